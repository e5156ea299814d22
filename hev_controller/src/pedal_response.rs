//! Pedal response adaptation (thesis §3.3.2, Fig. 3.37) and the feed-forward p_EM control
//! (3.73)–(3.78) of the driveability controller (SPEC §5 strategy 1).
//!
//! Adaptation: the accelerator pedal p becomes min(1, g(ω_EM, style)·p) with
//! g = 1 + style·(g_sporty(ω_EM) − 1): 1 for eco, `[driveability].pedal_gain_sporty` for sporty
//! (1.5, the upper end of the thesis's 1.2-1.5: issue #12), in between linearly. Full load
//! (p = 1) stays full load for every style.
//!
//! Feed-forward: the EM torque request is limited in advance so that the battery power and
//! current stay inside their limits given what the generator and the auxiliaries already take:
//! P_EM,el = T_req·ω_EM/η_EM (3.73), I_req = P_EM,el/U_Bat (3.74), P_EG,el = I_EG·U_Bat (3.75),
//! P_Bat = P_EM,el + P_EG,el (3.76), I_Bat = I_EG + I_req (3.77); the allowed torque (3.78)
//! T_c = min(T_1, T_2) with T_1 = P_c·η/(ω_EM + 1), T_2 = U_Bat·I_c·η/(ω_EM + 1), where P_c and
//! I_c are the power and current left for the EM (limit minus EG and auxiliaries); on the
//! charging side the same with max. The η of (3.78) is the EM map's at the request; because
//! the map's η changes with the torque, the result is then tightened with the exact map
//! (the same solve the battery window of strategy 0 uses), so the limit is never crossed.

use hev_data::{tables::Curve, VehicleData};

use crate::machine::Machine;

use crate::finite_or;
use crate::strategy::{electrical_power, torque_within_power};

const RPM: f64 = std::f64::consts::PI / 30.0;

/// Pedal response adaptation.
#[derive(Clone, Debug, PartialEq)]
pub struct PedalResponse {
    /// Sporty amplification over the EM speed [rpm → 1].
    pub gain_sporty: Curve,
}

impl PedalResponse {
    pub fn from_data(data: &VehicleData) -> Self {
        PedalResponse { gain_sporty: data.driveability.pedal_gain_sporty.clone() }
    }

    /// Amplification at EM speed `w_em` [rad/s] for `style`.
    pub fn gain(&self, w_em: f64, style: f64) -> f64 {
        let s = finite_or(style, 0.5).clamp(0.0, 1.0);
        1.0 + s * (self.gain_sporty.eval(finite_or(w_em, 0.0).abs() / RPM) - 1.0)
    }

    /// The adapted pedal ∈ [0, 1].
    pub fn adapt(&self, pedal: f64, w_em: f64, style: f64) -> f64 {
        (finite_or(pedal, 0.0).clamp(0.0, 1.0) * self.gain(w_em, style)).min(1.0)
    }
}

/// Battery limits for the feed-forward [W], [A] (with the strategy's margin): `p_dchg` ≥ 0,
/// `p_chg` ≤ 0, `i_dchg` ≥ 0, `i_chg` ≤ 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FeedForwardLimits {
    pub p_dchg: f64,
    pub p_chg: f64,
    pub i_dchg: f64,
    pub i_chg: f64,
}

/// The allowed EM torque (3.78) for the request `t_req` at `w_em`, with the EG's electrical
/// power `p_eg` (> 0 drawn), the auxiliary power `p_aux` and the battery voltage `u_bat`.
pub fn feed_forward_torque(
    em: &Machine,
    w_em: f64,
    t_req: f64,
    u_bat: f64,
    p_eg: f64,
    p_aux: f64,
    lim: &FeedForwardLimits,
) -> f64 {
    let (w, t_req) = (finite_or(w_em, 0.0), finite_or(t_req, 0.0));
    let u = finite_or(u_bat, 0.0).max(1.0);
    let other = finite_or(p_eg, 0.0) + finite_or(p_aux, 0.0);
    // Power left for the EM by the power limit and by the current limit (I_EG = P_EG,el/U).
    let p_hi = (lim.p_dchg - other).min(u * lim.i_dchg - other);
    let p_lo = (lim.p_chg - other).max(u * lim.i_chg - other);
    // (3.73)-(3.77): the battery power the request would cause.
    let p_em = electrical_power(em, w, t_req);
    let eta = em.efficiency.eval(w.abs(), t_req.abs()).max(0.01);
    let t_c = if p_em > p_hi && t_req * w > 0.0 {
        // (3.78), discharging: T = P·η/(ω + 1) (ω + 1 avoids the division at standstill).
        let p_c = p_hi.max(0.0);
        let t1 = p_c * eta / (w.abs() + 1.0);
        t_req.signum() * t1.min(t_req.abs())
    } else if p_em < p_lo && t_req * w < 0.0 {
        // Charging side: T = P/(η·(ω + 1)) with the sign change (max instead of min).
        let p_c = p_lo.min(0.0);
        let t1 = p_c.abs() / (eta * (w.abs() + 1.0));
        t_req.signum() * t1.min(t_req.abs())
    } else {
        t_req
    };
    // Exact with the efficiency map: never outside [p_lo, p_hi] (0 if nothing is left).
    torque_within_power(em, w, t_c, p_lo.min(0.0), p_hi.max(0.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn data() -> VehicleData {
        VehicleData::default_data().unwrap()
    }

    #[test]
    fn pedal_gain_per_style_and_full_load_identical() {
        let p = PedalResponse::from_data(&data());
        let corner = 124e3 / 307.0;
        for &w in &[0.0, 100.0, 0.9 * corner, corner, 1.2 * corner, 1000.0] {
            assert_eq!(p.gain(w, 0.0), 1.0);
            assert_eq!(p.adapt(0.3, w, 0.0), 0.3, "eco unchanged");
            for s in [0.0, 0.25, 0.5, 0.75, 1.0] {
                assert_eq!(p.adapt(1.0, w, s), 1.0, "full load identical");
                assert!(p.adapt(0.4, w, s) >= 0.4);
            }
        }
        // Sporty: 1.5 at every EM speed (the upper end of the thesis's 1.2-1.5), normal 1.25.
        for w in [0.5 * corner, corner, 4600.0 * RPM] {
            assert!((p.gain(w, 1.0) - 1.5).abs() < 1e-12);
            assert!((p.gain(w, 0.5) - 1.25).abs() < 1e-12);
        }
        assert!((p.adapt(0.3, 0.5 * corner, 1.0) - 0.45).abs() < 1e-12);
        assert_eq!(p.adapt(0.7, 0.5 * corner, 1.0), 1.0, "saturates at full EM torque");
        assert_eq!(p.adapt(0.9, 1000.0, 1.0), 1.0);
        assert!(p.adapt(f64::NAN, f64::NAN, f64::NAN).is_finite());
    }

    #[test]
    fn feed_forward_never_crosses_a_battery_limit() {
        let d = data();
        let em = &Machine::new(&d.traction_machine);
        let lim = FeedForwardLimits { p_dchg: 78.4e3, p_chg: -49e3, i_dchg: 294.0, i_chg: -145.0 };
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut limited = 0;
        for _ in 0..20000 {
            let w = rnd() * 1250.0;
            let t = (rnd() * 2.0 - 1.0) * em.torque_limit(w);
            let u = 250.0 + rnd() * 150.0;
            let p_eg = (rnd() * 2.0 - 1.0) * 90e3;
            let p_aux = 500.0;
            let tc = feed_forward_torque(em, w, t, u, p_eg, p_aux, &lim);
            let p_bat = electrical_power(em, w, tc) + p_eg + p_aux;
            let i_bat = p_bat / u;
            let p_req = electrical_power(em, w, t) + p_eg + p_aux;
            // Never beyond the request, never past zero.
            assert!(tc * t >= 0.0 && tc.abs() <= t.abs() + 1e-12);
            // The EM never pushes the battery across a limit (it cannot help what the EG does).
            if electrical_power(em, w, tc) > 0.0 {
                assert!(
                    p_bat <= lim.p_dchg + 1e-6 && i_bat <= lim.i_dchg + 1e-6,
                    "{w} {t} {u} {p_eg}: {p_bat} {i_bat}"
                );
            }
            if electrical_power(em, w, tc) < 0.0 {
                assert!(p_bat >= lim.p_chg - 1e-6 && i_bat >= lim.i_chg - 1e-6, "{w} {t} {u} {p_eg}: {p_bat} {i_bat}");
            }
            if p_req <= lim.p_dchg.min(u * lim.i_dchg) && p_req >= lim.p_chg.max(u * lim.i_chg) {
                assert_eq!(tc, t, "inside the limits: unchanged");
            } else {
                limited += 1;
            }
        }
        assert!(limited > 1000, "{limited}");
        // At standstill (ω = 0) no division by zero.
        assert!(feed_forward_torque(em, 0.0, 300.0, 360.0, 0.0, 0.0, &lim).is_finite());
    }
}
