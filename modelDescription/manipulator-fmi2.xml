<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="prrr manipulator: redundant 3(P)RRR with switching patterns" guid="1386489b9ba4a8c3830b03c00b95b89d" description="Kinematically redundant planar 3(P)RRR parallel manipulator: inverse and forward kinematics, Jacobians, kappa/eta/gamma, eq 14 pose-error bounds and optimised switching patterns of the prismatic actuator" generationTool="prrr 0.1.0" version="0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="prrr_manipulator" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="prrr_manipulator" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="2" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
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
  <LogCategories>
    <Category name="logEvents" description="Instance and model events (initialization, resources, tunable changes)"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logStatusError" description="Errors: refused calls and model failures (always logged)"/>
    <Category name="logStatusFatal" description="Fatal errors (always logged)"/>
    <Category name="logCalls" description="Every FMI function call (verbose)"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="19.85" stepSize="0.001"/>
  <VendorAnnotations>
    <Tool name="org.prrr">
      <Derivatives>
        <Variable name="theta1" order="2"/>
        <Variable name="theta2" order="2"/>
        <Variable name="theta3" order="2"/>
        <Variable name="delta" order="2"/>
        <Variable name="theta1_dot" order="1"/>
        <Variable name="theta2_dot" order="1"/>
        <Variable name="theta3_dot" order="1"/>
        <Variable name="delta_dot" order="1"/>
      </Derivatives>
    </Tool>
  </VendorAnnotations>
  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" description="Simulation time" causality="independent" variability="continuous">
      <Real unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="x_ref" valueReference="1" description="Desired x of the platform point E = B1 (follow mode)" causality="input" variability="continuous">
      <Real unit="m" displayUnit="mm" start="0.37"/>
    </ScalarVariable>
    <ScalarVariable name="y_ref" valueReference="2" description="Desired y of E (follow mode)" causality="input" variability="continuous">
      <Real unit="m" displayUnit="mm" start="0.55"/>
    </ScalarVariable>
    <ScalarVariable name="phi_ref" valueReference="3" description="Desired platform orientation (follow mode)" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="delta_cmd" valueReference="4" description="Commanded prismatic position (follow mode, delta_source = 0); outside [delta_min, delta_max] it is refused with a warning and the last valid value held" causality="input" variability="continuous">
      <Real unit="m" displayUnit="mm" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="target_x" valueReference="5" description="x of the end of the next straight segment (follow mode, delta_source = 2)" causality="input" variability="continuous">
      <Real unit="m" displayUnit="mm" start="0.37"/>
    </ScalarVariable>
    <ScalarVariable name="target_y" valueReference="6" description="y of the end of the next straight segment" causality="input" variability="continuous">
      <Real unit="m" displayUnit="mm" start="0.55"/>
    </ScalarVariable>
    <ScalarVariable name="switch_request" valueReference="7" description="Request counter (delta_source = 2): each increment optimises delta for the segment from the current pose to (target_x, target_y) and switches; hold the pose while switching is true" causality="input" variability="discrete">
      <Integer start="0"/>
    </ScalarVariable>
    <ScalarVariable name="theta1_meas" valueReference="8" description="Measured theta1 from a drive (use_measured)" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="theta2_meas" valueReference="9" description="Measured theta2 (use_measured)" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="theta3_meas" valueReference="10" description="Measured theta3 (use_measured)" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="delta_meas" valueReference="11" description="Measured delta (use_measured)" causality="input" variability="continuous">
      <Real unit="m" displayUnit="mm" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="theta1" valueReference="20" description="Actuator setpoint theta1 (eq 8), for a drive model" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta2" valueReference="21" description="Actuator setpoint theta2" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta3" valueReference="22" description="Actuator setpoint theta3" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="delta" valueReference="23" description="Prismatic actuator setpoint delta (eq 6)" causality="output" variability="continuous">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="psi1" valueReference="24" description="Passive elbow angle psi1 (eq 7)" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="psi2" valueReference="25" description="Passive elbow angle psi2" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="psi3" valueReference="26" description="Passive elbow angle psi3" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="x" valueReference="27" description="Desired x of E" causality="output" variability="continuous">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="28" description="Desired y of E" causality="output" variability="continuous">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="phi" valueReference="29" description="Desired orientation" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="err_x" valueReference="30" description="Linear error bound on x (eq 14; 1.7976931348623157e308, the largest Float64, where unbounded at a singularity)" causality="output" variability="continuous">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="err_y" valueReference="31" description="Linear error bound on y (eq 14; largest Float64 where unbounded)" causality="output" variability="continuous">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="err_phi" valueReference="32" description="Linear error bound on phi (eq 14; largest Float64 where unbounded)" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="err_xy" valueReference="33" description="Translational error bound sqrt(err_x^2 + err_y^2) (eq 21; largest Float64 where unbounded)" causality="output" variability="continuous">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="kappa" valueReference="34" description="Condition number of the rotary block of J&apos; (eq 15; 1.7976931348623157e308, the largest Float64, at a singularity)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="eta" valueReference="35" description="Dexterity 1/kappa (eq 19)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="gamma" valueReference="36" description="Gain of the rotary block of J&apos; (eq 20; largest Float64 at a singularity)" causality="output" variability="continuous">
      <Real unit="m/rad" displayUnit="mm/deg"/>
    </ScalarVariable>
    <ScalarVariable name="det_a" valueReference="37" description="det A / (l12 l22 l32 |B1B3|): sign = assembly mode, 0 = type-II singularity" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="reachable" valueReference="38" description="The desired pose is reachable (else the last valid setpoints are held)" causality="output" variability="discrete">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="singular" valueReference="39" description="The configuration is at a type-I or type-II singularity" causality="output" variability="discrete">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="segment" valueReference="40" description="Side of the built-in trajectory being travelled (1-based; follow mode: switches done)" causality="output" variability="discrete">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="switching" valueReference="41" description="delta is travelling to a new value; the pose is held" causality="output" variability="discrete">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="theta1_dot" valueReference="42" description="Rate of theta1 (velocity feed-forward for a drive)" causality="output" variability="continuous">
      <Real unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <ScalarVariable name="theta2_dot" valueReference="43" description="Rate of theta2" causality="output" variability="continuous">
      <Real unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <ScalarVariable name="theta3_dot" valueReference="44" description="Rate of theta3" causality="output" variability="continuous">
      <Real unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <ScalarVariable name="delta_dot" valueReference="45" description="Rate of delta (0 while the pose is unreachable)" causality="output" variability="continuous">
      <Real unit="m/s" displayUnit="mm/s"/>
    </ScalarVariable>
    <ScalarVariable name="x_act" valueReference="46" description="Actual x from the measured joints by forward kinematics (use_measured; else x)" causality="output" variability="continuous">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="y_act" valueReference="47" description="Actual y (use_measured; else y)" causality="output" variability="continuous">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="phi_act" valueReference="48" description="Actual phi (use_measured; else phi)" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="dev_x" valueReference="49" description="x_act - x (use_measured)" causality="output" variability="continuous">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="dev_y" valueReference="50" description="y_act - y (use_measured)" causality="output" variability="continuous">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="dev_phi" valueReference="51" description="phi_act - phi (use_measured)" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="dev_xy" valueReference="52" description="sqrt(dev_x^2 + dev_y^2) (use_measured)" causality="output" variability="continuous">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="nl_err_xy" valueReference="53" description="Nonlinear worst case of the translational error over the 16 corners of the joint-error box (compute_nonlinear; 1.7976931348623157e308, the largest Float64, where a corner has no pose)" causality="output" variability="continuous">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="nl_err_phi" valueReference="54" description="Nonlinear worst case of the orientation error (compute_nonlinear; largest Float64 where a corner has no pose)" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="operating_mode" valueReference="100" description="0 = trajectory mode (built-in trajectory and switching pattern), 1 = follow mode (pose from the inputs)" causality="parameter" variability="fixed">
      <Integer min="0" max="1" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="criterion" valueReference="101" description="Switching-pattern criterion: 0 = none (non-redundant 3RRR, delta = 0, ddelta ignored), 1 = dexterity eta, 2 = gain gamma" causality="parameter" variability="fixed">
      <Integer min="0" max="2" start="2"/>
    </ScalarVariable>
    <ScalarVariable name="delta_source" valueReference="102" description="Follow mode: 0 = input delta_cmd, 1 = parameter delta_hold, 2 = switched by the FMU on switch_request" causality="parameter" variability="fixed">
      <Integer min="0" max="2" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="delta_hold" valueReference="103" description="delta held in follow mode with delta_source = 1" causality="parameter" variability="fixed">
      <Real unit="m" displayUnit="mm" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="use_measured" valueReference="104" description="Compute the actual pose from theta*_meas, delta_meas by forward kinematics" causality="parameter" variability="fixed">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="compute_nonlinear" valueReference="105" description="Also compute the nonlinear worst case (16 forward kinematics per step)" causality="parameter" variability="fixed">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="mode1" valueReference="106" description="Working mode of chain 1: sign of psi1 (+1 or -1)" causality="parameter" variability="fixed">
      <Integer min="-1" max="1" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="mode2" valueReference="107" description="Working mode of chain 2 (+1 or -1)" causality="parameter" variability="fixed">
      <Integer min="-1" max="1" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="mode3" valueReference="108" description="Working mode of chain 3 (+1 or -1)" causality="parameter" variability="fixed">
      <Integer min="-1" max="1" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="dtheta1" valueReference="109" description="Joint error of theta1 (eq 14; paper: 0.1 deg)" causality="parameter" variability="fixed">
      <Real unit="rad" displayUnit="deg" min="0.0" max="1.0" start="0.0017453292519943296"/>
    </ScalarVariable>
    <ScalarVariable name="dtheta2" valueReference="110" description="Joint error of theta2" causality="parameter" variability="fixed">
      <Real unit="rad" displayUnit="deg" min="0.0" max="1.0" start="0.0017453292519943296"/>
    </ScalarVariable>
    <ScalarVariable name="dtheta3" valueReference="111" description="Joint error of theta3" causality="parameter" variability="fixed">
      <Real unit="rad" displayUnit="deg" min="0.0" max="1.0" start="0.0017453292519943296"/>
    </ScalarVariable>
    <ScalarVariable name="ddelta" valueReference="112" description="Joint error of delta (paper: 10 um)" causality="parameter" variability="fixed">
      <Real unit="m" displayUnit="mm" min="0.0" max="1.0" start="1e-5"/>
    </ScalarVariable>
    <ScalarVariable name="x_A1" valueReference="120" description="Base joint A1 at delta = 0, x" causality="parameter" variability="fixed">
      <Real unit="m" displayUnit="mm" start="0.6"/>
    </ScalarVariable>
    <ScalarVariable name="y_A1" valueReference="121" description="Base joint A1 at delta = 0, y" causality="parameter" variability="fixed">
      <Real unit="m" displayUnit="mm" start="1.0392304845413265"/>
    </ScalarVariable>
    <ScalarVariable name="x_A2" valueReference="122" description="Base joint A2, x" causality="parameter" variability="fixed">
      <Real unit="m" displayUnit="mm" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="y_A2" valueReference="123" description="Base joint A2, y" causality="parameter" variability="fixed">
      <Real unit="m" displayUnit="mm" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="x_A3" valueReference="124" description="Base joint A3, x" causality="parameter" variability="fixed">
      <Real unit="m" displayUnit="mm" start="1.2"/>
    </ScalarVariable>
    <ScalarVariable name="y_A3" valueReference="125" description="Base joint A3, y" causality="parameter" variability="fixed">
      <Real unit="m" displayUnit="mm" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="x_B1p" valueReference="126" description="Platform joint B1 in the platform frame, x (the pose is that of E; E = B1 when 0)" causality="parameter" variability="fixed">
      <Real unit="m" displayUnit="mm" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="y_B1p" valueReference="127" description="Platform joint B1 in the platform frame, y" causality="parameter" variability="fixed">
      <Real unit="m" displayUnit="mm" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="x_B2p" valueReference="128" description="Platform joint B2 in the platform frame, x" causality="parameter" variability="fixed">
      <Real unit="m" displayUnit="mm" start="-0.1"/>
    </ScalarVariable>
    <ScalarVariable name="y_B2p" valueReference="129" description="Platform joint B2 in the platform frame, y" causality="parameter" variability="fixed">
      <Real unit="m" displayUnit="mm" start="-0.17320508075688773"/>
    </ScalarVariable>
    <ScalarVariable name="x_B3p" valueReference="130" description="Platform joint B3 in the platform frame, x" causality="parameter" variability="fixed">
      <Real unit="m" displayUnit="mm" start="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="y_B3p" valueReference="131" description="Platform joint B3 in the platform frame, y" causality="parameter" variability="fixed">
      <Real unit="m" displayUnit="mm" start="-0.17320508075688773"/>
    </ScalarVariable>
    <ScalarVariable name="l11" valueReference="132" description="Proximal link of chain 1" causality="parameter" variability="fixed">
      <Real unit="m" displayUnit="mm" min="1e-6" max="100.0" start="0.6"/>
    </ScalarVariable>
    <ScalarVariable name="l12" valueReference="133" description="Distal link of chain 1" causality="parameter" variability="fixed">
      <Real unit="m" displayUnit="mm" min="1e-6" max="100.0" start="0.6"/>
    </ScalarVariable>
    <ScalarVariable name="l21" valueReference="134" description="Proximal link of chain 2" causality="parameter" variability="fixed">
      <Real unit="m" displayUnit="mm" min="1e-6" max="100.0" start="0.6"/>
    </ScalarVariable>
    <ScalarVariable name="l22" valueReference="135" description="Distal link of chain 2" causality="parameter" variability="fixed">
      <Real unit="m" displayUnit="mm" min="1e-6" max="100.0" start="0.6"/>
    </ScalarVariable>
    <ScalarVariable name="l31" valueReference="136" description="Proximal link of chain 3" causality="parameter" variability="fixed">
      <Real unit="m" displayUnit="mm" min="1e-6" max="100.0" start="0.6"/>
    </ScalarVariable>
    <ScalarVariable name="l32" valueReference="137" description="Distal link of chain 3" causality="parameter" variability="fixed">
      <Real unit="m" displayUnit="mm" min="1e-6" max="100.0" start="0.6"/>
    </ScalarVariable>
    <ScalarVariable name="alpha" valueReference="138" description="Direction of the prismatic actuator against the x axis (eq 6)" causality="parameter" variability="fixed">
      <Real unit="rad" displayUnit="deg" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="delta_min" valueReference="139" description="Lower limit of delta" causality="parameter" variability="fixed">
      <Real unit="m" displayUnit="mm" start="-0.5"/>
    </ScalarVariable>
    <ScalarVariable name="delta_max" valueReference="140" description="Upper limit of delta" causality="parameter" variability="fixed">
      <Real unit="m" displayUnit="mm" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="n_corners" valueReference="150" description="Corners of the built-in closed trajectory (3 to 8), travelled clockwise" causality="parameter" variability="fixed">
      <Integer min="3" max="8" start="3"/>
    </ScalarVariable>
    <ScalarVariable name="trajectory_phi" valueReference="151" description="Constant platform orientation along the built-in trajectory" causality="parameter" variability="fixed">
      <Real unit="rad" displayUnit="deg" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="corner1_x" valueReference="152" description="Corner of the built-in trajectory (trajectory mode)" causality="parameter" variability="fixed">
      <Real unit="m" displayUnit="mm" start="0.555"/>
    </ScalarVariable>
    <ScalarVariable name="corner1_y" valueReference="153" description="Corner of the built-in trajectory (trajectory mode)" causality="parameter" variability="fixed">
      <Real unit="m" displayUnit="mm" start="0.572"/>
    </ScalarVariable>
    <ScalarVariable name="corner2_x" valueReference="154" description="Corner of the built-in trajectory (trajectory mode)" causality="parameter" variability="fixed">
      <Real unit="m" displayUnit="mm" start="0.185"/>
    </ScalarVariable>
    <ScalarVariable name="corner2_y" valueReference="155" description="Corner of the built-in trajectory (trajectory mode)" causality="parameter" variability="fixed">
      <Real unit="m" displayUnit="mm" start="0.525"/>
    </ScalarVariable>
    <ScalarVariable name="corner3_x" valueReference="156" description="Corner of the built-in trajectory (trajectory mode)" causality="parameter" variability="fixed">
      <Real unit="m" displayUnit="mm" start="0.293"/>
    </ScalarVariable>
    <ScalarVariable name="corner3_y" valueReference="157" description="Corner of the built-in trajectory (trajectory mode)" causality="parameter" variability="fixed">
      <Real unit="m" displayUnit="mm" start="0.821"/>
    </ScalarVariable>
    <ScalarVariable name="corner4_x" valueReference="158" description="Corner of the built-in trajectory (trajectory mode)" causality="parameter" variability="fixed">
      <Real unit="m" displayUnit="mm" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="corner4_y" valueReference="159" description="Corner of the built-in trajectory (trajectory mode)" causality="parameter" variability="fixed">
      <Real unit="m" displayUnit="mm" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="corner5_x" valueReference="160" description="Corner of the built-in trajectory (trajectory mode)" causality="parameter" variability="fixed">
      <Real unit="m" displayUnit="mm" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="corner5_y" valueReference="161" description="Corner of the built-in trajectory (trajectory mode)" causality="parameter" variability="fixed">
      <Real unit="m" displayUnit="mm" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="corner6_x" valueReference="162" description="Corner of the built-in trajectory (trajectory mode)" causality="parameter" variability="fixed">
      <Real unit="m" displayUnit="mm" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="corner6_y" valueReference="163" description="Corner of the built-in trajectory (trajectory mode)" causality="parameter" variability="fixed">
      <Real unit="m" displayUnit="mm" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="corner7_x" valueReference="164" description="Corner of the built-in trajectory (trajectory mode)" causality="parameter" variability="fixed">
      <Real unit="m" displayUnit="mm" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="corner7_y" valueReference="165" description="Corner of the built-in trajectory (trajectory mode)" causality="parameter" variability="fixed">
      <Real unit="m" displayUnit="mm" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="corner8_x" valueReference="166" description="Corner of the built-in trajectory (trajectory mode)" causality="parameter" variability="fixed">
      <Real unit="m" displayUnit="mm" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="corner8_y" valueReference="167" description="Corner of the built-in trajectory (trajectory mode)" causality="parameter" variability="fixed">
      <Real unit="m" displayUnit="mm" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="speed" valueReference="170" description="Platform path speed limit" causality="parameter" variability="fixed">
      <Real unit="m/s" displayUnit="mm/s" min="1e-6" max="10.0" start="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="acceleration" valueReference="171" description="Platform path acceleration limit" causality="parameter" variability="fixed">
      <Real unit="m/s2" displayUnit="mm/s2" min="1e-6" max="100.0" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="delta_speed" valueReference="172" description="Speed limit of delta during a switch" causality="parameter" variability="fixed">
      <Real unit="m/s" displayUnit="mm/s" min="1e-6" max="10.0" start="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="delta_acceleration" valueReference="173" description="Acceleration limit of delta during a switch" causality="parameter" variability="fixed">
      <Real unit="m/s2" displayUnit="mm/s2" min="1e-6" max="100.0" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="samples_per_side" valueReference="174" description="Samples per side for the switching-pattern optimisation (paper: 51)" causality="parameter" variability="fixed">
      <Integer min="2" max="10000" start="51"/>
    </ScalarVariable>
    <ScalarVariable name="cycle_time" valueReference="200" description="Duration of one cycle of the built-in trajectory, switches included" causality="calculatedParameter" variability="fixed">
      <Real unit="s" displayUnit="ms"/>
    </ScalarVariable>
    <ScalarVariable name="pattern_delta1" valueReference="201" description="Optimised delta of this side of the built-in trajectory (0 beyond n_corners)" causality="calculatedParameter" variability="fixed">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="pattern_delta2" valueReference="202" description="Optimised delta of this side of the built-in trajectory (0 beyond n_corners)" causality="calculatedParameter" variability="fixed">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="pattern_delta3" valueReference="203" description="Optimised delta of this side of the built-in trajectory (0 beyond n_corners)" causality="calculatedParameter" variability="fixed">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="pattern_delta4" valueReference="204" description="Optimised delta of this side of the built-in trajectory (0 beyond n_corners)" causality="calculatedParameter" variability="fixed">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="pattern_delta5" valueReference="205" description="Optimised delta of this side of the built-in trajectory (0 beyond n_corners)" causality="calculatedParameter" variability="fixed">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="pattern_delta6" valueReference="206" description="Optimised delta of this side of the built-in trajectory (0 beyond n_corners)" causality="calculatedParameter" variability="fixed">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="pattern_delta7" valueReference="207" description="Optimised delta of this side of the built-in trajectory (0 beyond n_corners)" causality="calculatedParameter" variability="fixed">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="pattern_delta8" valueReference="208" description="Optimised delta of this side of the built-in trajectory (0 beyond n_corners)" causality="calculatedParameter" variability="fixed">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="pattern_feasible" valueReference="209" description="Every side has a feasible delta and every corner switch is feasible" causality="calculatedParameter" variability="fixed">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="theta1_true" valueReference="220" description="True (load-side) theta1 from a drive&apos;s position (use_true)" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="theta2_true" valueReference="221" description="True theta2 (use_true)" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="theta3_true" valueReference="222" description="True theta3 (use_true)" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="delta_true" valueReference="223" description="True delta (use_true)" causality="input" variability="continuous">
      <Real unit="m" displayUnit="mm" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="dev_phys_x" valueReference="230" description="Physical pose error in x: forward kinematics of theta*_true, delta_true minus x (use_true; else 0)" causality="output" variability="continuous">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="dev_phys_y" valueReference="231" description="Physical pose error in y (use_true; else 0)" causality="output" variability="continuous">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="dev_phys_phi" valueReference="232" description="Physical orientation error (use_true; else 0)" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="dev_phys_xy" valueReference="233" description="sqrt(dev_phys_x^2 + dev_phys_y^2) (use_true; else 0)" causality="output" variability="continuous">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="tau1" valueReference="234" description="Joint torque of theta1 that the commanded motion needs (rigid-body inverse dynamics, for a drive&apos;s load_torque; 0 where it has none)" causality="output" variability="continuous">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="tau2" valueReference="235" description="Joint torque of theta2 for the commanded motion" causality="output" variability="continuous">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="tau3" valueReference="236" description="Joint torque of theta3 for the commanded motion" causality="output" variability="continuous">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="f_delta" valueReference="237" description="Force of the prismatic actuator delta for the commanded motion (the carriage carries A1)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="wait_time" valueReference="238" description="Time the built-in trajectory has waited at corners and switch ends for the joints to be in position (trajectory mode, use_measured, wait_in_position)" causality="output" variability="continuous">
      <Real unit="s" displayUnit="ms"/>
    </ScalarVariable>
    <ScalarVariable name="waiting" valueReference="239" description="The built-in trajectory is held at a corner or switch end until the measured joints are in position" causality="output" variability="discrete">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="use_true" valueReference="250" description="Compute dev_phys_* from theta*_true, delta_true by forward kinematics (else they are 0)" causality="parameter" variability="fixed">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="wait_in_position" valueReference="251" description="Trajectory mode with use_measured: leave a corner or the end of a delta switch only once |theta*_meas - theta*| &lt;= dtheta* and |delta_meas - delta| &lt;= ddelta" causality="parameter" variability="fixed">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="in_position_timeout" valueReference="252" description="Longest wait for the joints to be in position at one corner or switch end; then the trajectory goes on with a warning" causality="parameter" variability="fixed">
      <Real unit="s" displayUnit="ms" min="0.0" max="1000000.0" start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="m_proximal1" valueReference="253" description="Mass of proximal link 1" causality="parameter" variability="fixed">
      <Real unit="kg" min="0.0" max="10000.0" start="1.2"/>
    </ScalarVariable>
    <ScalarVariable name="i_proximal1" valueReference="254" description="Inertia of proximal link 1 about its middle (rod: m l^2 / 12)" causality="parameter" variability="fixed">
      <Real unit="kg.m2" min="0.0" max="10000.0" start="0.036"/>
    </ScalarVariable>
    <ScalarVariable name="m_proximal2" valueReference="255" description="Mass of proximal link 2" causality="parameter" variability="fixed">
      <Real unit="kg" min="0.0" max="10000.0" start="1.2"/>
    </ScalarVariable>
    <ScalarVariable name="i_proximal2" valueReference="256" description="Inertia of proximal link 2 about its middle" causality="parameter" variability="fixed">
      <Real unit="kg.m2" min="0.0" max="10000.0" start="0.036"/>
    </ScalarVariable>
    <ScalarVariable name="m_proximal3" valueReference="257" description="Mass of proximal link 3" causality="parameter" variability="fixed">
      <Real unit="kg" min="0.0" max="10000.0" start="1.2"/>
    </ScalarVariable>
    <ScalarVariable name="i_proximal3" valueReference="258" description="Inertia of proximal link 3 about its middle" causality="parameter" variability="fixed">
      <Real unit="kg.m2" min="0.0" max="10000.0" start="0.036"/>
    </ScalarVariable>
    <ScalarVariable name="m_distal1" valueReference="259" description="Mass of distal link 1" causality="parameter" variability="fixed">
      <Real unit="kg" min="0.0" max="10000.0" start="0.8"/>
    </ScalarVariable>
    <ScalarVariable name="i_distal1" valueReference="260" description="Inertia of distal link 1 about its middle (rod: m l^2 / 12)" causality="parameter" variability="fixed">
      <Real unit="kg.m2" min="0.0" max="10000.0" start="0.024"/>
    </ScalarVariable>
    <ScalarVariable name="m_distal2" valueReference="261" description="Mass of distal link 2" causality="parameter" variability="fixed">
      <Real unit="kg" min="0.0" max="10000.0" start="0.8"/>
    </ScalarVariable>
    <ScalarVariable name="i_distal2" valueReference="262" description="Inertia of distal link 2 about its middle" causality="parameter" variability="fixed">
      <Real unit="kg.m2" min="0.0" max="10000.0" start="0.024"/>
    </ScalarVariable>
    <ScalarVariable name="m_distal3" valueReference="263" description="Mass of distal link 3" causality="parameter" variability="fixed">
      <Real unit="kg" min="0.0" max="10000.0" start="0.8"/>
    </ScalarVariable>
    <ScalarVariable name="i_distal3" valueReference="264" description="Inertia of distal link 3 about its middle" causality="parameter" variability="fixed">
      <Real unit="kg.m2" min="0.0" max="10000.0" start="0.024"/>
    </ScalarVariable>
    <ScalarVariable name="m_platform" valueReference="265" description="Platform mass" causality="parameter" variability="fixed">
      <Real unit="kg" min="0.0" max="10000.0" start="2.0"/>
    </ScalarVariable>
    <ScalarVariable name="i_platform" valueReference="266" description="Platform inertia about its centre of mass (triangle of side s: m s^2 / 12)" causality="parameter" variability="fixed">
      <Real unit="kg.m2" min="0.0" max="10000.0" start="0.006666666666666667"/>
    </ScalarVariable>
    <ScalarVariable name="x_platform_com" valueReference="267" description="Platform centre of mass in the platform frame, x (default: centroid of B&apos;1 B&apos;2 B&apos;3)" causality="parameter" variability="fixed">
      <Real unit="m" displayUnit="mm" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="y_platform_com" valueReference="268" description="Platform centre of mass in the platform frame, y" causality="parameter" variability="fixed">
      <Real unit="m" displayUnit="mm" start="-0.11547005383792515"/>
    </ScalarVariable>
    <ScalarVariable name="m_carriage" valueReference="269" description="Mass moved with delta: carriage, A1 bearing, motor and gear of chain 1" causality="parameter" variability="fixed">
      <Real unit="kg" min="0.0" max="10000.0" start="6.0"/>
    </ScalarVariable>
    <ScalarVariable name="in_position_poll" valueReference="280" description="Model Exchange: while the trajectory waits at a corner or switch end (wait_in_position), the in-position condition is checked at time events this far apart" causality="parameter" variability="fixed">
      <Real unit="s" displayUnit="ms" min="1e-6" max="1.0" start="0.001"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="13" dependencies="2 3 4 5"/>
      <Unknown index="14" dependencies="2 3 4"/>
      <Unknown index="15" dependencies="2 3 4"/>
      <Unknown index="16" dependencies="5"/>
      <Unknown index="17" dependencies="2 3 4 5"/>
      <Unknown index="18" dependencies="2 3 4"/>
      <Unknown index="19" dependencies="2 3 4"/>
      <Unknown index="20" dependencies="2"/>
      <Unknown index="21" dependencies="3"/>
      <Unknown index="22" dependencies="4"/>
      <Unknown index="23" dependencies="2 3 4 5"/>
      <Unknown index="24" dependencies="2 3 4 5"/>
      <Unknown index="25" dependencies="2 3 4 5"/>
      <Unknown index="26" dependencies="2 3 4 5"/>
      <Unknown index="27" dependencies="2 3 4 5"/>
      <Unknown index="28" dependencies="2 3 4 5"/>
      <Unknown index="29" dependencies="2 3 4 5"/>
      <Unknown index="30" dependencies="2 3 4 5"/>
      <Unknown index="31" dependencies="2 3 4 5"/>
      <Unknown index="32" dependencies="2 3 4 5"/>
      <Unknown index="33" dependencies=""/>
      <Unknown index="34" dependencies=""/>
      <Unknown index="35" dependencies="2 3 4 5"/>
      <Unknown index="36" dependencies="2 3 4 5"/>
      <Unknown index="37" dependencies="2 3 4 5"/>
      <Unknown index="38" dependencies="2 3 4 5"/>
      <Unknown index="39" dependencies="2 3 4 9 10 11 12"/>
      <Unknown index="40" dependencies="2 3 4 9 10 11 12"/>
      <Unknown index="41" dependencies="2 3 4 9 10 11 12"/>
      <Unknown index="42" dependencies="2 3 4 9 10 11 12"/>
      <Unknown index="43" dependencies="2 3 4 9 10 11 12"/>
      <Unknown index="44" dependencies="2 3 4 9 10 11 12"/>
      <Unknown index="45" dependencies="2 3 4 9 10 11 12"/>
      <Unknown index="46" dependencies="2 3 4 5"/>
      <Unknown index="47" dependencies="2 3 4 5"/>
      <Unknown index="119" dependencies="2 3 4 115 116 117 118"/>
      <Unknown index="120" dependencies="2 3 4 115 116 117 118"/>
      <Unknown index="121" dependencies="2 3 4 115 116 117 118"/>
      <Unknown index="122" dependencies="2 3 4 115 116 117 118"/>
      <Unknown index="123" dependencies="2 3 4 5"/>
      <Unknown index="124" dependencies="2 3 4 5"/>
      <Unknown index="125" dependencies="2 3 4 5"/>
      <Unknown index="126" dependencies="2 3 4 5"/>
      <Unknown index="127" dependencies=""/>
      <Unknown index="128" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
      <Unknown index="23"/>
      <Unknown index="24"/>
      <Unknown index="25"/>
      <Unknown index="26"/>
      <Unknown index="27"/>
      <Unknown index="28"/>
      <Unknown index="29"/>
      <Unknown index="30"/>
      <Unknown index="31"/>
      <Unknown index="32"/>
      <Unknown index="33"/>
      <Unknown index="34"/>
      <Unknown index="35"/>
      <Unknown index="36"/>
      <Unknown index="37"/>
      <Unknown index="38"/>
      <Unknown index="39"/>
      <Unknown index="40"/>
      <Unknown index="41"/>
      <Unknown index="42"/>
      <Unknown index="43"/>
      <Unknown index="44"/>
      <Unknown index="45"/>
      <Unknown index="46"/>
      <Unknown index="47"/>
      <Unknown index="105"/>
      <Unknown index="106"/>
      <Unknown index="107"/>
      <Unknown index="108"/>
      <Unknown index="109"/>
      <Unknown index="110"/>
      <Unknown index="111"/>
      <Unknown index="112"/>
      <Unknown index="113"/>
      <Unknown index="114"/>
      <Unknown index="119"/>
      <Unknown index="120"/>
      <Unknown index="121"/>
      <Unknown index="122"/>
      <Unknown index="123"/>
      <Unknown index="124"/>
      <Unknown index="125"/>
      <Unknown index="126"/>
      <Unknown index="127"/>
      <Unknown index="128"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
