//! Static and dynamic axle loads (thesis §3.1.9, (3.33)–(3.37), Fig. 3.11), whole axles.
//!
//! F_z,f/r = F⁰_z,f/r + F^d_z,f/r (3.33) with
//! F⁰_z,f = m·g·(l_r·cos β − h_COG·sin β)/l (3.34), F^d_z,f = −m·a·h_COG/l (3.35),
//! F⁰_z,r = m·g·(l_f·cos β + h_COG·sin β)/l (3.36), F^d_z,r = m·a·h_COG/l (3.37).
//! β > 0 uphill, a > 0 accelerating. l_r = share·l, l_f = l − l_r from
//! `[chassis].front_axle_load_share` and `[vehicle].wheelbase`.
//!
//! These are the quasi-static loads of a rigid vehicle. The plant's tyres take their loads
//! from the hub-pitch model ([`super::chassis`]), whose static equilibrium and steady state
//! reproduce these values; this module gives the reference and the static preloads.
//! Non-finite inputs count as 0.

use hev_data::{Chassis as ChassisData, Vehicle};

/// Mass and geometry for the axle loads.
#[derive(Clone, Debug, PartialEq)]
pub struct AxleLoad {
    /// m [kg].
    pub mass: f64,
    /// g [m/s²].
    pub gravity: f64,
    /// Distance of the centre of gravity from the front axle, l_f [m].
    pub l_f: f64,
    /// Distance of the centre of gravity from the rear axle, l_r [m].
    pub l_r: f64,
    /// Height of the centre of gravity, h_COG [m].
    pub h_cog: f64,
}

/// Front and rear axle loads [N].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxleLoads {
    pub front: f64,
    pub rear: f64,
}

fn finite_or_zero(x: f64) -> f64 {
    if x.is_finite() {
        x
    } else {
        0.0
    }
}

impl AxleLoad {
    pub fn from_data(c: &ChassisData, v: &Vehicle) -> Self {
        let (l_f, l_r) = c.axle_distances(v.wheelbase.value);
        AxleLoad { mass: v.mass.value, gravity: v.gravity.value, l_f, l_r, h_cog: c.cog_height.value }
    }

    /// Wheelbase l = l_f + l_r [m].
    pub fn wheelbase(&self) -> f64 {
        self.l_f + self.l_r
    }

    /// Static loads F⁰_z,f (3.34) and F⁰_z,r (3.36) on grade β [rad].
    pub fn static_loads(&self, grade: f64) -> AxleLoads {
        let (sin, cos) = finite_or_zero(grade).sin_cos();
        let w = self.mass * self.gravity / self.wheelbase();
        AxleLoads { front: w * (self.l_r * cos - self.h_cog * sin), rear: w * (self.l_f * cos + self.h_cog * sin) }
    }

    /// Dynamic load transfer F^d_z,f (3.35) and F^d_z,r (3.37) at acceleration a [m/s²].
    pub fn dynamic_loads(&self, accel: f64) -> AxleLoads {
        let transfer = self.mass * finite_or_zero(accel) * self.h_cog / self.wheelbase();
        AxleLoads { front: -transfer, rear: transfer }
    }

    /// Total axle loads (3.33) at acceleration a and grade β.
    pub fn loads(&self, accel: f64, grade: f64) -> AxleLoads {
        let (s, d) = (self.static_loads(grade), self.dynamic_loads(accel));
        AxleLoads { front: s.front + d.front, rear: s.rear + d.rear }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hev_data::VehicleData;

    fn axle() -> AxleLoad {
        let d = VehicleData::default_data().unwrap();
        AxleLoad::from_data(&d.chassis, &d.vehicle)
    }

    #[test]
    fn static_loads_sum_to_the_normal_weight() {
        let a = axle();
        let mg = a.mass * a.gravity;
        for beta in [0.0, 0.05, -0.1, 0.3] {
            let s = a.static_loads(beta);
            assert!((s.front + s.rear - mg * f64::cos(beta)).abs() <= 1e-12 * mg, "beta {beta}");
        }
    }

    #[test]
    fn front_rear_split_matches_hand_calculation() {
        let a = axle();
        // Flat: front = 0.6·1800·9.80665 = 10591.182 N, rear = 0.4·1800·9.80665 = 7060.788 N.
        let s = a.static_loads(0.0);
        assert!((s.front - 10591.182).abs() < 1e-12 * 1e4, "{}", s.front);
        assert!((s.rear - 7060.788).abs() < 1e-12 * 1e4, "{}", s.rear);
        // 10 % uphill: front = m g (l_r cos - h sin)/l.
        let beta = 0.1f64.atan();
        let s = a.static_loads(beta);
        let want = 1800.0 * 9.80665 * (1.665 * beta.cos() - 0.55 * beta.sin()) / 2.775;
        assert!((s.front - want).abs() <= 1e-12 * want, "{} {want}", s.front);
        assert!(s.front < a.static_loads(0.0).front * beta.cos(), "uphill unloads the front axle");
    }

    #[test]
    fn transfer_is_m_a_h_over_l() {
        let a = axle();
        for acc in [-9.0, -3.0, 0.0, 2.5] {
            let d = a.dynamic_loads(acc);
            let want = 1800.0 * acc * 0.55 / 2.775;
            assert!((d.rear - want).abs() <= 1e-12 * want.abs().max(1.0), "{acc}");
            assert_eq!(d.front, -d.rear);
            let t = a.loads(acc, 0.0);
            assert!((t.front - (10591.182 - want)).abs() <= 1e-12 * 1e4);
        }
        // Braking at 5 m/s² moves 1783.78 N to the front axle.
        assert!((a.dynamic_loads(-5.0).front - 1783.783783783784).abs() < 1e-9);
        assert_eq!(a.loads(f64::NAN, f64::NAN), a.static_loads(0.0));
    }
}
