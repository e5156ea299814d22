//! Pedal interpretation and the quasistatic pedal map (thesis §3.2.1, Fig. 3.16/3.17).
//!
//! **Interpretation.** The accelerator pedal p ∈ [0, 1] asks for the EM torque
//! p · T_EM,max(ω_EM), along the traction machine's full-load curve (SPEC §5; the plant's
//! driver inverts exactly this). The brake pedal is interpreted in [`crate::braking`].
//!
//! **Mode map.** Over vehicle speed v and accelerator pedal p the map selects electric,
//! series or parallel drive (recuperation and standstill are decided from the brake pedal
//! and the speed in [`crate::strategy`]). The thesis uses an *increasing* map for positive
//! pedal rates and a *decreasing* map for negative ones, the borders of the two separated by
//! a hysteresis band. Written as a state machine this is a two-threshold hysteresis: a
//! border of the increasing map is crossed only by a rising pedal (electric → series when
//! p > p_rise(v)), a border of the decreasing map only by a falling one (series → electric
//! when p < p_fall(v) < p_rise(v)); inside the band the mode holds, so a pedal dithering
//! inside it never toggles the mode. (Selecting a map by the sign of the last pedal step
//! and reading the mode off it would toggle for a dithering pedal: the increasing map says
//! "electric" and the decreasing one "series" for the same point inside the band.)
//!
//! Parallel mode (clutch closed) is rare, at steady high speed: entered from either mode
//! when v and p lie in the entry window and |a| is small, left when v or p leave the wider
//! exit window. Below `soc_low_map_enter` the low-SOC borders (Fig. 3.17) apply, above
//! `soc_low_map_exit` the high-SOC ones (Fig. 3.16).
//!
//! **Two high-SOC maps.** The initial layout (strategy 0) has its own high-SOC borders
//! (`initial_series_pedal_*_high_soc`, when the data file gives them): its rule-based map
//! makes series the main mode (§3.2.1), so its ICE runs often and charges (§4.3). The
//! driveability controller starts the ICE later, where TC1 would (§4.2: "the driveability
//! controller not only affects the rpm relation, but also the starting point of the ICE").
//! Two maps are an assumption that departs from §4.3 in one respect (docs/strategy.md, "Two
//! high-SOC mode maps"). [`PedalMap::for_initial_layout`] selects which set applies.

use hev_data::tables::Curve;
use hev_data::{ElectricMachine, VehicleData};
use serde::{Deserialize, Serialize};

use crate::finite_or;

/// The drive mode the map asks for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum MapMode {
    Electric,
    Series,
    Parallel,
}

/// The map's memory: its current mode and which SOC variant is active.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PedalMapState {
    pub mode: MapMode,
    /// The low-SOC variant (Fig. 3.17) is active.
    pub low_soc: bool,
}

/// The map's parameters (`[strategy]`).
#[derive(Clone, Debug, PartialEq)]
pub struct PedalMap {
    pub em: ElectricMachine,
    /// The high-SOC borders (rising, falling) of each layout: of the initial layout, of the
    /// driveability controller (the same when the data file gives no initial-layout map).
    high_initial: (Curve, Curve),
    high_driveability: (Curve, Curve),
    /// Which high-SOC pair applies ([`Self::for_initial_layout`]).
    initial_layout: bool,
    pub rising_low: Curve,
    pub falling_low: Curve,
    pub soc_low_enter: f64,
    pub soc_low_exit: f64,
    pub parallel_speed_enter: (f64, f64),
    pub parallel_speed_exit: (f64, f64),
    pub parallel_pedal_enter: (f64, f64),
    pub parallel_pedal_exit: (f64, f64),
    pub parallel_accel_max: f64,
}

impl PedalMap {
    pub fn from_data(data: &VehicleData) -> Self {
        let s = &data.strategy;
        let high_driveability = (s.series_pedal_rising_high_soc.clone(), s.series_pedal_falling_high_soc.clone());
        let high_initial = match (&s.initial_series_pedal_rising_high_soc, &s.initial_series_pedal_falling_high_soc) {
            (Some(rising), Some(falling)) => (rising.clone(), falling.clone()),
            _ => high_driveability.clone(),
        };
        PedalMap {
            em: data.traction_machine.clone(),
            high_initial,
            high_driveability,
            initial_layout: true,
            rising_low: s.series_pedal_rising_low_soc.clone(),
            falling_low: s.series_pedal_falling_low_soc.clone(),
            soc_low_enter: s.soc_low_map_enter.value,
            soc_low_exit: s.soc_low_map_exit.value,
            parallel_speed_enter: (s.parallel_speed_enter_min.value, s.parallel_speed_enter_max.value),
            parallel_speed_exit: (s.parallel_speed_exit_min.value, s.parallel_speed_exit_max.value),
            parallel_pedal_enter: (s.parallel_pedal_enter_min.value, s.parallel_pedal_enter_max.value),
            parallel_pedal_exit: (s.parallel_pedal_exit_min.value, s.parallel_pedal_exit_max.value),
            parallel_accel_max: s.parallel_accel_max.value,
        }
    }

    /// The same map with the initial layout's high-SOC borders (`true`, the state after
    /// [`Self::from_data`]) or the driveability controller's (`false`).
    pub fn for_initial_layout(mut self, initial: bool) -> Self {
        self.initial_layout = initial;
        self
    }

    /// EM torque demand of the accelerator pedal: p · T_EM,max(ω_EM) [N·m] (p clamped to
    /// [0, 1], NaN = 0).
    pub fn em_torque_demand(&self, pedal: f64, omega_em: f64) -> f64 {
        finite_or(pedal, 0.0).clamp(0.0, 1.0) * self.em.torque_limit(omega_em)
    }

    /// The initial state: electric, SOC variant from `soc`.
    pub fn initial_state(&self, soc: f64) -> PedalMapState {
        PedalMapState { mode: MapMode::Electric, low_soc: soc < self.soc_low_enter }
    }

    /// Borders (rising p_rise(v), falling p_fall(v)) of the series region for the variant.
    pub fn series_borders(&self, v: f64, low_soc: bool) -> (f64, f64) {
        let v = finite_or(v, 0.0).abs();
        if low_soc {
            (self.rising_low.eval(v), self.falling_low.eval(v))
        } else {
            let (rising, falling) = if self.initial_layout { &self.high_initial } else { &self.high_driveability };
            (rising.eval(v), falling.eval(v))
        }
    }

    /// True inside the window in which parallel mode may be entered.
    pub fn in_parallel_entry(&self, v: f64, pedal: f64, accel: f64) -> bool {
        let (v0, v1) = self.parallel_speed_enter;
        let (p0, p1) = self.parallel_pedal_enter;
        v >= v0 && v <= v1 && pedal >= p0 && pedal <= p1 && accel.abs() <= self.parallel_accel_max
    }

    /// True outside the window in which parallel mode is kept.
    pub fn outside_parallel_exit(&self, v: f64, pedal: f64) -> bool {
        let (v0, v1) = self.parallel_speed_exit;
        let (p0, p1) = self.parallel_pedal_exit;
        v < v0 || v > v1 || pedal < p0 || pedal > p1
    }

    /// Advances the map with the speed `v` [m/s], accelerator pedal, acceleration [m/s²] and
    /// SOC; returns the mode asked for.
    pub fn update(&self, st: &mut PedalMapState, v: f64, pedal: f64, accel: f64, soc: f64) -> MapMode {
        let (v, p, a) = (finite_or(v, 0.0), finite_or(pedal, 0.0).clamp(0.0, 1.0), finite_or(accel, 0.0));
        let soc = finite_or(soc, 0.5);
        if st.low_soc && soc > self.soc_low_exit {
            st.low_soc = false;
        } else if !st.low_soc && soc < self.soc_low_enter {
            st.low_soc = true;
        }
        let (rise, fall) = self.series_borders(v, st.low_soc);
        st.mode = match st.mode {
            MapMode::Electric | MapMode::Series if self.in_parallel_entry(v, p, a) => MapMode::Parallel,
            MapMode::Electric if p > rise => MapMode::Series,
            MapMode::Series if p < fall => MapMode::Electric,
            MapMode::Parallel if self.outside_parallel_exit(v, p) => {
                if p < fall {
                    MapMode::Electric
                } else {
                    MapMode::Series
                }
            }
            m => m,
        };
        st.mode
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accelerator_follows_the_em_full_load_curve() {
        let m = PedalMap::from_data(&crate::default_data());
        assert_eq!(m.em_torque_demand(1.0, 100.0), 307.0);
        assert!((m.em_torque_demand(0.5, 100.0) - 153.5).abs() < 1e-12);
        // Above the corner speed: constant power.
        assert!((m.em_torque_demand(1.0, 800.0) - 124e3 / 800.0).abs() < 1e-9);
        assert_eq!(m.em_torque_demand(f64::NAN, 100.0), 0.0);
        assert_eq!(m.em_torque_demand(2.0, 100.0), 307.0);
    }

    #[test]
    fn series_borders_with_hysteresis() {
        for m in both_layouts() {
            series_borders_with_hysteresis_of(&m);
        }
    }

    /// The map with the initial layout's and with the driveability controller's high-SOC
    /// borders.
    fn both_layouts() -> [PedalMap; 2] {
        let m = PedalMap::from_data(&crate::default_data());
        [m.clone().for_initial_layout(true), m.for_initial_layout(false)]
    }

    fn series_borders_with_hysteresis_of(m: &PedalMap) {
        for low in [false, true] {
            let mut st = PedalMapState { mode: MapMode::Electric, low_soc: low };
            let soc = if low { 0.35 } else { 0.8 };
            let v = 10.0;
            let (rise, fall) = m.series_borders(v, low);
            assert!(fall < rise);
            // Rising pedal: electric up to the rising border, series just above.
            assert_eq!(m.update(&mut st, v, rise, 0.0, soc), MapMode::Electric);
            assert_eq!(m.update(&mut st, v, rise + 1e-6, 0.0, soc), MapMode::Series);
            // Falling pedal: series down to the falling border, electric just below.
            assert_eq!(m.update(&mut st, v, fall, 0.0, soc), MapMode::Series);
            assert_eq!(m.update(&mut st, v, fall - 1e-6, 0.0, soc), MapMode::Electric);
        }
    }

    #[test]
    fn a_pedal_dithering_inside_the_band_does_not_toggle() {
        for m in both_layouts() {
            a_pedal_dithering_inside_the_band_does_not_toggle_in(&m);
        }
    }

    fn a_pedal_dithering_inside_the_band_does_not_toggle_in(m: &PedalMap) {
        for start in [MapMode::Electric, MapMode::Series] {
            let mut st = PedalMapState { mode: start, low_soc: false };
            for v in [3.0, 10.0, 17.0, 24.0, 35.0] {
                let (rise, fall) = m.series_borders(v, false);
                let mid = 0.5 * (rise + fall);
                let amp = 0.49 * (rise - fall);
                for k in 0..10_000 {
                    let p = mid + amp * (k as f64 * 0.37).sin();
                    // a = 1 keeps the parallel window shut at high speed.
                    assert_eq!(m.update(&mut st, v, p, 1.0, 0.8), start, "v {v}, p {p}");
                }
            }
        }
    }

    #[test]
    fn low_soc_map_has_lower_borders_and_its_own_hysteresis() {
        for m in both_layouts() {
            for v in [0.0, 5.0, 12.0, 20.0, 30.0, 45.0] {
                let (rh, fh) = m.series_borders(v, false);
                let (rl, fl) = m.series_borders(v, true);
                assert!(rl < rh && fl < fh, "{v}");
            }
        }
        let m = PedalMap::from_data(&crate::default_data());
        let mut st = m.initial_state(0.6);
        assert!(!st.low_soc);
        m.update(&mut st, 0.0, 0.0, 0.0, 0.449);
        assert!(st.low_soc);
        m.update(&mut st, 0.0, 0.0, 0.0, 0.49);
        assert!(st.low_soc, "hysteresis");
        m.update(&mut st, 0.0, 0.0, 0.0, 0.501);
        assert!(!st.low_soc);
    }

    #[test]
    fn parallel_only_at_steady_high_speed() {
        let m = PedalMap::from_data(&crate::default_data());
        let mut st = m.initial_state(0.8);
        // 120 km/h cruise, pedal 0.16, steady: parallel.
        assert_eq!(m.update(&mut st, 33.3, 0.16, 0.0, 0.8), MapMode::Parallel);
        // Accelerating through the window: no parallel.
        let mut st2 = m.initial_state(0.8);
        assert_ne!(m.update(&mut st2, 33.3, 0.16, 1.0, 0.8), MapMode::Parallel);
        // Low speed never parallel.
        let mut st3 = m.initial_state(0.8);
        for v in [5.0, 15.0, 25.0] {
            for p in [0.1, 0.2, 0.5, 0.9] {
                assert_ne!(m.update(&mut st3, v, p, 0.0, 0.8), MapMode::Parallel);
            }
        }
        // Leaving: tip-in beyond the exit pedal -> series; slowing below 90 km/h -> by the borders.
        assert_eq!(m.update(&mut st, 33.3, 0.35, 0.5, 0.8), MapMode::Parallel, "inside the exit window");
        assert_eq!(m.update(&mut st, 33.3, 0.37, 0.5, 0.8), MapMode::Series);
        assert_eq!(m.update(&mut st, 33.3, 0.16, 0.0, 0.8), MapMode::Parallel);
        assert_eq!(m.update(&mut st, 24.9, 0.16, 0.0, 0.8), MapMode::Series);
        let mut st4 = m.initial_state(0.8);
        m.update(&mut st4, 33.3, 0.16, 0.0, 0.8);
        assert_eq!(m.update(&mut st4, 33.3, 0.03, 0.0, 0.8), MapMode::Electric);
    }
}
