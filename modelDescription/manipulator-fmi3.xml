<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="prrr manipulator: redundant 3(P)RRR with switching patterns" instantiationToken="5ab229ed654f559cff2b2d63e8999c10" description="Kinematically redundant planar 3(P)RRR parallel manipulator: inverse and forward kinematics, Jacobians, kappa/eta/gamma, eq 14 pose-error bounds and optimised switching patterns of the prismatic actuator" generationTool="prrr 0.1.0" version="0.1.0" variableNamingConvention="flat">
  <ModelExchange modelIdentifier="prrr_manipulator" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" needsCompletedIntegratorStep="true"/>
  <CoSimulation modelIdentifier="prrr_manipulator" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="2" hasEventMode="false" providesIntermediateUpdate="false" canReturnEarlyAfterIntermediateUpdate="false"/>
  <UnitDefinitions>
    <Unit name="s">
      <BaseUnit s="1"/>
      <DisplayUnit name="ms" factor="1000.0"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
      <DisplayUnit name="mm" factor="1000.0"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="m/rad">
      <BaseUnit m="1" rad="-1"/>
      <DisplayUnit name="mm/deg" factor="17.453292519943293"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
      <DisplayUnit name="deg/s" factor="57.29577951308232"/>
      <DisplayUnit name="rpm" factor="9.549296585513721"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
      <DisplayUnit name="mm/s" factor="1000.0"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
      <DisplayUnit name="mm/s2" factor="1000.0"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <Float64Type name="Time_si" quantity="Time" unit="s"/>
    <Float64Type name="Length" quantity="Length" unit="m" displayUnit="mm"/>
    <Float64Type name="Angle" quantity="Angle" unit="rad" displayUnit="deg"/>
    <Float64Type name="LengthPerAngle" quantity="LengthPerAngle" unit="m/rad" displayUnit="mm/deg"/>
    <Float64Type name="AngularVelocity" quantity="AngularVelocity" unit="rad/s" displayUnit="deg/s"/>
    <Float64Type name="Velocity" quantity="Velocity" unit="m/s" displayUnit="mm/s"/>
    <Float64Type name="Acceleration" quantity="Acceleration" unit="m/s2" displayUnit="mm/s2"/>
    <Float64Type name="Time" quantity="Time" unit="s" displayUnit="ms"/>
    <Float64Type name="Torque" quantity="Torque" unit="N.m"/>
    <Float64Type name="Force" quantity="Force" unit="N"/>
    <Float64Type name="Mass" quantity="Mass" unit="kg"/>
    <Float64Type name="MomentOfInertia" quantity="MomentOfInertia" unit="kg.m2"/>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Instance and model events (initialization, resources, tunable changes)"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logStatusError" description="Errors: refused calls and model failures (always logged)"/>
    <Category name="logStatusFatal" description="Fatal errors (always logged)"/>
    <Category name="logCalls" description="Every FMI function call (verbose)"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="19.85" stepSize="0.001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" description="Simulation time" causality="independent" variability="continuous" declaredType="Time_si"/>
    <Float64 name="x_ref" valueReference="1" description="Desired x of the platform point E = B1 (follow mode)" causality="input" variability="continuous" declaredType="Length" start="0.37"/>
    <Float64 name="y_ref" valueReference="2" description="Desired y of E (follow mode)" causality="input" variability="continuous" declaredType="Length" start="0.55"/>
    <Float64 name="phi_ref" valueReference="3" description="Desired platform orientation (follow mode)" causality="input" variability="continuous" declaredType="Angle" start="0.0"/>
    <Float64 name="delta_cmd" valueReference="4" description="Commanded prismatic position (follow mode, delta_source = 0); outside [delta_min, delta_max] it is refused with a warning and the last valid value held" causality="input" variability="continuous" declaredType="Length" start="0.0"/>
    <Float64 name="target_x" valueReference="5" description="x of the end of the next straight segment (follow mode, delta_source = 2)" causality="input" variability="continuous" declaredType="Length" start="0.37"/>
    <Float64 name="target_y" valueReference="6" description="y of the end of the next straight segment" causality="input" variability="continuous" declaredType="Length" start="0.55"/>
    <Int32 name="switch_request" valueReference="7" description="Request counter (delta_source = 2): each increment optimises delta for the segment from the current pose to (target_x, target_y) and switches; hold the pose while switching is true" causality="input" variability="discrete" start="0"/>
    <Float64 name="theta1_meas" valueReference="8" description="Measured theta1 from a drive (use_measured)" causality="input" variability="continuous" declaredType="Angle" start="0.0"/>
    <Float64 name="theta2_meas" valueReference="9" description="Measured theta2 (use_measured)" causality="input" variability="continuous" declaredType="Angle" start="0.0"/>
    <Float64 name="theta3_meas" valueReference="10" description="Measured theta3 (use_measured)" causality="input" variability="continuous" declaredType="Angle" start="0.0"/>
    <Float64 name="delta_meas" valueReference="11" description="Measured delta (use_measured)" causality="input" variability="continuous" declaredType="Length" start="0.0"/>
    <Float64 name="theta1" valueReference="20" description="Actuator setpoint theta1 (eq 8), for a drive model" causality="output" variability="continuous" declaredType="Angle"/>
    <Float64 name="theta2" valueReference="21" description="Actuator setpoint theta2" causality="output" variability="continuous" declaredType="Angle"/>
    <Float64 name="theta3" valueReference="22" description="Actuator setpoint theta3" causality="output" variability="continuous" declaredType="Angle"/>
    <Float64 name="delta" valueReference="23" description="Prismatic actuator setpoint delta (eq 6)" causality="output" variability="continuous" declaredType="Length"/>
    <Float64 name="psi1" valueReference="24" description="Passive elbow angle psi1 (eq 7)" causality="output" variability="continuous" declaredType="Angle"/>
    <Float64 name="psi2" valueReference="25" description="Passive elbow angle psi2" causality="output" variability="continuous" declaredType="Angle"/>
    <Float64 name="psi3" valueReference="26" description="Passive elbow angle psi3" causality="output" variability="continuous" declaredType="Angle"/>
    <Float64 name="x" valueReference="27" description="Desired x of E" causality="output" variability="continuous" declaredType="Length"/>
    <Float64 name="y" valueReference="28" description="Desired y of E" causality="output" variability="continuous" declaredType="Length"/>
    <Float64 name="phi" valueReference="29" description="Desired orientation" causality="output" variability="continuous" declaredType="Angle"/>
    <Float64 name="err_x" valueReference="30" description="Linear error bound on x (eq 14; 1.7976931348623157e308, the largest Float64, where unbounded at a singularity)" causality="output" variability="continuous" declaredType="Length"/>
    <Float64 name="err_y" valueReference="31" description="Linear error bound on y (eq 14; largest Float64 where unbounded)" causality="output" variability="continuous" declaredType="Length"/>
    <Float64 name="err_phi" valueReference="32" description="Linear error bound on phi (eq 14; largest Float64 where unbounded)" causality="output" variability="continuous" declaredType="Angle"/>
    <Float64 name="err_xy" valueReference="33" description="Translational error bound sqrt(err_x^2 + err_y^2) (eq 21; largest Float64 where unbounded)" causality="output" variability="continuous" declaredType="Length"/>
    <Float64 name="kappa" valueReference="34" description="Condition number of the rotary block of J&apos; (eq 15; 1.7976931348623157e308, the largest Float64, at a singularity)" causality="output" variability="continuous"/>
    <Float64 name="eta" valueReference="35" description="Dexterity 1/kappa (eq 19)" causality="output" variability="continuous"/>
    <Float64 name="gamma" valueReference="36" description="Gain of the rotary block of J&apos; (eq 20; largest Float64 at a singularity)" causality="output" variability="continuous" declaredType="LengthPerAngle"/>
    <Float64 name="det_a" valueReference="37" description="det A / (l12 l22 l32 |B1B3|): sign = assembly mode, 0 = type-II singularity" causality="output" variability="continuous"/>
    <Boolean name="reachable" valueReference="38" description="The desired pose is reachable (else the last valid setpoints are held)" causality="output" variability="discrete"/>
    <Boolean name="singular" valueReference="39" description="The configuration is at a type-I or type-II singularity" causality="output" variability="discrete"/>
    <Int32 name="segment" valueReference="40" description="Side of the built-in trajectory being travelled (1-based; follow mode: switches done)" causality="output" variability="discrete"/>
    <Boolean name="switching" valueReference="41" description="delta is travelling to a new value; the pose is held" causality="output" variability="discrete"/>
    <Float64 name="theta1_dot" valueReference="42" description="Rate of theta1 (velocity feed-forward for a drive)" causality="output" variability="continuous" declaredType="AngularVelocity"/>
    <Float64 name="theta2_dot" valueReference="43" description="Rate of theta2" causality="output" variability="continuous" declaredType="AngularVelocity"/>
    <Float64 name="theta3_dot" valueReference="44" description="Rate of theta3" causality="output" variability="continuous" declaredType="AngularVelocity"/>
    <Float64 name="delta_dot" valueReference="45" description="Rate of delta (0 while the pose is unreachable)" causality="output" variability="continuous" declaredType="Velocity"/>
    <Float64 name="x_act" valueReference="46" description="Actual x from the measured joints by forward kinematics (use_measured; else x)" causality="output" variability="continuous" declaredType="Length"/>
    <Float64 name="y_act" valueReference="47" description="Actual y (use_measured; else y)" causality="output" variability="continuous" declaredType="Length"/>
    <Float64 name="phi_act" valueReference="48" description="Actual phi (use_measured; else phi)" causality="output" variability="continuous" declaredType="Angle"/>
    <Float64 name="dev_x" valueReference="49" description="x_act - x (use_measured)" causality="output" variability="continuous" declaredType="Length"/>
    <Float64 name="dev_y" valueReference="50" description="y_act - y (use_measured)" causality="output" variability="continuous" declaredType="Length"/>
    <Float64 name="dev_phi" valueReference="51" description="phi_act - phi (use_measured)" causality="output" variability="continuous" declaredType="Angle"/>
    <Float64 name="dev_xy" valueReference="52" description="sqrt(dev_x^2 + dev_y^2) (use_measured)" causality="output" variability="continuous" declaredType="Length"/>
    <Float64 name="nl_err_xy" valueReference="53" description="Nonlinear worst case of the translational error over the 16 corners of the joint-error box (compute_nonlinear; 1.7976931348623157e308, the largest Float64, where a corner has no pose)" causality="output" variability="continuous" declaredType="Length"/>
    <Float64 name="nl_err_phi" valueReference="54" description="Nonlinear worst case of the orientation error (compute_nonlinear; largest Float64 where a corner has no pose)" causality="output" variability="continuous" declaredType="Angle"/>
    <Int32 name="operating_mode" valueReference="100" description="0 = trajectory mode (built-in trajectory and switching pattern), 1 = follow mode (pose from the inputs)" causality="parameter" variability="fixed" min="0" max="1" start="0"/>
    <Int32 name="criterion" valueReference="101" description="Switching-pattern criterion: 0 = none (non-redundant 3RRR, delta = 0, ddelta ignored), 1 = dexterity eta, 2 = gain gamma" causality="parameter" variability="fixed" min="0" max="2" start="2"/>
    <Int32 name="delta_source" valueReference="102" description="Follow mode: 0 = input delta_cmd, 1 = parameter delta_hold, 2 = switched by the FMU on switch_request" causality="parameter" variability="fixed" min="0" max="2" start="0"/>
    <Float64 name="delta_hold" valueReference="103" description="delta held in follow mode with delta_source = 1" causality="parameter" variability="fixed" declaredType="Length" start="0.0"/>
    <Boolean name="use_measured" valueReference="104" description="Compute the actual pose from theta*_meas, delta_meas by forward kinematics" causality="parameter" variability="fixed" start="false"/>
    <Boolean name="compute_nonlinear" valueReference="105" description="Also compute the nonlinear worst case (16 forward kinematics per step)" causality="parameter" variability="fixed" start="false"/>
    <Int32 name="mode1" valueReference="106" description="Working mode of chain 1: sign of psi1 (+1 or -1)" causality="parameter" variability="fixed" min="-1" max="1" start="1"/>
    <Int32 name="mode2" valueReference="107" description="Working mode of chain 2 (+1 or -1)" causality="parameter" variability="fixed" min="-1" max="1" start="1"/>
    <Int32 name="mode3" valueReference="108" description="Working mode of chain 3 (+1 or -1)" causality="parameter" variability="fixed" min="-1" max="1" start="1"/>
    <Float64 name="dtheta1" valueReference="109" description="Joint error of theta1 (eq 14; paper: 0.1 deg)" causality="parameter" variability="fixed" declaredType="Angle" min="0.0" max="1.0" start="0.0017453292519943296"/>
    <Float64 name="dtheta2" valueReference="110" description="Joint error of theta2" causality="parameter" variability="fixed" declaredType="Angle" min="0.0" max="1.0" start="0.0017453292519943296"/>
    <Float64 name="dtheta3" valueReference="111" description="Joint error of theta3" causality="parameter" variability="fixed" declaredType="Angle" min="0.0" max="1.0" start="0.0017453292519943296"/>
    <Float64 name="ddelta" valueReference="112" description="Joint error of delta (paper: 10 um)" causality="parameter" variability="fixed" declaredType="Length" min="0.0" max="1.0" start="1e-5"/>
    <Float64 name="x_A1" valueReference="120" description="Base joint A1 at delta = 0, x" causality="parameter" variability="fixed" declaredType="Length" start="0.6"/>
    <Float64 name="y_A1" valueReference="121" description="Base joint A1 at delta = 0, y" causality="parameter" variability="fixed" declaredType="Length" start="1.0392304845413265"/>
    <Float64 name="x_A2" valueReference="122" description="Base joint A2, x" causality="parameter" variability="fixed" declaredType="Length" start="0.0"/>
    <Float64 name="y_A2" valueReference="123" description="Base joint A2, y" causality="parameter" variability="fixed" declaredType="Length" start="0.0"/>
    <Float64 name="x_A3" valueReference="124" description="Base joint A3, x" causality="parameter" variability="fixed" declaredType="Length" start="1.2"/>
    <Float64 name="y_A3" valueReference="125" description="Base joint A3, y" causality="parameter" variability="fixed" declaredType="Length" start="0.0"/>
    <Float64 name="x_B1p" valueReference="126" description="Platform joint B1 in the platform frame, x (the pose is that of E; E = B1 when 0)" causality="parameter" variability="fixed" declaredType="Length" start="0.0"/>
    <Float64 name="y_B1p" valueReference="127" description="Platform joint B1 in the platform frame, y" causality="parameter" variability="fixed" declaredType="Length" start="0.0"/>
    <Float64 name="x_B2p" valueReference="128" description="Platform joint B2 in the platform frame, x" causality="parameter" variability="fixed" declaredType="Length" start="-0.1"/>
    <Float64 name="y_B2p" valueReference="129" description="Platform joint B2 in the platform frame, y" causality="parameter" variability="fixed" declaredType="Length" start="-0.17320508075688773"/>
    <Float64 name="x_B3p" valueReference="130" description="Platform joint B3 in the platform frame, x" causality="parameter" variability="fixed" declaredType="Length" start="0.1"/>
    <Float64 name="y_B3p" valueReference="131" description="Platform joint B3 in the platform frame, y" causality="parameter" variability="fixed" declaredType="Length" start="-0.17320508075688773"/>
    <Float64 name="l11" valueReference="132" description="Proximal link of chain 1" causality="parameter" variability="fixed" declaredType="Length" min="1e-6" max="100.0" start="0.6"/>
    <Float64 name="l12" valueReference="133" description="Distal link of chain 1" causality="parameter" variability="fixed" declaredType="Length" min="1e-6" max="100.0" start="0.6"/>
    <Float64 name="l21" valueReference="134" description="Proximal link of chain 2" causality="parameter" variability="fixed" declaredType="Length" min="1e-6" max="100.0" start="0.6"/>
    <Float64 name="l22" valueReference="135" description="Distal link of chain 2" causality="parameter" variability="fixed" declaredType="Length" min="1e-6" max="100.0" start="0.6"/>
    <Float64 name="l31" valueReference="136" description="Proximal link of chain 3" causality="parameter" variability="fixed" declaredType="Length" min="1e-6" max="100.0" start="0.6"/>
    <Float64 name="l32" valueReference="137" description="Distal link of chain 3" causality="parameter" variability="fixed" declaredType="Length" min="1e-6" max="100.0" start="0.6"/>
    <Float64 name="alpha" valueReference="138" description="Direction of the prismatic actuator against the x axis (eq 6)" causality="parameter" variability="fixed" declaredType="Angle" start="0.0"/>
    <Float64 name="delta_min" valueReference="139" description="Lower limit of delta" causality="parameter" variability="fixed" declaredType="Length" start="-0.5"/>
    <Float64 name="delta_max" valueReference="140" description="Upper limit of delta" causality="parameter" variability="fixed" declaredType="Length" start="0.5"/>
    <Int32 name="n_corners" valueReference="150" description="Corners of the built-in closed trajectory (3 to 8), travelled clockwise" causality="parameter" variability="fixed" min="3" max="8" start="3"/>
    <Float64 name="trajectory_phi" valueReference="151" description="Constant platform orientation along the built-in trajectory" causality="parameter" variability="fixed" declaredType="Angle" start="0.0"/>
    <Float64 name="corner1_x" valueReference="152" description="Corner of the built-in trajectory (trajectory mode)" causality="parameter" variability="fixed" declaredType="Length" start="0.555"/>
    <Float64 name="corner1_y" valueReference="153" description="Corner of the built-in trajectory (trajectory mode)" causality="parameter" variability="fixed" declaredType="Length" start="0.572"/>
    <Float64 name="corner2_x" valueReference="154" description="Corner of the built-in trajectory (trajectory mode)" causality="parameter" variability="fixed" declaredType="Length" start="0.185"/>
    <Float64 name="corner2_y" valueReference="155" description="Corner of the built-in trajectory (trajectory mode)" causality="parameter" variability="fixed" declaredType="Length" start="0.525"/>
    <Float64 name="corner3_x" valueReference="156" description="Corner of the built-in trajectory (trajectory mode)" causality="parameter" variability="fixed" declaredType="Length" start="0.293"/>
    <Float64 name="corner3_y" valueReference="157" description="Corner of the built-in trajectory (trajectory mode)" causality="parameter" variability="fixed" declaredType="Length" start="0.821"/>
    <Float64 name="corner4_x" valueReference="158" description="Corner of the built-in trajectory (trajectory mode)" causality="parameter" variability="fixed" declaredType="Length" start="0.0"/>
    <Float64 name="corner4_y" valueReference="159" description="Corner of the built-in trajectory (trajectory mode)" causality="parameter" variability="fixed" declaredType="Length" start="0.0"/>
    <Float64 name="corner5_x" valueReference="160" description="Corner of the built-in trajectory (trajectory mode)" causality="parameter" variability="fixed" declaredType="Length" start="0.0"/>
    <Float64 name="corner5_y" valueReference="161" description="Corner of the built-in trajectory (trajectory mode)" causality="parameter" variability="fixed" declaredType="Length" start="0.0"/>
    <Float64 name="corner6_x" valueReference="162" description="Corner of the built-in trajectory (trajectory mode)" causality="parameter" variability="fixed" declaredType="Length" start="0.0"/>
    <Float64 name="corner6_y" valueReference="163" description="Corner of the built-in trajectory (trajectory mode)" causality="parameter" variability="fixed" declaredType="Length" start="0.0"/>
    <Float64 name="corner7_x" valueReference="164" description="Corner of the built-in trajectory (trajectory mode)" causality="parameter" variability="fixed" declaredType="Length" start="0.0"/>
    <Float64 name="corner7_y" valueReference="165" description="Corner of the built-in trajectory (trajectory mode)" causality="parameter" variability="fixed" declaredType="Length" start="0.0"/>
    <Float64 name="corner8_x" valueReference="166" description="Corner of the built-in trajectory (trajectory mode)" causality="parameter" variability="fixed" declaredType="Length" start="0.0"/>
    <Float64 name="corner8_y" valueReference="167" description="Corner of the built-in trajectory (trajectory mode)" causality="parameter" variability="fixed" declaredType="Length" start="0.0"/>
    <Float64 name="speed" valueReference="170" description="Platform path speed limit" causality="parameter" variability="fixed" declaredType="Velocity" min="1e-6" max="10.0" start="0.1"/>
    <Float64 name="acceleration" valueReference="171" description="Platform path acceleration limit" causality="parameter" variability="fixed" declaredType="Acceleration" min="1e-6" max="100.0" start="0.5"/>
    <Float64 name="delta_speed" valueReference="172" description="Speed limit of delta during a switch" causality="parameter" variability="fixed" declaredType="Velocity" min="1e-6" max="10.0" start="0.1"/>
    <Float64 name="delta_acceleration" valueReference="173" description="Acceleration limit of delta during a switch" causality="parameter" variability="fixed" declaredType="Acceleration" min="1e-6" max="100.0" start="0.5"/>
    <Int32 name="samples_per_side" valueReference="174" description="Samples per side for the switching-pattern optimisation (paper: 51)" causality="parameter" variability="fixed" min="2" max="10000" start="51"/>
    <Float64 name="cycle_time" valueReference="200" description="Duration of one cycle of the built-in trajectory, switches included" causality="calculatedParameter" variability="fixed" declaredType="Time"/>
    <Float64 name="pattern_delta1" valueReference="201" description="Optimised delta of this side of the built-in trajectory (0 beyond n_corners)" causality="calculatedParameter" variability="fixed" declaredType="Length"/>
    <Float64 name="pattern_delta2" valueReference="202" description="Optimised delta of this side of the built-in trajectory (0 beyond n_corners)" causality="calculatedParameter" variability="fixed" declaredType="Length"/>
    <Float64 name="pattern_delta3" valueReference="203" description="Optimised delta of this side of the built-in trajectory (0 beyond n_corners)" causality="calculatedParameter" variability="fixed" declaredType="Length"/>
    <Float64 name="pattern_delta4" valueReference="204" description="Optimised delta of this side of the built-in trajectory (0 beyond n_corners)" causality="calculatedParameter" variability="fixed" declaredType="Length"/>
    <Float64 name="pattern_delta5" valueReference="205" description="Optimised delta of this side of the built-in trajectory (0 beyond n_corners)" causality="calculatedParameter" variability="fixed" declaredType="Length"/>
    <Float64 name="pattern_delta6" valueReference="206" description="Optimised delta of this side of the built-in trajectory (0 beyond n_corners)" causality="calculatedParameter" variability="fixed" declaredType="Length"/>
    <Float64 name="pattern_delta7" valueReference="207" description="Optimised delta of this side of the built-in trajectory (0 beyond n_corners)" causality="calculatedParameter" variability="fixed" declaredType="Length"/>
    <Float64 name="pattern_delta8" valueReference="208" description="Optimised delta of this side of the built-in trajectory (0 beyond n_corners)" causality="calculatedParameter" variability="fixed" declaredType="Length"/>
    <Boolean name="pattern_feasible" valueReference="209" description="Every side has a feasible delta and every corner switch is feasible" causality="calculatedParameter" variability="fixed"/>
    <Float64 name="theta1_true" valueReference="220" description="True (load-side) theta1 from a drive&apos;s position (use_true)" causality="input" variability="continuous" declaredType="Angle" start="0.0"/>
    <Float64 name="theta2_true" valueReference="221" description="True theta2 (use_true)" causality="input" variability="continuous" declaredType="Angle" start="0.0"/>
    <Float64 name="theta3_true" valueReference="222" description="True theta3 (use_true)" causality="input" variability="continuous" declaredType="Angle" start="0.0"/>
    <Float64 name="delta_true" valueReference="223" description="True delta (use_true)" causality="input" variability="continuous" declaredType="Length" start="0.0"/>
    <Float64 name="dev_phys_x" valueReference="230" description="Physical pose error in x: forward kinematics of theta*_true, delta_true minus x (use_true; else 0)" causality="output" variability="continuous" declaredType="Length"/>
    <Float64 name="dev_phys_y" valueReference="231" description="Physical pose error in y (use_true; else 0)" causality="output" variability="continuous" declaredType="Length"/>
    <Float64 name="dev_phys_phi" valueReference="232" description="Physical orientation error (use_true; else 0)" causality="output" variability="continuous" declaredType="Angle"/>
    <Float64 name="dev_phys_xy" valueReference="233" description="sqrt(dev_phys_x^2 + dev_phys_y^2) (use_true; else 0)" causality="output" variability="continuous" declaredType="Length"/>
    <Float64 name="tau1" valueReference="234" description="Joint torque of theta1 that the commanded motion needs (rigid-body inverse dynamics, for a drive&apos;s load_torque; 0 where it has none)" causality="output" variability="continuous" declaredType="Torque"/>
    <Float64 name="tau2" valueReference="235" description="Joint torque of theta2 for the commanded motion" causality="output" variability="continuous" declaredType="Torque"/>
    <Float64 name="tau3" valueReference="236" description="Joint torque of theta3 for the commanded motion" causality="output" variability="continuous" declaredType="Torque"/>
    <Float64 name="f_delta" valueReference="237" description="Force of the prismatic actuator delta for the commanded motion (the carriage carries A1)" causality="output" variability="continuous" declaredType="Force"/>
    <Float64 name="wait_time" valueReference="238" description="Time the built-in trajectory has waited at corners and switch ends for the joints to be in position (trajectory mode, use_measured, wait_in_position)" causality="output" variability="continuous" declaredType="Time"/>
    <Boolean name="waiting" valueReference="239" description="The built-in trajectory is held at a corner or switch end until the measured joints are in position" causality="output" variability="discrete"/>
    <Boolean name="use_true" valueReference="250" description="Compute dev_phys_* from theta*_true, delta_true by forward kinematics (else they are 0)" causality="parameter" variability="fixed" start="false"/>
    <Boolean name="wait_in_position" valueReference="251" description="Trajectory mode with use_measured: leave a corner or the end of a delta switch only once |theta*_meas - theta*| &lt;= dtheta* and |delta_meas - delta| &lt;= ddelta" causality="parameter" variability="fixed" start="true"/>
    <Float64 name="in_position_timeout" valueReference="252" description="Longest wait for the joints to be in position at one corner or switch end; then the trajectory goes on with a warning" causality="parameter" variability="fixed" declaredType="Time" min="0.0" max="1000000.0" start="1.0"/>
    <Float64 name="m_proximal1" valueReference="253" description="Mass of proximal link 1" causality="parameter" variability="fixed" declaredType="Mass" min="0.0" max="10000.0" start="1.2"/>
    <Float64 name="i_proximal1" valueReference="254" description="Inertia of proximal link 1 about its middle (rod: m l^2 / 12)" causality="parameter" variability="fixed" declaredType="MomentOfInertia" min="0.0" max="10000.0" start="0.036"/>
    <Float64 name="m_proximal2" valueReference="255" description="Mass of proximal link 2" causality="parameter" variability="fixed" declaredType="Mass" min="0.0" max="10000.0" start="1.2"/>
    <Float64 name="i_proximal2" valueReference="256" description="Inertia of proximal link 2 about its middle" causality="parameter" variability="fixed" declaredType="MomentOfInertia" min="0.0" max="10000.0" start="0.036"/>
    <Float64 name="m_proximal3" valueReference="257" description="Mass of proximal link 3" causality="parameter" variability="fixed" declaredType="Mass" min="0.0" max="10000.0" start="1.2"/>
    <Float64 name="i_proximal3" valueReference="258" description="Inertia of proximal link 3 about its middle" causality="parameter" variability="fixed" declaredType="MomentOfInertia" min="0.0" max="10000.0" start="0.036"/>
    <Float64 name="m_distal1" valueReference="259" description="Mass of distal link 1" causality="parameter" variability="fixed" declaredType="Mass" min="0.0" max="10000.0" start="0.8"/>
    <Float64 name="i_distal1" valueReference="260" description="Inertia of distal link 1 about its middle (rod: m l^2 / 12)" causality="parameter" variability="fixed" declaredType="MomentOfInertia" min="0.0" max="10000.0" start="0.024"/>
    <Float64 name="m_distal2" valueReference="261" description="Mass of distal link 2" causality="parameter" variability="fixed" declaredType="Mass" min="0.0" max="10000.0" start="0.8"/>
    <Float64 name="i_distal2" valueReference="262" description="Inertia of distal link 2 about its middle" causality="parameter" variability="fixed" declaredType="MomentOfInertia" min="0.0" max="10000.0" start="0.024"/>
    <Float64 name="m_distal3" valueReference="263" description="Mass of distal link 3" causality="parameter" variability="fixed" declaredType="Mass" min="0.0" max="10000.0" start="0.8"/>
    <Float64 name="i_distal3" valueReference="264" description="Inertia of distal link 3 about its middle" causality="parameter" variability="fixed" declaredType="MomentOfInertia" min="0.0" max="10000.0" start="0.024"/>
    <Float64 name="m_platform" valueReference="265" description="Platform mass" causality="parameter" variability="fixed" declaredType="Mass" min="0.0" max="10000.0" start="2.0"/>
    <Float64 name="i_platform" valueReference="266" description="Platform inertia about its centre of mass (triangle of side s: m s^2 / 12)" causality="parameter" variability="fixed" declaredType="MomentOfInertia" min="0.0" max="10000.0" start="0.006666666666666667"/>
    <Float64 name="x_platform_com" valueReference="267" description="Platform centre of mass in the platform frame, x (default: centroid of B&apos;1 B&apos;2 B&apos;3)" causality="parameter" variability="fixed" declaredType="Length" start="0.0"/>
    <Float64 name="y_platform_com" valueReference="268" description="Platform centre of mass in the platform frame, y" causality="parameter" variability="fixed" declaredType="Length" start="-0.11547005383792515"/>
    <Float64 name="m_carriage" valueReference="269" description="Mass moved with delta: carriage, A1 bearing, motor and gear of chain 1" causality="parameter" variability="fixed" declaredType="Mass" min="0.0" max="10000.0" start="6.0"/>
    <Float64 name="in_position_poll" valueReference="280" description="Model Exchange: while the trajectory waits at a corner or switch end (wait_in_position), the in-position condition is checked at time events this far apart" causality="parameter" variability="fixed" declaredType="Time" min="1e-6" max="1.0" start="0.001"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="20" dependencies="1 2 3 4"/>
    <Output valueReference="21" dependencies="1 2 3"/>
    <Output valueReference="22" dependencies="1 2 3"/>
    <Output valueReference="23" dependencies="4"/>
    <Output valueReference="24" dependencies="1 2 3 4"/>
    <Output valueReference="25" dependencies="1 2 3"/>
    <Output valueReference="26" dependencies="1 2 3"/>
    <Output valueReference="27" dependencies="1"/>
    <Output valueReference="28" dependencies="2"/>
    <Output valueReference="29" dependencies="3"/>
    <Output valueReference="30" dependencies="1 2 3 4"/>
    <Output valueReference="31" dependencies="1 2 3 4"/>
    <Output valueReference="32" dependencies="1 2 3 4"/>
    <Output valueReference="33" dependencies="1 2 3 4"/>
    <Output valueReference="34" dependencies="1 2 3 4"/>
    <Output valueReference="35" dependencies="1 2 3 4"/>
    <Output valueReference="36" dependencies="1 2 3 4"/>
    <Output valueReference="37" dependencies="1 2 3 4"/>
    <Output valueReference="38" dependencies="1 2 3 4"/>
    <Output valueReference="39" dependencies="1 2 3 4"/>
    <Output valueReference="40" dependencies=""/>
    <Output valueReference="41" dependencies=""/>
    <Output valueReference="42" dependencies="1 2 3 4"/>
    <Output valueReference="43" dependencies="1 2 3 4"/>
    <Output valueReference="44" dependencies="1 2 3 4"/>
    <Output valueReference="45" dependencies="1 2 3 4"/>
    <Output valueReference="46" dependencies="1 2 3 8 9 10 11"/>
    <Output valueReference="47" dependencies="1 2 3 8 9 10 11"/>
    <Output valueReference="48" dependencies="1 2 3 8 9 10 11"/>
    <Output valueReference="49" dependencies="1 2 3 8 9 10 11"/>
    <Output valueReference="50" dependencies="1 2 3 8 9 10 11"/>
    <Output valueReference="51" dependencies="1 2 3 8 9 10 11"/>
    <Output valueReference="52" dependencies="1 2 3 8 9 10 11"/>
    <Output valueReference="53" dependencies="1 2 3 4"/>
    <Output valueReference="54" dependencies="1 2 3 4"/>
    <Output valueReference="230" dependencies="1 2 3 220 221 222 223"/>
    <Output valueReference="231" dependencies="1 2 3 220 221 222 223"/>
    <Output valueReference="232" dependencies="1 2 3 220 221 222 223"/>
    <Output valueReference="233" dependencies="1 2 3 220 221 222 223"/>
    <Output valueReference="234" dependencies="1 2 3 4"/>
    <Output valueReference="235" dependencies="1 2 3 4"/>
    <Output valueReference="236" dependencies="1 2 3 4"/>
    <Output valueReference="237" dependencies="1 2 3 4"/>
    <Output valueReference="238" dependencies=""/>
    <Output valueReference="239" dependencies=""/>
    <InitialUnknown valueReference="20"/>
    <InitialUnknown valueReference="21"/>
    <InitialUnknown valueReference="22"/>
    <InitialUnknown valueReference="23"/>
    <InitialUnknown valueReference="24"/>
    <InitialUnknown valueReference="25"/>
    <InitialUnknown valueReference="26"/>
    <InitialUnknown valueReference="27"/>
    <InitialUnknown valueReference="28"/>
    <InitialUnknown valueReference="29"/>
    <InitialUnknown valueReference="30"/>
    <InitialUnknown valueReference="31"/>
    <InitialUnknown valueReference="32"/>
    <InitialUnknown valueReference="33"/>
    <InitialUnknown valueReference="34"/>
    <InitialUnknown valueReference="35"/>
    <InitialUnknown valueReference="36"/>
    <InitialUnknown valueReference="37"/>
    <InitialUnknown valueReference="38"/>
    <InitialUnknown valueReference="39"/>
    <InitialUnknown valueReference="40"/>
    <InitialUnknown valueReference="41"/>
    <InitialUnknown valueReference="42"/>
    <InitialUnknown valueReference="43"/>
    <InitialUnknown valueReference="44"/>
    <InitialUnknown valueReference="45"/>
    <InitialUnknown valueReference="46"/>
    <InitialUnknown valueReference="47"/>
    <InitialUnknown valueReference="48"/>
    <InitialUnknown valueReference="49"/>
    <InitialUnknown valueReference="50"/>
    <InitialUnknown valueReference="51"/>
    <InitialUnknown valueReference="52"/>
    <InitialUnknown valueReference="53"/>
    <InitialUnknown valueReference="54"/>
    <InitialUnknown valueReference="200"/>
    <InitialUnknown valueReference="201"/>
    <InitialUnknown valueReference="202"/>
    <InitialUnknown valueReference="203"/>
    <InitialUnknown valueReference="204"/>
    <InitialUnknown valueReference="205"/>
    <InitialUnknown valueReference="206"/>
    <InitialUnknown valueReference="207"/>
    <InitialUnknown valueReference="208"/>
    <InitialUnknown valueReference="209"/>
    <InitialUnknown valueReference="230"/>
    <InitialUnknown valueReference="231"/>
    <InitialUnknown valueReference="232"/>
    <InitialUnknown valueReference="233"/>
    <InitialUnknown valueReference="234"/>
    <InitialUnknown valueReference="235"/>
    <InitialUnknown valueReference="236"/>
    <InitialUnknown valueReference="237"/>
    <InitialUnknown valueReference="238"/>
    <InitialUnknown valueReference="239"/>
  </ModelStructure>
</fmiModelDescription>
