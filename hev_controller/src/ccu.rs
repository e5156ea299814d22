//! Component controller units (thesis §3.2.3): the ICE start/stop state machine with the
//! transition conditions TC1–TC6 (3.64)–(3.69), the SOC guards, and the battery limits of
//! Table 3.1 that every torque demand is held within.
//!
//! ## State machine (thesis Fig. 3.19)
//!
//! | from | to | condition |
//! |---|---|---|
//! | Off | Starting | TC1 (3.64) — or the SOC guard (SOC ≤ `soc_ice_force_on`) — or the mode map asks for the ICE and it has been off for `ice_min_off_time`; never at SOC ≥ SOC_max |
//! | Starting | On | TC2 (3.65): ω_ICE ≥ ω_idle |
//! | Starting | Stopping | SOC ≥ SOC_max |
//! | On | Stopping | TC4 (3.67) (overcharging: no hysteresis), or SOC ≥ SOC_max |
//! | On | Hysteresis | TC3 (3.66), unless the map or the SOC guard holds the ICE on |
//! | Hysteresis | Stopping | TC6 (3.69) (its first clause after 1 s in Hysteresis), or SOC ≥ SOC_max |
//! | Hysteresis | On | TC5 (3.68), or the map or the SOC guard asks for the ICE (the map's return departs from §3.2.3, which leaves the hysteresis only by TC5 or TC6: docs/driveability.md, "Found and not adopted") |
//! | Stopping | Off | ω_ICE < `stop_speed` (the EG has recuperated the shaft's kinetic energy) |
//! | Stopping | Starting | TC1 or the SOC guard |
//!
//! The TCs are evaluated exactly as printed (`&&`/`||` short-circuit as in the thesis, which
//! changes nothing for side-effect-free comparisons). P_EM, I_EM are the traction machine's
//! electrical power and current of the driver's torque demand (before the battery limits,
//! so that TC1 sees a demand the battery cannot cover), P_Bat, I_Bat the measured battery
//! power and current (> 0 discharging), p_EM the accelerator pedal and p_driver the signed
//! driver pedal p_acc − p_brake (< 0 while braking).

use hev_data::battery::PackMaps;
use hev_data::VehicleData;
use serde::{Deserialize, Serialize};

use crate::finite_or;

/// State of the ICE start/stop machine; the integer is the `ice_state` output.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum IceState {
    /// Fuel off, EG idle, ICE at rest.
    Off = 0,
    /// Start routine: the EG motors the ICE, fuel enabled (the ECU injects from ω_tow).
    Starting = 1,
    /// Running.
    On = 2,
    /// Running, the demand having fallen (TC3): waits for TC5 or TC6.
    Hysteresis = 3,
    /// Stop routine: fuel off, the EG recuperates the ICE's kinetic energy.
    Stopping = 4,
}

impl IceState {
    /// The ICE is fuelled (running or starting).
    pub fn fuelled(self) -> bool {
        matches!(self, IceState::Starting | IceState::On | IceState::Hysteresis)
    }

    /// The ICE is running (started and not stopping).
    pub fn running(self) -> bool {
        matches!(self, IceState::On | IceState::Hysteresis)
    }
}

/// Why the last transition happened (diagnostics and tests).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Reason {
    None,
    Tc1,
    Tc2,
    Tc3,
    Tc4,
    Tc5,
    Tc6,
    SocLow,
    SocHigh,
    Map,
    /// The predictive charging strategy's schedule switches the ICE off.
    Schedule,
    Stopped,
}

/// Table 3.1 battery limits used in the TCs [W, A]; charge limits negative.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TcLimits {
    pub p_chg: f64,
    pub p_dchg: f64,
    pub i_chg: f64,
    pub i_dchg: f64,
}

/// The signals the TCs read.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Signals {
    /// EM electrical power [W].
    pub p_em: f64,
    /// EM current [A].
    pub i_em: f64,
    /// Battery power [W], > 0 discharging.
    pub p_bat: f64,
    /// Battery current [A], > 0 discharging.
    pub i_bat: f64,
    /// Accelerator pedal p_EM [1].
    pub p_em_pedal: f64,
    /// Signed driver pedal p_driver = p_acc − p_brake [1].
    pub p_driver: f64,
    /// ICE speed [rad/s].
    pub w_ice: f64,
}

/// TC1 (3.64), TC3 (3.66) and TC6 (3.69): the ICE is needed when the EM's electrical power
/// comes within this margin of the battery's discharge limit [W].
pub const TC1_POWER_MARGIN: f64 = 30000.0;
/// The same for the EM current [A].
pub const TC1_CURRENT_MARGIN: f64 = 50.0;
/// TC5 (3.68): back from the hysteresis to on within these margins [W, A].
pub const TC5_POWER_MARGIN: f64 = 20000.0;
pub const TC5_CURRENT_MARGIN: f64 = 40.0;
/// A stop the PCS schedules is executed only this far below the discharge limits [W, A]:
/// TC3's margins (3.66) plus the band between TC3 and TC5 (3.68) ([`scheduled_stop`]; the
/// PCS's model plans with the same threshold).
pub const SCHEDULED_STOP_POWER_MARGIN: f64 = TC1_POWER_MARGIN + (TC1_POWER_MARGIN - TC5_POWER_MARGIN);
pub const SCHEDULED_STOP_CURRENT_MARGIN: f64 = TC1_CURRENT_MARGIN + (TC1_CURRENT_MARGIN - TC5_CURRENT_MARGIN);

/// TC1 (3.64): start — EM power or current near the discharge limits, or kickdown, while
/// the battery is not near its charge limits. Written clause by clause as printed (3.64).
#[allow(clippy::nonminimal_bool)]
pub fn tc1(l: &TcLimits, s: &Signals, p_kickdown: f64) -> bool {
    (s.p_em > l.p_dchg - TC1_POWER_MARGIN && s.p_bat > l.p_chg + 5000.0 && s.i_bat > l.i_chg + 10.0)
        || (s.i_em > l.i_dchg - TC1_CURRENT_MARGIN && s.p_bat > l.p_chg + 5000.0 && s.i_bat > l.i_chg + 10.0)
        || (s.p_em_pedal > p_kickdown && s.p_bat > l.p_chg + 5000.0 && s.i_bat > l.i_chg + 10.0)
}

/// TC2 (3.65): the start routine is done — ω_ICE ≥ ω_idle.
pub fn tc2(s: &Signals, w_idle: f64) -> bool {
    s.w_ice >= w_idle
}

/// TC3 (3.66): enter the hysteresis — EM power and current well below the discharge limits.
pub fn tc3(l: &TcLimits, s: &Signals) -> bool {
    s.p_em < l.p_dchg - TC1_POWER_MARGIN && s.i_em < l.i_dchg - TC1_CURRENT_MARGIN
}

/// A stop the PCS schedules (strategy 2): TC3 with the same 10 kW / 10 A band below it that
/// separates TC3 from TC5 in (3.66)/(3.68), so that a demand hovering at TC1's start
/// threshold (P_dchg − 30 kW) does not stop and restart the ICE every few tenths of a second.
pub fn scheduled_stop(l: &TcLimits, s: &Signals) -> bool {
    s.p_em < l.p_dchg - SCHEDULED_STOP_POWER_MARGIN && s.i_em < l.i_dchg - SCHEDULED_STOP_CURRENT_MARGIN
}

/// TC4 (3.67): overcharging — straight to off, no hysteresis.
pub fn tc4(l: &TcLimits, s: &Signals) -> bool {
    s.p_bat < l.p_chg || s.i_bat < l.i_chg
}

/// TC5 (3.68): leave the hysteresis back to on — the discharge demand rises again.
pub fn tc5(l: &TcLimits, s: &Signals) -> bool {
    s.p_em > l.p_dchg - TC5_POWER_MARGIN && s.i_em > l.i_dchg - TC5_CURRENT_MARGIN
}

/// TC6 (3.69): stop from the hysteresis — low demand while braking, `after(1, sec)`
/// (`after_elapsed`: the time in the hysteresis state has reached 1 s), or the battery near
/// its charge limits.
pub fn tc6(l: &TcLimits, s: &Signals, after_elapsed: bool) -> bool {
    ((tc3(l, s) && s.p_driver < 0.0) && after_elapsed) || (s.p_bat < l.p_chg + 5000.0) || (s.i_bat < l.i_chg + 10.0)
}

/// What else asks for, or forbids, the ICE.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Requests {
    /// The mode map asks for series or parallel drive.
    pub map: bool,
    /// SOC at or above SOC_max: the ICE may not run.
    pub forbidden: bool,
    /// The predictive charging strategy schedules the ICE off (strategy 2): a running ICE
    /// stops as soon as the EM demand is well below the battery's limits
    /// ([`scheduled_stop`]), without waiting for the driver to brake (TC6) — the schedule is
    /// the ICE state the vehicle follows (thesis §3.4.5, Fig. 3.44).
    pub scheduled_off: bool,
}

/// The machine's memory.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct IceMachineState {
    pub state: IceState,
    /// Time since the last transition [s].
    pub time_in_state: f64,
    /// SOC guard (hysteresis between `soc_ice_force_on` and `soc_ice_force_release`).
    pub forced_on: bool,
    /// Transitions into Starting so far.
    pub starts: u32,
    pub last_reason: Reason,
}

/// Parameters of the state machine.
#[derive(Clone, Debug, PartialEq)]
pub struct IceMachine {
    pub limits: TcLimits,
    pub p_kickdown: f64,
    pub w_idle: f64,
    pub hysteresis_time: f64,
    pub min_off_time: f64,
    pub soc_force_on: f64,
    pub soc_force_release: f64,
    pub stop_speed: f64,
}

impl IceMachine {
    pub fn from_data(data: &VehicleData) -> Self {
        let (b, s) = (&data.battery, &data.strategy);
        IceMachine {
            limits: TcLimits {
                p_chg: b.power_charge_max.value,
                p_dchg: b.power_discharge_max.value,
                i_chg: b.current_charge_max.value,
                i_dchg: b.current_discharge_max.value,
            },
            p_kickdown: s.kickdown_pedal.value,
            w_idle: data.engine.speed_idle.value,
            hysteresis_time: s.hysteresis_time.value,
            min_off_time: s.ice_min_off_time.value,
            soc_force_on: s.soc_ice_force_on.value,
            soc_force_release: s.soc_ice_force_release.value,
            stop_speed: s.stop_speed.value,
        }
    }

    pub fn initial_state(&self) -> IceMachineState {
        IceMachineState {
            state: IceState::Off,
            // As if off for long: the map may start the ICE at once.
            time_in_state: self.min_off_time,
            forced_on: false,
            starts: 0,
            last_reason: Reason::None,
        }
    }

    /// The transition out of `st.state` this step, if any, with its reason (pure).
    pub fn transition(&self, st: &IceMachineState, s: &Signals, r: &Requests) -> Option<(IceState, Reason)> {
        let l = &self.limits;
        let hold = r.map || st.forced_on;
        match st.state {
            IceState::Off => {
                if r.forbidden {
                    None
                } else if tc1(l, s, self.p_kickdown) {
                    Some((IceState::Starting, Reason::Tc1))
                } else if st.forced_on {
                    Some((IceState::Starting, Reason::SocLow))
                } else if r.map && st.time_in_state >= self.min_off_time {
                    Some((IceState::Starting, Reason::Map))
                } else {
                    None
                }
            }
            IceState::Starting => {
                if r.forbidden {
                    Some((IceState::Stopping, Reason::SocHigh))
                } else if tc2(s, self.w_idle) {
                    Some((IceState::On, Reason::Tc2))
                } else {
                    None
                }
            }
            IceState::On => {
                if r.forbidden {
                    Some((IceState::Stopping, Reason::SocHigh))
                } else if tc4(l, s) {
                    Some((IceState::Stopping, Reason::Tc4))
                } else if r.scheduled_off && !st.forced_on && scheduled_stop(l, s) {
                    Some((IceState::Stopping, Reason::Schedule))
                } else if !hold && tc3(l, s) {
                    Some((IceState::Hysteresis, Reason::Tc3))
                } else {
                    None
                }
            }
            IceState::Hysteresis => {
                if r.forbidden {
                    Some((IceState::Stopping, Reason::SocHigh))
                } else if tc6(l, s, st.time_in_state >= self.hysteresis_time) {
                    Some((IceState::Stopping, Reason::Tc6))
                } else if r.scheduled_off && !st.forced_on && scheduled_stop(l, s) {
                    Some((IceState::Stopping, Reason::Schedule))
                } else if tc5(l, s) {
                    Some((IceState::On, Reason::Tc5))
                } else if hold {
                    Some((IceState::On, if st.forced_on { Reason::SocLow } else { Reason::Map }))
                } else {
                    None
                }
            }
            IceState::Stopping => {
                if !r.forbidden && tc1(l, s, self.p_kickdown) {
                    Some((IceState::Starting, Reason::Tc1))
                } else if !r.forbidden && st.forced_on {
                    Some((IceState::Starting, Reason::SocLow))
                } else if s.w_ice < self.stop_speed {
                    Some((IceState::Off, Reason::Stopped))
                } else {
                    None
                }
            }
        }
    }

    /// Advances the machine by `h` with the SOC `soc`; returns the new state.
    pub fn step(&self, st: &mut IceMachineState, s: &Signals, r: &Requests, soc: f64, h: f64) -> IceState {
        let soc = finite_or(soc, 0.5);
        if soc <= self.soc_force_on {
            st.forced_on = true;
        } else if soc > self.soc_force_release {
            st.forced_on = false;
        }
        st.time_in_state += finite_or(h, 0.0).max(0.0);
        if let Some((next, reason)) = self.transition(st, s, r) {
            if next == IceState::Starting {
                st.starts = st.starts.saturating_add(1);
            }
            st.state = next;
            st.time_in_state = 0.0;
            st.last_reason = reason;
        }
        st.state
    }
}

/// The battery power window the controller keeps to (Table 3.1 with the SOC limits).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PowerWindow {
    /// Most negative (charging) terminal power allowed [W] (≤ 0).
    pub charge: f64,
    /// Largest discharging terminal power allowed [W] (≥ 0).
    pub discharge: f64,
}

/// Battery limits of Table 3.1 as a power window.
#[derive(Clone, Debug, PartialEq)]
pub struct BatteryLimits {
    /// The pack's open-circuit voltage and internal resistance over SOC and temperature
    /// (`hev_data::battery::PackMaps`, the plant's too): `hev_data::Battery::open_circuit_voltage`
    /// and `internal_resistance` bit for bit, with a cheaper look-up in every step.
    pub maps: PackMaps,
    pub limits: TcLimits,
    pub soc_min: f64,
    pub soc_max: f64,
    /// Width of the SOC band over which charging (below SOC_max) and discharging (above
    /// SOC_min) taper to zero.
    pub soc_band: f64,
    pub margin: f64,
}

impl BatteryLimits {
    pub fn from_data(data: &VehicleData) -> Self {
        let b = &data.battery;
        BatteryLimits {
            maps: PackMaps::new(b),
            limits: IceMachine::from_data(data).limits,
            soc_min: b.soc_min.value,
            soc_max: b.soc_max.value,
            soc_band: (b.soc_max.value - data.strategy.soc_charge_taper.value).max(1e-6),
            margin: data.strategy.limit_margin.value,
        }
    }

    /// The window at `soc` and battery temperature `temp` [°C]: the power limits, and the
    /// terminal power at the current limits with the full (steady-state) resistive drop
    /// (U_oc − R_i·I)·I — conservative while the RC voltage has not settled — reduced by the
    /// margin; charging tapers to zero over the band below SOC_max, discharging over the band
    /// above SOC_min.
    pub fn window(&self, soc: f64, temp: f64) -> PowerWindow {
        let soc = finite_or(soc, self.soc_min);
        let temp = finite_or(temp, 25.0);
        let (u, r) = self.maps.voltage_and_resistance(soc, temp);
        let l = &self.limits;
        let at_current = |i: f64| (u - r * i) * i;
        let k = 1.0 - self.margin;
        let charge_taper = ((self.soc_max - soc) / self.soc_band).clamp(0.0, 1.0);
        let discharge_taper = ((soc - self.soc_min) / self.soc_band).clamp(0.0, 1.0);
        PowerWindow {
            charge: (l.p_chg.max(at_current(l.i_chg)) * k * charge_taper).min(0.0),
            discharge: (l.p_dchg.min(at_current(l.i_dchg)) * k * discharge_taper).max(0.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn machine() -> IceMachine {
        IceMachine::from_data(&VehicleData::default_data().unwrap())
    }

    /// Signals of a quiet cruise: no TC true except TC3.
    fn quiet() -> Signals {
        Signals { p_em: 10e3, i_em: 30.0, p_bat: 5e3, i_bat: 15.0, p_em_pedal: 0.2, p_driver: 0.2, w_ice: 300.0 }
    }

    /// The window's current-limited powers are (U_oc − R_i·I)·I with the data file's U_oc and
    /// R_i bit for bit (`hev_data::Battery`'s methods; the limits and tapers as in `window`).
    #[test]
    fn the_window_reads_the_batterys_voltage_and_resistance() {
        let data = VehicleData::default_data().unwrap();
        let l = BatteryLimits::from_data(&data);
        let b = &data.battery;
        let k = 1.0 - l.margin;
        let mut current_limited = 0;
        for i in 0..=100 {
            for temp in [-20.0, -5.0, 0.0, 12.5, 25.0, 33.0, 45.0, 60.0] {
                let soc = f64::from(i) * 0.01;
                let (u, r) = (b.open_circuit_voltage(soc, temp), b.internal_resistance(soc, temp));
                let at = |i: f64| (u - r * i) * i;
                let w = l.window(soc, temp);
                let charge_taper = ((l.soc_max - soc) / l.soc_band).clamp(0.0, 1.0);
                let discharge_taper = ((soc - l.soc_min) / l.soc_band).clamp(0.0, 1.0);
                let charge = (l.limits.p_chg.max(at(l.limits.i_chg)) * k * charge_taper).min(0.0);
                let discharge = (l.limits.p_dchg.min(at(l.limits.i_dchg)) * k * discharge_taper).max(0.0);
                assert_eq!((w.charge.to_bits(), w.discharge.to_bits()), (charge.to_bits(), discharge.to_bits()));
                current_limited += usize::from(at(l.limits.i_dchg) < l.limits.p_dchg && discharge_taper > 0.0);
            }
        }
        assert!(current_limited > 10, "the current limit binds somewhere: {current_limited}");
    }

    const L: TcLimits = TcLimits { p_chg: -50e3, p_dchg: 80e3, i_chg: -148.0, i_dchg: 300.0 };
    const EPS: f64 = 1e-6;

    #[test]
    fn tc1_each_clause_at_its_thresholds() {
        let q = quiet();
        assert!(!tc1(&L, &q, 0.95));
        // Clause 1: P_EM > 50 kW.
        assert!(!tc1(&L, &Signals { p_em: 50e3, ..q }, 0.95));
        assert!(tc1(&L, &Signals { p_em: 50e3 + EPS, ..q }, 0.95));
        // Clause 2: I_EM > 250 A.
        assert!(!tc1(&L, &Signals { i_em: 250.0, ..q }, 0.95));
        assert!(tc1(&L, &Signals { i_em: 250.0 + EPS, ..q }, 0.95));
        // Clause 3: kickdown.
        assert!(!tc1(&L, &Signals { p_em_pedal: 0.95, ..q }, 0.95));
        assert!(tc1(&L, &Signals { p_em_pedal: 0.95 + EPS, ..q }, 0.95));
        // Every clause is blocked when P_Bat <= -45 kW or I_Bat <= -138 A.
        for hot in [Signals { p_em: 60e3, ..q }, Signals { i_em: 260.0, ..q }, Signals { p_em_pedal: 1.0, ..q }] {
            assert!(tc1(&L, &hot, 0.95));
            assert!(!tc1(&L, &Signals { p_bat: -45e3, ..hot }, 0.95));
            assert!(tc1(&L, &Signals { p_bat: -45e3 + EPS, ..hot }, 0.95));
            assert!(!tc1(&L, &Signals { i_bat: -138.0, ..hot }, 0.95));
            assert!(tc1(&L, &Signals { i_bat: -138.0 + EPS, ..hot }, 0.95));
        }
    }

    #[test]
    fn tc2_to_tc6_at_their_thresholds() {
        let q = quiet();
        let w_idle = 104.7;
        assert!(!tc2(&Signals { w_ice: w_idle - EPS, ..q }, w_idle));
        assert!(tc2(&Signals { w_ice: w_idle, ..q }, w_idle));
        // TC3: P_EM < 50 kW && I_EM < 250 A.
        assert!(tc3(&L, &q));
        assert!(!tc3(&L, &Signals { p_em: 50e3, ..q }));
        assert!(tc3(&L, &Signals { p_em: 50e3 - EPS, ..q }));
        assert!(!tc3(&L, &Signals { i_em: 250.0, ..q }));
        assert!(tc3(&L, &Signals { i_em: 250.0 - EPS, ..q }));
        // TC4: P_Bat < -50 kW || I_Bat < -148 A.
        assert!(!tc4(&L, &q));
        assert!(!tc4(&L, &Signals { p_bat: -50e3, ..q }));
        assert!(tc4(&L, &Signals { p_bat: -50e3 - EPS, ..q }));
        assert!(!tc4(&L, &Signals { i_bat: -148.0, ..q }));
        assert!(tc4(&L, &Signals { i_bat: -148.0 - EPS, ..q }));
        // TC5: P_EM > 60 kW && I_EM > 260 A (both).
        let both = Signals { p_em: 60e3 + EPS, i_em: 260.0 + EPS, ..q };
        assert!(tc5(&L, &both));
        assert!(!tc5(&L, &Signals { p_em: 60e3, ..both }));
        assert!(!tc5(&L, &Signals { i_em: 260.0, ..both }));
        // TC6 clause 1: low demand, braking, after 1 s.
        let braking = Signals { p_driver: -0.1, ..q };
        assert!(tc6(&L, &braking, true));
        assert!(!tc6(&L, &braking, false), "after(1, sec) not yet");
        assert!(!tc6(&L, &Signals { p_driver: 0.0, ..braking }, true));
        assert!(!tc6(&L, &Signals { p_em: 50e3, ..braking }, true));
        assert!(!tc6(&L, &Signals { i_em: 250.0, ..braking }, true));
        // Clauses 2 and 3: near the charge limits, at once.
        assert!(!tc6(&L, &Signals { p_bat: -45e3, ..q }, false));
        assert!(tc6(&L, &Signals { p_bat: -45e3 - EPS, ..q }, false));
        assert!(!tc6(&L, &Signals { i_bat: -138.0, ..q }, false));
        assert!(tc6(&L, &Signals { i_bat: -138.0 - EPS, ..q }, false));
    }

    /// Runs the machine with constant inputs for `seconds`; returns the states visited.
    fn run(
        m: &IceMachine,
        st: &mut IceMachineState,
        s: &Signals,
        r: &Requests,
        soc: f64,
        seconds: f64,
    ) -> Vec<IceState> {
        let mut seen = vec![];
        for _ in 0..(seconds / 1e-3).round() as usize {
            let x = m.step(st, s, r, soc, 1e-3);
            if seen.last() != Some(&x) {
                seen.push(x);
            }
        }
        seen
    }

    #[test]
    fn every_transition_and_its_reason() {
        let m = machine();
        let none = Requests::default();
        let q = quiet();
        let mut st = m.initial_state();
        // Off stays off with a quiet demand.
        assert_eq!(run(&m, &mut st, &Signals { w_ice: 0.0, ..q }, &none, 0.6, 1.0), vec![IceState::Off]);
        // Off -> Starting by TC1 (kickdown), Starting waits for TC2.
        let kick = Signals { p_em_pedal: 1.0, w_ice: 50.0, ..q };
        assert_eq!(run(&m, &mut st, &kick, &none, 0.6, 0.1), vec![IceState::Starting]);
        assert_eq!(st.last_reason, Reason::Tc1);
        // Starting -> On by TC2.
        let high = Signals { p_em: 70e3, i_em: 270.0, ..q };
        assert_eq!(run(&m, &mut st, &Signals { w_ice: 110.0, ..high }, &none, 0.6, 0.01), vec![IceState::On]);
        assert_eq!(st.last_reason, Reason::Tc2);
        // On stays on while the demand is high (TC3 false).
        assert_eq!(run(&m, &mut st, &high, &none, 0.6, 1.0), vec![IceState::On]);
        // On -> Hysteresis by TC3.
        assert_eq!(run(&m, &mut st, &q, &none, 0.6, 0.01), vec![IceState::Hysteresis]);
        assert_eq!(st.last_reason, Reason::Tc3);
        // Hysteresis -> On by TC5.
        assert_eq!(run(&m, &mut st, &high, &none, 0.6, 0.01), vec![IceState::On]);
        assert_eq!(st.last_reason, Reason::Tc5);
        // Hysteresis holds without braking; with braking TC6 needs 1 s in the state.
        run(&m, &mut st, &q, &none, 0.6, 0.01);
        assert_eq!(run(&m, &mut st, &q, &none, 0.6, 5.0), vec![IceState::Hysteresis]);
        let brake = Signals { p_driver: -0.2, ..q };
        let mut st2 = st.clone();
        st2.time_in_state = 0.0;
        for _ in 0..999 {
            assert_eq!(m.step(&mut st2, &brake, &none, 0.6, 1e-3), IceState::Hysteresis);
        }
        assert_eq!(m.step(&mut st2, &brake, &none, 0.6, 1e-3), IceState::Stopping, "after 1 s");
        assert_eq!(st2.last_reason, Reason::Tc6);
        // Stopping -> Off when the shaft has run down.
        assert_eq!(run(&m, &mut st2, &Signals { w_ice: 5.0, ..brake }, &none, 0.6, 0.01), vec![IceState::Off]);
        // On -> Stopping by TC4 directly, no hysteresis.
        let mut st3 = IceMachineState { state: IceState::On, ..m.initial_state() };
        let over = Signals { p_bat: -50.5e3, ..q };
        assert_eq!(m.step(&mut st3, &over, &Requests { map: true, ..none }, 0.6, 1e-3), IceState::Stopping);
        assert_eq!(st3.last_reason, Reason::Tc4);
        // Hysteresis -> Stopping at once near the charge limit (TC6 clauses 2, 3).
        let mut st4 = IceMachineState { state: IceState::Hysteresis, time_in_state: 0.0, ..m.initial_state() };
        assert_eq!(m.step(&mut st4, &Signals { i_bat: -139.0, ..q }, &none, 0.6, 1e-3), IceState::Stopping);
        // Stopping -> Starting by TC1.
        assert_eq!(m.step(&mut st4, &kick, &none, 0.6, 1e-3), IceState::Starting);
        // Starting / On / Hysteresis -> Stopping at SOC_max; Off never starts there.
        let high_soc = Requests { forbidden: true, ..none };
        for from in [IceState::Starting, IceState::On, IceState::Hysteresis] {
            let mut s = IceMachineState { state: from, ..m.initial_state() };
            assert_eq!(m.step(&mut s, &q, &high_soc, 0.95, 1e-3), IceState::Stopping, "{from:?}");
            assert_eq!(s.last_reason, Reason::SocHigh);
        }
        let mut off = m.initial_state();
        assert_eq!(
            run(&m, &mut off, &kick, &Requests { map: true, forbidden: true, ..none }, 0.95, 1.0),
            vec![IceState::Off]
        );
    }

    #[test]
    fn map_requests_respect_the_minimum_off_time_and_hold_the_ice_on() {
        let m = machine();
        let q = Signals { w_ice: 0.0, ..quiet() };
        let map = Requests { map: true, ..Requests::default() };
        let mut st = IceMachineState { time_in_state: 0.0, ..m.initial_state() };
        // Just stopped: the map waits 2 s.
        for _ in 0..1998 {
            assert_eq!(m.step(&mut st, &q, &map, 0.6, 1e-3), IceState::Off);
        }
        let more = (0..3).map(|_| m.step(&mut st, &q, &map, 0.6, 1e-3)).collect::<Vec<_>>();
        assert!(more.contains(&IceState::Starting), "{more:?} after 2 s");
        assert_eq!(st.last_reason, Reason::Map);
        // ... but TC1 starts at once.
        let mut st = IceMachineState { time_in_state: 0.0, ..m.initial_state() };
        assert_eq!(m.step(&mut st, &Signals { p_em: 60e3, ..q }, &Requests::default(), 0.6, 1e-3), IceState::Starting);
        // The map holds On against TC3.
        let mut st = IceMachineState { state: IceState::On, ..m.initial_state() };
        assert_eq!(run(&m, &mut st, &quiet(), &map, 0.6, 3.0), vec![IceState::On]);
        // and brings Hysteresis back to On.
        let mut st = IceMachineState { state: IceState::Hysteresis, ..m.initial_state() };
        assert_eq!(m.step(&mut st, &quiet(), &map, 0.6, 1e-3), IceState::On);
        assert_eq!(st.last_reason, Reason::Map);
    }

    #[test]
    fn soc_guard_forces_the_ice_on_near_soc_min_with_hysteresis() {
        let m = machine();
        let q = Signals { w_ice: 0.0, ..quiet() };
        let none = Requests::default();
        let mut st = IceMachineState { time_in_state: 0.0, ..m.initial_state() };
        assert_eq!(m.step(&mut st, &q, &none, 0.331, 1e-3), IceState::Off);
        assert_eq!(m.step(&mut st, &q, &none, 0.33, 1e-3), IceState::Starting);
        assert_eq!(st.last_reason, Reason::SocLow);
        st.state = IceState::On;
        // Held on against TC3 until SOC > 0.36.
        assert_eq!(run(&m, &mut st, &quiet(), &none, 0.359, 2.0), vec![IceState::On]);
        assert_eq!(m.step(&mut st, &quiet(), &none, 0.361, 1e-3), IceState::Hysteresis);
    }

    #[test]
    fn no_illegal_transition_under_random_signals() {
        // Random walks of every signal: only the transitions of the table happen.
        let m = machine();
        let legal = |a: IceState, b: IceState| {
            use IceState::*;
            matches!(
                (a, b),
                (Off, Starting)
                    | (Starting, On)
                    | (Starting, Stopping)
                    | (On, Stopping)
                    | (On, Hysteresis)
                    | (Hysteresis, Stopping)
                    | (Hysteresis, On)
                    | (Stopping, Off)
                    | (Stopping, Starting)
            )
        };
        let mut seed: u64 = 0x9E37_79B9_7F4A_7C15;
        let mut rnd = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut st = m.initial_state();
        let mut counts = std::collections::BTreeMap::new();
        for _ in 0..400_000 {
            let s = Signals {
                p_em: -60e3 + 160e3 * rnd(),
                i_em: -180.0 + 500.0 * rnd(),
                p_bat: -60e3 + 150e3 * rnd(),
                i_bat: -160.0 + 480.0 * rnd(),
                p_em_pedal: rnd(),
                p_driver: 2.0 * rnd() - 1.0,
                w_ice: 200.0 * rnd(),
            };
            let r = Requests { map: rnd() < 0.5, forbidden: rnd() < 0.02, scheduled_off: false };
            let soc = 0.25 + 0.75 * rnd();
            let before = st.state;
            let after = m.step(&mut st, &s, &r, soc, 0.01);
            if after != before {
                assert!(legal(before, after), "{before:?} -> {after:?}");
                assert_ne!(st.last_reason, Reason::None);
                *counts.entry(format!("{before:?}->{after:?}")).or_insert(0) += 1;
                if after == IceState::Starting {
                    assert!(!r.forbidden);
                }
            }
        }
        // Every legal transition was exercised.
        assert_eq!(counts.len(), 9, "{counts:?}");
    }

    #[test]
    fn battery_window_is_table_3_1_with_margin_and_soc_tapers() {
        let d = VehicleData::default_data().unwrap();
        let b = BatteryLimits::from_data(&d);
        let w = b.window(0.6, 25.0);
        // 80 kW is reachable within 300 A at SOC 0.6: the power limit binds.
        assert!((w.discharge - 80e3 * 0.98).abs() < 1e-6, "{w:?}");
        assert!((w.charge + 50e3 * 0.98).abs() < 1e-6, "{w:?}");
        // At -20 degC the current limit binds the discharge power.
        let cold = b.window(0.31, -20.0);
        assert!(cold.discharge < 0.98 * 80e3, "{cold:?}");
        // SOC tapers.
        assert_eq!(b.window(0.95, 25.0).charge, 0.0);
        assert!((b.window(0.94, 25.0).charge + 0.5 * 49e3).abs() < 1.0);
        assert_eq!(b.window(0.3, 25.0).discharge, 0.0);
        assert!(b.window(0.31, 25.0).discharge > 0.0);
        let nan = b.window(f64::NAN, f64::NAN);
        assert!(nan.charge.is_finite() && nan.discharge.is_finite());
    }
}
