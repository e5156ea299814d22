//! `hev_controller`: the hybrid control unit's rule-based operating strategy (thesis §3.2,
//! SPEC §5 strategy 0) as plain Rust, without FMI. One module per component, in the thesis's
//! vocabulary:
//!
//! | module | thesis | what |
//! |---|---|---|
//! | [`pedal_map`] | §3.2.1, Fig. 3.16/3.17 | pedal interpretation, quasistatic mode map with hysteresis and high/low-SOC variants |
//! | [`braking`] | §3.2.2, Fig. 3.18 | split of the brake demand into EM recuperation and friction |
//! | [`ccu`] | §3.2.3, (3.64)–(3.69), Table 3.1 | ICE start/stop state machine with TC1–TC6, battery limits |
//! | [`ecvt`] | §3.2, Fig. 3.36 | series mode: ICE on the eCVT target line, EG speed controller |
//! | [`classifier`] | §3.3.1–3.3.2 | driving-style classifier (fuzzy Sugeno, 2 s filter, 60 s cadence, 180 s weighted window) |
//! | [`engine_speed`] | §3.3.2, Fig. 3.22 | ω_ICE,target = f(v, style), generator P-controller (3.72) |
//! | [`pedal_response`] | Fig. 3.37, (3.73)–(3.78) | pedal response adaptation, feed-forward p_EM control |
//! | [`strategy`] | — | the operating strategy (0) and the driveability controller (1) combining them into every HCU output |
//!
//! Per-step code does not allocate, panic or unwrap, and is deterministic; every number comes
//! from the vehicle data file (`[strategy]` and the component sections).

pub mod braking;
pub mod ccu;
pub mod classifier;
pub mod ecvt;
pub mod engine_speed;
pub mod machine;
pub mod pedal_map;
pub mod pedal_response;
pub mod strategy;

pub use ccu::IceState;
pub use pedal_map::MapMode;
pub use strategy::{Inputs, Mode, Outputs, Strategy, StrategyLayout, StrategyState};

use hev_data::lag::Decay;

/// `x` if finite, else `fallback`.
pub(crate) fn finite_or(x: f64, fallback: f64) -> f64 {
    if x.is_finite() {
        x
    } else {
        fallback
    }
}

/// The factor of an exact first-order lag update over a step h with time constant τ,
/// y ← y + k·(u − y), k = 1 − e^(−h/τ) (1 for τ ≤ 0), with e^(−h/τ) precomputed for the
/// default communication step (`hev_data::DEFAULT_STEP`) by [`Decay`], as the plant's lags
/// are: no `exp` every step; any other step, or a time constant changed since, computes it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct NominalLag(Decay);

impl NominalLag {
    pub(crate) fn new(tau: f64) -> Self {
        NominalLag(Decay::new(tau, hev_data::DEFAULT_STEP))
    }

    /// k for the step `h` and the owner's current time constant `tau`.
    #[inline]
    pub(crate) fn factor(&self, h: f64, tau: f64) -> f64 {
        if tau > 0.0 {
            1.0 - self.0.over(tau, h.max(0.0))
        } else {
            1.0
        }
    }
}

/// The shipped vehicle data (`data/hev_default.toml`), for the unit tests.
#[cfg(test)]
pub(crate) fn default_data() -> hev_data::VehicleData {
    hev_data::VehicleData::default_data().unwrap()
}
