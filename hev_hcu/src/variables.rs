//! The controller FMU's interface (SPEC §3): the one table from which modelDescription.xml,
//! the documentation and the value store are generated.

use fmi_shell::Causality::*;
use hev_controller::{Inputs, Outputs};

fmi_shell::variable_table! {
    /// Every variable of `hev_hcu`; the value reference is the position in this list.
    pub const VARIABLES = [
        // --- parameters -------------------------------------------------------------------
        PARAM_FILE = string("param_file", Parameter, "Vehicle data file (TOML, same format as the plant's); empty = resources/hev_default.toml");
        STRATEGY = integer("strategy", Parameter, "0 = initial rule-based layout (free eCVT engine speed), 1 = driveability controller, 2 = driveability controller + predictive charging strategy")
            .start_int(0)
            .range(0.0, 2.0);
        STYLE_MODE = integer("style_mode", Parameter, "Driving style: 0 = from the classifier, 1 = fixed to style_fixed")
            .start_int(0)
            .range(0.0, 1.0);
        STYLE_FIXED = real("style_fixed", Parameter, "Fixed driving style: 0 = eco, 0.5 = normal, 1 = sporty")
            .start(0.5)
            .unit("1")
            .range(0.0, 1.0);
        PCS_CYCLE_FILE = string("pcs_cycle_file", Parameter, "Drive cycle (CSV) the predictive charging strategy optimises over");
        PCS_SOC_GRID = integer("pcs_soc_grid", Parameter, "Number of SOC grid points of the PCS dynamic programme")
            .start_int(64)
            .range(2.0, 65536.0);
        PCS_SOC_FINAL = real("pcs_soc_final", Parameter, "SOC the PCS schedule ends at").start(0.3).unit("1").range(0.0, 1.0);
        PCS_DT = real("pcs_dt", Parameter, "Time step of the PCS schedule").start(1.0).unit("s").range(0.01, 60.0);
        // --- inputs: plant sensors and pedals -----------------------------------------------
        PEDAL_ACC = real("pedal_acc", Input, "Accelerator pedal").unit("1").range(0.0, 1.0) <= pedal_acc;
        PEDAL_BRAKE = real("pedal_brake", Input, "Brake pedal").unit("1").range(0.0, 1.0) <= pedal_brake;
        V_VEH = real("v_veh", Input, "Vehicle speed").unit("m/s") <= v_veh;
        A_VEH = real("a_veh", Input, "Vehicle longitudinal acceleration").unit("m/s2") <= a_veh;
        W_ICE = real("w_ice", Input, "ICE speed").unit("rad/s") <= w_ice;
        W_EG = real("w_eg", Input, "Generator EMG speed").unit("rad/s");
        W_EM = real("w_em", Input, "Traction EMG speed").unit("rad/s") <= w_em;
        SOC = real("soc", Input, "Battery state of charge").unit("1").start(0.9).range(0.0, 1.0) <= soc;
        U_BAT = real("u_bat", Input, "Battery terminal voltage").unit("V") <= u_bat;
        I_BAT = real("i_bat", Input, "Battery current, > 0 discharging").unit("A") <= i_bat;
        P_BAT = real("p_bat", Input, "Battery power, > 0 discharging").unit("W") <= p_bat;
        TEMP_BAT = real("temp_bat", Input, "Battery temperature").unit("degC").start(25.0) <= temp_bat;
        V_LIMIT = real("v_limit", Input, "Legal speed limit (from the cycle or navigation)").unit("m/s").start(13.8889).min(0.0) <= v_limit;
        // --- outputs: actuator commands -----------------------------------------------------
        ICE_ON = boolean("ice_on", Output, "ICE fuel and ignition enabled") => out.ice_on;
        ICE_PEDAL = real("ice_pedal", Output, "ICE load pedal").unit("1") => out.ice_pedal;
        EG_TORQUE_DEM = real("eg_torque_dem", Output, "Generator EMG torque demand, > 0 motoring").unit("N.m") => out.eg_torque_dem;
        EM_TORQUE_DEM = real("em_torque_dem", Output, "Traction EMG torque demand, > 0 motoring").unit("N.m") => out.em_torque_dem;
        CLUTCH_CMD = real("clutch_cmd", Output, "Clutch engagement command, 0 open .. 1 closed").unit("1") => out.clutch_cmd;
        BRAKE_TORQUE_DEM = real("brake_torque_dem", Output, "Friction brake torque demand at the wheels").unit("N.m") => out.brake_torque_dem;
        // --- outputs: diagnostics -----------------------------------------------------------
        MODE = integer("mode", Output, "Operating mode: 0 standstill, 1 electric, 2 series, 3 parallel, 4 recuperation") => out.mode as i32;
        ICE_STATE = integer(
            "ice_state",
            Output,
            "State of the ICE start/stop state machine (TC1-TC6): 0 off, 1 starting, 2 on, 3 hysteresis (on, the demand having fallen), 4 stopping",
        ) => out.ice_state as i32;
        STYLE = real("style", Output, "Driving style from the classifier, 0 eco .. 1 sporty").unit("1").start(0.5) => out.style;
        W_ICE_TARGET = real("w_ice_target", Output, "ICE target speed").unit("rad/s") => out.w_ice_target;
        PCS_ICE_ON = boolean("pcs_ice_on", Output, "ICE state the PCS schedule plans for now");
        PCS_SOC_PLAN = real("pcs_soc_plan", Output, "SOC the PCS schedule plans for now").unit("1");
        // --- outputs: diagnostics of the operating strategy (issue #5) ----------------------
        EM_TORQUE_REQUEST = real("em_torque_request", Output, "Driver's EM torque demand (accelerator pedal x EM full-load torque) before the battery limits").unit("N.m") => out.em_torque_request;
        P_ICE_DEM = real("p_ice_dem", Output, "ICE power demand of the strategy").unit("W") => out.p_ice_dem;
        P_BAT_MAX = real("p_bat_max", Output, "Battery discharge power the strategy keeps to (Table 3.1 with margin and SOC taper)").unit("W") => out.window.discharge;
        P_BAT_MIN = real("p_bat_min", Output, "Battery charge power the strategy keeps to (negative; Table 3.1 with margin and SOC taper)").unit("W") => out.window.charge;
        ICE_STARTS = integer("ice_starts", Output, "ICE starts (transitions into the start routine) so far") => i32::try_from(starts).unwrap_or(i32::MAX);
        // --- parameter of issue #12 (appended: the value references above stay) --------------
        SOC_TARGET = real("soc_target", Parameter, "Charge-sustaining SOC target of strategy 1 (and of the load-following initial layout); 0 = the data file's [strategy].soc_target; at pcs_soc_final it is the charge-depleting / charge-sustaining reference of the PCS (docs/pcs.md)")
            .start(0.0)
            .unit("1")
            .range(0.0, 1.0);
    ];
    inputs pub(crate) fn read_inputs(io) -> Inputs;
    outputs pub(crate) fn write_outputs(io, out: &Outputs, starts: u32);
}
