<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="AMC ROV-IV sensors"
  guid="{8f0c2a4e-7d1b-4c39-9e5a-2b6d0f3c8a17}"
  description="Onboard sensors of the AMC ROV-IV: pressure depth, 3-axis gyro and accelerometer (IMU), compass, DVL and USBL, each at its own mounting point (lever arms) and sample period, with white noise, constant bias, bias random walk, resolution and range, from a seeded ChaCha12 generator that is part of the FMU state. Accelerometer convention: specific force f = a_P - R^T g_n, a level vehicle at rest reads accel_z = -g. Samples at t0 + k*period use the inputs held over the communication step (latency at most one step). Default sources: pressure = Blue Robotics Bar30 / TE MS5837-30BA datasheet (0.2 mbar RMS at OSR 8192, about 2 mm; 30 bar); gyro and accelerometer = InvenSense MPU-9250 datasheet (0.01 deg/s/sqrt(Hz), +-250 deg/s at 131 LSB/(deg/s); 300 ug/sqrt(Hz), +-4 g at 8192 LSB/g); compass = Bosch BNO055 datasheet for the 1/16 deg output resolution, the 0.5 deg RMS noise is a typical MEMS-compass figure, not a datasheet number; DVL = Water Linked DVL A50 datasheet (0.1 mm/s resolution, 3 m/s maximum), the 5 mm/s RMS noise is a typical figure; USBL = a typical 0.25 m RMS per axis (about 1 % of a 25 m slant range, the class of the Water Linked Underwater GPS and Blueprint SeaTrac X150), not a datasheet number; all bias-walk figures are typical values, not datasheet numbers; constant biases default to 0 (a calibrated unit)."
  author="AMC ROV-IV FMU project"
  version="0.1.0"
  license="MIT"
  generationTool="amc_rov_sensors (Rust)"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">
  <CoSimulation
    modelIdentifier="amc_rov_sensors"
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
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="m/s/s/sqrt(Hz)"/>
    <Unit name="m/s/sqrt(Hz)"/>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="m/s2/s/sqrt(Hz)"/>
    <Unit name="m/s2/sqrt(Hz)"/>
    <Unit name="m/sqrt(Hz)"/>
    <Unit name="rad">
      <BaseUnit rad="1"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit rad="1" s="-1"/>
    </Unit>
    <Unit name="rad/s/s/sqrt(Hz)"/>
    <Unit name="rad/s/sqrt(Hz)"/>
    <Unit name="rad/s2">
      <BaseUnit rad="1" s="-2"/>
    </Unit>
    <Unit name="rad/sqrt(Hz)"/>
    <Unit name="s">
      <BaseUnit s="1"/>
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
    <ScalarVariable name="x" valueReference="1" description="Truth (plant output): North position of CO" causality="input" variability="continuous">
      <Real unit="m" start="0.0" min="-1e7" max="1e7"/>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="2" description="Truth (plant output): East position of CO" causality="input" variability="continuous">
      <Real unit="m" start="0.0" min="-1e7" max="1e7"/>
    </ScalarVariable>
    <ScalarVariable name="z" valueReference="3" description="Truth (plant output): Down position (depth) of CO" causality="input" variability="continuous">
      <Real unit="m" start="0.0" min="-1e7" max="1e7"/>
    </ScalarVariable>
    <ScalarVariable name="phi" valueReference="4" description="Truth (plant output): Roll angle (zyx Euler)" causality="input" variability="continuous">
      <Real unit="rad" start="0.0" min="-1e6" max="1e6"/>
    </ScalarVariable>
    <ScalarVariable name="theta" valueReference="5" description="Truth (plant output): Pitch angle (zyx Euler)" causality="input" variability="continuous">
      <Real unit="rad" start="0.0" min="-1e6" max="1e6"/>
    </ScalarVariable>
    <ScalarVariable name="psi" valueReference="6" description="Truth (plant output): Yaw angle (zyx Euler)" causality="input" variability="continuous">
      <Real unit="rad" start="0.0" min="-1e6" max="1e6"/>
    </ScalarVariable>
    <ScalarVariable name="u" valueReference="7" description="Truth (plant output): Surge velocity of CO over ground, body x" causality="input" variability="continuous">
      <Real unit="m/s" start="0.0" min="-100" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="v" valueReference="8" description="Truth (plant output): Sway velocity of CO over ground, body y" causality="input" variability="continuous">
      <Real unit="m/s" start="0.0" min="-100" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="w" valueReference="9" description="Truth (plant output): Heave velocity of CO over ground, body z" causality="input" variability="continuous">
      <Real unit="m/s" start="0.0" min="-100" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="p" valueReference="10" description="Truth (plant output): Roll rate, body x" causality="input" variability="continuous">
      <Real unit="rad/s" start="0.0" min="-100" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="q" valueReference="11" description="Truth (plant output): Pitch rate, body y" causality="input" variability="continuous">
      <Real unit="rad/s" start="0.0" min="-100" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="r" valueReference="12" description="Truth (plant output): Yaw rate, body z" causality="input" variability="continuous">
      <Real unit="rad/s" start="0.0" min="-100" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="u_dot" valueReference="13" description="Truth (plant output): du/dt (body component derivative, as the plant's equations of motion give it)" causality="input" variability="continuous">
      <Real unit="m/s2" start="0.0" min="-1e4" max="1e4"/>
    </ScalarVariable>
    <ScalarVariable name="v_dot" valueReference="14" description="Truth (plant output): dv/dt" causality="input" variability="continuous">
      <Real unit="m/s2" start="0.0" min="-1e4" max="1e4"/>
    </ScalarVariable>
    <ScalarVariable name="w_dot" valueReference="15" description="Truth (plant output): dw/dt" causality="input" variability="continuous">
      <Real unit="m/s2" start="0.0" min="-1e4" max="1e4"/>
    </ScalarVariable>
    <ScalarVariable name="p_dot" valueReference="16" description="Truth (plant output): dp/dt" causality="input" variability="continuous">
      <Real unit="rad/s2" start="0.0" min="-1e4" max="1e4"/>
    </ScalarVariable>
    <ScalarVariable name="q_dot" valueReference="17" description="Truth (plant output): dq/dt" causality="input" variability="continuous">
      <Real unit="rad/s2" start="0.0" min="-1e4" max="1e4"/>
    </ScalarVariable>
    <ScalarVariable name="r_dot" valueReference="18" description="Truth (plant output): dr/dt" causality="input" variability="continuous">
      <Real unit="rad/s2" start="0.0" min="-1e4" max="1e4"/>
    </ScalarVariable>
    <ScalarVariable name="pressure_depth" valueReference="101" description="Pressure sensor: depth of its mounting point, clamped to [0, pressure_range]; held between samples" causality="output" variability="discrete">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="gyro_x" valueReference="111" description="Gyro: body rate p + errors; held between samples" causality="output" variability="discrete">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="gyro_y" valueReference="112" description="Gyro: body rate q + errors; held between samples" causality="output" variability="discrete">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="gyro_z" valueReference="113" description="Gyro: body rate r + errors; held between samples" causality="output" variability="discrete">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="accel_x" valueReference="114" description="Accelerometer: specific force a_P - R^T g_n at the IMU, body x (level at rest: accel_z = -g) + errors; held between samples" causality="output" variability="discrete">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="accel_y" valueReference="115" description="Accelerometer: specific force a_P - R^T g_n at the IMU, body y (level at rest: accel_z = -g) + errors; held between samples" causality="output" variability="discrete">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="accel_z" valueReference="116" description="Accelerometer: specific force a_P - R^T g_n at the IMU, body z (level at rest: accel_z = -g) + errors; held between samples" causality="output" variability="discrete">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="compass_heading" valueReference="121" description="Compass: heading psi + errors, wrapped to (-pi, pi]; held between samples" causality="output" variability="discrete">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="dvl_u" valueReference="131" description="DVL: velocity over ground of its mounting point (v + omega x r_dvl), body x + errors (bottom lock always assumed); held between samples" causality="output" variability="discrete">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="dvl_v" valueReference="132" description="DVL: velocity over ground of its mounting point (v + omega x r_dvl), body y + errors (bottom lock always assumed); held between samples" causality="output" variability="discrete">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="dvl_w" valueReference="133" description="DVL: velocity over ground of its mounting point (v + omega x r_dvl), body z + errors (bottom lock always assumed); held between samples" causality="output" variability="discrete">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="usbl_n" valueReference="141" description="USBL: North position of the transponder's mounting point (eta1 + R r_usbl) + errors; held between samples" causality="output" variability="discrete">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="usbl_e" valueReference="142" description="USBL: East position of the transponder's mounting point (eta1 + R r_usbl) + errors; held between samples" causality="output" variability="discrete">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="usbl_d" valueReference="143" description="USBL: Down position of the transponder's mounting point (eta1 + R r_usbl) + errors; held between samples" causality="output" variability="discrete">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="pressure_count" valueReference="151" description="Number of samples the pressure sensor has taken (1 after initialization)" causality="output" variability="discrete">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="imu_count" valueReference="152" description="Number of samples the imu sensor has taken (1 after initialization)" causality="output" variability="discrete">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="compass_count" valueReference="153" description="Number of samples the compass sensor has taken (1 after initialization)" causality="output" variability="discrete">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="dvl_count" valueReference="154" description="Number of samples the dvl sensor has taken (1 after initialization)" causality="output" variability="discrete">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="usbl_count" valueReference="155" description="Number of samples the usbl sensor has taken (1 after initialization)" causality="output" variability="discrete">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="g" valueReference="200" description="Gravity (same as the plant's g)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" start="9.81"/>
    </ScalarVariable>
    <ScalarVariable name="pressure_x" valueReference="201" description="Pressure sensor mounting position, body x, relative to CO" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="-0.1"/>
    </ScalarVariable>
    <ScalarVariable name="pressure_y" valueReference="202" description="Pressure sensor mounting position, body y, relative to CO" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.05"/>
    </ScalarVariable>
    <ScalarVariable name="pressure_z" valueReference="203" description="Pressure sensor mounting position, body z, relative to CO" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="-0.05"/>
    </ScalarVariable>
    <ScalarVariable name="pressure_period" valueReference="204" description="Pressure sensor sample period" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="pressure_noise_density" valueReference="205" description="Pressure depth white-noise density (discrete sigma = density/sqrt(period))" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/sqrt(Hz)" start="0.00063"/>
    </ScalarVariable>
    <ScalarVariable name="pressure_bias" valueReference="206" description="Pressure depth constant bias" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="pressure_bias_walk" valueReference="207" description="Pressure depth bias random-walk density (bias sigma after t seconds = bias_walk*sqrt(t))" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s/sqrt(Hz)" start="0.0001"/>
    </ScalarVariable>
    <ScalarVariable name="pressure_resolution" valueReference="208" description="Pressure depth resolution (quantization step), 0 = none" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="pressure_range" valueReference="209" description="Pressure sensor maximum depth: depth saturates at 0 and at this value" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="290.0"/>
    </ScalarVariable>
    <ScalarVariable name="imu_x" valueReference="211" description="IMU (gyro and accelerometer; the compass is there too) mounting position, body x, relative to CO" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.05"/>
    </ScalarVariable>
    <ScalarVariable name="imu_y" valueReference="212" description="IMU (gyro and accelerometer; the compass is there too) mounting position, body y, relative to CO" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="imu_z" valueReference="213" description="IMU (gyro and accelerometer; the compass is there too) mounting position, body z, relative to CO" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="-0.05"/>
    </ScalarVariable>
    <ScalarVariable name="imu_period" valueReference="214" description="IMU (gyro and accelerometer) sample period" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.02"/>
    </ScalarVariable>
    <ScalarVariable name="gyro_noise_density" valueReference="221" description="Gyro white-noise density (discrete sigma = density/sqrt(period))" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s/sqrt(Hz)" start="0.00017453292519943296"/>
    </ScalarVariable>
    <ScalarVariable name="gyro_bias_x" valueReference="222" description="Gyro constant bias, axis x" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gyro_bias_y" valueReference="223" description="Gyro constant bias, axis y" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gyro_bias_z" valueReference="224" description="Gyro constant bias, axis z" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gyro_bias_walk" valueReference="225" description="Gyro bias random-walk density (bias sigma after t seconds = bias_walk*sqrt(t))" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s/s/sqrt(Hz)" start="1e-05"/>
    </ScalarVariable>
    <ScalarVariable name="gyro_resolution" valueReference="226" description="Gyro resolution (quantization step), 0 = none" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="0.00013323124061025417"/>
    </ScalarVariable>
    <ScalarVariable name="gyro_range" valueReference="227" description="Gyro range: output saturates at +-range" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="4.363323129985824"/>
    </ScalarVariable>
    <ScalarVariable name="accel_noise_density" valueReference="231" description="Accelerometer white-noise density (discrete sigma = density/sqrt(period))" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2/sqrt(Hz)" start="0.0029419949999999998"/>
    </ScalarVariable>
    <ScalarVariable name="accel_bias_x" valueReference="232" description="Accelerometer constant bias, axis x" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="accel_bias_y" valueReference="233" description="Accelerometer constant bias, axis y" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="accel_bias_z" valueReference="234" description="Accelerometer constant bias, axis z" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="accel_bias_walk" valueReference="235" description="Accelerometer bias random-walk density (bias sigma after t seconds = bias_walk*sqrt(t))" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2/s/sqrt(Hz)" start="0.0001"/>
    </ScalarVariable>
    <ScalarVariable name="accel_resolution" valueReference="236" description="Accelerometer resolution (quantization step), 0 = none" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" start="0.001197100830078125"/>
    </ScalarVariable>
    <ScalarVariable name="accel_range" valueReference="237" description="Accelerometer range: output saturates at +-range" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" start="39.2266"/>
    </ScalarVariable>
    <ScalarVariable name="compass_period" valueReference="241" description="Compass sample period" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="compass_noise_density" valueReference="242" description="Compass heading white-noise density (discrete sigma = density/sqrt(period))" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/sqrt(Hz)" start="0.002759607851610028"/>
    </ScalarVariable>
    <ScalarVariable name="compass_bias" valueReference="243" description="Compass heading constant bias" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="compass_bias_walk" valueReference="244" description="Compass heading bias random-walk density (bias sigma after t seconds = bias_walk*sqrt(t))" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s/sqrt(Hz)" start="0.0001"/>
    </ScalarVariable>
    <ScalarVariable name="compass_resolution" valueReference="245" description="Compass heading resolution (quantization step), 0 = none" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0.001090830782496456"/>
    </ScalarVariable>
    <ScalarVariable name="dvl_x" valueReference="251" description="DVL mounting position, body x, relative to CO" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="dvl_y" valueReference="252" description="DVL mounting position, body y, relative to CO" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="dvl_z" valueReference="253" description="DVL mounting position, body z, relative to CO" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.15"/>
    </ScalarVariable>
    <ScalarVariable name="dvl_period" valueReference="254" description="DVL sample period" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.2"/>
    </ScalarVariable>
    <ScalarVariable name="dvl_noise_density" valueReference="255" description="DVL white-noise density (discrete sigma = density/sqrt(period))" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s/sqrt(Hz)" start="0.00223606797749979"/>
    </ScalarVariable>
    <ScalarVariable name="dvl_bias_x" valueReference="256" description="DVL constant bias, axis x" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="dvl_bias_y" valueReference="257" description="DVL constant bias, axis y" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="dvl_bias_z" valueReference="258" description="DVL constant bias, axis z" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="dvl_bias_walk" valueReference="259" description="DVL bias random-walk density (bias sigma after t seconds = bias_walk*sqrt(t))" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s/s/sqrt(Hz)" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="dvl_resolution" valueReference="260" description="DVL resolution (quantization step), 0 = none" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="0.0001"/>
    </ScalarVariable>
    <ScalarVariable name="dvl_range" valueReference="261" description="DVL range: output saturates at +-range" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="3.0"/>
    </ScalarVariable>
    <ScalarVariable name="usbl_x" valueReference="271" description="USBL transponder mounting position, body x, relative to CO" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="-0.1"/>
    </ScalarVariable>
    <ScalarVariable name="usbl_y" valueReference="272" description="USBL transponder mounting position, body y, relative to CO" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="usbl_z" valueReference="273" description="USBL transponder mounting position, body z, relative to CO" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="-0.15"/>
    </ScalarVariable>
    <ScalarVariable name="usbl_period" valueReference="274" description="USBL sample period" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="usbl_noise_density" valueReference="275" description="USBL white-noise density (discrete sigma = density/sqrt(period))" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/sqrt(Hz)" start="0.25"/>
    </ScalarVariable>
    <ScalarVariable name="usbl_bias_n" valueReference="276" description="USBL constant bias, axis n" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="usbl_bias_e" valueReference="277" description="USBL constant bias, axis e" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="usbl_bias_d" valueReference="278" description="USBL constant bias, axis d" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="usbl_bias_walk" valueReference="279" description="USBL bias random-walk density (bias sigma after t seconds = bias_walk*sqrt(t))" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s/sqrt(Hz)" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="usbl_resolution" valueReference="280" description="USBL resolution (quantization step), 0 = none" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="usbl_range" valueReference="281" description="USBL range: output saturates at +-range" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="1000.0"/>
    </ScalarVariable>
    <ScalarVariable name="seed" valueReference="301" description="Seed of the noise generators (same seed: bit-identical outputs)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="1"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="19" dependencies=""/>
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
      <Unknown index="35" dependencies=""/>
      <Unknown index="36" dependencies=""/>
      <Unknown index="37" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="19" dependencies="3 4 5"/>
      <Unknown index="20" dependencies="10"/>
      <Unknown index="21" dependencies="11"/>
      <Unknown index="22" dependencies="12"/>
      <Unknown index="23" dependencies="4 5 7 8 9 10 11 12 13 14 15 16 17 18"/>
      <Unknown index="24" dependencies="4 5 7 8 9 10 11 12 13 14 15 16 17 18"/>
      <Unknown index="25" dependencies="4 5 7 8 9 10 11 12 13 14 15 16 17 18"/>
      <Unknown index="26" dependencies="6"/>
      <Unknown index="27" dependencies="7 8 9 10 11 12"/>
      <Unknown index="28" dependencies="7 8 9 10 11 12"/>
      <Unknown index="29" dependencies="7 8 9 10 11 12"/>
      <Unknown index="30" dependencies="1 2 3 4 5 6"/>
      <Unknown index="31" dependencies="1 2 3 4 5 6"/>
      <Unknown index="32" dependencies="1 2 3 4 5 6"/>
      <Unknown index="33" dependencies=""/>
      <Unknown index="34" dependencies=""/>
      <Unknown index="35" dependencies=""/>
      <Unknown index="36" dependencies=""/>
      <Unknown index="37" dependencies=""/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
