<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="AMC ROV-IV"
  guid="{6f1e4b2a-9c3d-4e5f-8a7b-2d1c0e9f8a6b}"
  description="6-DOF model of the AMC ROV-IV low-cost ROV (Nguyen, Malalagama, Ranmuthugala 2013) with Fossen's marine-craft equations"
  author="AMC ROV-IV FMU project"
  version="0.1.0"
  license="MIT"
  generationTool="amc_rov_iv (Rust)"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">
  <ModelExchange
    modelIdentifier="amc_rov_iv"
    needsExecutionTool="false"
    completedIntegratorStepNotNeeded="true"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="true"/>
  <CoSimulation
    modelIdentifier="amc_rov_iv"
    needsExecutionTool="false"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="false"
    maxOutputDerivativeOrder="0"
    canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="true"/>
  <UnitDefinitions>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit rad="1" s="-1"/>
      <DisplayUnit name="deg/s" factor="57.29577951308232"/>
    </Unit>
    <Unit name="V">
      <BaseUnit kg="1" m="2" s="-3" A="-1"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
    <Unit name="m3">
      <BaseUnit m="3"/>
    </Unit>
    <Unit name="kg/m3">
      <BaseUnit kg="1" m="-3"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="kg/s">
      <BaseUnit kg="1" s="-1"/>
    </Unit>
    <Unit name="kg/m">
      <BaseUnit kg="1" m="-1"/>
    </Unit>
    <Unit name="kg.m2/s">
      <BaseUnit kg="1" m="2" s="-1"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="N/V">
      <BaseUnit m="-1" s="1" A="1"/>
    </Unit>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="N/s">
      <BaseUnit kg="1" m="1" s="-3"/>
    </Unit>
    <Unit name="rad/s2">
      <BaseUnit rad="1" s="-2"/>
    </Unit>
    <Unit name="1">
      <BaseUnit />
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusWarning" description="Warnings: questionable input the FMU corrected"/>
    <Category name="logStatusError" description="Errors: refused calls and invalid input"/>
    <Category name="logStatusFatal" description="Fatal: internal faults"/>
    <Category name="logCalls" description="Every FMI call with its arguments (debug)"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="30.0" stepSize="0.01"/>
  <ModelVariables>
    <ScalarVariable name="x" valueReference="1" description="North position of CO in the NED frame; start value = initial condition" causality="output" variability="continuous" initial="exact">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="2" description="East position of CO in the NED frame; start value = initial condition" causality="output" variability="continuous" initial="exact">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="z" valueReference="3" description="Depth of CO (NED down); start value = initial condition" causality="output" variability="continuous" initial="exact">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="phi" valueReference="4" description="Roll angle (Zyx Euler); start value = initial condition" causality="output" variability="continuous" initial="exact">
      <Real unit="rad" displayUnit="deg" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="theta" valueReference="5" description="Pitch angle (Zyx Euler); start value = initial condition" causality="output" variability="continuous" initial="exact">
      <Real unit="rad" displayUnit="deg" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="psi" valueReference="6" description="Yaw (heading) angle (Zyx Euler); start value = initial condition" causality="output" variability="continuous" initial="exact">
      <Real unit="rad" displayUnit="deg" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="u" valueReference="7" description="Surge velocity over ground (body x); start value = initial condition" causality="output" variability="continuous" initial="exact">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="v" valueReference="8" description="Sway velocity over ground (body y); start value = initial condition" causality="output" variability="continuous" initial="exact">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="w" valueReference="9" description="Heave velocity over ground (body z); start value = initial condition" causality="output" variability="continuous" initial="exact">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="p" valueReference="10" description="Roll rate (body x); start value = initial condition" causality="output" variability="continuous" initial="exact">
      <Real unit="rad/s" displayUnit="deg/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="q" valueReference="11" description="Pitch rate (body y); start value = initial condition" causality="output" variability="continuous" initial="exact">
      <Real unit="rad/s" displayUnit="deg/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="r" valueReference="12" description="Yaw rate (body z); start value = initial condition" causality="output" variability="continuous" initial="exact">
      <Real unit="rad/s" displayUnit="deg/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="T1" valueReference="13" description="Thrust delivered by thruster 1 along its direction; start value = initial thrust when t1_tau &gt; 0" causality="output" variability="continuous" initial="exact">
      <Real unit="N" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="T2" valueReference="14" description="Thrust delivered by thruster 2 along its direction; start value = initial thrust when t2_tau &gt; 0" causality="output" variability="continuous" initial="exact">
      <Real unit="N" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="T3" valueReference="15" description="Thrust delivered by thruster 3 along its direction; start value = initial thrust when t3_tau &gt; 0" causality="output" variability="continuous" initial="exact">
      <Real unit="N" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="u1" valueReference="101" description="Voltage command of thruster 1 (clamped to +-t1_u_max)" causality="input" variability="continuous">
      <Real unit="V" start="0.0" min="-1000" max="1000"/>
    </ScalarVariable>
    <ScalarVariable name="u2" valueReference="102" description="Voltage command of thruster 2 (clamped to +-t2_u_max)" causality="input" variability="continuous">
      <Real unit="V" start="0.0" min="-1000" max="1000"/>
    </ScalarVariable>
    <ScalarVariable name="u3" valueReference="103" description="Voltage command of thruster 3 (clamped to +-t3_u_max)" causality="input" variability="continuous">
      <Real unit="V" start="0.0" min="-1000" max="1000"/>
    </ScalarVariable>
    <ScalarVariable name="current_n" valueReference="104" description="North component of the irrotational ocean current (NED)" causality="input" variability="continuous">
      <Real unit="m/s" start="0.0" min="-20" max="20"/>
    </ScalarVariable>
    <ScalarVariable name="current_e" valueReference="105" description="East component of the irrotational ocean current (NED)" causality="input" variability="continuous">
      <Real unit="m/s" start="0.0" min="-20" max="20"/>
    </ScalarVariable>
    <ScalarVariable name="current_d" valueReference="106" description="Down component of the irrotational ocean current (NED)" causality="input" variability="continuous">
      <Real unit="m/s" start="0.0" min="-20" max="20"/>
    </ScalarVariable>
    <ScalarVariable name="m" valueReference="201" description="Mass of the vehicle" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" start="2.975" min="1e-3" max="1e5"/>
    </ScalarVariable>
    <ScalarVariable name="volume" valueReference="202" description="Displaced volume" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m3" start="0.002965" min="0" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="rho" valueReference="203" description="Water density" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg/m3" start="1000.0" min="1" max="2000"/>
    </ScalarVariable>
    <ScalarVariable name="g" valueReference="204" description="Acceleration of gravity" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" start="9.81" min="0" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="x_g" valueReference="205" description="CG x relative to CO (body)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0" min="-100" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="y_g" valueReference="206" description="CG y relative to CO (body)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0" min="-100" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="z_g" valueReference="207" description="CG z relative to CO (body)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0" min="-100" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="x_b" valueReference="208" description="CB x relative to CO (body)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0" min="-100" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="y_b" valueReference="209" description="CB y relative to CO (body)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0" min="-100" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="z_b" valueReference="210" description="CB z relative to CO (body)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="-0.04067409615494617" min="-100" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="I_x" valueReference="211" description="Moment of inertia about x through G" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" start="0.043653114750313596" min="0" max="1e5"/>
    </ScalarVariable>
    <ScalarVariable name="I_y" valueReference="212" description="Moment of inertia about y through G" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" start="0.07405454599528699" min="0" max="1e5"/>
    </ScalarVariable>
    <ScalarVariable name="I_z" valueReference="213" description="Moment of inertia about z through G" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" start="0.0917035482568695" min="0" max="1e5"/>
    </ScalarVariable>
    <ScalarVariable name="I_xy" valueReference="214" description="Product of inertia xy about G" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" start="0.0" min="-1e5" max="1e5"/>
    </ScalarVariable>
    <ScalarVariable name="I_xz" valueReference="215" description="Product of inertia xz about G" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" start="-0.0020180571028719893" min="-1e5" max="1e5"/>
    </ScalarVariable>
    <ScalarVariable name="I_yz" valueReference="216" description="Product of inertia yz about G" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" start="0.0" min="-1e5" max="1e5"/>
    </ScalarVariable>
    <ScalarVariable name="X_udot" valueReference="217" description="Added mass in surge (SNAME, &lt;= 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" start="-2.727697435436148" min="-1e5" max="0"/>
    </ScalarVariable>
    <ScalarVariable name="Y_vdot" valueReference="218" description="Added mass in sway (&lt;= 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" start="-3.3894984960326213" min="-1e5" max="0"/>
    </ScalarVariable>
    <ScalarVariable name="Z_wdot" valueReference="219" description="Added mass in heave (&lt;= 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" start="-3.7891843304686397" min="-1e5" max="0"/>
    </ScalarVariable>
    <ScalarVariable name="K_pdot" valueReference="220" description="Added inertia in roll (&lt;= 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" start="-0.055369326038389156" min="-1e5" max="0"/>
    </ScalarVariable>
    <ScalarVariable name="M_qdot" valueReference="221" description="Added inertia in pitch (&lt;= 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" start="-0.10536539928048458" min="-1e5" max="0"/>
    </ScalarVariable>
    <ScalarVariable name="N_rdot" valueReference="222" description="Added inertia in yaw (&lt;= 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" start="-0.10588429118915973" min="-1e5" max="0"/>
    </ScalarVariable>
    <ScalarVariable name="X_u" valueReference="223" description="Linear surge damping (&lt;= 0)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg/s" start="-10.0108127244148" min="-1e5" max="0"/>
    </ScalarVariable>
    <ScalarVariable name="Y_v" valueReference="224" description="Linear sway damping (&lt;= 0)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg/s" start="-11.053036153662365" min="-1e5" max="0"/>
    </ScalarVariable>
    <ScalarVariable name="Z_w" valueReference="225" description="Linear heave damping (&lt;= 0)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg/s" start="-13.167174188017535" min="-1e5" max="0"/>
    </ScalarVariable>
    <ScalarVariable name="K_p" valueReference="226" description="Linear roll damping (&lt;= 0)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg.m2/s" start="-0.21444189920586676" min="-1e5" max="0"/>
    </ScalarVariable>
    <ScalarVariable name="M_q" valueReference="227" description="Linear pitch damping (&lt;= 0)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg.m2/s" start="-0.4012838014218787" min="-1e5" max="0"/>
    </ScalarVariable>
    <ScalarVariable name="N_r" valueReference="228" description="Linear yaw damping (&lt;= 0)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg.m2/s" start="-0.38822886620989155" min="-1e5" max="0"/>
    </ScalarVariable>
    <ScalarVariable name="X_uu" valueReference="229" description="Quadratic surge damping (&lt;= 0)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg/m" start="-40.0432508976592" min="-1e5" max="0"/>
    </ScalarVariable>
    <ScalarVariable name="Y_vv" valueReference="230" description="Quadratic sway damping (&lt;= 0)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg/m" start="-44.21214461464946" min="-1e5" max="0"/>
    </ScalarVariable>
    <ScalarVariable name="Z_ww" valueReference="231" description="Quadratic heave damping (&lt;= 0)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg/m" start="-52.66869675207014" min="-1e5" max="0"/>
    </ScalarVariable>
    <ScalarVariable name="K_pp" valueReference="232" description="Quadratic roll damping (&lt;= 0)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg.m2" start="-0.09955909720011666" min="-1e5" max="0"/>
    </ScalarVariable>
    <ScalarVariable name="M_qq" valueReference="233" description="Quadratic pitch damping (&lt;= 0)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg.m2" start="-0.3025951172622522" min="-1e5" max="0"/>
    </ScalarVariable>
    <ScalarVariable name="N_rr" valueReference="234" description="Quadratic yaw damping (&lt;= 0)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="kg.m2" start="-0.27929912515837857" min="-1e5" max="0"/>
    </ScalarVariable>
    <ScalarVariable name="t1_x" valueReference="235" description="Thruster 1 position x relative to CO (body)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="-0.20659356074107096" min="-100" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="t1_y" valueReference="236" description="Thruster 1 position y relative to CO (body)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="-0.095" min="-100" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="t1_z" valueReference="237" description="Thruster 1 position z relative to CO (body)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0" min="-100" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="t1_dx" valueReference="238" description="Thruster 1 direction x component (body)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="1.0" min="-1e3" max="1e3"/>
    </ScalarVariable>
    <ScalarVariable name="t1_dy" valueReference="239" description="Thruster 1 direction y component (body)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="0.0" min="-1e3" max="1e3"/>
    </ScalarVariable>
    <ScalarVariable name="t1_dz" valueReference="240" description="Thruster 1 direction z component (body)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="0.0" min="-1e3" max="1e3"/>
    </ScalarVariable>
    <ScalarVariable name="t1_k_fwd" valueReference="241" description="Thruster 1 gain for positive voltage (magnitude)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N/V" start="0.4341164232231704" min="0" max="1e4"/>
    </ScalarVariable>
    <ScalarVariable name="t1_k_rev" valueReference="242" description="Thruster 1 gain for negative voltage (magnitude)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N/V" start="0.2604698539339022" min="0" max="1e4"/>
    </ScalarVariable>
    <ScalarVariable name="t1_u_max" valueReference="243" description="Thruster 1 voltage limit" causality="parameter" variability="tunable" initial="exact">
      <Real unit="V" start="12.0" min="0" max="1000"/>
    </ScalarVariable>
    <ScalarVariable name="t1_tau" valueReference="244" description="Thruster 1 first-order lag time constant (0 = none)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="s" start="0.2" min="0" max="1000"/>
    </ScalarVariable>
    <ScalarVariable name="t2_x" valueReference="245" description="Thruster 2 position x relative to CO (body)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="-0.20659356074107096" min="-100" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="t2_y" valueReference="246" description="Thruster 2 position y relative to CO (body)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.095" min="-100" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="t2_z" valueReference="247" description="Thruster 2 position z relative to CO (body)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0" min="-100" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="t2_dx" valueReference="248" description="Thruster 2 direction x component (body)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="1.0" min="-1e3" max="1e3"/>
    </ScalarVariable>
    <ScalarVariable name="t2_dy" valueReference="249" description="Thruster 2 direction y component (body)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="0.0" min="-1e3" max="1e3"/>
    </ScalarVariable>
    <ScalarVariable name="t2_dz" valueReference="250" description="Thruster 2 direction z component (body)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="0.0" min="-1e3" max="1e3"/>
    </ScalarVariable>
    <ScalarVariable name="t2_k_fwd" valueReference="251" description="Thruster 2 gain for positive voltage (magnitude)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N/V" start="0.4341164232231704" min="0" max="1e4"/>
    </ScalarVariable>
    <ScalarVariable name="t2_k_rev" valueReference="252" description="Thruster 2 gain for negative voltage (magnitude)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N/V" start="0.2604698539339022" min="0" max="1e4"/>
    </ScalarVariable>
    <ScalarVariable name="t2_u_max" valueReference="253" description="Thruster 2 voltage limit" causality="parameter" variability="tunable" initial="exact">
      <Real unit="V" start="12.0" min="0" max="1000"/>
    </ScalarVariable>
    <ScalarVariable name="t2_tau" valueReference="254" description="Thruster 2 first-order lag time constant (0 = none)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="s" start="0.2" min="0" max="1000"/>
    </ScalarVariable>
    <ScalarVariable name="t3_x" valueReference="255" description="Thruster 3 position x relative to CO (body)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0" min="-100" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="t3_y" valueReference="256" description="Thruster 3 position y relative to CO (body)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0" min="-100" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="t3_z" valueReference="257" description="Thruster 3 position z relative to CO (body)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0" min="-100" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="t3_dx" valueReference="258" description="Thruster 3 direction x component (body)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="0.0" min="-1e3" max="1e3"/>
    </ScalarVariable>
    <ScalarVariable name="t3_dy" valueReference="259" description="Thruster 3 direction y component (body)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="0.0" min="-1e3" max="1e3"/>
    </ScalarVariable>
    <ScalarVariable name="t3_dz" valueReference="260" description="Thruster 3 direction z component (body)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="1.0" min="-1e3" max="1e3"/>
    </ScalarVariable>
    <ScalarVariable name="t3_k_fwd" valueReference="261" description="Thruster 3 gain for positive voltage (magnitude)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N/V" start="0.4341164232231704" min="0" max="1e4"/>
    </ScalarVariable>
    <ScalarVariable name="t3_k_rev" valueReference="262" description="Thruster 3 gain for negative voltage (magnitude)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N/V" start="0.2604698539339022" min="0" max="1e4"/>
    </ScalarVariable>
    <ScalarVariable name="t3_u_max" valueReference="263" description="Thruster 3 voltage limit" causality="parameter" variability="tunable" initial="exact">
      <Real unit="V" start="12.0" min="0" max="1000"/>
    </ScalarVariable>
    <ScalarVariable name="t3_tau" valueReference="264" description="Thruster 3 first-order lag time constant (0 = none)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="s" start="0.2" min="0" max="1000"/>
    </ScalarVariable>
    <ScalarVariable name="h_max" valueReference="265" description="Largest internal RK4 step" causality="parameter" variability="tunable" initial="exact">
      <Real unit="s" start="0.005" min="1e-9" max="1000"/>
    </ScalarVariable>
    <ScalarVariable name="solver" valueReference="300" description="Integrator: 1 = classical RK4 with equal substeps of at most h_max; 2 = adaptive Dormand-Prince 5(4) with the tolerance of fmi2SetupExperiment (default 1e-8) and steps of at most h_max" causality="parameter" variability="fixed" initial="exact">
      <Integer start="1" min="1" max="2"/>
    </ScalarVariable>
    <ScalarVariable name="parameter_file" valueReference="400" description="TOML parameter set, absolute or relative to the FMU's resources/ folder; empty = built-in defaults. Precedence: defaults &lt; file &lt; start values set by the importer" causality="parameter" variability="fixed" initial="exact">
      <String start=""/>
    </ScalarVariable>
    <ScalarVariable name="quat_w" valueReference="500" description="Attitude unit quaternion, scalar part eta (Fossen eq. 2.69; BODY to NED); a Model Exchange state, calculated at initialization from the start values of phi, theta, psi" causality="local" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="quat_x" valueReference="501" description="Attitude unit quaternion, vector part eps1; a Model Exchange state, calculated from phi, theta, psi" causality="local" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="quat_y" valueReference="502" description="Attitude unit quaternion, vector part eps2; a Model Exchange state, calculated from phi, theta, psi" causality="local" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="quat_z" valueReference="503" description="Attitude unit quaternion, vector part eps3; a Model Exchange state, calculated from phi, theta, psi" causality="local" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="T1_lag" valueReference="504" description="Thrust lag state of thruster 1 (a Model Exchange state); with t1_tau &gt; 0 it is T1; with t1_tau = 0 it is frozen (zero derivative) and set to the steady thrust at every event" causality="local" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="T2_lag" valueReference="505" description="Thrust lag state of thruster 2 (a Model Exchange state); with t2_tau &gt; 0 it is T2; with t2_tau = 0 it is frozen (zero derivative) and set to the steady thrust at every event" causality="local" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="T3_lag" valueReference="506" description="Thrust lag state of thruster 3 (a Model Exchange state); with t3_tau &gt; 0 it is T3; with t3_tau = 0 it is frozen (zero derivative) and set to the steady thrust at every event" causality="local" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="der(x)" valueReference="600" description="North velocity of CO, R(q) [u v w]: the time derivative of state x" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" derivative="1"/>
    </ScalarVariable>
    <ScalarVariable name="der(y)" valueReference="601" description="East velocity of CO: the time derivative of state y" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" derivative="2"/>
    </ScalarVariable>
    <ScalarVariable name="der(z)" valueReference="602" description="Down velocity of CO: the time derivative of state z" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" derivative="3"/>
    </ScalarVariable>
    <ScalarVariable name="der(quat_w)" valueReference="603" description="Quaternion rate, scalar part, with the norm-stabilizing term: the time derivative of state quat_w" causality="local" variability="continuous" initial="calculated">
      <Real unit="1/s" derivative="89"/>
    </ScalarVariable>
    <ScalarVariable name="der(quat_x)" valueReference="604" description="Quaternion rate, eps1: the time derivative of state quat_x" causality="local" variability="continuous" initial="calculated">
      <Real unit="1/s" derivative="90"/>
    </ScalarVariable>
    <ScalarVariable name="der(quat_y)" valueReference="605" description="Quaternion rate, eps2: the time derivative of state quat_y" causality="local" variability="continuous" initial="calculated">
      <Real unit="1/s" derivative="91"/>
    </ScalarVariable>
    <ScalarVariable name="der(quat_z)" valueReference="606" description="Quaternion rate, eps3: the time derivative of state quat_z" causality="local" variability="continuous" initial="calculated">
      <Real unit="1/s" derivative="92"/>
    </ScalarVariable>
    <ScalarVariable name="der(u)" valueReference="607" description="Surge acceleration (body): the time derivative of state u" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s2" derivative="7"/>
    </ScalarVariable>
    <ScalarVariable name="der(v)" valueReference="608" description="Sway acceleration (body): the time derivative of state v" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s2" derivative="8"/>
    </ScalarVariable>
    <ScalarVariable name="der(w)" valueReference="609" description="Heave acceleration (body): the time derivative of state w" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s2" derivative="9"/>
    </ScalarVariable>
    <ScalarVariable name="der(p)" valueReference="610" description="Roll acceleration (body): the time derivative of state p" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s2" derivative="10"/>
    </ScalarVariable>
    <ScalarVariable name="der(q)" valueReference="611" description="Pitch acceleration (body): the time derivative of state q" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s2" derivative="11"/>
    </ScalarVariable>
    <ScalarVariable name="der(r)" valueReference="612" description="Yaw acceleration (body): the time derivative of state r" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s2" derivative="12"/>
    </ScalarVariable>
    <ScalarVariable name="der(T1_lag)" valueReference="613" description="Rate of the thrust lag state of thruster 1: the time derivative of state T1_lag" causality="local" variability="continuous" initial="calculated">
      <Real unit="N/s" derivative="93"/>
    </ScalarVariable>
    <ScalarVariable name="der(T2_lag)" valueReference="614" description="Rate of the thrust lag state of thruster 2: the time derivative of state T2_lag" causality="local" variability="continuous" initial="calculated">
      <Real unit="N/s" derivative="94"/>
    </ScalarVariable>
    <ScalarVariable name="der(T3_lag)" valueReference="615" description="Rate of the thrust lag state of thruster 3: the time derivative of state T3_lag" causality="local" variability="continuous" initial="calculated">
      <Real unit="N/s" derivative="95"/>
    </ScalarVariable>
    <ScalarVariable name="F_ext_n" valueReference="107" description="North component (NED) of an external force applied at the attachment point (att_x, att_y, att_z), e.g. a tether; it rotates with the vehicle into the body frame and adds its moment about CO" causality="input" variability="continuous">
      <Real unit="N" start="0.0" min="-1e5" max="1e5"/>
    </ScalarVariable>
    <ScalarVariable name="F_ext_e" valueReference="108" description="East component (NED) of an external force applied at the attachment point (att_x, att_y, att_z), e.g. a tether; it rotates with the vehicle into the body frame and adds its moment about CO" causality="input" variability="continuous">
      <Real unit="N" start="0.0" min="-1e5" max="1e5"/>
    </ScalarVariable>
    <ScalarVariable name="F_ext_d" valueReference="109" description="Down component (NED) of an external force applied at the attachment point (att_x, att_y, att_z), e.g. a tether; it rotates with the vehicle into the body frame and adds its moment about CO" causality="input" variability="continuous">
      <Real unit="N" start="0.0" min="-1e5" max="1e5"/>
    </ScalarVariable>
    <ScalarVariable name="X_ext" valueReference="110" description="External surge force in the body frame (a generalized force about CO: manipulator, contact, waves), added to the thruster forces" causality="input" variability="continuous">
      <Real unit="N" start="0.0" min="-1e5" max="1e5"/>
    </ScalarVariable>
    <ScalarVariable name="Y_ext" valueReference="111" description="External sway force in the body frame (a generalized force about CO: manipulator, contact, waves), added to the thruster forces" causality="input" variability="continuous">
      <Real unit="N" start="0.0" min="-1e5" max="1e5"/>
    </ScalarVariable>
    <ScalarVariable name="Z_ext" valueReference="112" description="External heave force in the body frame (a generalized force about CO: manipulator, contact, waves), added to the thruster forces" causality="input" variability="continuous">
      <Real unit="N" start="0.0" min="-1e5" max="1e5"/>
    </ScalarVariable>
    <ScalarVariable name="K_ext" valueReference="113" description="External roll moment about CO in the body frame (a generalized force about CO: manipulator, contact, waves), added to the thruster forces" causality="input" variability="continuous">
      <Real unit="N.m" start="0.0" min="-1e5" max="1e5"/>
    </ScalarVariable>
    <ScalarVariable name="M_ext" valueReference="114" description="External pitch moment about CO in the body frame (a generalized force about CO: manipulator, contact, waves), added to the thruster forces" causality="input" variability="continuous">
      <Real unit="N.m" start="0.0" min="-1e5" max="1e5"/>
    </ScalarVariable>
    <ScalarVariable name="N_ext" valueReference="115" description="External yaw moment about CO in the body frame (a generalized force about CO: manipulator, contact, waves), added to the thruster forces" causality="input" variability="continuous">
      <Real unit="N.m" start="0.0" min="-1e5" max="1e5"/>
    </ScalarVariable>
    <ScalarVariable name="att_x" valueReference="266" description="Attachment point of the external NED force (F_ext_*), x relative to CO (body); the point whose position and velocity att_* report" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0" min="-100" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="att_y" valueReference="267" description="Attachment point of the external NED force (F_ext_*), y relative to CO (body); the point whose position and velocity att_* report" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0" min="-100" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="att_z" valueReference="268" description="Attachment point of the external NED force (F_ext_*), z relative to CO (body); the point whose position and velocity att_* report" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0" min="-100" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="u_dot" valueReference="16" description="Surge acceleration du/dt (body-frame components of the time derivative of nu, direct feedthrough of the forces)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="v_dot" valueReference="17" description="Sway acceleration dv/dt (body)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="w_dot" valueReference="18" description="Heave acceleration dw/dt (body)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="p_dot" valueReference="19" description="Roll acceleration dp/dt (body)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s2"/>
    </ScalarVariable>
    <ScalarVariable name="q_dot" valueReference="20" description="Pitch acceleration dq/dt (body)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s2"/>
    </ScalarVariable>
    <ScalarVariable name="r_dot" valueReference="21" description="Yaw acceleration dr/dt (body)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s2"/>
    </ScalarVariable>
    <ScalarVariable name="x_dot" valueReference="22" description="North velocity of CO over ground, R(Theta) [u v w]" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="y_dot" valueReference="23" description="East velocity of CO over ground" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="z_dot" valueReference="24" description="Down velocity of CO over ground" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="att_n" valueReference="25" description="North position of the attachment point (att_x, att_y, att_z): x + R(Theta) r_att" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="att_e" valueReference="26" description="East position of the attachment point" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="att_d" valueReference="27" description="Down position (depth) of the attachment point" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="att_vn" valueReference="28" description="North velocity of the attachment point over ground: R(Theta) (v + omega x r_att)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="att_ve" valueReference="29" description="East velocity of the attachment point" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="att_vd" valueReference="30" description="Down velocity of the attachment point" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="1" dependencies="1"/>
      <Unknown index="2" dependencies="2"/>
      <Unknown index="3" dependencies="3"/>
      <Unknown index="4" dependencies="89 90 91 92"/>
      <Unknown index="5" dependencies="89 90 91 92"/>
      <Unknown index="6" dependencies="89 90 91 92"/>
      <Unknown index="7" dependencies="7"/>
      <Unknown index="8" dependencies="8"/>
      <Unknown index="9" dependencies="9"/>
      <Unknown index="10" dependencies="10"/>
      <Unknown index="11" dependencies="11"/>
      <Unknown index="12" dependencies="12"/>
      <!-- T1..T3 (indices 13-15) are declared to depend directly on u1..u3 (16-18) as well as on
           the lag states T1_lag..T3_lag (93-95). With the default thrusters (t1_tau..t3_tau > 0)
           the output is the lag state and a change of the voltage shows only after a step (the
           partial derivative on u is 0); with t_tau = 0 the output is the steady thrust of the
           voltage, a direct feedthrough. The time constants are parameters, and the declared
           dependencies must cover every value the FMU accepts (a declared dependency may be 0);
           tests/hardening.rs checks both cases. -->
      <Unknown index="13" dependencies="16 93"/>
      <Unknown index="14" dependencies="17 94"/>
      <Unknown index="15" dependencies="18 95"/>
      <Unknown index="124" dependencies="7 8 9 10 11 12 16 17 18 19 20 21 89 90 91 92 93 94 95 112 113 114 115 116 117 118 119 120"/>
      <Unknown index="125" dependencies="7 8 9 10 11 12 16 17 18 19 20 21 89 90 91 92 93 94 95 112 113 114 115 116 117 118 119 120"/>
      <Unknown index="126" dependencies="7 8 9 10 11 12 16 17 18 19 20 21 89 90 91 92 93 94 95 112 113 114 115 116 117 118 119 120"/>
      <Unknown index="127" dependencies="7 8 9 10 11 12 16 17 18 19 20 21 89 90 91 92 93 94 95 112 113 114 115 116 117 118 119 120"/>
      <Unknown index="128" dependencies="7 8 9 10 11 12 16 17 18 19 20 21 89 90 91 92 93 94 95 112 113 114 115 116 117 118 119 120"/>
      <Unknown index="129" dependencies="7 8 9 10 11 12 16 17 18 19 20 21 89 90 91 92 93 94 95 112 113 114 115 116 117 118 119 120"/>
      <Unknown index="130" dependencies="7 8 9 89 90 91 92"/>
      <Unknown index="131" dependencies="7 8 9 89 90 91 92"/>
      <Unknown index="132" dependencies="7 8 9 89 90 91 92"/>
      <Unknown index="133" dependencies="1 89 90 91 92"/>
      <Unknown index="134" dependencies="2 89 90 91 92"/>
      <Unknown index="135" dependencies="3 89 90 91 92"/>
      <Unknown index="136" dependencies="7 8 9 10 11 12 89 90 91 92"/>
      <Unknown index="137" dependencies="7 8 9 10 11 12 89 90 91 92"/>
      <Unknown index="138" dependencies="7 8 9 10 11 12 89 90 91 92"/>
    </Outputs>
    <Derivatives>
      <Unknown index="96" dependencies="7 8 9 89 90 91 92"/>
      <Unknown index="97" dependencies="7 8 9 89 90 91 92"/>
      <Unknown index="98" dependencies="7 8 9 89 90 91 92"/>
      <Unknown index="99" dependencies="10 11 12 89 90 91 92"/>
      <Unknown index="100" dependencies="10 11 12 89 90 91 92"/>
      <Unknown index="101" dependencies="10 11 12 89 90 91 92"/>
      <Unknown index="102" dependencies="10 11 12 89 90 91 92"/>
      <Unknown index="103" dependencies="7 8 9 10 11 12 16 17 18 19 20 21 89 90 91 92 93 94 95 112 113 114 115 116 117 118 119 120"/>
      <Unknown index="104" dependencies="7 8 9 10 11 12 16 17 18 19 20 21 89 90 91 92 93 94 95 112 113 114 115 116 117 118 119 120"/>
      <Unknown index="105" dependencies="7 8 9 10 11 12 16 17 18 19 20 21 89 90 91 92 93 94 95 112 113 114 115 116 117 118 119 120"/>
      <Unknown index="106" dependencies="7 8 9 10 11 12 16 17 18 19 20 21 89 90 91 92 93 94 95 112 113 114 115 116 117 118 119 120"/>
      <Unknown index="107" dependencies="7 8 9 10 11 12 16 17 18 19 20 21 89 90 91 92 93 94 95 112 113 114 115 116 117 118 119 120"/>
      <Unknown index="108" dependencies="7 8 9 10 11 12 16 17 18 19 20 21 89 90 91 92 93 94 95 112 113 114 115 116 117 118 119 120"/>
      <Unknown index="109" dependencies="16 93"/>
      <Unknown index="110" dependencies="17 94"/>
      <Unknown index="111" dependencies="18 95"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="89" dependencies="4 5 6"/>
      <Unknown index="90" dependencies="4 5 6"/>
      <Unknown index="91" dependencies="4 5 6"/>
      <Unknown index="92" dependencies="4 5 6"/>
      <Unknown index="93"/>
      <Unknown index="94"/>
      <Unknown index="95"/>
      <Unknown index="96"/>
      <Unknown index="97"/>
      <Unknown index="98"/>
      <Unknown index="99"/>
      <Unknown index="100"/>
      <Unknown index="101"/>
      <Unknown index="102"/>
      <Unknown index="103"/>
      <Unknown index="104"/>
      <Unknown index="105"/>
      <Unknown index="106"/>
      <Unknown index="107"/>
      <Unknown index="108"/>
      <Unknown index="109"/>
      <Unknown index="110"/>
      <Unknown index="111"/>
      <Unknown index="124"/>
      <Unknown index="125"/>
      <Unknown index="126"/>
      <Unknown index="127"/>
      <Unknown index="128"/>
      <Unknown index="129"/>
      <Unknown index="130"/>
      <Unknown index="131"/>
      <Unknown index="132"/>
      <Unknown index="133"/>
      <Unknown index="134"/>
      <Unknown index="135"/>
      <Unknown index="136"/>
      <Unknown index="137"/>
      <Unknown index="138"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
