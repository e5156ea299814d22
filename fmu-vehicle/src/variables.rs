//! The plant FMU's interface (SPEC §3): the one table from which modelDescription.xml, the
//! documentation and the value store are generated.

use fmi_shell::{boolean_var, integer_var, real_var, string_var, BooleanVar, IntegerVar, RealVar, StringVar};
use fmi_shell::{Causality::*, Variable};

/// Every variable of `hev_vehicle`; the value reference is the position in this list.
pub const VARIABLES: &[Variable] = &[
    // --- parameters -------------------------------------------------------------------
    Variable::string("param_file", Parameter, "Vehicle data file (TOML); empty = resources/hev_default.toml"),
    Variable::integer(
        "driver_mode",
        Parameter,
        "0 = built-in driver follows v_cycle, 1 = open loop: pedals from pedal_acc_in/pedal_brake_in",
    )
    .start_int(0)
    .range(0.0, 1.0),
    Variable::real("soc_init", Parameter, "Initial battery state of charge").start(0.9).unit("1").range(0.0, 1.0),
    Variable::real("v_init", Parameter, "Initial vehicle speed").start(0.0).unit("m/s").range(0.0, 70.0),
    Variable::real("temp_ambient", Parameter, "Ambient temperature (also the initial battery temperature)")
        .start(25.0)
        .unit("degC")
        .range(-40.0, 60.0),
    Variable::real("h_internal", Parameter, "Internal fixed integration step").start(1e-3).unit("s").range(1e-5, 1e-2),
    Variable::real("mass", Parameter, "Vehicle test mass; 0 = vehicle.mass of the data file")
        .start(0.0)
        .unit("kg")
        .range(0.0, 5000.0),
    Variable::real("bat_capacity", Parameter, "Battery capacity; 0 = battery.capacity of the data file")
        .start(0.0)
        .unit("A.h")
        .range(0.0, 500.0),
    Variable::real("bat_power_charge_max", Parameter, "Battery charging power limit (negative); 0 = data file")
        .start(0.0)
        .unit("W")
        .range(-500e3, 0.0),
    Variable::real("bat_power_discharge_max", Parameter, "Battery discharging power limit; 0 = data file")
        .start(0.0)
        .unit("W")
        .range(0.0, 500e3),
    Variable::real("bat_current_charge_max", Parameter, "Battery charging current limit (negative); 0 = data file")
        .start(0.0)
        .unit("A")
        .range(-2000.0, 0.0),
    Variable::real("bat_current_discharge_max", Parameter, "Battery discharging current limit; 0 = data file")
        .start(0.0)
        .unit("A")
        .range(0.0, 2000.0),
    // --- inputs: drive cycle and open-loop pedals ---------------------------------------
    Variable::real("v_cycle", Input, "Drive-cycle speed the driver follows (driver_mode 0)")
        .unit("m/s")
        .range(0.0, 100.0),
    Variable::real("grade", Input, "Road grade angle, positive uphill").unit("rad").range(-0.5, 0.5),
    Variable::real("pedal_acc_in", Input, "Accelerator pedal in open loop (driver_mode 1)").unit("1").range(0.0, 1.0),
    Variable::real("pedal_brake_in", Input, "Brake pedal in open loop (driver_mode 1)").unit("1").range(0.0, 1.0),
    // --- inputs: actuator commands from the HCU ----------------------------------------
    Variable::boolean("ice_on", Input, "ICE fuel and ignition enabled"),
    Variable::real("ice_pedal", Input, "ICE load pedal").unit("1").range(0.0, 1.0),
    Variable::real("eg_torque_dem", Input, "Generator EMG (EG) torque demand, > 0 motoring").unit("N.m"),
    Variable::real("em_torque_dem", Input, "Traction EMG (EM) torque demand, > 0 motoring").unit("N.m"),
    Variable::real("clutch_cmd", Input, "Clutch engagement command, 0 open .. 1 closed").unit("1").range(0.0, 1.0),
    Variable::real("brake_torque_dem", Input, "Friction brake torque demand at the wheels").unit("N.m").min(0.0),
    // --- outputs ------------------------------------------------------------------------
    Variable::real("pedal_acc", Output, "Accelerator pedal the driver applies").unit("1"),
    Variable::real("pedal_brake", Output, "Brake pedal the driver applies").unit("1"),
    Variable::real("v_veh", Output, "Vehicle speed").unit("m/s"),
    Variable::real("a_veh", Output, "Vehicle longitudinal acceleration").unit("m/s2"),
    Variable::real("distance", Output, "Distance travelled").unit("m"),
    Variable::real("w_ice", Output, "ICE crankshaft speed").unit("rad/s"),
    Variable::real("w_eg", Output, "Generator EMG speed").unit("rad/s"),
    Variable::real("w_em", Output, "Traction EMG speed").unit("rad/s"),
    Variable::real("t_ice", Output, "ICE torque delivered").unit("N.m"),
    Variable::real("t_eg", Output, "Generator EMG torque delivered").unit("N.m"),
    Variable::real("t_em", Output, "Traction EMG torque delivered").unit("N.m"),
    Variable::real("soc", Output, "Battery state of charge").unit("1").start(0.9),
    Variable::real("u_bat", Output, "Battery terminal voltage").unit("V"),
    Variable::real("i_bat", Output, "Battery current, > 0 discharging").unit("A"),
    Variable::real("p_bat", Output, "Battery terminal power, > 0 discharging").unit("W"),
    Variable::real("temp_bat", Output, "Battery temperature").unit("degC").start(25.0),
    Variable::real("fuel_rate", Output, "Fuel mass flow").unit("kg/s"),
    Variable::real("fuel_mass", Output, "Fuel mass consumed").unit("kg"),
    Variable::boolean("clutch_locked", Output, "Clutch sticking (locked)"),
    Variable::real("a_seat_x", Output, "Longitudinal acceleration at the driver's seat").unit("m/s2"),
    Variable::real("a_seat_z", Output, "Vertical acceleration at the driver's seat").unit("m/s2"),
    Variable::real("pitch", Output, "Body pitch angle, positive nose down").unit("rad"),
    Variable::real("slip_front", Output, "Longitudinal slip of the front (driven) tyres").unit("1"),
    Variable::real("slip_rear", Output, "Longitudinal slip of the rear tyres").unit("1"),
    Variable::integer(
        "ice_phase",
        Output,
        "ICE state: 0 = off (no ignition, at rest), 1 = starting (ignition on, cranked by the EG below the tow \
         speed), 2 = running (ignition on at or above the tow speed; fuelled unless in fuel cut-off), 3 = stopping \
         (ignition off, still turning)",
    )
    .range(0.0, 3.0),
    // --- calculated parameters -----------------------------------------------------------
    Variable::real(
        "bat_energy_nominal",
        CalculatedParameter,
        "Nominal battery energy the plant runs with: nominal voltage x capacity (battery.capacity of the data file, \
         or bat_capacity), E_bat,nominal",
    )
    .unit("J"),
];

pub const PARAM_FILE: StringVar = string_var(VARIABLES, "param_file");
pub const DRIVER_MODE: IntegerVar = integer_var(VARIABLES, "driver_mode");
pub const SOC_INIT: RealVar = real_var(VARIABLES, "soc_init");
pub const V_INIT: RealVar = real_var(VARIABLES, "v_init");
pub const TEMP_AMBIENT: RealVar = real_var(VARIABLES, "temp_ambient");
pub const H_INTERNAL: RealVar = real_var(VARIABLES, "h_internal");
pub const MASS: RealVar = real_var(VARIABLES, "mass");
pub const BAT_CAPACITY: RealVar = real_var(VARIABLES, "bat_capacity");
pub const BAT_POWER_CHARGE_MAX: RealVar = real_var(VARIABLES, "bat_power_charge_max");
pub const BAT_POWER_DISCHARGE_MAX: RealVar = real_var(VARIABLES, "bat_power_discharge_max");
pub const BAT_CURRENT_CHARGE_MAX: RealVar = real_var(VARIABLES, "bat_current_charge_max");
pub const BAT_CURRENT_DISCHARGE_MAX: RealVar = real_var(VARIABLES, "bat_current_discharge_max");
pub const BAT_ENERGY_NOMINAL: RealVar = real_var(VARIABLES, "bat_energy_nominal");

pub const V_CYCLE: RealVar = real_var(VARIABLES, "v_cycle");
pub const GRADE: RealVar = real_var(VARIABLES, "grade");
pub const PEDAL_ACC_IN: RealVar = real_var(VARIABLES, "pedal_acc_in");
pub const PEDAL_BRAKE_IN: RealVar = real_var(VARIABLES, "pedal_brake_in");
pub const ICE_ON: BooleanVar = boolean_var(VARIABLES, "ice_on");
pub const ICE_PEDAL: RealVar = real_var(VARIABLES, "ice_pedal");
pub const EG_TORQUE_DEM: RealVar = real_var(VARIABLES, "eg_torque_dem");
pub const EM_TORQUE_DEM: RealVar = real_var(VARIABLES, "em_torque_dem");
pub const CLUTCH_CMD: RealVar = real_var(VARIABLES, "clutch_cmd");
pub const BRAKE_TORQUE_DEM: RealVar = real_var(VARIABLES, "brake_torque_dem");

pub const PEDAL_ACC: RealVar = real_var(VARIABLES, "pedal_acc");
pub const PEDAL_BRAKE: RealVar = real_var(VARIABLES, "pedal_brake");
pub const V_VEH: RealVar = real_var(VARIABLES, "v_veh");
pub const A_VEH: RealVar = real_var(VARIABLES, "a_veh");
pub const DISTANCE: RealVar = real_var(VARIABLES, "distance");
pub const W_ICE: RealVar = real_var(VARIABLES, "w_ice");
pub const W_EG: RealVar = real_var(VARIABLES, "w_eg");
pub const W_EM: RealVar = real_var(VARIABLES, "w_em");
pub const T_ICE: RealVar = real_var(VARIABLES, "t_ice");
pub const T_EG: RealVar = real_var(VARIABLES, "t_eg");
pub const T_EM: RealVar = real_var(VARIABLES, "t_em");
pub const SOC: RealVar = real_var(VARIABLES, "soc");
pub const U_BAT: RealVar = real_var(VARIABLES, "u_bat");
pub const I_BAT: RealVar = real_var(VARIABLES, "i_bat");
pub const P_BAT: RealVar = real_var(VARIABLES, "p_bat");
pub const TEMP_BAT: RealVar = real_var(VARIABLES, "temp_bat");
pub const FUEL_RATE: RealVar = real_var(VARIABLES, "fuel_rate");
pub const FUEL_MASS: RealVar = real_var(VARIABLES, "fuel_mass");
pub const CLUTCH_LOCKED: BooleanVar = boolean_var(VARIABLES, "clutch_locked");
pub const A_SEAT_X: RealVar = real_var(VARIABLES, "a_seat_x");
pub const A_SEAT_Z: RealVar = real_var(VARIABLES, "a_seat_z");
pub const PITCH: RealVar = real_var(VARIABLES, "pitch");
pub const SLIP_FRONT: RealVar = real_var(VARIABLES, "slip_front");
pub const SLIP_REAR: RealVar = real_var(VARIABLES, "slip_rear");
pub const ICE_PHASE: IntegerVar = integer_var(VARIABLES, "ice_phase");
