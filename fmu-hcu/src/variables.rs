//! The controller FMU's interface (SPEC §3): the one table from which modelDescription.xml,
//! the documentation and the value store are generated.

use fmi_shell::{boolean_var, integer_var, real_var, string_var, BooleanVar, IntegerVar, RealVar, StringVar};
use fmi_shell::{Causality::*, Variable};

/// Every variable of `hev_hcu`; the value reference is the position in this list.
pub const VARIABLES: &[Variable] = &[
    // --- parameters -------------------------------------------------------------------
    Variable::string("param_file", Parameter, "Vehicle data file (TOML, same format as the plant's); empty = resources/hev_default.toml"),
    Variable::integer("strategy", Parameter, "0 = initial rule-based layout (free eCVT engine speed), 1 = driveability controller, 2 = driveability controller + predictive charging strategy")
        .start_int(0)
        .range(0.0, 2.0),
    Variable::integer("style_mode", Parameter, "Driving style: 0 = from the classifier, 1 = fixed to style_fixed")
        .start_int(0)
        .range(0.0, 1.0),
    Variable::real("style_fixed", Parameter, "Fixed driving style: 0 = eco, 0.5 = normal, 1 = sporty")
        .start(0.5)
        .unit("1")
        .range(0.0, 1.0),
    Variable::string("pcs_cycle_file", Parameter, "Drive cycle (CSV) the predictive charging strategy optimises over"),
    Variable::integer("pcs_soc_grid", Parameter, "Number of SOC grid points of the PCS dynamic programme")
        .start_int(64)
        .range(2.0, 65536.0),
    Variable::real("pcs_soc_final", Parameter, "SOC the PCS schedule ends at").start(0.3).unit("1").range(0.0, 1.0),
    Variable::real("pcs_dt", Parameter, "Time step of the PCS schedule").start(1.0).unit("s").range(0.01, 60.0),
    // --- inputs: plant sensors and pedals -----------------------------------------------
    Variable::real("pedal_acc", Input, "Accelerator pedal").unit("1").range(0.0, 1.0),
    Variable::real("pedal_brake", Input, "Brake pedal").unit("1").range(0.0, 1.0),
    Variable::real("v_veh", Input, "Vehicle speed").unit("m/s"),
    Variable::real("a_veh", Input, "Vehicle longitudinal acceleration").unit("m/s2"),
    Variable::real("w_ice", Input, "ICE speed").unit("rad/s"),
    Variable::real("w_eg", Input, "Generator EMG speed").unit("rad/s"),
    Variable::real("w_em", Input, "Traction EMG speed").unit("rad/s"),
    Variable::real("soc", Input, "Battery state of charge").unit("1").start(0.9).range(0.0, 1.0),
    Variable::real("u_bat", Input, "Battery terminal voltage").unit("V"),
    Variable::real("i_bat", Input, "Battery current, > 0 discharging").unit("A"),
    Variable::real("p_bat", Input, "Battery power, > 0 discharging").unit("W"),
    Variable::real("temp_bat", Input, "Battery temperature").unit("degC").start(25.0),
    Variable::real("v_limit", Input, "Legal speed limit (from the cycle or navigation)").unit("m/s").start(13.8889).min(0.0),
    // --- outputs: actuator commands -----------------------------------------------------
    Variable::boolean("ice_on", Output, "ICE fuel and ignition enabled"),
    Variable::real("ice_pedal", Output, "ICE load pedal").unit("1"),
    Variable::real("eg_torque_dem", Output, "Generator EMG torque demand, > 0 motoring").unit("N.m"),
    Variable::real("em_torque_dem", Output, "Traction EMG torque demand, > 0 motoring").unit("N.m"),
    Variable::real("clutch_cmd", Output, "Clutch engagement command, 0 open .. 1 closed").unit("1"),
    Variable::real("brake_torque_dem", Output, "Friction brake torque demand at the wheels").unit("N.m"),
    // --- outputs: diagnostics -----------------------------------------------------------
    Variable::integer("mode", Output, "Operating mode: 0 standstill, 1 electric, 2 series, 3 parallel, 4 recuperation"),
    Variable::integer(
        "ice_state",
        Output,
        "State of the ICE start/stop state machine (TC1-TC6): 0 off, 1 starting, 2 on, 3 hysteresis (on, the demand having fallen), 4 stopping",
    ),
    Variable::real("style", Output, "Driving style from the classifier, 0 eco .. 1 sporty").unit("1").start(0.5),
    Variable::real("w_ice_target", Output, "ICE target speed").unit("rad/s"),
    Variable::boolean("pcs_ice_on", Output, "ICE state the PCS schedule plans for now"),
    Variable::real("pcs_soc_plan", Output, "SOC the PCS schedule plans for now").unit("1"),
    // --- outputs: diagnostics of the operating strategy (issue #5) ----------------------
    Variable::real("em_torque_request", Output, "Driver's EM torque demand (accelerator pedal x EM full-load torque) before the battery limits").unit("N.m"),
    Variable::real("p_ice_dem", Output, "ICE power demand of the strategy").unit("W"),
    Variable::real("p_bat_max", Output, "Battery discharge power the strategy keeps to (Table 3.1 with margin and SOC taper)").unit("W"),
    Variable::real("p_bat_min", Output, "Battery charge power the strategy keeps to (negative; Table 3.1 with margin and SOC taper)").unit("W"),
    Variable::integer("ice_starts", Output, "ICE starts (transitions into the start routine) so far"),
    // --- parameter of issue #12 (appended: the value references above stay) --------------
    Variable::real("soc_target", Parameter, "Charge-sustaining SOC target of strategy 1 (and of the load-following initial layout); 0 = the data file's [strategy].soc_target; at pcs_soc_final it is the charge-depleting / charge-sustaining reference of the PCS (docs/pcs.md)")
        .start(0.0)
        .unit("1")
        .range(0.0, 1.0),
];

pub const PARAM_FILE: StringVar = string_var(VARIABLES, "param_file");
pub const STRATEGY: IntegerVar = integer_var(VARIABLES, "strategy");
pub const STYLE_MODE: IntegerVar = integer_var(VARIABLES, "style_mode");
pub const STYLE_FIXED: RealVar = real_var(VARIABLES, "style_fixed");
pub const PCS_CYCLE_FILE: StringVar = string_var(VARIABLES, "pcs_cycle_file");
pub const PCS_SOC_GRID: IntegerVar = integer_var(VARIABLES, "pcs_soc_grid");
pub const PCS_SOC_FINAL: RealVar = real_var(VARIABLES, "pcs_soc_final");
pub const PCS_DT: RealVar = real_var(VARIABLES, "pcs_dt");
pub const STYLE: RealVar = real_var(VARIABLES, "style");
pub const PEDAL_ACC: RealVar = real_var(VARIABLES, "pedal_acc");
pub const PEDAL_BRAKE: RealVar = real_var(VARIABLES, "pedal_brake");
pub const V_VEH: RealVar = real_var(VARIABLES, "v_veh");
pub const A_VEH: RealVar = real_var(VARIABLES, "a_veh");
pub const W_ICE: RealVar = real_var(VARIABLES, "w_ice");
pub const W_EM: RealVar = real_var(VARIABLES, "w_em");
pub const SOC: RealVar = real_var(VARIABLES, "soc");
pub const U_BAT: RealVar = real_var(VARIABLES, "u_bat");
pub const I_BAT: RealVar = real_var(VARIABLES, "i_bat");
pub const P_BAT: RealVar = real_var(VARIABLES, "p_bat");
pub const TEMP_BAT: RealVar = real_var(VARIABLES, "temp_bat");
pub const V_LIMIT: RealVar = real_var(VARIABLES, "v_limit");
pub const ICE_ON: BooleanVar = boolean_var(VARIABLES, "ice_on");
pub const ICE_PEDAL: RealVar = real_var(VARIABLES, "ice_pedal");
pub const EG_TORQUE_DEM: RealVar = real_var(VARIABLES, "eg_torque_dem");
pub const EM_TORQUE_DEM: RealVar = real_var(VARIABLES, "em_torque_dem");
pub const CLUTCH_CMD: RealVar = real_var(VARIABLES, "clutch_cmd");
pub const BRAKE_TORQUE_DEM: RealVar = real_var(VARIABLES, "brake_torque_dem");
pub const MODE: IntegerVar = integer_var(VARIABLES, "mode");
pub const ICE_STATE: IntegerVar = integer_var(VARIABLES, "ice_state");
pub const W_ICE_TARGET: RealVar = real_var(VARIABLES, "w_ice_target");
pub const EM_TORQUE_REQUEST: RealVar = real_var(VARIABLES, "em_torque_request");
pub const P_ICE_DEM: RealVar = real_var(VARIABLES, "p_ice_dem");
pub const P_BAT_MAX: RealVar = real_var(VARIABLES, "p_bat_max");
pub const P_BAT_MIN: RealVar = real_var(VARIABLES, "p_bat_min");
pub const PCS_ICE_ON: BooleanVar = boolean_var(VARIABLES, "pcs_ice_on");
pub const PCS_SOC_PLAN: RealVar = real_var(VARIABLES, "pcs_soc_plan");
pub const ICE_STARTS: IntegerVar = integer_var(VARIABLES, "ice_starts");
pub const SOC_TARGET: RealVar = real_var(VARIABLES, "soc_target");
