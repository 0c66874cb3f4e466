<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="prrr drive: position-controlled servo axis" guid="cbaa98215e8899b73242cf92a4c26c3c" description="Servo axis for a joint of the redundant 3(P)RRR manipulator: geared motor and load inertia with viscous and Coulomb friction, load input, optional backlash, sampled cascaded P/PI controller with encoder velocity estimate, current-loop lag, computation delay, speed and effort limits, quantising motor encoder" generationTool="prrr 0.1.0" version="0.1.0" variableNamingConvention="flat" numberOfEventIndicators="2">
  <ModelExchange modelIdentifier="prrr_drive" needsExecutionTool="false" completedIntegratorStepNotNeeded="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="prrr_drive" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <UnitDefinitions>
    <Unit name="s">
      <BaseUnit s="1"/>
      <DisplayUnit name="ms" factor="1000.0"/>
    </Unit>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Instance and model events (initialization, resources, tunable changes)"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logStatusError" description="Errors: refused calls and model failures (always logged)"/>
    <Category name="logStatusFatal" description="Fatal errors (always logged)"/>
    <Category name="logCalls" description="Every FMI function call (verbose)"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="2.0" stepSize="0.001"/>
  <VendorAnnotations>
    <Tool name="org.prrr">
      <Derivatives>
        <Variable name="position_ref" order="2"/>
        <Variable name="velocity_ff" order="2"/>
      </Derivatives>
    </Tool>
  </VendorAnnotations>
  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" description="Simulation time" causality="independent" variability="continuous">
      <Real unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="position_ref" valueReference="1" description="Commanded position [rad | m]; |position_ref| &lt;= 1e10, beyond any encoder&apos;s Int32 count" causality="input" variability="continuous">
      <Real min="-10000000000.0" max="10000000000.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="velocity_ff" valueReference="2" description="Velocity feed-forward [rad/s | m/s]; |velocity_ff| &lt;= 1e10" causality="input" variability="continuous">
      <Real min="-10000000000.0" max="10000000000.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="position_meas" valueReference="10" description="Encoder position (quantised) [rad | m]" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="position" valueReference="11" description="True joint position, after backlash [rad | m]" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="velocity" valueReference="12" description="Motor velocity [rad/s | m/s]" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="torque" valueReference="13" description="Actuator effort applied in the last internal step [N.m | N]" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="following_error" valueReference="14" description="position_ref - position_meas (modulo position_modulo when set) [rad | m]" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="encoder_count" valueReference="15" description="Encoder count since homing at position 0" causality="output" variability="discrete">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="saturated" valueReference="16" description="Effort limited in the last internal step" causality="output" variability="discrete">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="motor_position" valueReference="17" description="True motor position, before backlash [rad | m]" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="axis_kind" valueReference="20" description="0 = rotary joint (rad, N.m, kg.m2), 1 = linear axis (m, N, kg)" causality="parameter" variability="fixed">
      <Integer min="0" max="1" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="inertia" valueReference="21" description="Inertia at the joint moved by the drive besides the rotor and not in load_torque (gear output side) [kg.m2 | kg]" causality="parameter" variability="fixed">
      <Real min="1e-9" max="1000000.0" start="0.005"/>
    </ScalarVariable>
    <ScalarVariable name="viscous_friction" valueReference="22" description="Viscous friction coefficient [N.m.s/rad | N.s/m]" causality="parameter" variability="fixed">
      <Real min="0.0" max="1000000000.0" start="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="coulomb_friction" valueReference="23" description="Coulomb friction effort [N.m | N]" causality="parameter" variability="fixed">
      <Real min="0.0" max="1000000000.0" start="0.2"/>
    </ScalarVariable>
    <ScalarVariable name="coulomb_velocity" valueReference="24" description="Velocity scale of the smooth Coulomb friction tanh(v/v_s) [rad/s | m/s]" causality="parameter" variability="fixed">
      <Real min="1e-9" max="1000000.0" start="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="backlash" valueReference="25" description="Backlash (total play) between motor and joint; 0 = none [rad | m]" causality="parameter" variability="fixed">
      <Real min="0.0" max="1000.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="effort_limit" valueReference="26" description="Actuator saturation |torque| &lt;= effort_limit [N.m | N]" causality="parameter" variability="fixed">
      <Real min="1e-9" max="1000000000.0" start="25.0"/>
    </ScalarVariable>
    <ScalarVariable name="position_gain" valueReference="27" description="Position loop gain k_p" causality="parameter" variability="tunable">
      <Real unit="1/s" min="0.0" max="10000.0" start="125.0"/>
    </ScalarVariable>
    <ScalarVariable name="velocity_bandwidth" valueReference="28" description="Velocity loop bandwidth w_v (gain K_v = inertia * w_v)" causality="parameter" variability="tunable">
      <Real unit="1/s" min="0.0" max="1000000.0" start="500.0"/>
    </ScalarVariable>
    <ScalarVariable name="integral_time" valueReference="29" description="Velocity loop integral time T_i" causality="parameter" variability="tunable">
      <Real unit="s" displayUnit="ms" min="1e-6" max="1000000.0" start="0.008"/>
    </ScalarVariable>
    <ScalarVariable name="counts_per_rev" valueReference="30" description="Encoder counts per revolution (rotary axis; 3600 = 0.1 deg)" causality="parameter" variability="fixed">
      <Integer min="1" max="2147483647" start="3600"/>
    </ScalarVariable>
    <ScalarVariable name="counts_per_metre" valueReference="31" description="Encoder counts per metre (linear axis; 100000 = 10 um)" causality="parameter" variability="fixed">
      <Integer min="1" max="2147483647" start="100000"/>
    </ScalarVariable>
    <ScalarVariable name="internal_step" valueReference="32" description="Largest integration step: the plant is integrated with ceil(sample_time / internal_step) equal steps per controller sample; one doStep performs at most 1000000 of them (larger communication steps are discarded: retry smaller)" causality="parameter" variability="fixed">
      <Real unit="s" displayUnit="ms" min="1e-7" max="0.01" start="0.0001"/>
    </ScalarVariable>
    <ScalarVariable name="initial_position" valueReference="33" description="Motor and joint position at the start time [rad | m]; it must lie within the encoder&apos;s Int32 count range" causality="parameter" variability="fixed">
      <Real min="-10000000000.0" max="10000000000.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="position_modulo" valueReference="34" description="Modulo axis: the position error is taken in (-m/2, m/2] of this span, so a reference given as an angle in one turn (2*pi) is reached the short way across the wrap; 0 = off, else at least encoder_quantum [rad | m]" causality="parameter" variability="fixed">
      <Real min="0.0" max="10000000000.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="encoder_quantum" valueReference="40" description="Position quantum of the encoder, 2*pi/counts_per_rev or 1/counts_per_metre [rad | m]" causality="calculatedParameter" variability="fixed">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="load_torque" valueReference="50" description="Effort the mechanism demands at the joint (inverse-dynamics torque or force); it opposes the actuator: J a = torque - load_torque - friction [N.m | N]" causality="input" variability="continuous">
      <Real min="-10000000000.0" max="10000000000.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="torque_ff" valueReference="51" description="Effort feed-forward added to the controller output before the limit [N.m | N]" causality="input" variability="continuous">
      <Real min="-10000000000.0" max="10000000000.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="acceleration_ff" valueReference="52" description="Acceleration feed-forward: total_inertia * acceleration_ff is added to the controller output before the limit [rad/s2 | m/s2]" causality="input" variability="continuous">
      <Real min="-10000000000.0" max="10000000000.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="in_position" valueReference="60" description="|position_ref - position_meas| &lt;= in_position_window and |velocity| &lt;= position_gain * in_position_window" causality="output" variability="discrete">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="velocity_estimate" valueReference="61" description="Velocity the controller uses: encoder count differences over sample_time, first-order filtered [rad/s | m/s]" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="torque_command" valueReference="62" description="Effort command of the last tick, limited; the current loop follows it from the next tick on [N.m | N]" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="in_position_window" valueReference="70" description="Window of in_position; 0 = one joint error quantum of the paper: 0.1 deg (rotary) or 10 um (linear) [rad | m]" causality="parameter" variability="fixed">
      <Real min="0.0" max="10000000000.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gear_ratio" valueReference="71" description="Motor radians per joint radian (rotary) or per metre (linear: 2*pi / screw lead) [1 | rad/m]" causality="parameter" variability="fixed">
      <Real min="0.001" max="1000000.0" start="50.0"/>
    </ScalarVariable>
    <ScalarVariable name="encoder_counts" valueReference="72" description="Motor encoder counts per motor revolution (joint_quantum = 2*pi / (gear_ratio * encoder_counts)); 0 = the former joint-side encoder of counts_per_rev / counts_per_metre" causality="parameter" variability="fixed">
      <Integer min="0" max="2147483647" start="131072"/>
    </ScalarVariable>
    <ScalarVariable name="rotor_inertia" valueReference="73" description="Motor rotor inertia (with the gear&apos;s input side); reflected to the joint as gear_ratio^2 * rotor_inertia" causality="parameter" variability="fixed">
      <Real unit="kg.m2" min="0.0" max="1000.0" start="4e-6"/>
    </ScalarVariable>
    <ScalarVariable name="sample_time" valueReference="74" description="Controller sample time: ticks at t0 + k * sample_time; the plant is integrated with ceil(sample_time / internal_step) equal steps per sample" causality="parameter" variability="fixed">
      <Real unit="s" displayUnit="ms" min="1e-6" max="0.01" start="0.00025"/>
    </ScalarVariable>
    <ScalarVariable name="velocity_filter_time" valueReference="75" description="Time constant of the first-order filter of the encoder velocity estimate; 0 = unfiltered count differences" causality="parameter" variability="fixed">
      <Real unit="s" displayUnit="ms" min="0.0" max="1.0" start="0.00025"/>
    </ScalarVariable>
    <ScalarVariable name="current_time_constant" valueReference="76" description="Time constant of the current (torque) loop, a first-order lag; 0 = ideal" causality="parameter" variability="fixed">
      <Real unit="s" displayUnit="ms" min="0.0" max="1.0" start="0.0001"/>
    </ScalarVariable>
    <ScalarVariable name="speed_limit" valueReference="77" description="Limit of the velocity command |position loop + velocity_ff| [rad/s | m/s]" causality="parameter" variability="fixed">
      <Real min="1e-9" max="10000000000.0" start="10.0"/>
    </ScalarVariable>
    <ScalarVariable name="joint_quantum" valueReference="90" description="Position quantum of the encoder seen at the joint [rad | m]" causality="calculatedParameter" variability="fixed">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="total_inertia" valueReference="91" description="J = inertia + gear_ratio^2 * rotor_inertia, the inertia the plant and the velocity loop gain use [kg.m2 | kg]" causality="calculatedParameter" variability="fixed">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="der(motor_position)" valueReference="100" description="Model Exchange: time derivative of the state motor_position, = velocity [rad/s | m/s]" causality="local" variability="continuous">
      <Real derivative="11"/>
    </ScalarVariable>
    <ScalarVariable name="der(velocity)" valueReference="101" description="Model Exchange: time derivative of the state velocity, (torque - load_torque - viscous_friction velocity - coulomb_friction tanh(velocity / coulomb_velocity)) / total_inertia [rad/s2 | m/s2]" causality="local" variability="continuous">
      <Real derivative="6"/>
    </ScalarVariable>
    <ScalarVariable name="der(torque)" valueReference="102" description="Model Exchange: time derivative of the state torque, the current loop (command of the previous tick - torque) / current_time_constant; 0 without lag (torque is then reset at each tick) [N.m/s | N/s]" causality="local" variability="continuous">
      <Real derivative="7"/>
    </ScalarVariable>
    <ScalarVariable name="backlash_closing_up" valueReference="103" description="Model Exchange event indicator: with the joint free, the play left before the motor pushes it up (backlash/2 - (motor_position - position)); while pushing up, velocity; constant 1 without backlash [rad | m, or rad/s | m/s]" causality="local" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="backlash_closing_down" valueReference="104" description="Model Exchange event indicator: with the joint free, the play left before the motor pushes it down (backlash/2 + (motor_position - position)); while pushing down, -velocity; constant 1 without backlash [rad | m, or rad/s | m/s]" causality="local" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="controller_ticks" valueReference="105" description="Controller ticks done since the start time (the tick at the start time included)" causality="local" variability="discrete">
      <Integer/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5" dependencies="11"/>
      <Unknown index="6" dependencies="6"/>
      <Unknown index="7" dependencies="7"/>
      <Unknown index="8" dependencies="2"/>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
      <Unknown index="11" dependencies="11"/>
      <Unknown index="31" dependencies="2"/>
      <Unknown index="32" dependencies=""/>
      <Unknown index="33" dependencies=""/>
    </Outputs>
    <Derivatives>
      <Unknown index="44" dependencies="6"/>
      <Unknown index="45" dependencies="6 7 28"/>
      <Unknown index="46" dependencies="7"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="4"/>
      <Unknown index="5"/>
      <Unknown index="6"/>
      <Unknown index="7"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="27"/>
      <Unknown index="31"/>
      <Unknown index="32"/>
      <Unknown index="33"/>
      <Unknown index="42"/>
      <Unknown index="43"/>
      <Unknown index="44"/>
      <Unknown index="45"/>
      <Unknown index="46"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
