<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="hev_vehicle" guid="{9a08dba7-0be5-d023-e167-e524a0e6e937}" description="HEV plant: combined series/parallel hybrid drivetrain, hub-pitch chassis and driver (thesis §3.1)" author="hev-fmu developers" version="0.1.0" license="MIT OR Apache-2.0" generationTool="fmi_shell 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="hev_vehicle" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
    <Unit name="A">
      <BaseUnit A="1"/>
    </Unit>
    <Unit name="A.h">
      <BaseUnit s="1" A="1"/>
    </Unit>
    <Unit name="J">
      <BaseUnit kg="1" m="2" s="-2"/>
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
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="kg/s">
      <BaseUnit kg="1" s="-1"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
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
    <ScalarVariable name="param_file" valueReference="0" description="Vehicle data file (TOML); empty = resources/hev_default.toml" causality="parameter" variability="fixed" initial="exact">
      <String start=""/>
    </ScalarVariable>
    <ScalarVariable name="driver_mode" valueReference="1" description="0 = built-in driver follows v_cycle, 1 = open loop: pedals from pedal_acc_in/pedal_brake_in" causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="1" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="soc_init" valueReference="2" description="Initial battery state of charge" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" max="1.0" start="0.9"/>
    </ScalarVariable>
    <ScalarVariable name="v_init" valueReference="3" description="Initial vehicle speed" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" min="0.0" max="70.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="temp_ambient" valueReference="4" description="Ambient temperature (also the initial battery temperature)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="degC" min="-40.0" max="60.0" start="25.0"/>
    </ScalarVariable>
    <ScalarVariable name="h_internal" valueReference="5" description="Internal fixed integration step" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="1e-5" max="0.01" start="0.001"/>
    </ScalarVariable>
    <ScalarVariable name="mass" valueReference="6" description="Vehicle test mass; 0 = vehicle.mass of the data file" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="0.0" max="5000.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="bat_capacity" valueReference="7" description="Battery capacity; 0 = battery.capacity of the data file" causality="parameter" variability="fixed" initial="exact">
      <Real unit="A.h" min="0.0" max="500.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="bat_power_charge_max" valueReference="8" description="Battery charging power limit (negative); 0 = data file" causality="parameter" variability="fixed" initial="exact">
      <Real unit="W" min="-500000.0" max="0.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="bat_power_discharge_max" valueReference="9" description="Battery discharging power limit; 0 = data file" causality="parameter" variability="fixed" initial="exact">
      <Real unit="W" min="0.0" max="500000.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="bat_current_charge_max" valueReference="10" description="Battery charging current limit (negative); 0 = data file" causality="parameter" variability="fixed" initial="exact">
      <Real unit="A" min="-2000.0" max="0.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="bat_current_discharge_max" valueReference="11" description="Battery discharging current limit; 0 = data file" causality="parameter" variability="fixed" initial="exact">
      <Real unit="A" min="0.0" max="2000.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="v_cycle" valueReference="12" description="Drive-cycle speed the driver follows (driver_mode 0)" causality="input" variability="continuous">
      <Real unit="m/s" min="0.0" max="100.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="grade" valueReference="13" description="Road grade angle, positive uphill" causality="input" variability="continuous">
      <Real unit="rad" min="-0.5" max="0.5" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="pedal_acc_in" valueReference="14" description="Accelerator pedal in open loop (driver_mode 1)" causality="input" variability="continuous">
      <Real unit="1" min="0.0" max="1.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="pedal_brake_in" valueReference="15" description="Brake pedal in open loop (driver_mode 1)" causality="input" variability="continuous">
      <Real unit="1" min="0.0" max="1.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="ice_on" valueReference="16" description="ICE fuel and ignition enabled" causality="input" variability="discrete">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="ice_pedal" valueReference="17" description="ICE load pedal" causality="input" variability="continuous">
      <Real unit="1" min="0.0" max="1.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="eg_torque_dem" valueReference="18" description="Generator EMG (EG) torque demand, &gt; 0 motoring" causality="input" variability="continuous">
      <Real unit="N.m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="em_torque_dem" valueReference="19" description="Traction EMG (EM) torque demand, &gt; 0 motoring" causality="input" variability="continuous">
      <Real unit="N.m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="clutch_cmd" valueReference="20" description="Clutch engagement command, 0 open .. 1 closed" causality="input" variability="continuous">
      <Real unit="1" min="0.0" max="1.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="brake_torque_dem" valueReference="21" description="Friction brake torque demand at the wheels" causality="input" variability="continuous">
      <Real unit="N.m" min="0.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="pedal_acc" valueReference="22" description="Accelerator pedal the driver applies" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="pedal_brake" valueReference="23" description="Brake pedal the driver applies" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="v_veh" valueReference="24" description="Vehicle speed" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="a_veh" valueReference="25" description="Vehicle longitudinal acceleration" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="distance" valueReference="26" description="Distance travelled" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="w_ice" valueReference="27" description="ICE crankshaft speed" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="w_eg" valueReference="28" description="Generator EMG speed" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="w_em" valueReference="29" description="Traction EMG speed" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="t_ice" valueReference="30" description="ICE torque delivered" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="t_eg" valueReference="31" description="Generator EMG torque delivered" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="t_em" valueReference="32" description="Traction EMG torque delivered" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="soc" valueReference="33" description="Battery state of charge" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="u_bat" valueReference="34" description="Battery terminal voltage" causality="output" variability="continuous" initial="calculated">
      <Real unit="V"/>
    </ScalarVariable>
    <ScalarVariable name="i_bat" valueReference="35" description="Battery current, &gt; 0 discharging" causality="output" variability="continuous" initial="calculated">
      <Real unit="A"/>
    </ScalarVariable>
    <ScalarVariable name="p_bat" valueReference="36" description="Battery terminal power, &gt; 0 discharging" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="temp_bat" valueReference="37" description="Battery temperature" causality="output" variability="continuous" initial="calculated">
      <Real unit="degC"/>
    </ScalarVariable>
    <ScalarVariable name="fuel_rate" valueReference="38" description="Fuel mass flow" causality="output" variability="continuous" initial="calculated">
      <Real unit="kg/s"/>
    </ScalarVariable>
    <ScalarVariable name="fuel_mass" valueReference="39" description="Fuel mass consumed" causality="output" variability="continuous" initial="calculated">
      <Real unit="kg"/>
    </ScalarVariable>
    <ScalarVariable name="clutch_locked" valueReference="40" description="Clutch sticking (locked)" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="a_seat_x" valueReference="41" description="Longitudinal acceleration at the driver&apos;s seat" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="a_seat_z" valueReference="42" description="Vertical acceleration at the driver&apos;s seat" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="pitch" valueReference="43" description="Body pitch angle, positive nose down" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="slip_front" valueReference="44" description="Longitudinal slip of the front (driven) tyres" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="slip_rear" valueReference="45" description="Longitudinal slip of the rear tyres" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="ice_phase" valueReference="46" description="ICE state: 0 = off (no ignition, at rest), 1 = starting (ignition on, cranked by the EG below the tow speed), 2 = running (ignition on at or above the tow speed; fuelled unless in fuel cut-off), 3 = stopping (ignition off, still turning)" causality="output" variability="discrete" initial="calculated">
      <Integer min="0" max="3"/>
    </ScalarVariable>
    <ScalarVariable name="bat_energy_nominal" valueReference="47" description="Nominal battery energy the plant runs with: nominal voltage x capacity (battery.capacity of the data file, or bat_capacity), E_bat,nominal" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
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
      <Unknown index="39" dependencies=""/>
      <Unknown index="40" dependencies=""/>
      <Unknown index="41" dependencies=""/>
      <Unknown index="42" dependencies=""/>
      <Unknown index="43" dependencies=""/>
      <Unknown index="44" dependencies=""/>
      <Unknown index="45" dependencies=""/>
      <Unknown index="46" dependencies=""/>
      <Unknown index="47" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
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
      <Unknown index="48"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
