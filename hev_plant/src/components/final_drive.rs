//! Final drive (thesis §3.1.7): a rigid axle without inertia, ratio i_FD and efficiency
//! η_FD that is below one when driving and acts as a loss (η > 1 in (3.26)) when the wheels
//! drive the drivetrain.

use hev_data::Driveline;

/// The final drive.
#[derive(Clone, Debug, PartialEq)]
pub struct FinalDrive {
    pub ratio: f64,
    /// η_FD when the drivetrain drives the wheels.
    pub efficiency: f64,
}

impl FinalDrive {
    pub fn from_data(d: &Driveline) -> Self {
        FinalDrive { ratio: d.final_drive_ratio.value, efficiency: d.final_drive_efficiency.value }
    }

    /// Input speed from the two wheel speeds (3.25).
    pub fn input_speed(&self, omega_left: f64, omega_right: f64) -> f64 {
        0.5 * self.ratio * (omega_left + omega_right)
    }

    /// The efficiency factor of (3.26) for an input torque at an input speed: η_FD ≤ 1 when
    /// power flows to the wheels, 1/η_FD > 1 when it flows back.
    pub fn efficiency_factor(&self, torque_in: f64, omega_in: f64) -> f64 {
        if torque_in * omega_in >= 0.0 {
            self.efficiency
        } else {
            1.0 / self.efficiency
        }
    }

    /// Torque on each of the two wheels for an input torque (3.24).
    pub fn wheel_torque(&self, torque_in: f64, omega_in: f64) -> f64 {
        0.5 * self.ratio * torque_in * self.efficiency_factor(torque_in, omega_in)
    }

    /// Power lost in the final drive [W] (≥ 0).
    pub fn loss_power(&self, torque_in: f64, omega_in: f64) -> f64 {
        let p_in = torque_in * omega_in;
        p_in - 2.0 * self.wheel_torque(torque_in, omega_in) * omega_in / self.ratio
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn loss_direction_follows_the_power_flow() {
        let fd = FinalDrive { ratio: 3.42, efficiency: 0.97 };
        assert!((fd.input_speed(10.0, 12.0) - 3.42 * 11.0).abs() < 1e-12);
        let w = 300.0;
        // Driving: each wheel gets ½·i·T·η.
        assert!((fd.wheel_torque(100.0, w) - 0.5 * 3.42 * 100.0 * 0.97).abs() < 1e-12);
        // Back-driven (engine braking / recuperation): the wheels must deliver ½·i·T/η.
        assert!((fd.wheel_torque(-100.0, w) + 0.5 * 3.42 * 100.0 / 0.97).abs() < 1e-12);
        // Both ways the loss is positive: 3 % of the input power driving, 3/97 back-driven.
        assert!((fd.loss_power(100.0, w) - 0.03 * 100.0 * w).abs() < 1e-9);
        assert!((fd.loss_power(-100.0, w) - (1.0 / 0.97 - 1.0) * 100.0 * w).abs() < 1e-9);
    }
}
