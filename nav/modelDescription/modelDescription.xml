<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="AMC ROV-IV navigation filter"
  guid="{8e2f4a61-93c7-4d0b-b5a2-6c1e7f9d3a48}"
  description="Complementary attitude/heading filter with gyro-bias estimation, DVL velocity, pressure depth and DVL dead reckoning corrected by USBL fixes, estimating the AMC ROV-IV plant's outputs (eta, nu) from the sensor FMU's samples"
  author="AMC ROV-IV FMU project"
  version="0.1.0"
  license="MIT"
  generationTool="amc_rov_nav (Rust)"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">
  <CoSimulation
    modelIdentifier="amc_rov_nav"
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
    <Unit name="1"/>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/><DisplayUnit name="deg" factor="57.29577951308232"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/><DisplayUnit name="deg/s" factor="57.29577951308232"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusWarning" description="Warnings: questionable input the FMU corrected"/>
    <Category name="logStatusError" description="Errors: refused calls and invalid input"/>
    <Category name="logStatusFatal" description="Fatal: internal faults"/>
    <Category name="logCalls" description="Every FMI call with its arguments (debug)"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="60.0" stepSize="0.02"/>
  <ModelVariables>
    <ScalarVariable name="pressure_depth" valueReference="1" description="Pressure sensor: depth of the sensor point (sensor FMU output)" causality="input" variability="continuous">
      <Real unit="m" start="0.0" min="-1e7" max="1e7"/>
    </ScalarVariable>
    <ScalarVariable name="gyro_x" valueReference="2" description="Gyro: body rate about x (sensor FMU output)" causality="input" variability="continuous">
      <Real unit="rad/s" start="0.0" min="-100" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="gyro_y" valueReference="3" description="Gyro: body rate about y (sensor FMU output)" causality="input" variability="continuous">
      <Real unit="rad/s" start="0.0" min="-100" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="gyro_z" valueReference="4" description="Gyro: body rate about z (sensor FMU output)" causality="input" variability="continuous">
      <Real unit="rad/s" start="0.0" min="-100" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="accel_x" valueReference="5" description="Accelerometer: specific force along body x at the IMU point (sensor FMU output)" causality="input" variability="continuous">
      <Real unit="m/s2" start="0.0" min="-1e4" max="1e4"/>
    </ScalarVariable>
    <ScalarVariable name="accel_y" valueReference="6" description="Accelerometer: specific force along body y at the IMU point (sensor FMU output)" causality="input" variability="continuous">
      <Real unit="m/s2" start="0.0" min="-1e4" max="1e4"/>
    </ScalarVariable>
    <ScalarVariable name="accel_z" valueReference="7" description="Accelerometer: specific force along body z at the IMU point (sensor FMU output)" causality="input" variability="continuous">
      <Real unit="m/s2" start="0.0" min="-1e4" max="1e4"/>
    </ScalarVariable>
    <ScalarVariable name="compass_heading" valueReference="8" description="Compass heading (sensor FMU output), any angle" causality="input" variability="continuous">
      <Real unit="rad" start="0.0" min="-1e6" max="1e6"/>
    </ScalarVariable>
    <ScalarVariable name="dvl_u" valueReference="9" description="DVL: body x velocity over ground of the DVL point (sensor FMU output)" causality="input" variability="continuous">
      <Real unit="m/s" start="0.0" min="-100" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="dvl_v" valueReference="10" description="DVL: body y velocity over ground of the DVL point (sensor FMU output)" causality="input" variability="continuous">
      <Real unit="m/s" start="0.0" min="-100" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="dvl_w" valueReference="11" description="DVL: body z velocity over ground of the DVL point (sensor FMU output)" causality="input" variability="continuous">
      <Real unit="m/s" start="0.0" min="-100" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="usbl_n" valueReference="12" description="USBL: North position of the transponder (sensor FMU output)" causality="input" variability="continuous">
      <Real unit="m" start="0.0" min="-1e7" max="1e7"/>
    </ScalarVariable>
    <ScalarVariable name="usbl_e" valueReference="13" description="USBL: East position of the transponder (sensor FMU output)" causality="input" variability="continuous">
      <Real unit="m" start="0.0" min="-1e7" max="1e7"/>
    </ScalarVariable>
    <ScalarVariable name="usbl_d" valueReference="14" description="USBL: Down position of the transponder (sensor FMU output)" causality="input" variability="continuous">
      <Real unit="m" start="0.0" min="-1e7" max="1e7"/>
    </ScalarVariable>
    <ScalarVariable name="pressure_count" valueReference="21" description="Samples taken so far by the pressure sensor (a change marks a new sample)" causality="input" variability="discrete">
      <Integer start="0" min="0" max="2147483647"/>
    </ScalarVariable>
    <ScalarVariable name="imu_count" valueReference="22" description="Samples taken so far by the imu sensor (a change marks a new sample)" causality="input" variability="discrete">
      <Integer start="0" min="0" max="2147483647"/>
    </ScalarVariable>
    <ScalarVariable name="compass_count" valueReference="23" description="Samples taken so far by the compass sensor (a change marks a new sample)" causality="input" variability="discrete">
      <Integer start="0" min="0" max="2147483647"/>
    </ScalarVariable>
    <ScalarVariable name="dvl_count" valueReference="24" description="Samples taken so far by the dvl sensor (a change marks a new sample)" causality="input" variability="discrete">
      <Integer start="0" min="0" max="2147483647"/>
    </ScalarVariable>
    <ScalarVariable name="usbl_count" valueReference="25" description="Samples taken so far by the usbl sensor (a change marks a new sample)" causality="input" variability="discrete">
      <Integer start="0" min="0" max="2147483647"/>
    </ScalarVariable>
    <ScalarVariable name="x" valueReference="101" description="Estimated North position of the CO" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="102" description="Estimated East position of the CO" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="z" valueReference="103" description="Estimated depth of the CO (NED down)" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="phi" valueReference="104" description="Estimated roll angle" causality="output" variability="continuous">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="theta" valueReference="105" description="Estimated pitch angle" causality="output" variability="continuous">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="psi" valueReference="106" description="Estimated heading, in (-pi, pi]" causality="output" variability="continuous">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="u" valueReference="107" description="Estimated surge velocity over ground (from the last DVL sample)" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="v" valueReference="108" description="Estimated sway velocity over ground" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="w" valueReference="109" description="Estimated heave velocity over ground" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="p" valueReference="110" description="Estimated roll rate (gyro minus bias estimate)" causality="output" variability="continuous">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="q" valueReference="111" description="Estimated pitch rate" causality="output" variability="continuous">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="r" valueReference="112" description="Estimated yaw rate" causality="output" variability="continuous">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="gyro_bias_est_x" valueReference="121" description="Estimated gyro bias about body x (0 with tau_bias = 0)" causality="output" variability="continuous">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="gyro_bias_est_y" valueReference="122" description="Estimated gyro bias about body y (0 with tau_bias = 0)" causality="output" variability="continuous">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="gyro_bias_est_z" valueReference="123" description="Estimated gyro bias about body z (0 with tau_bias = 0)" causality="output" variability="continuous">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="pressure_x" valueReference="201" description="Mounting of the pressure sensor: body x offset from the CO (as the sensor FMU's)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="-0.1"/>
    </ScalarVariable>
    <ScalarVariable name="pressure_y" valueReference="202" description="Mounting of the pressure sensor: body y offset from the CO (as the sensor FMU's)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.05"/>
    </ScalarVariable>
    <ScalarVariable name="pressure_z" valueReference="203" description="Mounting of the pressure sensor: body z offset from the CO (as the sensor FMU's)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="-0.05"/>
    </ScalarVariable>
    <ScalarVariable name="imu_x" valueReference="204" description="Mounting of the imu sensor: body x offset from the CO (as the sensor FMU's)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.05"/>
    </ScalarVariable>
    <ScalarVariable name="imu_y" valueReference="205" description="Mounting of the imu sensor: body y offset from the CO (as the sensor FMU's)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="imu_z" valueReference="206" description="Mounting of the imu sensor: body z offset from the CO (as the sensor FMU's)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="-0.05"/>
    </ScalarVariable>
    <ScalarVariable name="dvl_x" valueReference="207" description="Mounting of the dvl sensor: body x offset from the CO (as the sensor FMU's)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="dvl_y" valueReference="208" description="Mounting of the dvl sensor: body y offset from the CO (as the sensor FMU's)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="dvl_z" valueReference="209" description="Mounting of the dvl sensor: body z offset from the CO (as the sensor FMU's)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.15"/>
    </ScalarVariable>
    <ScalarVariable name="usbl_x" valueReference="210" description="Mounting of the usbl sensor: body x offset from the CO (as the sensor FMU's)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="-0.1"/>
    </ScalarVariable>
    <ScalarVariable name="usbl_y" valueReference="211" description="Mounting of the usbl sensor: body y offset from the CO (as the sensor FMU's)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="usbl_z" valueReference="212" description="Mounting of the usbl sensor: body z offset from the CO (as the sensor FMU's)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="-0.15"/>
    </ScalarVariable>
    <ScalarVariable name="g" valueReference="213" description="Gravitational acceleration (as the sensor FMU's)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" start="9.81"/>
    </ScalarVariable>
    <ScalarVariable name="tau_tilt" valueReference="221" description="Time constant of the accelerometer roll/pitch correction" causality="parameter" variability="tunable" initial="exact">
      <Real unit="s" start="5.0" min="0" max="1e6"/>
    </ScalarVariable>
    <ScalarVariable name="tau_heading" valueReference="222" description="Time constant of the compass heading correction" causality="parameter" variability="tunable" initial="exact">
      <Real unit="s" start="5.0" min="0" max="1e6"/>
    </ScalarVariable>
    <ScalarVariable name="tau_bias" valueReference="223" description="Gyro-bias integrator time constant (critically damped at 4 tau); 0 switches bias estimation off" causality="parameter" variability="tunable" initial="exact">
      <Real unit="s" start="20.0" min="0" max="1e6"/>
    </ScalarVariable>
    <ScalarVariable name="usbl_gain" valueReference="224" description="Fraction of each USBL innovation applied to x, y (0: pure DVL dead reckoning)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1" start="0.1" min="0" max="1"/>
    </ScalarVariable>
    <ScalarVariable name="depth_gain" valueReference="225" description="Fraction of each pressure-depth innovation applied to z" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1" start="1.0" min="0" max="1"/>
    </ScalarVariable>
    <ScalarVariable name="x0" valueReference="241" description="Launch pose: x at the start, used where a sensor has no sample at initialization (or init_from_sensors = 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="y0" valueReference="242" description="Launch pose: y at the start, used where a sensor has no sample at initialization (or init_from_sensors = 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="z0" valueReference="243" description="Launch pose: z at the start, used where a sensor has no sample at initialization (or init_from_sensors = 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="phi0" valueReference="244" description="Launch pose: phi at the start, used where a sensor has no sample at initialization (or init_from_sensors = 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="theta0" valueReference="245" description="Launch pose: theta at the start, used where a sensor has no sample at initialization (or init_from_sensors = 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="psi0" valueReference="246" description="Launch pose: psi at the start, used where a sensor has no sample at initialization (or init_from_sensors = 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="accel_compensation" valueReference="301" description="1: subtract omega x v + omega x (omega x r_imu) from the accelerometer before reading the tilt; 0: read the raw accelerometer" causality="parameter" variability="fixed" initial="exact">
      <Integer start="1" min="0" max="1"/>
    </ScalarVariable>
    <ScalarVariable name="init_from_sensors" valueReference="302" description="1: at initialization take roll/pitch, heading, velocity, depth and x, y from the samples already taken; 0: start at the launch pose" causality="parameter" variability="fixed" initial="exact">
      <Integer start="1" min="0" max="1"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="20" dependencies=""/>
      <Unknown index="21" dependencies=""/>
      <Unknown index="22" dependencies=""/>
      <Unknown index="23" dependencies=""/>
      <Unknown index="24" dependencies=""/>
      <Unknown index="25" dependencies=""/>
      <Unknown index="26" dependencies=""/>
      <Unknown index="27" dependencies=""/>
      <Unknown index="28" dependencies=""/>
      <Unknown index="29" dependencies=""/>
      <Unknown index="30" dependencies=""/>
      <Unknown index="31" dependencies=""/>
      <Unknown index="32" dependencies=""/>
      <Unknown index="33" dependencies=""/>
      <Unknown index="34" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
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
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
