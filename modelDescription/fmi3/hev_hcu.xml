<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="hev_hcu" instantiationToken="{6d71ff4e-6748-9403-a776-9dbe0b34c5a3}" description="HEV hybrid control unit: operating strategy, driveability controller, predictive charging strategy (thesis §3.2-3.4)" author="hev-fmu developers" version="0.1.0" license="MIT OR Apache-2.0" generationTool="fmi_shell 0.1.0" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="hev_hcu" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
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
    <Category name="logStatusWarning" description="Messages logged with status fmi3Warning"/>
    <Category name="logStatusError" description="Messages logged with status fmi3Error or fmi3Fatal (always on)"/>
    <Category name="logAll" description="Every message, including each function call"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="10.0" stepSize="0.001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="39" description="Simulation time" causality="independent" variability="continuous" unit="s"/>
    <String name="param_file" valueReference="0" description="Vehicle data file (TOML, same format as the plant&apos;s); empty = resources/hev_default.toml" causality="parameter" variability="fixed" initial="exact">
      <Start value=""/>
    </String>
    <Int32 name="strategy" valueReference="1" description="0 = initial rule-based layout (free eCVT engine speed), 1 = driveability controller, 2 = driveability controller + predictive charging strategy" causality="parameter" variability="fixed" initial="exact" min="0" max="2" start="0"/>
    <Int32 name="style_mode" valueReference="2" description="Driving style: 0 = from the classifier, 1 = fixed to style_fixed" causality="parameter" variability="fixed" initial="exact" min="0" max="1" start="0"/>
    <Float64 name="style_fixed" valueReference="3" description="Fixed driving style: 0 = eco, 0.5 = normal, 1 = sporty" causality="parameter" variability="fixed" initial="exact" unit="1" min="0.0" max="1.0" start="0.5"/>
    <String name="pcs_cycle_file" valueReference="4" description="Drive cycle (CSV) the predictive charging strategy optimises over" causality="parameter" variability="fixed" initial="exact">
      <Start value=""/>
    </String>
    <Int32 name="pcs_soc_grid" valueReference="5" description="Number of SOC grid points of the PCS dynamic programme" causality="parameter" variability="fixed" initial="exact" min="2" max="65536" start="64"/>
    <Float64 name="pcs_soc_final" valueReference="6" description="SOC the PCS schedule ends at" causality="parameter" variability="fixed" initial="exact" unit="1" min="0.0" max="1.0" start="0.3"/>
    <Float64 name="pcs_dt" valueReference="7" description="Time step of the PCS schedule" causality="parameter" variability="fixed" initial="exact" unit="s" min="0.01" max="60.0" start="1.0"/>
    <Float64 name="pedal_acc" valueReference="8" description="Accelerator pedal" causality="input" variability="continuous" unit="1" min="0.0" max="1.0" start="0.0"/>
    <Float64 name="pedal_brake" valueReference="9" description="Brake pedal" causality="input" variability="continuous" unit="1" min="0.0" max="1.0" start="0.0"/>
    <Float64 name="v_veh" valueReference="10" description="Vehicle speed" causality="input" variability="continuous" unit="m/s" start="0.0"/>
    <Float64 name="a_veh" valueReference="11" description="Vehicle longitudinal acceleration" causality="input" variability="continuous" unit="m/s2" start="0.0"/>
    <Float64 name="w_ice" valueReference="12" description="ICE speed" causality="input" variability="continuous" unit="rad/s" start="0.0"/>
    <Float64 name="w_eg" valueReference="13" description="Generator EMG speed" causality="input" variability="continuous" unit="rad/s" start="0.0"/>
    <Float64 name="w_em" valueReference="14" description="Traction EMG speed" causality="input" variability="continuous" unit="rad/s" start="0.0"/>
    <Float64 name="soc" valueReference="15" description="Battery state of charge" causality="input" variability="continuous" unit="1" min="0.0" max="1.0" start="0.9"/>
    <Float64 name="u_bat" valueReference="16" description="Battery terminal voltage" causality="input" variability="continuous" unit="V" start="0.0"/>
    <Float64 name="i_bat" valueReference="17" description="Battery current, &gt; 0 discharging" causality="input" variability="continuous" unit="A" start="0.0"/>
    <Float64 name="p_bat" valueReference="18" description="Battery power, &gt; 0 discharging" causality="input" variability="continuous" unit="W" start="0.0"/>
    <Float64 name="temp_bat" valueReference="19" description="Battery temperature" causality="input" variability="continuous" unit="degC" start="25.0"/>
    <Float64 name="v_limit" valueReference="20" description="Legal speed limit (from the cycle or navigation)" causality="input" variability="continuous" unit="m/s" min="0.0" start="13.8889"/>
    <Boolean name="ice_on" valueReference="21" description="ICE fuel and ignition enabled" causality="output" variability="discrete" initial="calculated"/>
    <Float64 name="ice_pedal" valueReference="22" description="ICE load pedal" causality="output" variability="continuous" initial="calculated" unit="1"/>
    <Float64 name="eg_torque_dem" valueReference="23" description="Generator EMG torque demand, &gt; 0 motoring" causality="output" variability="continuous" initial="calculated" unit="N.m"/>
    <Float64 name="em_torque_dem" valueReference="24" description="Traction EMG torque demand, &gt; 0 motoring" causality="output" variability="continuous" initial="calculated" unit="N.m"/>
    <Float64 name="clutch_cmd" valueReference="25" description="Clutch engagement command, 0 open .. 1 closed" causality="output" variability="continuous" initial="calculated" unit="1"/>
    <Float64 name="brake_torque_dem" valueReference="26" description="Friction brake torque demand at the wheels" causality="output" variability="continuous" initial="calculated" unit="N.m"/>
    <Int32 name="mode" valueReference="27" description="Operating mode: 0 standstill, 1 electric, 2 series, 3 parallel, 4 recuperation" causality="output" variability="discrete" initial="calculated"/>
    <Int32 name="ice_state" valueReference="28" description="State of the ICE start/stop state machine (TC1-TC6): 0 off, 1 starting, 2 on, 3 hysteresis (on, the demand having fallen), 4 stopping" causality="output" variability="discrete" initial="calculated"/>
    <Float64 name="style" valueReference="29" description="Driving style from the classifier, 0 eco .. 1 sporty" causality="output" variability="continuous" initial="calculated" unit="1"/>
    <Float64 name="w_ice_target" valueReference="30" description="ICE target speed" causality="output" variability="continuous" initial="calculated" unit="rad/s"/>
    <Boolean name="pcs_ice_on" valueReference="31" description="ICE state the PCS schedule plans for now" causality="output" variability="discrete" initial="calculated"/>
    <Float64 name="pcs_soc_plan" valueReference="32" description="SOC the PCS schedule plans for now" causality="output" variability="continuous" initial="calculated" unit="1"/>
    <Float64 name="em_torque_request" valueReference="33" description="Driver&apos;s EM torque demand (accelerator pedal x EM full-load torque) before the battery limits" causality="output" variability="continuous" initial="calculated" unit="N.m"/>
    <Float64 name="p_ice_dem" valueReference="34" description="ICE power demand of the strategy" causality="output" variability="continuous" initial="calculated" unit="W"/>
    <Float64 name="p_bat_max" valueReference="35" description="Battery discharge power the strategy keeps to (Table 3.1 with margin and SOC taper)" causality="output" variability="continuous" initial="calculated" unit="W"/>
    <Float64 name="p_bat_min" valueReference="36" description="Battery charge power the strategy keeps to (negative; Table 3.1 with margin and SOC taper)" causality="output" variability="continuous" initial="calculated" unit="W"/>
    <Int32 name="ice_starts" valueReference="37" description="ICE starts (transitions into the start routine) so far" causality="output" variability="discrete" initial="calculated"/>
    <Float64 name="soc_target" valueReference="38" description="Charge-sustaining SOC target of strategy 1 (and of the load-following initial layout); 0 = the data file&apos;s [strategy].soc_target; at pcs_soc_final it is the charge-depleting / charge-sustaining reference of the PCS (docs/pcs.md)" causality="parameter" variability="fixed" initial="exact" unit="1" min="0.0" max="1.0" start="0.0"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="21" dependencies=""/>
    <Output valueReference="22" dependencies=""/>
    <Output valueReference="23" dependencies=""/>
    <Output valueReference="24" dependencies=""/>
    <Output valueReference="25" dependencies=""/>
    <Output valueReference="26" dependencies=""/>
    <Output valueReference="27" dependencies=""/>
    <Output valueReference="28" dependencies=""/>
    <Output valueReference="29" dependencies=""/>
    <Output valueReference="30" dependencies=""/>
    <Output valueReference="31" dependencies=""/>
    <Output valueReference="32" dependencies=""/>
    <Output valueReference="33" dependencies=""/>
    <Output valueReference="34" dependencies=""/>
    <Output valueReference="35" dependencies=""/>
    <Output valueReference="36" dependencies=""/>
    <Output valueReference="37" dependencies=""/>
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
  </ModelStructure>
</fmiModelDescription>
