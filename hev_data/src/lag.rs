//! The decay factor e^(−h/τ) of a first-order lag with a constant time constant, integrated
//! exactly over a step h: in the plant the actuator lags of §3.1 (EM/EG torque (3.19),
//! clutch force, brake torque, battery temperature), in the controller its torque estimates
//! and the ICE power filter. Both step with a fixed step, so the factor is computed once for
//! that step and reused; any other step computes it afresh. Either way the value is
//! `(-h / tau).exp()`, bit for bit.

/// e^(−h/τ) for the time constant `tau`, precomputed for the step `h`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Decay {
    tau: f64,
    h: f64,
    factor: f64,
}

impl Decay {
    /// The factor of `tau` for the step `h` (a NaN `h` precomputes nothing).
    pub fn new(tau: f64, h: f64) -> Self {
        Decay { tau, h, factor: (-h / tau).exp() }
    }

    /// e^(−h/τ) for the time constant `tau` (the owner's current value, so a changed time
    /// constant is never served a stale factor): the precomputed factor when `tau` and `h`
    /// are those it was computed for.
    #[inline]
    pub fn over(&self, tau: f64, h: f64) -> f64 {
        if h == self.h && tau == self.tau {
            self.factor
        } else {
            (-h / tau).exp()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Decay;

    #[test]
    fn precomputed_and_fresh_factors_are_the_same_bits() {
        let d = Decay::new(0.015, 1e-3);
        assert_eq!(d.over(0.015, 1e-3).to_bits(), (-1e-3f64 / 0.015).exp().to_bits());
        assert_eq!(d.over(0.015, 2.5e-4).to_bits(), (-2.5e-4f64 / 0.015).exp().to_bits());
        assert!((d.over(0.015, 0.015) - (-1.0f64).exp()).abs() < 1e-15);
        assert_eq!(d.over(0.03, 1e-3).to_bits(), (-1e-3f64 / 0.03).exp().to_bits(), "another time constant");
        assert_eq!(Decay::new(0.0, 1e-3).over(0.0, 1e-3), 0.0, "no lag: the target at once");
        assert_eq!(Decay::new(0.1, f64::NAN).over(0.1, 0.1).to_bits(), (-1.0f64).exp().to_bits());
    }
}
