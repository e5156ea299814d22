<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="hev_vehicle" instantiationToken="{9a08dba7-0be5-d023-e167-e524a0e6e937}" description="HEV plant: combined series/parallel hybrid drivetrain, hub-pitch chassis and driver (thesis §3.1)" author="hev-fmu developers" version="0.1.0" license="MIT OR Apache-2.0" generationTool="fmi_shell 0.1.0" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="hev_vehicle" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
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
    <Category name="logStatusWarning" description="Messages logged with status fmi3Warning"/>
    <Category name="logStatusError" description="Messages logged with status fmi3Error or fmi3Fatal (always on)"/>
    <Category name="logAll" description="Every message, including each function call"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="10.0" stepSize="0.001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="48" description="Simulation time" causality="independent" variability="continuous" unit="s"/>
    <String name="param_file" valueReference="0" description="Vehicle data file (TOML); empty = resources/hev_default.toml" causality="parameter" variability="fixed" initial="exact">
      <Start value=""/>
    </String>
    <Int32 name="driver_mode" valueReference="1" description="0 = built-in driver follows v_cycle, 1 = open loop: pedals from pedal_acc_in/pedal_brake_in" causality="parameter" variability="fixed" initial="exact" min="0" max="1" start="0"/>
    <Float64 name="soc_init" valueReference="2" description="Initial battery state of charge" causality="parameter" variability="fixed" initial="exact" unit="1" min="0.0" max="1.0" start="0.9"/>
    <Float64 name="v_init" valueReference="3" description="Initial vehicle speed" causality="parameter" variability="fixed" initial="exact" unit="m/s" min="0.0" max="70.0" start="0.0"/>
    <Float64 name="temp_ambient" valueReference="4" description="Ambient temperature (also the initial battery temperature)" causality="parameter" variability="fixed" initial="exact" unit="degC" min="-40.0" max="60.0" start="25.0"/>
    <Float64 name="h_internal" valueReference="5" description="Internal fixed integration step" causality="parameter" variability="fixed" initial="exact" unit="s" min="1e-5" max="0.01" start="0.001"/>
    <Float64 name="mass" valueReference="6" description="Vehicle test mass; 0 = vehicle.mass of the data file" causality="parameter" variability="fixed" initial="exact" unit="kg" min="0.0" max="5000.0" start="0.0"/>
    <Float64 name="bat_capacity" valueReference="7" description="Battery capacity; 0 = battery.capacity of the data file" causality="parameter" variability="fixed" initial="exact" unit="A.h" min="0.0" max="500.0" start="0.0"/>
    <Float64 name="bat_power_charge_max" valueReference="8" description="Battery charging power limit (negative); 0 = data file" causality="parameter" variability="fixed" initial="exact" unit="W" min="-500000.0" max="0.0" start="0.0"/>
    <Float64 name="bat_power_discharge_max" valueReference="9" description="Battery discharging power limit; 0 = data file" causality="parameter" variability="fixed" initial="exact" unit="W" min="0.0" max="500000.0" start="0.0"/>
    <Float64 name="bat_current_charge_max" valueReference="10" description="Battery charging current limit (negative); 0 = data file" causality="parameter" variability="fixed" initial="exact" unit="A" min="-2000.0" max="0.0" start="0.0"/>
    <Float64 name="bat_current_discharge_max" valueReference="11" description="Battery discharging current limit; 0 = data file" causality="parameter" variability="fixed" initial="exact" unit="A" min="0.0" max="2000.0" start="0.0"/>
    <Float64 name="v_cycle" valueReference="12" description="Drive-cycle speed the driver follows (driver_mode 0)" causality="input" variability="continuous" unit="m/s" min="0.0" max="100.0" start="0.0"/>
    <Float64 name="grade" valueReference="13" description="Road grade angle, positive uphill" causality="input" variability="continuous" unit="rad" min="-0.5" max="0.5" start="0.0"/>
    <Float64 name="pedal_acc_in" valueReference="14" description="Accelerator pedal in open loop (driver_mode 1)" causality="input" variability="continuous" unit="1" min="0.0" max="1.0" start="0.0"/>
    <Float64 name="pedal_brake_in" valueReference="15" description="Brake pedal in open loop (driver_mode 1)" causality="input" variability="continuous" unit="1" min="0.0" max="1.0" start="0.0"/>
    <Boolean name="ice_on" valueReference="16" description="ICE fuel and ignition enabled" causality="input" variability="discrete" start="false"/>
    <Float64 name="ice_pedal" valueReference="17" description="ICE load pedal" causality="input" variability="continuous" unit="1" min="0.0" max="1.0" start="0.0"/>
    <Float64 name="eg_torque_dem" valueReference="18" description="Generator EMG (EG) torque demand, &gt; 0 motoring" causality="input" variability="continuous" unit="N.m" start="0.0"/>
    <Float64 name="em_torque_dem" valueReference="19" description="Traction EMG (EM) torque demand, &gt; 0 motoring" causality="input" variability="continuous" unit="N.m" start="0.0"/>
    <Float64 name="clutch_cmd" valueReference="20" description="Clutch engagement command, 0 open .. 1 closed" causality="input" variability="continuous" unit="1" min="0.0" max="1.0" start="0.0"/>
    <Float64 name="brake_torque_dem" valueReference="21" description="Friction brake torque demand at the wheels" causality="input" variability="continuous" unit="N.m" min="0.0" start="0.0"/>
    <Float64 name="pedal_acc" valueReference="22" description="Accelerator pedal the driver applies" causality="output" variability="continuous" initial="calculated" unit="1"/>
    <Float64 name="pedal_brake" valueReference="23" description="Brake pedal the driver applies" causality="output" variability="continuous" initial="calculated" unit="1"/>
    <Float64 name="v_veh" valueReference="24" description="Vehicle speed" causality="output" variability="continuous" initial="calculated" unit="m/s"/>
    <Float64 name="a_veh" valueReference="25" description="Vehicle longitudinal acceleration" causality="output" variability="continuous" initial="calculated" unit="m/s2"/>
    <Float64 name="distance" valueReference="26" description="Distance travelled" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="w_ice" valueReference="27" description="ICE crankshaft speed" causality="output" variability="continuous" initial="calculated" unit="rad/s"/>
    <Float64 name="w_eg" valueReference="28" description="Generator EMG speed" causality="output" variability="continuous" initial="calculated" unit="rad/s"/>
    <Float64 name="w_em" valueReference="29" description="Traction EMG speed" causality="output" variability="continuous" initial="calculated" unit="rad/s"/>
    <Float64 name="t_ice" valueReference="30" description="ICE torque delivered" causality="output" variability="continuous" initial="calculated" unit="N.m"/>
    <Float64 name="t_eg" valueReference="31" description="Generator EMG torque delivered" causality="output" variability="continuous" initial="calculated" unit="N.m"/>
    <Float64 name="t_em" valueReference="32" description="Traction EMG torque delivered" causality="output" variability="continuous" initial="calculated" unit="N.m"/>
    <Float64 name="soc" valueReference="33" description="Battery state of charge" causality="output" variability="continuous" initial="calculated" unit="1"/>
    <Float64 name="u_bat" valueReference="34" description="Battery terminal voltage" causality="output" variability="continuous" initial="calculated" unit="V"/>
    <Float64 name="i_bat" valueReference="35" description="Battery current, &gt; 0 discharging" causality="output" variability="continuous" initial="calculated" unit="A"/>
    <Float64 name="p_bat" valueReference="36" description="Battery terminal power, &gt; 0 discharging" causality="output" variability="continuous" initial="calculated" unit="W"/>
    <Float64 name="temp_bat" valueReference="37" description="Battery temperature" causality="output" variability="continuous" initial="calculated" unit="degC"/>
    <Float64 name="fuel_rate" valueReference="38" description="Fuel mass flow" causality="output" variability="continuous" initial="calculated" unit="kg/s"/>
    <Float64 name="fuel_mass" valueReference="39" description="Fuel mass consumed" causality="output" variability="continuous" initial="calculated" unit="kg"/>
    <Boolean name="clutch_locked" valueReference="40" description="Clutch sticking (locked)" causality="output" variability="discrete" initial="calculated"/>
    <Float64 name="a_seat_x" valueReference="41" description="Longitudinal acceleration at the driver&apos;s seat" causality="output" variability="continuous" initial="calculated" unit="m/s2"/>
    <Float64 name="a_seat_z" valueReference="42" description="Vertical acceleration at the driver&apos;s seat" causality="output" variability="continuous" initial="calculated" unit="m/s2"/>
    <Float64 name="pitch" valueReference="43" description="Body pitch angle, positive nose down" causality="output" variability="continuous" initial="calculated" unit="rad"/>
    <Float64 name="slip_front" valueReference="44" description="Longitudinal slip of the front (driven) tyres" causality="output" variability="continuous" initial="calculated" unit="1"/>
    <Float64 name="slip_rear" valueReference="45" description="Longitudinal slip of the rear tyres" causality="output" variability="continuous" initial="calculated" unit="1"/>
    <Int32 name="ice_phase" valueReference="46" description="ICE state: 0 = off (no ignition, at rest), 1 = starting (ignition on, cranked by the EG below the tow speed), 2 = running (ignition on at or above the tow speed; fuelled unless in fuel cut-off), 3 = stopping (ignition off, still turning)" causality="output" variability="discrete" initial="calculated" min="0" max="3"/>
    <Float64 name="bat_energy_nominal" valueReference="47" description="Nominal battery energy the plant runs with: nominal voltage x capacity (battery.capacity of the data file, or bat_capacity), E_bat,nominal" causality="calculatedParameter" variability="fixed" initial="calculated" unit="J"/>
  </ModelVariables>
  <ModelStructure>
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
    <Output valueReference="38" dependencies=""/>
    <Output valueReference="39" dependencies=""/>
    <Output valueReference="40" dependencies=""/>
    <Output valueReference="41" dependencies=""/>
    <Output valueReference="42" dependencies=""/>
    <Output valueReference="43" dependencies=""/>
    <Output valueReference="44" dependencies=""/>
    <Output valueReference="45" dependencies=""/>
    <Output valueReference="46" dependencies=""/>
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
  </ModelStructure>
</fmiModelDescription>
