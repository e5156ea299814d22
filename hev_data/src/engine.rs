//! `[engine]`, `[fuel]`: the combustion engine and its fuel (thesis §3.1.3).
//!
//! Besides the data, this module holds the engine characteristics that both FMUs need (the
//! plant's ICE model and the controller's operating strategy): the full-load and drag torque
//! of the torque map (3.9), the fuel flow from the BSFC map (3.13)/(3.14) with a fuelled-idle
//! extension below the map, and the eCVT target line (minimum BSFC for each power, thesis
//! Fig. 3.36) derived from the map.

use serde::Deserialize;

use crate::tables::{interp_first_of_plateau, Curve, Grid2, Map2};
use crate::{DataError, Quantity};

/// 1 g/(kW.h) in kg/J.
pub const KG_PER_J_PER_G_PER_KWH: f64 = 1.0 / 3.6e9;

/// Combustion engine: rating, torque map, dynamics, ECU calibration and BSFC map.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Engine {
    /// Displacement [m3].
    pub displacement: Quantity,
    /// Rated power [W].
    pub power_max: Quantity,
    /// Speed of rated power [rad/s].
    pub speed_power_max: Quantity,
    /// Maximum torque [N.m].
    pub torque_max: Quantity,
    /// Idle speed ω_idle [rad/s].
    pub speed_idle: Quantity,
    /// Maximum speed (speed limiter: the full-load torque is zero here) [rad/s].
    pub speed_max: Quantity,
    /// Tow speed ω_tow: the speed the generator must motor the engine to before fuel is
    /// injected (thesis §3.2.3) [rad/s].
    pub speed_tow: Quantity,
    /// Rotating inertia of the engine Θ_ICE (3.10) [kg.m2].
    pub inertia: Quantity,
    /// Time constant T_l,ICE of the first-order torque lag (3.11) [s].
    pub lag_time_constant: Quantity,
    /// Dead time T_d,ICE of the torque response (3.12) [s].
    pub dead_time: Quantity,
    /// Idle-speed PID: proportional gain, pedal per relative speed error (ω_idle − ω)/ω_idle [1].
    pub idle_gain: Quantity,
    /// Idle-speed PID: integral time T_i [s].
    pub idle_integral_time: Quantity,
    /// Idle-speed PID: derivative time T_D (derivative of the measured speed) [s].
    pub idle_derivative_time: Quantity,
    /// Idle-speed PID: time constant of the first-order filter on the derivative [s].
    pub idle_derivative_filter: Quantity,
    /// Idle-speed PID: largest pedal the controller may add [1].
    pub idle_pedal_max: Quantity,
    /// Deceleration fuel cut-off: the cut may start above this speed [rad/s].
    pub fuel_cut_speed: Quantity,
    /// Deceleration fuel cut-off: fuel is re-engaged below this speed [rad/s].
    pub fuel_reengage_speed: Quantity,
    /// Deceleration fuel cut-off: an effective pedal at or below this counts as "demand at
    /// or below drag" [1].
    pub fuel_cut_pedal: Quantity,
    /// Full-load torque T_ICE,max(ω) (3.9, p_p = 1) [rad/s → N.m]; zero at `speed_max`.
    pub full_load: Curve,
    /// Drag torque T_ICE,drag(ω) (3.9, p_p = 0), negative, linear in speed [rad/s → N.m].
    pub drag: Curve,
    /// Brake specific fuel consumption over speed × brake torque (3.14) [g/(kW.h)]; the
    /// torque axis starts above zero (the fuelled-idle model covers the rest).
    pub bsfc: Map2,
}

/// The eCVT target line: for each power, the speed and torque of minimum BSFC within the
/// full-load limit (thesis Fig. 3.36). Powers are strictly increasing.
#[derive(Clone, Debug, PartialEq)]
pub struct EcvtLine {
    /// Brake power [W], strictly increasing.
    pub power: Vec<f64>,
    /// Engine speed [rad/s].
    pub speed: Vec<f64>,
    /// Brake torque [N.m].
    pub torque: Vec<f64>,
    /// BSFC at the point [g/(kW.h)].
    pub bsfc: Vec<f64>,
}

impl EcvtLine {
    /// Speed of the line for brake power `p` [W → rad/s].
    pub fn speed_at_power(&self, p: f64) -> f64 {
        interp_first_of_plateau(&self.power, &self.speed, p)
    }

    /// Torque of the line for brake power `p` [W → N.m].
    pub fn torque_at_power(&self, p: f64) -> f64 {
        interp_first_of_plateau(&self.power, &self.torque, p)
    }

    /// BSFC of the line for brake power `p` [W → g/(kW.h)].
    pub fn bsfc_at_power(&self, p: f64) -> f64 {
        interp_first_of_plateau(&self.power, &self.bsfc, p)
    }

    /// Power of the line at engine speed `omega` [rad/s → W]. The line's speed is
    /// non-decreasing with power; where it stays at one speed (at idle speed, for the
    /// smallest powers) the lowest power of that plateau is returned.
    pub fn power_at_speed(&self, omega: f64) -> f64 {
        interp_first_of_plateau(&self.speed, &self.power, omega)
    }

    /// Torque of the line at engine speed `omega` [rad/s → N.m] (plateaus as in
    /// [`EcvtLine::power_at_speed`]).
    pub fn torque_at_speed(&self, omega: f64) -> f64 {
        interp_first_of_plateau(&self.speed, &self.torque, omega)
    }

    /// BSFC of the line at engine speed `omega` [rad/s → g/(kW.h)].
    pub fn bsfc_at_speed(&self, omega: f64) -> f64 {
        interp_first_of_plateau(&self.speed, &self.bsfc, omega)
    }
}

/// Number of speed samples of the coarse search of [`Engine::ecvt_line`].
const ECVT_SCAN_SAMPLES: usize = 1024;
/// Golden-section iterations of the refinement of [`Engine::ecvt_line`] (bracket shrinks by 0.618^n).
const ECVT_REFINE_ITERATIONS: usize = 48;

impl Engine {
    /// Checks units, plausible ranges, sources, and the relations between entries;
    /// `section` is the TOML table name.
    pub fn check(&self, section: &str) -> Result<(), DataError> {
        let k = |name: &str| format!("{section}.{name}");
        self.displacement.check(&k("displacement"), "m3", 0.5e-3, 8e-3)?;
        self.power_max.check(&k("power_max"), "W", 10e3, 500e3)?;
        self.speed_power_max.check(&k("speed_power_max"), "rad/s", 150.0, 1000.0)?;
        self.torque_max.check(&k("torque_max"), "N.m", 50.0, 1000.0)?;
        self.speed_idle.check(&k("speed_idle"), "rad/s", 40.0, 150.0)?;
        self.speed_max.check(&k("speed_max"), "rad/s", 300.0, 1000.0)?;
        self.speed_tow.check(&k("speed_tow"), "rad/s", 10.0, 150.0)?;
        self.inertia.check(&k("inertia"), "kg.m2", 0.01, 2.0)?;
        self.lag_time_constant.check(&k("lag_time_constant"), "s", 1e-3, 2.0)?;
        self.dead_time.check(&k("dead_time"), "s", 0.0, 0.5)?;
        self.idle_gain.check(&k("idle_gain"), "1", 0.0, 100.0)?;
        self.idle_integral_time.check(&k("idle_integral_time"), "s", 0.01, 100.0)?;
        self.idle_derivative_time.check(&k("idle_derivative_time"), "s", 0.0, 10.0)?;
        self.idle_derivative_filter.check(&k("idle_derivative_filter"), "s", 1e-3, 1.0)?;
        self.idle_pedal_max.check(&k("idle_pedal_max"), "1", 0.0, 1.0)?;
        self.fuel_cut_speed.check(&k("fuel_cut_speed"), "rad/s", 40.0, 1000.0)?;
        self.fuel_reengage_speed.check(&k("fuel_reengage_speed"), "rad/s", 40.0, 1000.0)?;
        self.fuel_cut_pedal.check(&k("fuel_cut_pedal"), "1", 0.0, 0.2)?;

        if self.speed_idle.value >= self.speed_power_max.value || self.speed_power_max.value > self.speed_max.value {
            return Err(DataError(format!("{section}: speed_idle < speed_power_max <= speed_max does not hold")));
        }
        if self.power_max.value > self.torque_max.value * self.speed_power_max.value * 1.0001 {
            return Err(DataError(format!(
                "{section}.power_max {} W needs more than torque_max x speed_power_max = {} W",
                self.power_max.value,
                self.torque_max.value * self.speed_power_max.value
            )));
        }
        if self.speed_tow.value > self.speed_idle.value {
            return Err(DataError(format!(
                "{section}.speed_tow {} rad/s must not exceed speed_idle {} rad/s",
                self.speed_tow.value, self.speed_idle.value
            )));
        }
        if !(self.speed_idle.value < self.fuel_reengage_speed.value
            && self.fuel_reengage_speed.value <= self.fuel_cut_speed.value
            && self.fuel_cut_speed.value < self.speed_power_max.value)
        {
            return Err(DataError(format!(
                "{section}: speed_idle < fuel_reengage_speed <= fuel_cut_speed < speed_power_max does not hold"
            )));
        }

        let key = k("full_load");
        self.full_load.check(&key, "rad/s", "N.m", 0.0, 1000.0)?;
        if self.full_load.x[0] > self.speed_idle.value {
            return Err(DataError(format!(
                "{key}: must start at or below speed_idle {} rad/s, starts at {}",
                self.speed_idle.value, self.full_load.x[0]
            )));
        }
        let at_max = self.full_load.eval(self.speed_max.value);
        if at_max != 0.0 {
            return Err(DataError(format!(
                "{key}: must be 0 N.m at speed_max {} rad/s (the speed limiter, thesis §3.1.3), is {at_max}",
                self.speed_max.value
            )));
        }
        let peak = self.full_load.y.iter().fold(0.0_f64, |a, &b| a.max(b));
        if (peak - self.torque_max.value).abs() > 0.01 * self.torque_max.value {
            return Err(DataError(format!(
                "{key}: peak {peak} N.m differs from torque_max {} N.m by more than 1 %",
                self.torque_max.value
            )));
        }
        let (p, w) = self.rated_power();
        if (p - self.power_max.value).abs() > 0.01 * self.power_max.value
            || (w - self.speed_power_max.value).abs() > 0.02 * self.speed_power_max.value
        {
            return Err(DataError(format!(
                "{key}: peak power {p} W at {w} rad/s differs from power_max {} W (1 %) at speed_power_max {} rad/s (2 %)",
                self.power_max.value, self.speed_power_max.value
            )));
        }

        let key = k("drag");
        self.drag.check(&key, "rad/s", "N.m", -1000.0, -1e-3)?;
        if let Some(i) = self.drag.y.windows(2).position(|w| w[1] > w[0]) {
            return Err(DataError(format!(
                "{key}: the drag torque must not decrease in magnitude with speed (y[{}] = {} > y[{i}] = {})",
                i + 1,
                self.drag.y[i + 1],
                self.drag.y[i]
            )));
        }

        let key = k("bsfc");
        self.bsfc.check(&key, "rad/s", "N.m", "g/(kW.h)", 100.0, 5000.0)?;
        if self.bsfc.y[0] <= 0.0 {
            return Err(DataError(format!(
                "{key}: the torque axis must start above 0 N.m (BSFC diverges at zero torque), y[0] = {}",
                self.bsfc.y[0]
            )));
        }
        Ok(())
    }

    /// Full-load torque T_ICE,max(ω) [N.m] (3.9 at p_p = 1). Below ω_idle it is held at its
    /// value at idle speed (thesis §3.2.3: "the torque at ω_tow is assumed to be equal to the
    /// torque at idle speed"); at and above `speed_max` it is zero (the speed limiter is part
    /// of the map, thesis §3.1.3). NaN gives the idle value.
    pub fn full_load_torque(&self, omega: f64) -> f64 {
        self.full_load.eval(omega.max(self.speed_idle.value)).max(0.0)
    }

    /// Drag torque T_ICE,drag(ω) < 0 [N.m] (3.9 at p_p = 0): friction and pumping of the
    /// motored engine, linear in speed; held at the curve's ends outside it. This is the
    /// curve as given; the plant model regularises it to zero at standstill.
    pub fn drag_torque(&self, omega: f64) -> f64 {
        self.drag.eval(omega)
    }

    /// Torque of the map (3.9): T = T_drag + p (T_max − T_drag) for pedal `p` (clamped to
    /// [0, 1]; NaN counts as 0) [N.m].
    pub fn map_torque(&self, omega: f64, pedal: f64) -> f64 {
        let p = if pedal.is_nan() { 0.0 } else { pedal.clamp(0.0, 1.0) };
        let drag = self.drag_torque(omega);
        drag + p * (self.full_load_torque(omega) - drag)
    }

    /// BSFC at (ω, T) [g/(kW.h)], bilinear in the map, held at its edges.
    pub fn bsfc_at(&self, omega: f64, torque: f64) -> f64 {
        self.bsfc.eval(omega, torque)
    }

    /// Fuel mass flow ṁ_f(ω, T) [kg/s] for brake torque `torque` [N.m] at `omega` [rad/s]
    /// (3.13), with the map (3.14): ṁ_f = bsfc(ω, T) · ω · T for T at or above the map's
    /// lowest torque T_low = `bsfc.y[0]`.
    ///
    /// Below T_low, where BSFC diverges, a Willans line: fuel power is proportional to the
    /// indicated power ω (T + T_fr) with T_fr = −T_drag(ω) > 0, anchored at the map value at
    /// T_low: ṁ_f = ṁ_f(ω, T_low) · (T + T_fr) / (T_low + T_fr); zero at and below
    /// T = T_drag (no combustion torque, no fuel). This is the fuel of a fuelled engine;
    /// the plant sets it to zero while the fuel is cut. The map is held at its speed edges,
    /// so below its first speed the flow falls in proportion to ω.
    ///
    /// Zero for ω ≤ 0 or a non-finite input; ω is clamped to 2 · `speed_max` and T to
    /// 2 · `torque_max`, so the result is always finite and ≥ 0.
    pub fn fuel_rate(&self, omega: f64, torque: f64) -> f64 {
        if !omega.is_finite() || !torque.is_finite() || omega <= 0.0 {
            return 0.0;
        }
        let omega = omega.min(2.0 * self.speed_max.value);
        let torque = torque.min(2.0 * self.torque_max.value);
        let t_low = self.bsfc.y[0];
        if torque >= t_low {
            return self.bsfc_at(omega, torque) * KG_PER_J_PER_G_PER_KWH * omega * torque;
        }
        let t_fr = (-self.drag_torque(omega)).max(0.0);
        let indicated = torque + t_fr;
        if indicated <= 0.0 {
            return 0.0;
        }
        let at_low = self.bsfc_at(omega, t_low) * KG_PER_J_PER_G_PER_KWH * omega * t_low;
        at_low * indicated / (t_low + t_fr)
    }

    /// Brake efficiency η_ICE = P / (ṁ_f H_u) (3.14) at (ω, T), with the lower heating value
    /// of `fuel`; 0 where no fuel flows or the brake power is not positive.
    pub fn efficiency(&self, fuel: &Fuel, omega: f64, torque: f64) -> f64 {
        let m = self.fuel_rate(omega, torque);
        let p = omega * torque;
        if m > 0.0 && p > 0.0 {
            p / (m * fuel.lower_heating_value.value)
        } else {
            0.0
        }
    }

    /// Largest power of the full-load curve and its speed, (P [W], ω [rad/s]), found
    /// exactly on the piecewise-linear curve (T = a + bω per segment, P = aω + bω²).
    pub fn rated_power(&self) -> (f64, f64) {
        let (x, y) = (&self.full_load.x, &self.full_load.y);
        let mut best = (0.0, self.speed_idle.value);
        let mut consider = |w: f64| {
            let p = w * self.full_load_torque(w);
            if p > best.0 {
                best = (p, w);
            }
        };
        for i in 0..x.len().min(y.len()) {
            consider(x[i]);
            if i + 1 < x.len().min(y.len()) {
                let b = (y[i + 1] - y[i]) / (x[i + 1] - x[i]);
                let a = y[i] - b * x[i];
                if b < 0.0 {
                    let w = -a / (2.0 * b);
                    if w > x[i] && w < x[i + 1] {
                        consider(w);
                    }
                }
            }
        }
        best
    }

    /// The eCVT target line (thesis Fig. 3.36) derived from the BSFC map: for `n` powers
    /// (at least 2) evenly spaced from ω_idle · T_low (T_low = `bsfc.y[0]`) to the rated
    /// power, the speed in [ω_idle, `speed_max`] of minimum BSFC with T = P/ω within
    /// T_low ≤ T ≤ T_max(ω). Search: 1024 evenly spaced speeds, then a golden-section
    /// refinement between the neighbours of the best sample. The last point is the rated
    /// power point. Allocates; meant for construction time. Deterministic.
    pub fn ecvt_line(&self, n: usize) -> EcvtLine {
        let n = n.max(2);
        let (p_rated, w_rated) = self.rated_power();
        let w_lo = self.speed_idle.value;
        let w_hi = self.speed_max.value;
        let t_low = self.bsfc.y[0];
        let p_lo = (w_lo * t_low).min(0.5 * p_rated);
        // The BSFC map as one block of values: the same numbers as `bsfc_at`, bit for bit
        // (`Grid2`), for the ~220 000 look-ups of the search.
        let bsfc = Grid2::new(&self.bsfc);
        let cost = |p: f64, w: f64| {
            let t = p / w;
            if t >= t_low && t <= self.full_load_torque(w) {
                bsfc.eval(w, t)
            } else {
                f64::INFINITY
            }
        };
        let mut line = EcvtLine {
            power: Vec::with_capacity(n),
            speed: Vec::with_capacity(n),
            torque: Vec::with_capacity(n),
            bsfc: Vec::with_capacity(n),
        };
        for k in 0..n {
            let p = if k + 1 == n { p_rated } else { p_lo + (p_rated - p_lo) * k as f64 / (n - 1) as f64 };
            let dw = (w_hi - w_lo) / (ECVT_SCAN_SAMPLES - 1) as f64;
            let mut best = (f64::INFINITY, w_rated);
            for i in 0..ECVT_SCAN_SAMPLES {
                let w = w_lo + dw * i as f64;
                let c = cost(p, w);
                if c < best.0 {
                    best = (c, w);
                }
            }
            if best.0.is_finite() {
                // Golden-section search on [w - dw, w + dw]; keep the refined point only if better.
                let g = 0.5 * (5.0_f64.sqrt() - 1.0);
                let (mut a, mut b) = ((best.1 - dw).max(w_lo), (best.1 + dw).min(w_hi));
                let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
                let (mut fc, mut fd) = (cost(p, c), cost(p, d));
                for _ in 0..ECVT_REFINE_ITERATIONS {
                    if fc <= fd {
                        b = d;
                        d = c;
                        fd = fc;
                        c = b - g * (b - a);
                        fc = cost(p, c);
                    } else {
                        a = c;
                        c = d;
                        fc = fd;
                        d = a + g * (b - a);
                        fd = cost(p, d);
                    }
                }
                let w = 0.5 * (a + b);
                let f = cost(p, w);
                if f < best.0 {
                    best = (f, w);
                }
            }
            let w = if k + 1 == n || !best.0.is_finite() { w_rated } else { best.1 };
            let t = (p / w).min(self.full_load_torque(w));
            line.power.push(p);
            line.speed.push(w);
            line.torque.push(t);
            line.bsfc.push(self.bsfc_at(w, t));
        }
        line
    }
}

/// Fuel properties.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fuel {
    /// Lower heating value H_u [J/kg].
    pub lower_heating_value: Quantity,
    /// Density [kg/m3].
    pub density: Quantity,
}

impl Fuel {
    /// Checks units, plausible ranges and sources; `section` is the TOML table name.
    pub fn check(&self, section: &str) -> Result<(), DataError> {
        self.lower_heating_value.check(&format!("{section}.lower_heating_value"), "J/kg", 10e6, 60e6)?;
        self.density.check(&format!("{section}.density"), "kg/m3", 500.0, 1000.0)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use crate::test_support::replace;
    use crate::VehicleData;

    const RPM: f64 = std::f64::consts::PI / 30.0;

    fn data() -> VehicleData {
        VehicleData::default_data().unwrap()
    }

    #[test]
    fn map_torque_is_the_interpolation_3_9() {
        let e = data().engine;
        // At 3500 rpm (366.52 rad/s) the curve gives 165 N.m; drag -(11 + 0.05 ω) by hand.
        let w = 366.52;
        let drag = -(11.0 + 0.05 * w);
        let drag_curve = e.drag_torque(w);
        assert!((drag_curve - drag).abs() < 1e-12, "{drag_curve} {drag}");
        assert_eq!(e.map_torque(w, 0.0), drag_curve);
        assert_eq!(e.map_torque(w, 1.0), 165.0);
        assert!((e.map_torque(w, 0.5) - 0.5 * (drag_curve + 165.0)).abs() < 1e-12);
    }

    #[test]
    fn speed_limiter_and_tow_torque() {
        let e = data().engine;
        assert_eq!(e.full_load_torque(e.speed_max.value), 0.0);
        assert_eq!(e.full_load_torque(e.speed_max.value + 50.0), 0.0);
        assert_eq!(e.map_torque(e.speed_max.value, 1.0), 0.0);
        // Below idle the full load is the idle value (thesis: torque at ω_tow = torque at idle).
        assert_eq!(e.full_load_torque(e.speed_tow.value), e.full_load_torque(e.speed_idle.value));
    }

    #[test]
    fn rated_power_matches_the_rating() {
        let e = data().engine;
        let (p, w) = e.rated_power();
        assert!((p - 105e3).abs() < 0.01 * 105e3, "{p}");
        assert!((w / RPM - 6200.0).abs() < 50.0, "{}", w / RPM);
    }

    #[test]
    fn fuel_rate_at_grid_points_is_bsfc_times_power() {
        let e = data().engine;
        let m = &e.bsfc;
        for (i, &w) in m.x.iter().enumerate() {
            for (j, &t) in m.y.iter().enumerate() {
                let expected = m.z[i][j] * w * t / 3.6e9;
                let got = e.fuel_rate(w, t);
                assert!((got - expected).abs() <= 1e-9 * expected, "{w} {t}: {got} vs {expected}");
            }
        }
    }

    #[test]
    fn fuelled_idle_and_willans_extension() {
        let e = data().engine;
        let w = e.speed_idle.value;
        let idle = e.fuel_rate(w, 0.0);
        // Idle at zero brake torque: ~0.15-0.3 g/s for a warm 2.0 l engine (0.7-1.4 l/h).
        assert!(idle > 0.15e-3 && idle < 0.3e-3, "{} g/s", idle * 1e3);
        // Continuous at the map's lowest torque, zero at the drag torque, linear between.
        let t_low = e.bsfc.y[0];
        assert!((e.fuel_rate(w, t_low - 1e-9) - e.fuel_rate(w, t_low)).abs() < 1e-12);
        let drag = e.drag_torque(w);
        assert_eq!(e.fuel_rate(w, drag), 0.0);
        assert_eq!(e.fuel_rate(w, drag - 5.0), 0.0);
        let mid = e.fuel_rate(w, 0.5 * (drag + t_low));
        assert!((mid - 0.5 * e.fuel_rate(w, t_low)).abs() < 1e-15, "linear in the indicated torque");
        // Not rotating, or non-finite input: no fuel, no NaN.
        for (w, t) in [(0.0, 50.0), (-10.0, 50.0), (f64::NAN, 50.0), (300.0, f64::NAN), (f64::INFINITY, 1.0)] {
            assert_eq!(e.fuel_rate(w, t), 0.0, "{w} {t}");
        }
        assert!(e.fuel_rate(300.0, f64::INFINITY).is_finite());
    }

    #[test]
    fn indicated_efficiency_stays_physical() {
        // Fuel power must exceed the indicated power ω (T − T_drag) everywhere (η_i < 1),
        // and the brake efficiency peaks near 1 / (220 g/kWh · H_u) = 38 %.
        let d = data();
        let e = &d.engine;
        let hu = d.fuel.lower_heating_value.value;
        let mut eta_b_max: f64 = 0.0;
        for n in (1000..=6500).step_by(50) {
            let w = n as f64 * RPM;
            for t in 0..=170 {
                let t = t as f64;
                if t > e.full_load_torque(w) {
                    continue;
                }
                let fuel_power = e.fuel_rate(w, t) * hu;
                let indicated = w * (t - e.drag_torque(w));
                assert!(indicated < 0.6 * fuel_power, "{n} rpm {t} N.m: η_i = {}", indicated / fuel_power);
                eta_b_max = eta_b_max.max(e.efficiency(&d.fuel, w, t));
            }
        }
        assert!((eta_b_max - 3.6e9 / (220.0 * hu)).abs() < 0.006, "{eta_b_max}");
    }

    #[test]
    fn bsfc_minimum_is_220_near_3000_rpm() {
        let e = data().engine;
        let m = &e.bsfc;
        // Bilinear interpolation has its extrema at grid points: the grid minimum within
        // the full load is the map's minimum.
        let mut best = (f64::INFINITY, 0.0, 0.0);
        for (i, &w) in m.x.iter().enumerate() {
            for (j, &t) in m.y.iter().enumerate() {
                if t <= e.full_load_torque(w) && m.z[i][j] < best.0 {
                    best = (m.z[i][j], w, t);
                }
            }
        }
        assert!((best.0 - 220.0).abs() <= 3.0, "{best:?}");
        assert!((best.1 / RPM - 3000.0).abs() <= 300.0, "{} rpm", best.1 / RPM);
    }

    #[test]
    fn ecvt_line_passes_the_spec_points() {
        let e = data().engine;
        let line = e.ecvt_line(200);
        for (rpm, kw) in [(3000.0, 34.0), (3800.0, 44.0), (6000.0, 100.0)] {
            let p = line.power_at_speed(rpm * RPM) / 1e3;
            assert!((p - kw).abs() <= 0.05 * kw, "{rpm} rpm: {p} kW, expected {kw} kW ± 5 %");
        }
        // Minimum of the line: 220 ± 3 g/kWh near 3000 ± 300 rpm.
        let (i, b) =
            line.bsfc.iter().enumerate().fold((0, f64::INFINITY), |a, (i, &b)| if b < a.1 { (i, b) } else { a });
        assert!((b - 220.0).abs() <= 3.0 && (line.speed[i] / RPM - 3000.0).abs() <= 300.0, "{b} at {}", line.speed[i]);
        // SPEC §6 / thesis §3.3: BSFC <= 233 g/kWh on the line over 1900-4000 rpm (the band the
        // eco/normal/sporty speed lines use below 20 m/s).
        for rpm in (1900..=4000).step_by(25) {
            let b = line.bsfc_at_speed(rpm as f64 * RPM);
            assert!(b <= 233.0, "{rpm} rpm: {b} g/kWh");
        }
    }

    #[test]
    fn ecvt_line_is_consistent() {
        let e = data().engine;
        let line = e.ecvt_line(120);
        assert_eq!(line.power.len(), 120);
        for k in 0..line.power.len() {
            let (p, w, t) = (line.power[k], line.speed[k], line.torque[k]);
            assert!((w * t - p).abs() <= 1e-9 * p, "P = ω T at {k}");
            assert!(t <= e.full_load_torque(w) + 1e-9, "within full load at {k}");
            assert!(w >= e.speed_idle.value && w <= e.speed_max.value);
            if k > 0 {
                assert!(line.power[k] > line.power[k - 1]);
                assert!(line.speed[k] >= line.speed[k - 1] - 1e-9, "speed non-decreasing at {k}");
            }
            // No point of the same power within the full load has a lower BSFC (1 rpm scan).
            for n in 1000..=6500 {
                let w2 = n as f64 * RPM;
                let t2 = p / w2;
                if t2 >= e.bsfc.y[0] && t2 <= e.full_load_torque(w2) {
                    assert!(e.bsfc_at(w2, t2) >= line.bsfc[k] - 1e-9, "{k}: {n} rpm better");
                }
            }
        }
        assert_eq!(line.power[119], e.rated_power().0);
        assert_eq!(line.speed_at_power(line.power[40]), line.speed[40]);
        assert_eq!(e.ecvt_line(120), line, "deterministic");
    }

    #[test]
    fn checks_name_the_key() {
        let cases = [
            (
                "y = [125.0, 138.0, 148.0, 155.0, 160.0, 165.0, 165.0, 161.7, 0.0]",
                "y = [125.0, 138.0, 148.0, 155.0, 160.0, 165.0, 165.0, 161.7, 10.0]",
                "engine.full_load: must be 0 N.m at speed_max",
            ),
            ("y = [-11.0, -46.0]", "y = [-11.0, 0.0]", "engine.drag: y[1] = 0"),
            ("y = [-11.0, -46.0]", "y = [-46.0, -11.0]", "engine.drag: the drag torque must not decrease"),
            ("y = [10.0, 20.0,", "y = [-10.0, 20.0,", "engine.bsfc: the torque axis must start above 0"),
            ("speed_tow = { value = 83.8", "speed_tow = { value = 120.0", "engine.speed_tow 120 rad/s must not exceed"),
            (
                "fuel_reengage_speed = { value = 125.7",
                "fuel_reengage_speed = { value = 200.0",
                "fuel_reengage_speed <= fuel_cut_speed",
            ),
            (
                "dead_time = { value = 0.04, unit = \"s\"",
                "dead_time = { value = 0.04, unit = \"ms\"",
                "engine.dead_time: unit 'ms' given",
            ),
        ];
        for (from, to, msg) in cases {
            let e = VehicleData::from_toml(&replace(from, to), "x.toml").unwrap_err();
            assert!(e.0.contains(msg), "{to}: {e}");
        }
    }
}
