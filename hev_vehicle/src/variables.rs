//! The plant FMU's interface (SPEC §3): the one table from which modelDescription.xml, the
//! documentation and the value store are generated.

use fmi_shell::Causality::*;
use hev_plant::{PlantInputs, PlantOutputs};

fmi_shell::variable_table! {
    /// Every variable of `hev_vehicle`; the value reference is the position in this list.
    pub const VARIABLES = [
        // --- parameters -------------------------------------------------------------------
        PARAM_FILE = string("param_file", Parameter, "Vehicle data file (TOML); empty = resources/hev_default.toml");
        DRIVER_MODE = integer(
            "driver_mode",
            Parameter,
            "0 = built-in driver follows v_cycle, 1 = open loop: pedals from pedal_acc_in/pedal_brake_in",
        )
        .start_int(0)
        .range(0.0, 1.0);
        SOC_INIT = real("soc_init", Parameter, "Initial battery state of charge").start(0.9).unit("1").range(0.0, 1.0);
        V_INIT = real("v_init", Parameter, "Initial vehicle speed").start(0.0).unit("m/s").range(0.0, 70.0);
        TEMP_AMBIENT = real("temp_ambient", Parameter, "Ambient temperature (also the initial battery temperature)")
            .start(25.0)
            .unit("degC")
            .range(-40.0, 60.0);
        H_INTERNAL = real("h_internal", Parameter, "Internal fixed integration step").start(1e-3).unit("s").range(1e-5, 1e-2);
        MASS = real("mass", Parameter, "Vehicle test mass; 0 = vehicle.mass of the data file")
            .start(0.0)
            .unit("kg")
            .range(0.0, 5000.0);
        BAT_CAPACITY = real("bat_capacity", Parameter, "Battery capacity; 0 = battery.capacity of the data file")
            .start(0.0)
            .unit("A.h")
            .range(0.0, 500.0);
        BAT_POWER_CHARGE_MAX = real("bat_power_charge_max", Parameter, "Battery charging power limit (negative); 0 = data file")
            .start(0.0)
            .unit("W")
            .range(-500e3, 0.0);
        BAT_POWER_DISCHARGE_MAX = real("bat_power_discharge_max", Parameter, "Battery discharging power limit; 0 = data file")
            .start(0.0)
            .unit("W")
            .range(0.0, 500e3);
        BAT_CURRENT_CHARGE_MAX = real("bat_current_charge_max", Parameter, "Battery charging current limit (negative); 0 = data file")
            .start(0.0)
            .unit("A")
            .range(-2000.0, 0.0);
        BAT_CURRENT_DISCHARGE_MAX = real("bat_current_discharge_max", Parameter, "Battery discharging current limit; 0 = data file")
            .start(0.0)
            .unit("A")
            .range(0.0, 2000.0);
        // --- inputs: drive cycle and open-loop pedals ---------------------------------------
        V_CYCLE = real("v_cycle", Input, "Drive-cycle speed the driver follows (driver_mode 0)")
            .unit("m/s")
            .range(0.0, 100.0) <= v_cycle;
        GRADE = real("grade", Input, "Road grade angle, positive uphill").unit("rad").range(-0.5, 0.5) <= grade;
        PEDAL_ACC_IN = real("pedal_acc_in", Input, "Accelerator pedal in open loop (driver_mode 1)").unit("1").range(0.0, 1.0) <= pedal_acc_in;
        PEDAL_BRAKE_IN = real("pedal_brake_in", Input, "Brake pedal in open loop (driver_mode 1)").unit("1").range(0.0, 1.0) <= pedal_brake_in;
        // --- inputs: actuator commands from the HCU ----------------------------------------
        ICE_ON = boolean("ice_on", Input, "ICE fuel and ignition enabled") <= ice_on;
        ICE_PEDAL = real("ice_pedal", Input, "ICE load pedal").unit("1").range(0.0, 1.0) <= ice_pedal;
        EG_TORQUE_DEM = real("eg_torque_dem", Input, "Generator EMG (EG) torque demand, > 0 motoring").unit("N.m") <= eg_torque_dem;
        EM_TORQUE_DEM = real("em_torque_dem", Input, "Traction EMG (EM) torque demand, > 0 motoring").unit("N.m") <= em_torque_dem;
        CLUTCH_CMD = real("clutch_cmd", Input, "Clutch engagement command, 0 open .. 1 closed").unit("1").range(0.0, 1.0) <= clutch_cmd;
        BRAKE_TORQUE_DEM = real("brake_torque_dem", Input, "Friction brake torque demand at the wheels").unit("N.m").min(0.0) <= brake_torque_dem;
        // --- outputs ------------------------------------------------------------------------
        PEDAL_ACC = real("pedal_acc", Output, "Accelerator pedal the driver applies").unit("1") => o.pedal_acc;
        PEDAL_BRAKE = real("pedal_brake", Output, "Brake pedal the driver applies").unit("1") => o.pedal_brake;
        V_VEH = real("v_veh", Output, "Vehicle speed").unit("m/s") => o.v_veh;
        A_VEH = real("a_veh", Output, "Vehicle longitudinal acceleration").unit("m/s2") => o.a_veh;
        DISTANCE = real("distance", Output, "Distance travelled").unit("m") => o.distance;
        W_ICE = real("w_ice", Output, "ICE crankshaft speed").unit("rad/s") => o.w_ice;
        W_EG = real("w_eg", Output, "Generator EMG speed").unit("rad/s") => o.w_eg;
        W_EM = real("w_em", Output, "Traction EMG speed").unit("rad/s") => o.w_em;
        T_ICE = real("t_ice", Output, "ICE torque delivered").unit("N.m") => o.t_ice;
        T_EG = real("t_eg", Output, "Generator EMG torque delivered").unit("N.m") => o.t_eg;
        T_EM = real("t_em", Output, "Traction EMG torque delivered").unit("N.m") => o.t_em;
        SOC = real("soc", Output, "Battery state of charge").unit("1").start(0.9) => o.soc;
        U_BAT = real("u_bat", Output, "Battery terminal voltage").unit("V") => o.u_bat;
        I_BAT = real("i_bat", Output, "Battery current, > 0 discharging").unit("A") => o.i_bat;
        P_BAT = real("p_bat", Output, "Battery terminal power, > 0 discharging").unit("W") => o.p_bat;
        TEMP_BAT = real("temp_bat", Output, "Battery temperature").unit("degC").start(25.0) => o.temp_bat;
        FUEL_RATE = real("fuel_rate", Output, "Fuel mass flow").unit("kg/s") => o.fuel_rate;
        FUEL_MASS = real("fuel_mass", Output, "Fuel mass consumed").unit("kg") => o.fuel_mass;
        CLUTCH_LOCKED = boolean("clutch_locked", Output, "Clutch sticking (locked)") => o.clutch_locked;
        A_SEAT_X = real("a_seat_x", Output, "Longitudinal acceleration at the driver's seat").unit("m/s2") => o.a_seat_x;
        A_SEAT_Z = real("a_seat_z", Output, "Vertical acceleration at the driver's seat").unit("m/s2") => o.a_seat_z;
        PITCH = real("pitch", Output, "Body pitch angle, positive nose down").unit("rad") => o.pitch;
        SLIP_FRONT = real("slip_front", Output, "Longitudinal slip of the front (driven) tyres").unit("1") => o.slip_front;
        SLIP_REAR = real("slip_rear", Output, "Longitudinal slip of the rear tyres").unit("1") => o.slip_rear;
        ICE_PHASE = integer(
            "ice_phase",
            Output,
            "ICE state: 0 = off (no ignition, at rest), 1 = starting (ignition on, cranked by the EG below the tow \
             speed), 2 = running (ignition on at or above the tow speed; fuelled unless in fuel cut-off), 3 = stopping \
             (ignition off, still turning)",
        )
        .range(0.0, 3.0) => o.ice_phase as i32;
        // --- calculated parameters -----------------------------------------------------------
        BAT_ENERGY_NOMINAL = real(
            "bat_energy_nominal",
            CalculatedParameter,
            "Nominal battery energy the plant runs with: nominal voltage x capacity (battery.capacity of the data file, \
             or bat_capacity), E_bat,nominal",
        )
        .unit("J");
    ];
    inputs pub(crate) fn read_inputs(io) -> PlantInputs;
    outputs pub(crate) fn write_plant_outputs(io, o: &PlantOutputs);
}
