//! Braking and recuperation strategy (thesis §3.2.2, Fig. 3.18).
//!
//! The brake pedal b ∈ [0, 1] asks for the total wheel brake torque
//! T_B = b · `brake_torque_at_full_pedal` (the plant's driver inverts this scale). The
//! traction machine recuperates up to T_rec(v): constant (`recuperation_torque_max`) below
//! the corner speed (50 km/h), above it limited by the maximum recuperation power
//! P_rec = T_rec,max · v_corner / r, i.e. T_rec = P_rec · r / v; below
//! `recuperation_fade_speed` it fades linearly to zero so that the friction brake stops and
//! holds the car. The recuperation torque is further limited by the EM's generator torque
//! and by the battery's charge limits (P_lim,chg, I_lim,chg, SOC_max): the caller passes the
//! most negative EM torque those permit. The friction brakes take the rest.

use hev_data::VehicleData;

use crate::finite_or;

/// Parameters of the braking strategy.
#[derive(Clone, Debug, PartialEq)]
pub struct Braking {
    /// Wheel torque at brake pedal 1 [N·m].
    pub torque_at_full_pedal: f64,
    /// Recuperation wheel torque below the corner speed [N·m].
    pub recuperation_torque_max: f64,
    /// Corner speed of the recuperation limit [m/s].
    pub corner_speed: f64,
    /// Fade-out speed [m/s].
    pub fade_speed: f64,
    /// EM : wheel speed ratio i_EM · i_FD.
    pub em_to_wheel: f64,
    /// Gear × final-drive efficiency: a generating EM torque T brakes the wheels with
    /// |T| · i / η (the back-driven gears lose torque, thesis (3.26)).
    pub efficiency: f64,
}

/// How a brake demand is split.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BrakeSplit {
    /// Total demanded wheel brake torque [N·m] (≥ 0).
    pub total: f64,
    /// EM torque demand at the EM shaft [N·m] (≤ 0, generating).
    pub em_torque: f64,
    /// Wheel brake torque of the EM [N·m] (≥ 0).
    pub recuperation: f64,
    /// Friction brake torque at the wheels [N·m] (≥ 0).
    pub friction: f64,
}

impl Braking {
    pub fn from_data(data: &VehicleData) -> Self {
        let s = &data.strategy;
        let d = &data.driveline;
        Braking {
            torque_at_full_pedal: data.driver.brake_torque_at_full_pedal.value,
            recuperation_torque_max: s.recuperation_torque_max.value,
            corner_speed: s.recuperation_corner_speed.value,
            fade_speed: s.recuperation_fade_speed.value,
            em_to_wheel: d.em_to_wheel_ratio(),
            efficiency: d.gearbox_efficiency.value * d.final_drive_efficiency.value,
        }
    }

    /// Total wheel brake torque for the brake pedal [N·m].
    pub fn total_torque(&self, pedal: f64) -> f64 {
        finite_or(pedal, 0.0).clamp(0.0, 1.0) * self.torque_at_full_pedal
    }

    /// Recuperation wheel-torque limit of Fig. 3.18 at vehicle speed `v` [N·m].
    pub fn recuperation_limit(&self, v: f64) -> f64 {
        let v = finite_or(v, 0.0).abs();
        let base = if v <= self.corner_speed {
            self.recuperation_torque_max
        } else {
            self.recuperation_torque_max * self.corner_speed / v
        };
        if v < self.fade_speed {
            base * v / self.fade_speed
        } else {
            base
        }
    }

    /// Wheel brake torque of a generating EM torque `em_torque` (≤ 0) [N·m].
    pub fn wheel_torque_of_em(&self, em_torque: f64) -> f64 {
        (-em_torque).max(0.0) * self.em_to_wheel / self.efficiency
    }

    /// Splits the brake pedal's demand at speed `v`; `em_torque_min` (≤ 0) is the most
    /// negative EM torque the machine and the battery's charge limits permit now.
    pub fn split(&self, pedal: f64, v: f64, em_torque_min: f64) -> BrakeSplit {
        let total = self.total_torque(pedal);
        let wanted = total.min(self.recuperation_limit(v));
        let em_floor = finite_or(em_torque_min, 0.0).min(0.0);
        let em_torque = (-wanted * self.efficiency / self.em_to_wheel).max(em_floor);
        let recuperation = self.wheel_torque_of_em(em_torque).min(total);
        BrakeSplit { total, em_torque, recuperation, friction: (total - recuperation).max(0.0) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recuperation_is_constant_below_50_kmh_then_power_limited() {
        let b = Braking::from_data(&crate::default_data());
        for v in [2.0, 5.0, 10.0, 13.889] {
            assert_eq!(b.recuperation_limit(v), 1000.0, "{v}");
        }
        // Above: constant power = 1000 N.m · ω_wheel(50 km/h).
        let p = 1000.0 * 13.889;
        for v in [15.0, 20.0, 30.0, 40.0] {
            assert!((b.recuperation_limit(v) * v - p).abs() < 1e-9, "{v}");
        }
        // Fade below 1 m/s.
        assert!((b.recuperation_limit(0.5) - 500.0).abs() < 1e-9);
        assert_eq!(b.recuperation_limit(0.0), 0.0);
    }

    #[test]
    fn split_adds_up_and_respects_the_em_floor() {
        let b = Braking::from_data(&crate::default_data());
        for &pedal in &[0.0, 0.05, 0.1, 0.2, 0.5, 1.0] {
            for &v in &[0.0, 0.5, 5.0, 13.0, 20.0, 35.0] {
                for &floor in &[0.0, -20.0, -100.0, -307.0] {
                    let s = b.split(pedal, v, floor);
                    assert!((s.recuperation + s.friction - s.total).abs() < 1e-9);
                    assert!(s.friction >= 0.0 && s.recuperation >= 0.0 && s.em_torque <= 0.0);
                    assert!(s.em_torque >= floor - 1e-12);
                    assert!(s.recuperation <= b.recuperation_limit(v) + 1e-9);
                    assert!((s.recuperation - b.wheel_torque_of_em(s.em_torque)).abs() < 1e-9);
                }
            }
        }
        // Light braking at 10 m/s: all recuperated.
        let s = b.split(0.1, 10.0, -307.0);
        assert!((s.recuperation - 600.0).abs() < 1e-9 && s.friction.abs() < 1e-9);
        // Hard braking: recuperation at its limit, the rest friction.
        let s = b.split(0.5, 10.0, -307.0);
        assert!((s.recuperation - 1000.0).abs() < 1e-9 && (s.friction - 2000.0).abs() < 1e-9);
        // Battery full (floor 0): all friction.
        let s = b.split(0.5, 10.0, 0.0);
        assert_eq!((s.recuperation, s.friction), (0.0, 3000.0));
    }
}
