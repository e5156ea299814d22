<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="hev_hcu" guid="{6d71ff4e-6748-9403-a776-9dbe0b34c5a3}" description="HEV hybrid control unit: operating strategy, driveability controller, predictive charging strategy (thesis §3.2-3.4)" author="hev-fmu developers" version="0.1.0" license="MIT OR Apache-2.0" generationTool="fmi_shell 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="hev_hcu" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
    <Unit name="A">
      <BaseUnit A="1"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="V">
      <BaseUnit kg="1" m="2" s="-3" A="-1"/>
    </Unit>
    <Unit name="W">
      <BaseUnit kg="1" m="2" s="-3"/>
    </Unit>
    <Unit name="degC">
      <BaseUnit K="1" offset="273.15"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Phase changes, initialisation, loading of parameter and data files"/>
    <Category name="logStatusWarning" description="Messages logged with status fmi2Warning"/>
    <Category name="logStatusError" description="Messages logged with status fmi2Error or fmi2Fatal (always on)"/>
    <Category name="logAll" description="Every message, including each function call"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="10.0" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="param_file" valueReference="0" description="Vehicle data file (TOML, same format as the plant&apos;s); empty = resources/hev_default.toml" causality="parameter" variability="fixed" initial="exact">
      <String start=""/>
    </ScalarVariable>
    <ScalarVariable name="strategy" valueReference="1" description="0 = initial rule-based layout (free eCVT engine speed), 1 = driveability controller, 2 = driveability controller + predictive charging strategy" causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="2" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="style_mode" valueReference="2" description="Driving style: 0 = from the classifier, 1 = fixed to style_fixed" causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="1" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="style_fixed" valueReference="3" description="Fixed driving style: 0 = eco, 0.5 = normal, 1 = sporty" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" max="1.0" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="pcs_cycle_file" valueReference="4" description="Drive cycle (CSV) the predictive charging strategy optimises over" causality="parameter" variability="fixed" initial="exact">
      <String start=""/>
    </ScalarVariable>
    <ScalarVariable name="pcs_soc_grid" valueReference="5" description="Number of SOC grid points of the PCS dynamic programme" causality="parameter" variability="fixed" initial="exact">
      <Integer min="2" max="65536" start="64"/>
    </ScalarVariable>
    <ScalarVariable name="pcs_soc_final" valueReference="6" description="SOC the PCS schedule ends at" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" max="1.0" start="0.3"/>
    </ScalarVariable>
    <ScalarVariable name="pcs_dt" valueReference="7" description="Time step of the PCS schedule" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0.01" max="60.0" start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="pedal_acc" valueReference="8" description="Accelerator pedal" causality="input" variability="continuous">
      <Real unit="1" min="0.0" max="1.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="pedal_brake" valueReference="9" description="Brake pedal" causality="input" variability="continuous">
      <Real unit="1" min="0.0" max="1.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="v_veh" valueReference="10" description="Vehicle speed" causality="input" variability="continuous">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="a_veh" valueReference="11" description="Vehicle longitudinal acceleration" causality="input" variability="continuous">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="w_ice" valueReference="12" description="ICE speed" causality="input" variability="continuous">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="w_eg" valueReference="13" description="Generator EMG speed" causality="input" variability="continuous">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="w_em" valueReference="14" description="Traction EMG speed" causality="input" variability="continuous">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="soc" valueReference="15" description="Battery state of charge" causality="input" variability="continuous">
      <Real unit="1" min="0.0" max="1.0" start="0.9"/>
    </ScalarVariable>
    <ScalarVariable name="u_bat" valueReference="16" description="Battery terminal voltage" causality="input" variability="continuous">
      <Real unit="V" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="i_bat" valueReference="17" description="Battery current, &gt; 0 discharging" causality="input" variability="continuous">
      <Real unit="A" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="p_bat" valueReference="18" description="Battery power, &gt; 0 discharging" causality="input" variability="continuous">
      <Real unit="W" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="temp_bat" valueReference="19" description="Battery temperature" causality="input" variability="continuous">
      <Real unit="degC" start="25.0"/>
    </ScalarVariable>
    <ScalarVariable name="v_limit" valueReference="20" description="Legal speed limit (from the cycle or navigation)" causality="input" variability="continuous">
      <Real unit="m/s" min="0.0" start="13.8889"/>
    </ScalarVariable>
    <ScalarVariable name="ice_on" valueReference="21" description="ICE fuel and ignition enabled" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="ice_pedal" valueReference="22" description="ICE load pedal" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="eg_torque_dem" valueReference="23" description="Generator EMG torque demand, &gt; 0 motoring" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="em_torque_dem" valueReference="24" description="Traction EMG torque demand, &gt; 0 motoring" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="clutch_cmd" valueReference="25" description="Clutch engagement command, 0 open .. 1 closed" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="brake_torque_dem" valueReference="26" description="Friction brake torque demand at the wheels" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="mode" valueReference="27" description="Operating mode: 0 standstill, 1 electric, 2 series, 3 parallel, 4 recuperation" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="ice_state" valueReference="28" description="State of the ICE start/stop state machine (TC1-TC6): 0 off, 1 starting, 2 on, 3 hysteresis (on, the demand having fallen), 4 stopping" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="style" valueReference="29" description="Driving style from the classifier, 0 eco .. 1 sporty" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="w_ice_target" valueReference="30" description="ICE target speed" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="pcs_ice_on" valueReference="31" description="ICE state the PCS schedule plans for now" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="pcs_soc_plan" valueReference="32" description="SOC the PCS schedule plans for now" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="em_torque_request" valueReference="33" description="Driver&apos;s EM torque demand (accelerator pedal x EM full-load torque) before the battery limits" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="p_ice_dem" valueReference="34" description="ICE power demand of the strategy" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="p_bat_max" valueReference="35" description="Battery discharge power the strategy keeps to (Table 3.1 with margin and SOC taper)" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="p_bat_min" valueReference="36" description="Battery charge power the strategy keeps to (negative; Table 3.1 with margin and SOC taper)" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="ice_starts" valueReference="37" description="ICE starts (transitions into the start routine) so far" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="soc_target" valueReference="38" description="Charge-sustaining SOC target of strategy 1 (and of the load-following initial layout); 0 = the data file&apos;s [strategy].soc_target; at pcs_soc_final it is the charge-depleting / charge-sustaining reference of the PCS (docs/pcs.md)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" max="1.0" start="0.0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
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
      <Unknown index="38" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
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
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
