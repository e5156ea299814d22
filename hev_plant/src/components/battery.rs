//! High-voltage battery (thesis §3.1.4): one-RC equivalent circuit (3.15)–(3.17), coulomb
//! counting (3.18) and a lumped thermal model that makes OCV and resistances temperature
//! dependent.
//!
//! # Circuit
//!
//! ```text
//!          R_o         R_rc = R_d + R_ct
//!   U_oc ──/\/\──┬────/\/\────┬── U_bat
//!                └─────||─────┘
//!                      C
//! ```
//!
//! The thesis puts the whole R_i (3.15) in parallel with C, (3.16), with U_Bat = U_oc − U_RC,
//! (3.17). Here the ohmic part R_o is in series (it acts without delay) and the RC pair holds
//! the diffusion and charge-transfer parts:
//!
//! - U_bat = U_oc(SOC, ϑ) − R_o·I − U_RC                       (3.17 with the series R_o)
//! - C·dU_RC/dt = I − U_RC / R_rc,  R_rc = R_d + R_ct           (3.16 with R_rc for R_i)
//! - dSOC/dt = −I / Q_nom                                       (3.18)
//! - C_th·dϑ/dt = P_loss − (ϑ − ϑ_amb) / R_th,  P_loss = R_o·I² + U_RC² / R_rc
//!
//! In steady state U_RC = R_rc·I, so U_bat = U_oc − (R_o + R_d + R_ct)·I = U_oc − R_i·I: the
//! DC behaviour is exactly the thesis's R_i of (3.15). I > 0 discharges. Self-discharge
//! (named in the thesis's circuit) is neglected: its time scale is months.
//!
//! # Integration
//!
//! [`Battery::step`] advances the state by `h` with the current held constant, *exactly*:
//! the RC voltage and the temperature follow their exponential solutions (R, C, U_oc taken at
//! the state at the start of the step), so the step is stable and accurate for any h (the
//! plant uses 1 ms, tested up to 10 ms and beyond). The integrator computes the current from
//! the electrical power demand with [`Battery::current_for_power`], which solves the algebraic
//! loop P = U_bat(I)·I with the RC voltage of the state.
//!
//! # Limits and clamping
//!
//! The BMS limits of the data (Table 3.1) are provided by [`Battery::limits`]; keeping the
//! current, power and SOC within them is the controller's job (thesis §3.2.3), not enforced
//! here. The model only guarantees physical ranges: SOC is clamped to [0, 1] (a step that
//! would leave it reports `soc_clamped`; the charge beyond is then not counted), currents are
//! saturated at ±[`CURRENT_ABS_MAX`], a non-finite current counts as 0 A, a non-finite
//! ambient temperature as "no heat exchange", a non-finite or non-positive step as no step.
//! Maps are held at their edges outside their axes.

use hev_data::battery::PackMaps;

use hev_data::lag::Decay;
use serde::{Deserialize, Serialize};

/// Saturation of the current [A] against absurd inputs (far beyond any BMS limit).
pub const CURRENT_ABS_MAX: f64 = 1e5;

/// The battery's dynamic state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BatteryState {
    /// State of charge [1], within [0, 1].
    pub soc: f64,
    /// Voltage over the RC element [V] (> 0 after discharging).
    pub u_rc: f64,
    /// Battery temperature ϑ_Bat [degC].
    pub temp: f64,
}

/// Pack-level circuit parameters at one SOC and temperature.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Circuit {
    /// Open-circuit voltage U_oc [V].
    pub u_oc: f64,
    /// Series (ohmic) resistance R_o [Ohm].
    pub r_o: f64,
    /// RC-element resistance R_rc = R_d + R_ct [Ohm].
    pub r_rc: f64,
    /// RC-element capacitance C [F].
    pub c: f64,
}

/// What [`Battery::current_for_power`] achieved.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PowerStatus {
    /// The current delivers the requested power exactly.
    Exact,
    /// The request exceeds the maximum the battery can deliver now: the current is the one of
    /// maximum power (U_bat = E/2), which is delivered instead.
    AboveMaximum,
    /// The requested power was not finite: the current is 0.
    NotFinite,
    /// The exact current would exceed ±[`CURRENT_ABS_MAX`] (an absurd request): saturated.
    Saturated,
}

/// A current solving P = U_bat(I)·I, and whether it is exact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurrentForPower {
    /// Battery current [A, > 0 discharging].
    pub current: f64,
    pub status: PowerStatus,
}

/// Energies over one [`Battery::step`], for the energy audit [J]. Up to rounding,
/// `chemical = terminal + heat + Δ(½·C·U_RC²)`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct StepEnergy {
    /// ∫U_oc·I dt: energy drawn from the cell chemistry (< 0 when charging).
    pub chemical: f64,
    /// ∫U_bat·I dt: energy delivered at the terminals (< 0 when charging).
    pub terminal: f64,
    /// ∫(R_o·I² + U_RC²/R_rc) dt: heat released (≥ 0), the input of the thermal model.
    pub heat: f64,
    /// The SOC would have left [0, 1] and was clamped.
    pub soc_clamped: bool,
}

/// The BMS limits of thesis Table 3.1 (for the controller; not enforced by the model).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// P_lim,chg (negative) [W].
    pub power_charge_max: f64,
    /// P_lim,dchg [W].
    pub power_discharge_max: f64,
    /// I_lim,chg (negative) [A].
    pub current_charge_max: f64,
    /// I_lim,dchg [A].
    pub current_discharge_max: f64,
    /// SOC_min [1].
    pub soc_min: f64,
    /// SOC_max [1].
    pub soc_max: f64,
}

/// The battery pack: `cells` identical cells in one string.
#[derive(Clone, Debug, PartialEq)]
pub struct Battery {
    /// Capacity Q_nom [A.s].
    capacity: f64,
    /// Pack capacitance [F].
    capacitance: f64,
    heat_capacity: f64,
    thermal_resistance: f64,
    /// U_oc and the resistances over SOC and temperature, pack values (hev_data's, as the
    /// controller reads them).
    maps: PackMaps,
    /// e^(−h/τ_th) of the thermal model for the internal step.
    thermal_decay: Decay,
    limits: Limits,
}

/// Replaces a non-finite value by `default`.
fn finite_or(x: f64, default: f64) -> f64 {
    if x.is_finite() {
        x
    } else {
        default
    }
}

/// Solves (E − R·I)·I = P for the physical (smaller-|I|) root, I = 2P / (E + √(E² − 4RP))
/// (the form without cancellation). Beyond the maximum power E²/(4R) returns I = E/(2R).
fn solve_power(e: f64, r: f64, p: f64) -> CurrentForPower {
    if !p.is_finite() {
        return CurrentForPower { current: 0.0, status: PowerStatus::NotFinite };
    }
    if e <= 0.0 {
        // No source voltage (cannot happen with checked data): nothing can be delivered.
        return CurrentForPower { current: 0.0, status: PowerStatus::AboveMaximum };
    }
    let disc = e * e - 4.0 * r * p;
    if disc < 0.0 {
        let current = (e / (2.0 * r)).min(CURRENT_ABS_MAX);
        return CurrentForPower { current, status: PowerStatus::AboveMaximum };
    }
    let current = 2.0 * p / (e + disc.sqrt());
    if current.abs() > CURRENT_ABS_MAX {
        return CurrentForPower {
            current: current.clamp(-CURRENT_ABS_MAX, CURRENT_ABS_MAX),
            status: PowerStatus::Saturated,
        };
    }
    CurrentForPower { current, status: PowerStatus::Exact }
}

impl Battery {
    /// Builds the pack from its (checked) data section.
    pub fn from_data(d: &hev_data::Battery) -> Self {
        let cells = d.cells_series.value;
        Battery {
            capacity: d.capacity.value * 3600.0,
            capacitance: d.capacitance.value / cells,
            heat_capacity: d.heat_capacity.value,
            thermal_resistance: d.thermal_resistance.value,
            maps: PackMaps::new(d),
            thermal_decay: Decay::new(d.heat_capacity.value * d.thermal_resistance.value, f64::NAN),
            limits: Limits {
                power_charge_max: d.power_charge_max.value,
                power_discharge_max: d.power_discharge_max.value,
                current_charge_max: d.current_charge_max.value,
                current_discharge_max: d.current_discharge_max.value,
                soc_min: d.soc_min.value,
                soc_max: d.soc_max.value,
            },
        }
    }

    /// The same pack with its thermal decay precomputed for the internal step `h`.
    pub fn with_step(mut self, h: f64) -> Self {
        self.thermal_decay = Decay::new(self.thermal_time_constant(), h);
        self
    }

    /// A relaxed state: `soc` (clamped to [0, 1]), no RC voltage, temperature `temp` [degC].
    pub fn initial_state(&self, soc: f64, temp: f64) -> BatteryState {
        BatteryState { soc: finite_or(soc, 0.0).clamp(0.0, 1.0), u_rc: 0.0, temp: finite_or(temp, 25.0) }
    }

    /// The BMS limits (thesis Table 3.1).
    pub fn limits(&self) -> &Limits {
        &self.limits
    }

    /// Capacity Q_nom [A.s].
    pub fn capacity(&self) -> f64 {
        self.capacity
    }

    /// Thermal time constant C_th·R_th [s].
    pub fn thermal_time_constant(&self) -> f64 {
        self.heat_capacity * self.thermal_resistance
    }

    /// Thermal resistance to the ambient R_th [K/W].
    pub fn thermal_resistance(&self) -> f64 {
        self.thermal_resistance
    }

    /// Pack open-circuit voltage U_oc(SOC, ϑ) [V] (3.17).
    pub fn open_circuit_voltage(&self, soc: f64, temp: f64) -> f64 {
        self.maps.open_circuit_voltage(soc, temp)
    }

    /// Pack circuit parameters at (SOC, ϑ) (one search of the maps' axes).
    pub fn circuit(&self, soc: f64, temp: f64) -> Circuit {
        let c = self.maps.circuit(soc, temp);
        Circuit { u_oc: c.u_oc, r_o: c.r_o, r_rc: c.r_rc, c: self.capacitance }
    }

    /// Pack internal resistance R_i = R_d + R_ct + R_o (3.15) [Ohm] (steady-state resistance):
    /// the data's and the controller's ([`PackMaps::internal_resistance`]); R_o + R_rc of
    /// [`Self::circuit`] may differ from it in the last bit.
    pub fn internal_resistance(&self, soc: f64, temp: f64) -> f64 {
        self.maps.internal_resistance(soc, temp)
    }

    /// Terminal voltage U_bat = U_oc − R_o·I − U_RC [V] (3.17) at `current` [A, > 0 discharging].
    pub fn terminal_voltage(&self, s: &BatteryState, current: f64) -> f64 {
        let c = self.circuit(s.soc, s.temp);
        c.u_oc - c.r_o * current - s.u_rc
    }

    /// Terminal power U_bat·I [W] (> 0 discharging).
    pub fn terminal_power(&self, s: &BatteryState, current: f64) -> f64 {
        self.terminal_voltage(s, current) * current
    }

    /// The current that delivers the terminal power `p_terminal` [W, > 0 discharging] now:
    /// solves (U_oc − U_RC − R_o·I)·I = P (the RC voltage is a state, so only R_o acts
    /// instantly). If P exceeds the maximum (U_oc − U_RC)²/(4R_o), the current of maximum
    /// power is returned with [`PowerStatus::AboveMaximum`]; never NaN.
    pub fn current_for_power(&self, s: &BatteryState, p_terminal: f64) -> CurrentForPower {
        let c = self.circuit(s.soc, s.temp);
        solve_power(c.u_oc - s.u_rc, c.r_o, p_terminal)
    }

    /// Quasi-static variant: the current for `p_terminal` once the RC element has settled,
    /// (U_oc − R_i·I)·I = P, as the controller's quasistatic model uses it (thesis (3.99)–(3.101)).
    pub fn current_for_power_steady(&self, soc: f64, temp: f64, p_terminal: f64) -> CurrentForPower {
        let (u_oc, r_i) = self.maps.voltage_and_resistance(soc, temp);
        solve_power(u_oc, r_i, p_terminal)
    }

    /// The maximum terminal power available now, (U_oc − U_RC)²/(4R_o) [W].
    pub fn max_power(&self, s: &BatteryState) -> f64 {
        let c = self.circuit(s.soc, s.temp);
        let e = (c.u_oc - s.u_rc).max(0.0);
        e * e / (4.0 * c.r_o)
    }

    /// Heat (loss) power R_o·I² + U_RC²/R_rc [W] at `current` now, for the energy audit and
    /// the thermal model.
    pub fn loss_power(&self, s: &BatteryState, current: f64) -> f64 {
        let c = self.circuit(s.soc, s.temp);
        c.r_o * current * current + s.u_rc * s.u_rc / c.r_rc
    }

    /// Advances `s` by `h` [s] at constant `current` [A, > 0 discharging] and ambient
    /// temperature `temp_ambient` [degC]; returns the energies of the step.
    ///
    /// Exact for constant inputs and the parameters at the start of the step (see the module
    /// documentation): U_RC(h) = R_rc·I + (U_RC − R_rc·I)·e^(−h/τ), τ = R_rc·C; the RC heat is
    /// integrated in closed form; SOC −= I·h/Q_nom (3.18), clamped to [0, 1]; the temperature
    /// relaxes exactly towards ϑ_amb + P̄_loss·R_th with the step's mean heat power P̄_loss.
    pub fn step(&self, s: &mut BatteryState, current: f64, temp_ambient: f64, h: f64) -> StepEnergy {
        let c = self.circuit(s.soc, s.temp);
        self.step_with_circuit(s, &c, current, temp_ambient, h)
    }

    /// One step at a terminal power demand: the current of [`Self::current_for_power`], the
    /// terminal voltage at the start of the step, and [`Self::step`] with that current —
    /// with the circuit maps evaluated once instead of three times.
    pub fn step_at_power(
        &self,
        s: &mut BatteryState,
        p_terminal: f64,
        temp_ambient: f64,
        h: f64,
    ) -> (CurrentForPower, f64, StepEnergy) {
        let c = self.circuit(s.soc, s.temp);
        let demand = solve_power(c.u_oc - s.u_rc, c.r_o, p_terminal);
        let u_bat = c.u_oc - c.r_o * demand.current - s.u_rc;
        let energy = self.step_with_circuit(s, &c, demand.current, temp_ambient, h);
        (demand, u_bat, energy)
    }

    /// [`Self::step`] with the circuit parameters already evaluated at the start state.
    fn step_with_circuit(
        &self,
        s: &mut BatteryState,
        c: &Circuit,
        current: f64,
        temp_ambient: f64,
        h: f64,
    ) -> StepEnergy {
        if !(h.is_finite() && h > 0.0) {
            return StepEnergy::default();
        }
        let i = finite_or(current, 0.0).clamp(-CURRENT_ABS_MAX, CURRENT_ABS_MAX);

        // RC element: U(t) = a + b·e^(−t/τ).
        let tau = c.r_rc * c.c;
        let a = c.r_rc * i;
        let b = s.u_rc - a;
        let one_minus_e1 = -(-h / tau).exp_m1(); // 1 − e^(−h/τ)
        let one_minus_e2 = -(-2.0 * h / tau).exp_m1(); // 1 − e^(−2h/τ)
        let u_rc_new = a + b * (-h / tau).exp();
        let int_u = a * h + b * tau * one_minus_e1;
        let int_u2 = a * a * h + 2.0 * a * b * tau * one_minus_e1 + b * b * 0.5 * tau * one_minus_e2;
        let heat = c.r_o * i * i * h + int_u2 / c.r_rc;

        // Coulomb counting (3.18).
        let soc_raw = s.soc - i * h / self.capacity;
        let soc_new = soc_raw.clamp(0.0, 1.0);
        let soc_clamped = soc_raw != soc_new;

        // Chemical energy: U_oc averaged over the step (trapezoid in SOC).
        let u_oc_new = self.open_circuit_voltage(soc_new, s.temp);
        let int_uoc = 0.5 * (c.u_oc + u_oc_new) * h;
        let chemical = int_uoc * i;
        let terminal = (int_uoc - c.r_o * i * h) * i - i * int_u;

        // Lumped thermal model, exact for the step's mean heat power.
        let ambient = finite_or(temp_ambient, s.temp);
        let t_ss = ambient + heat / h * self.thermal_resistance;
        let decay = self.thermal_decay.over(self.thermal_time_constant(), h);
        let temp_new = t_ss + (s.temp - t_ss) * decay;

        s.soc = soc_new;
        s.u_rc = u_rc_new;
        s.temp = temp_new;
        StepEnergy { chemical, terminal, heat, soc_clamped }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn data() -> hev_data::Battery {
        hev_data::VehicleData::default_data().unwrap().battery
    }

    fn battery() -> Battery {
        Battery::from_data(&data())
    }

    /// The same pack without self-heating (huge heat capacity), to isolate the circuit.
    fn isothermal() -> Battery {
        let mut d = data();
        d.heat_capacity.value = 1e15;
        Battery::from_data(&d)
    }

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    #[test]
    fn constant_current_soc_slope_is_i_over_q() {
        let b = battery();
        let mut s = b.initial_state(0.8, 25.0);
        let (i, h, n) = (50.0, 0.01, 10_000);
        for _ in 0..n {
            b.step(&mut s, i, 25.0, h);
        }
        // 100 s at 50 A from 19.4 A.h: ΔSOC = −5000 / 69840.
        let expected = -i * h * n as f64 / (19.4 * 3600.0);
        assert!(rel(s.soc - 0.8, expected) < 1e-9, "{} vs {expected}", s.soc - 0.8);
        // Charging the other way.
        let mut s = b.initial_state(0.5, 25.0);
        for _ in 0..n {
            b.step(&mut s, -30.0, 25.0, h);
        }
        assert!(rel(s.soc - 0.5, 3000.0 / 69840.0) < 1e-9);
    }

    #[test]
    fn rc_reaches_63_2_percent_after_r_times_c() {
        let b = isothermal();
        // SOC 0.6 and a short pulse: R_rc is flat in SOC between 0.5 and 0.7.
        let mut s = b.initial_state(0.6, 25.0);
        let c = b.circuit(0.6, 25.0);
        let tau = c.r_rc * c.c;
        // Hand calculation: 96 x 0.65 mOhm x (46000 F / 96) = 29.9 s.
        assert!(rel(tau, 0.65e-3 * 46000.0) < 1e-12, "{tau}");
        let (i, h) = (100.0, 1e-3);
        let n = (tau / h).round() as usize;
        for _ in 0..n {
            b.step(&mut s, i, 25.0, h);
        }
        let ratio = s.u_rc / (i * c.r_rc);
        let target = 1.0 - (-1.0f64).exp();
        assert!(rel(ratio, target) < 0.005, "{ratio} vs {target}");
    }

    #[test]
    fn step_is_stable_for_large_steps() {
        // A time constant far below the step: 10 ms steps must not overshoot or oscillate.
        let mut d = data();
        d.capacitance.value = 1.0; // tau = 0.65 mOhm x 1 F = 0.65 ms
        d.heat_capacity.value = 1e15;
        let b = Battery::from_data(&d);
        let mut s = b.initial_state(0.6, 25.0);
        let u_inf = 200.0 * b.circuit(0.6, 25.0).r_rc;
        for _ in 0..20 {
            b.step(&mut s, 200.0, 25.0, 0.01);
            assert!(s.u_rc > 0.0 && s.u_rc <= u_inf * (1.0 + 1e-12), "{}", s.u_rc);
        }
        assert!(rel(s.u_rc, u_inf) < 1e-3, "{} vs {u_inf}", s.u_rc);
    }

    #[test]
    fn thermal_steady_state_is_ambient_plus_loss_times_r_th() {
        let b = battery();
        let mut s = b.initial_state(0.6, 20.0);
        // Ten thermal time constants at 40 A, 1 s steps; SOC held (a charge-sustaining
        // duty) so that only temperature evolves.
        let n = (10.0 * b.thermal_time_constant()) as usize;
        for _ in 0..n {
            b.step(&mut s, 40.0, 20.0, 1.0);
            s.soc = 0.6;
        }
        let loss = b.loss_power(&s, 40.0);
        // Steady RC: the loss is R_i I^2 (about 96 x 1.4 mOhm x 1600 A^2 = 215 W at 25 degC).
        assert!(rel(loss, b.internal_resistance(0.6, s.temp) * 1600.0) < 1e-6);
        let expected = 20.0 + loss * b.thermal_resistance();
        assert!(rel(s.temp - 20.0, expected - 20.0) < 0.01, "{} vs {expected}", s.temp);
        assert!(s.temp > 28.0, "{}", s.temp);
    }

    #[test]
    fn current_for_power_inverts_terminal_power() {
        let b = battery();
        for (soc, u_rc, temp) in [(0.3, 0.0, 25.0), (0.6, 8.0, 10.0), (0.95, -5.0, 40.0), (0.5, 0.0, -20.0)] {
            let s = BatteryState { soc, u_rc, temp };
            for p in [-50e3, -1e3, -1.0, 0.0, 1.0, 1e3, 40e3, 80e3] {
                let r = b.current_for_power(&s, p);
                assert_eq!(r.status, PowerStatus::Exact, "{p} at {s:?}");
                let back = b.terminal_power(&s, r.current);
                assert!((back - p).abs() <= 1e-9 * p.abs().max(1.0), "{p} -> {} -> {back}", r.current);
                assert_eq!(r.current.signum(), if p < 0.0 { -1.0 } else { 1.0 }, "{p}");
            }
        }
    }

    #[test]
    fn power_beyond_the_maximum_gives_the_current_of_maximum_power() {
        let b = battery();
        let s = b.initial_state(0.5, 25.0);
        let p_max = b.max_power(&s);
        let r = b.current_for_power(&s, 2.0 * p_max);
        assert_eq!(r.status, PowerStatus::AboveMaximum);
        assert!(rel(b.terminal_power(&s, r.current), p_max) < 1e-12);
        // Half the source voltage at the terminals.
        assert!(rel(b.terminal_voltage(&s, r.current), 0.5 * b.open_circuit_voltage(0.5, 25.0)) < 1e-12);
        let r = b.current_for_power(&s, f64::INFINITY);
        assert_eq!(r.status, PowerStatus::NotFinite);
        assert_eq!(r.current, 0.0);
        assert_eq!(b.current_for_power(&s, f64::NAN).current, 0.0);
        let r = b.current_for_power(&s, -1e15);
        assert_eq!((r.current, r.status), (-CURRENT_ABS_MAX, PowerStatus::Saturated));
    }

    #[test]
    fn eighty_kilowatts_at_soc_0_3_within_300_amperes() {
        let b = battery();
        let limits = *b.limits();
        // Quasi-static, with the full R_i drop: hand check 2 x 80 kW / (338.88 V + sqrt(...)) = 265.7 A.
        let r = b.current_for_power_steady(0.3, 25.0, limits.power_discharge_max);
        assert_eq!(r.status, PowerStatus::Exact);
        assert!(r.current <= limits.current_discharge_max, "{}", r.current);
        assert!((r.current - 265.7).abs() < 0.1, "{}", r.current);
        // From a relaxed state (only R_o acts at once) it needs less.
        let s = b.initial_state(0.3, 25.0);
        let now = b.current_for_power(&s, limits.power_discharge_max);
        assert!(now.status == PowerStatus::Exact && now.current < r.current);
        // And with the RC element settled at that current the dynamic solve agrees with the steady one.
        let c = b.circuit(0.3, 25.0);
        let settled = BatteryState { u_rc: c.r_rc * r.current, ..s };
        assert!(rel(b.current_for_power(&settled, limits.power_discharge_max).current, r.current) < 1e-9);
    }

    #[test]
    fn energy_balance_of_a_step_closes() {
        let b = battery();
        let mut s = BatteryState { soc: 0.55, u_rc: 3.0, temp: 30.0 };
        for (i, h) in [(250.0, 0.01), (-140.0, 0.001), (0.0, 0.01), (80.0, 5.0)] {
            let c = b.circuit(s.soc, s.temp);
            let e_cap0 = 0.5 * c.c * s.u_rc * s.u_rc;
            let e = b.step(&mut s, i, 25.0, h);
            let e_cap1 = 0.5 * c.c * s.u_rc * s.u_rc;
            let residual = e.chemical - e.terminal - e.heat - (e_cap1 - e_cap0);
            let scale = e.chemical.abs().max(e.heat).max(1.0);
            assert!(residual.abs() < 1e-9 * scale, "{i} A {h} s: {residual} J of {scale}");
            assert!(e.heat >= 0.0 && !e.soc_clamped);
        }
    }

    #[test]
    fn soc_stays_within_0_and_1_and_bad_inputs_do_not_make_nan() {
        let b = battery();
        let mut s = b.initial_state(0.001, 25.0);
        let e = b.step(&mut s, 300.0, 25.0, 10.0);
        assert!(e.soc_clamped);
        assert_eq!(s.soc, 0.0);
        let mut s = b.initial_state(0.999, 25.0);
        assert!(b.step(&mut s, -148.0, 25.0, 10.0).soc_clamped);
        assert_eq!(s.soc, 1.0);
        let mut s = b.initial_state(0.5, 25.0);
        let before = s.clone();
        b.step(&mut s, 10.0, 25.0, f64::NAN);
        b.step(&mut s, 10.0, 25.0, -1.0);
        assert_eq!(s, before, "no step for a bad h");
        b.step(&mut s, f64::NAN, f64::NAN, 0.01);
        assert_eq!(s, before, "NaN current counts as 0 A, NaN ambient as no exchange");
        b.step(&mut s, f64::INFINITY, 25.0, 0.001);
        assert!(s.soc.is_finite() && s.u_rc.is_finite() && s.temp.is_finite(), "{s:?}");
        assert!(b.terminal_voltage(&s, 1e9).is_finite());
    }

    #[test]
    fn deterministic_and_resistance_temperature_dependent() {
        let b = battery();
        let run = || {
            let mut s = b.initial_state(0.7, 5.0);
            for k in 0..1000 {
                b.step(&mut s, 100.0 * ((k as f64) * 0.01).sin(), 5.0, 1e-3);
            }
            s
        };
        let (a, c) = (run(), run());
        assert_eq!(a.soc.to_bits(), c.soc.to_bits());
        assert_eq!(a.u_rc.to_bits(), c.u_rc.to_bits());
        assert_eq!(a.temp.to_bits(), c.temp.to_bits());
        // Cold raises R_i (Arrhenius data). Grid point SOC 0.5, 0 degC: 96 x (1.0850 + 0.9082 +
        // 0.7324) mOhm = 0.26166 Ohm, 1.95 x the 25 degC value; halfway (12.5 degC) bilinear.
        assert!(rel(b.internal_resistance(0.5, 0.0), 96.0 * 2.7256e-3) < 1e-12);
        assert!(rel(b.internal_resistance(0.5, 25.0), 96.0 * 1.40e-3) < 1e-12);
        assert!(rel(b.internal_resistance(0.5, 12.5), 96.0 * 0.5 * (2.7256e-3 + 1.40e-3)) < 1e-12);
    }
}
