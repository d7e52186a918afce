<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="AMC ROV-IV PID/LOS controller"
  guid="{3b9d7c21-5e4f-4a8b-9c6d-1f2e3a4b5c6d}"
  description="Depth, heading and surge-speed PID loops with anti-windup, a heading-priority thruster mixer and (integral) line-of-sight waypoint guidance with station keeping, for the AMC ROV-IV plant FMU (amc_rov_iv)"
  author="AMC ROV-IV FMU project"
  version="0.1.0"
  license="MIT"
  generationTool="amc_rov_pid (Rust)"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">
  <CoSimulation
    modelIdentifier="amc_rov_pid"
    needsExecutionTool="false"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="false"
    maxOutputDerivativeOrder="0"
    canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="V">
      <BaseUnit kg="1" m="2" s="-3" A="-1"/>
    </Unit>
    <Unit name="V.s/m">
      <BaseUnit kg="1" m="1" s="-2" A="-1"/>
    </Unit>
    <Unit name="V.s/rad">
      <BaseUnit kg="1" m="2" s="-2" A="-1" rad="-1"/>
    </Unit>
    <Unit name="V.s2/m">
      <BaseUnit kg="1" m="1" s="-1" A="-1"/>
    </Unit>
    <Unit name="V/(m.s)">
      <BaseUnit kg="1" m="1" s="-4" A="-1"/>
    </Unit>
    <Unit name="V/(rad.s)">
      <BaseUnit kg="1" m="2" s="-4" A="-1" rad="-1"/>
    </Unit>
    <Unit name="V/m">
      <BaseUnit kg="1" m="1" s="-3" A="-1"/>
    </Unit>
    <Unit name="V/rad">
      <BaseUnit kg="1" m="2" s="-3" A="-1" rad="-1"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit rad="1" s="-1"/>
      <DisplayUnit name="deg/s" factor="57.29577951308232"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusWarning" description="Warnings: questionable input the FMU corrected"/>
    <Category name="logStatusError" description="Errors: refused calls and invalid input"/>
    <Category name="logStatusFatal" description="Fatal: internal faults"/>
    <Category name="logCalls" description="Every FMI call with its arguments (debug)"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="60.0" stepSize="0.02"/>
  <ModelVariables>
    <ScalarVariable name="x" valueReference="1" description="Measured: North position (plant output x)" causality="input" variability="continuous">
      <Real unit="m" start="0.0" min="-1e7" max="1e7"/>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="2" description="Measured: East position (plant output y)" causality="input" variability="continuous">
      <Real unit="m" start="0.0" min="-1e7" max="1e7"/>
    </ScalarVariable>
    <ScalarVariable name="z" valueReference="3" description="Measured: Depth, NED down (plant output z)" causality="input" variability="continuous">
      <Real unit="m" start="0.0" min="-1e7" max="1e7"/>
    </ScalarVariable>
    <ScalarVariable name="phi" valueReference="4" description="Measured: Roll angle (plant output phi)" causality="input" variability="continuous">
      <Real unit="rad" start="0.0" min="-1e6" max="1e6"/>
    </ScalarVariable>
    <ScalarVariable name="theta" valueReference="5" description="Measured: Pitch angle (plant output theta)" causality="input" variability="continuous">
      <Real unit="rad" start="0.0" min="-1e6" max="1e6"/>
    </ScalarVariable>
    <ScalarVariable name="psi" valueReference="6" description="Measured: Heading (plant output psi)" causality="input" variability="continuous">
      <Real unit="rad" start="0.0" min="-1e6" max="1e6"/>
    </ScalarVariable>
    <ScalarVariable name="u" valueReference="7" description="Measured: Surge velocity over ground (plant output u)" causality="input" variability="continuous">
      <Real unit="m/s" start="0.0" min="-100" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="v" valueReference="8" description="Measured: Sway velocity over ground (plant output v)" causality="input" variability="continuous">
      <Real unit="m/s" start="0.0" min="-100" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="w" valueReference="9" description="Measured: Heave velocity over ground (plant output w)" causality="input" variability="continuous">
      <Real unit="m/s" start="0.0" min="-100" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="p" valueReference="10" description="Measured: Roll rate (plant output p)" causality="input" variability="continuous">
      <Real unit="rad/s" start="0.0" min="-100" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="q" valueReference="11" description="Measured: Pitch rate (plant output q)" causality="input" variability="continuous">
      <Real unit="rad/s" start="0.0" min="-100" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="r" valueReference="12" description="Measured: Yaw rate (plant output r)" causality="input" variability="continuous">
      <Real unit="rad/s" start="0.0" min="-100" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="z_ref" valueReference="21" description="Depth reference (used when guidance = 0)" causality="input" variability="continuous">
      <Real unit="m" start="0.0" min="-1e7" max="1e7"/>
    </ScalarVariable>
    <ScalarVariable name="psi_ref" valueReference="22" description="Heading reference (used when guidance = 0); any angle, the error is wrapped to (-pi, pi]" causality="input" variability="continuous">
      <Real unit="rad" start="0.0" min="-1e6" max="1e6"/>
    </ScalarVariable>
    <ScalarVariable name="u_ref" valueReference="23" description="Surge speed reference (used when guidance = 0)" causality="input" variability="continuous">
      <Real unit="m/s" start="0.0" min="-100" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="u1" valueReference="101" description="Voltage command of thruster 1 (port horizontal): common + differential, within +-u_max; 0 before the first step" causality="output" variability="continuous">
      <Real unit="V"/>
    </ScalarVariable>
    <ScalarVariable name="u2" valueReference="102" description="Voltage command of thruster 2 (starboard horizontal): common - differential, within +-u_max; 0 before the first step" causality="output" variability="continuous">
      <Real unit="V"/>
    </ScalarVariable>
    <ScalarVariable name="u3" valueReference="103" description="Voltage command of thruster 3 (vertical, + pushes down), within +-u_max; 0 before the first step" causality="output" variability="continuous">
      <Real unit="V"/>
    </ScalarVariable>
    <ScalarVariable name="psi_d" valueReference="111" description="Active heading reference (psi_ref, or the LOS course); 0 before the first step" causality="output" variability="continuous">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="z_d" valueReference="112" description="Active depth reference (z_ref, or the target waypoint's z); 0 before the first step" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="u_d" valueReference="113" description="Active surge speed reference (u_ref, cruise_speed, or the station-keeping speed); 0 before the first step" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="cross_track_error" valueReference="114" description="LOS cross-track error of the current segment, + when the vehicle is to starboard (right) of the path; 0 when guidance = 0; 0 before the first step" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="waypoint_index" valueReference="121" description="Index (0-based) of the waypoint steered to; the number of waypoints once the last is reached; 0 when guidance = 0" causality="output" variability="discrete">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="Kp_z" valueReference="201" description="Depth PID proportional gain" causality="parameter" variability="tunable" initial="exact">
      <Real unit="V/m" start="80.0" min="0" max="1e6"/>
    </ScalarVariable>
    <ScalarVariable name="Ki_z" valueReference="202" description="Depth PID integral gain" causality="parameter" variability="tunable" initial="exact">
      <Real unit="V/(m.s)" start="4.0" min="0" max="1e6"/>
    </ScalarVariable>
    <ScalarVariable name="Kd_z" valueReference="203" description="Depth PID derivative gain (on the measured depth rate)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="V.s/m" start="20.0" min="0" max="1e6"/>
    </ScalarVariable>
    <ScalarVariable name="Kp_psi" valueReference="204" description="Heading PID proportional gain (differential voltage)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="V/rad" start="16.0" min="0" max="1e6"/>
    </ScalarVariable>
    <ScalarVariable name="Ki_psi" valueReference="205" description="Heading PID integral gain" causality="parameter" variability="tunable" initial="exact">
      <Real unit="V/(rad.s)" start="0.1" min="0" max="1e6"/>
    </ScalarVariable>
    <ScalarVariable name="Kd_psi" valueReference="206" description="Heading PID derivative gain (on the measured yaw rate r)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="V.s/rad" start="8.0" min="0" max="1e6"/>
    </ScalarVariable>
    <ScalarVariable name="Kp_u" valueReference="207" description="Surge speed PID proportional gain (common-mode voltage)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="V.s/m" start="40.0" min="0" max="1e6"/>
    </ScalarVariable>
    <ScalarVariable name="Ki_u" valueReference="208" description="Surge speed PID integral gain" causality="parameter" variability="tunable" initial="exact">
      <Real unit="V/m" start="40.0" min="0" max="1e6"/>
    </ScalarVariable>
    <ScalarVariable name="Kd_u" valueReference="209" description="Surge speed PID derivative gain (on the measured surge acceleration)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="V.s2/m" start="0.0" min="0" max="1e6"/>
    </ScalarVariable>
    <ScalarVariable name="u_max" valueReference="210" description="Voltage limit of every thruster (saturation and anti-windup)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="V" start="12.0" min="0" max="1000"/>
    </ScalarVariable>
    <ScalarVariable name="cruise_speed" valueReference="211" description="Surge speed along the path; speed limit of station keeping" causality="parameter" variability="tunable" initial="exact">
      <Real unit="m/s" start="0.25" min="0" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="los_lookahead" valueReference="212" description="LOS lookahead distance Delta" causality="parameter" variability="tunable" initial="exact">
      <Real unit="m" start="0.5" min="0" max="1e6"/>
    </ScalarVariable>
    <ScalarVariable name="los_ki" valueReference="213" description="Integral LOS gain (0 = plain LOS)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1/s" start="0.3" min="0" max="1e3"/>
    </ScalarVariable>
    <ScalarVariable name="acceptance_radius" valueReference="214" description="Radius of the circle of acceptance around each waypoint" causality="parameter" variability="tunable" initial="exact">
      <Real unit="m" start="0.5" min="0" max="1e6"/>
    </ScalarVariable>
    <ScalarVariable name="station_gain" valueReference="215" description="Station keeping: surge speed reference per metre of position error along the body x axis" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1/s" start="0.3" min="0" max="1e3"/>
    </ScalarVariable>
    <ScalarVariable name="guidance" valueReference="301" description="Reference source: 0 = the z_ref, psi_ref, u_ref inputs; 1 = LOS guidance through the waypoints" causality="parameter" variability="fixed" initial="exact">
      <Integer start="0" min="0" max="1"/>
    </ScalarVariable>
    <ScalarVariable name="station_keeping" valueReference="302" description="With guidance = 1, after the last waypoint: 1 = hold position there; 0 = stop thrusting horizontally, hold heading and depth" causality="parameter" variability="fixed" initial="exact">
      <Integer start="1" min="0" max="1"/>
    </ScalarVariable>
    <ScalarVariable name="waypoints" valueReference="401" description="Waypoints x,y,z [m, NED] separated by ';' or newlines, e.g. '0,0,1.5;10,0,1.5'" causality="parameter" variability="fixed" initial="exact">
      <String start=""/>
    </ScalarVariable>
    <ScalarVariable name="waypoints_file" valueReference="402" description="File of waypoints (same format), absolute or relative to the FMU's resources/ folder; used when waypoints is empty" causality="parameter" variability="fixed" initial="exact">
      <String start=""/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="16" dependencies=""/>
      <Unknown index="17" dependencies=""/>
      <Unknown index="18" dependencies=""/>
      <Unknown index="19" dependencies=""/>
      <Unknown index="20" dependencies=""/>
      <Unknown index="21" dependencies=""/>
      <Unknown index="22" dependencies=""/>
      <Unknown index="23" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="16" dependencies=""/>
      <Unknown index="17" dependencies=""/>
      <Unknown index="18" dependencies=""/>
      <Unknown index="19" dependencies=""/>
      <Unknown index="20" dependencies=""/>
      <Unknown index="21" dependencies=""/>
      <Unknown index="22" dependencies=""/>
      <Unknown index="23" dependencies=""/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
