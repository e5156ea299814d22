//! Summation gear (thesis §3.1.6, Fig. 3.8): two input shafts — the traction machine EM and
//! the clutch output of the ICE path — on one output shaft, with the inertias of all three
//! shafts.

use hev_data::Driveline;

/// The summation gear.
#[derive(Clone, Debug, PartialEq)]
pub struct SummationGear {
    /// i_1: EM input shaft : output shaft.
    pub ratio_em: f64,
    /// i_2: clutch-side input shaft : output shaft.
    pub ratio_ice: f64,
    pub inertia_input_em: f64,
    pub inertia_input_ice: f64,
    pub inertia_output: f64,
    /// η_GBX when power flows from the inputs to the output.
    pub efficiency: f64,
}

impl SummationGear {
    pub fn from_data(d: &Driveline) -> Self {
        SummationGear {
            ratio_em: d.em_ratio.value,
            ratio_ice: d.ice_ratio.value,
            inertia_input_em: d.inertia_input_em.value,
            inertia_input_ice: d.inertia_input_ice.value,
            inertia_output: d.inertia_output.value,
            efficiency: d.gearbox_efficiency.value,
        }
    }

    /// Input shaft speeds (ω_in,1, ω_in,2) for an output speed, (3.22)–(3.23).
    pub fn input_speeds(&self, omega_out: f64) -> (f64, f64) {
        (omega_out * self.ratio_em, omega_out * self.ratio_ice)
    }

    /// The gear's own inertia reflected to the output shaft,
    /// Θ_in,1·i_1² + Θ_in,2·i_2² + Θ_out, the bracket of (3.21).
    pub fn reflected_inertia(&self) -> f64 {
        self.inertia_input_em * self.ratio_em.powi(2)
            + self.inertia_input_ice * self.ratio_ice.powi(2)
            + self.inertia_output
    }

    /// A torque on an input shaft as it arrives at the output shaft: `t·i·η` when it drives
    /// the output, `t·i/η` when the output drives it back (the loss always opposes the power
    /// flow).
    pub fn transmitted(&self, torque_in: f64, ratio: f64, omega_in: f64) -> f64 {
        let t = torque_in * ratio;
        if torque_in * omega_in >= 0.0 {
            t * self.efficiency
        } else {
            t / self.efficiency
        }
    }

    /// Output torque (3.21) with the gear efficiency applied to each input path.
    pub fn output_torque(&self, t_in_em: f64, t_in_ice: f64, omega_out: f64, domega_out: f64) -> f64 {
        let (w_em, w_ice) = self.input_speeds(omega_out);
        self.transmitted(t_in_em, self.ratio_em, w_em) + self.transmitted(t_in_ice, self.ratio_ice, w_ice)
            - domega_out * self.reflected_inertia()
    }

    /// Power lost in the gear for input torques at an output speed [W] (≥ 0).
    pub fn loss_power(&self, t_in_em: f64, t_in_ice: f64, omega_out: f64) -> f64 {
        let (w_em, w_ice) = self.input_speeds(omega_out);
        let p_in = t_in_em * w_em + t_in_ice * w_ice;
        let p_out = (self.transmitted(t_in_em, self.ratio_em, w_em)
            + self.transmitted(t_in_ice, self.ratio_ice, w_ice))
            * omega_out;
        p_in - p_out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gear() -> SummationGear {
        SummationGear::from_data(&hev_data::VehicleData::default_data().unwrap().driveline)
    }

    #[test]
    fn reflected_inertia_is_the_sum_of_squared_ratios() {
        let g = SummationGear {
            ratio_em: 2.0,
            ratio_ice: 0.5,
            inertia_input_em: 0.1,
            inertia_input_ice: 0.4,
            inertia_output: 0.3,
            efficiency: 1.0,
        };
        // 0.1·4 + 0.4·0.25 + 0.3 = 0.8 kg·m² (hand calculation)
        assert!((g.reflected_inertia() - 0.8).abs() < 1e-15);
        // (3.21) with no acceleration: T_out = T1·i1 + T2·i2
        assert!((g.output_torque(10.0, 20.0, 5.0, 0.0) - 30.0).abs() < 1e-12);
        // accelerating the gear itself costs Θ_red·dω
        assert!((g.output_torque(0.0, 0.0, 5.0, 2.0) + 1.6).abs() < 1e-12);
        assert_eq!(g.input_speeds(10.0), (20.0, 5.0));
    }

    #[test]
    fn losses_oppose_the_power_flow() {
        let g = gear();
        let w = 100.0;
        // Driving: less torque arrives than i·T.
        assert!(g.transmitted(100.0, g.ratio_em, w * g.ratio_em) < 100.0 * g.ratio_em);
        // Recuperating: the wheels must supply more than i·|T| to turn the EM as a generator.
        assert!(g.transmitted(-100.0, g.ratio_em, w * g.ratio_em) < -100.0 * g.ratio_em);
        for t in [-100.0, 100.0] {
            let loss = g.loss_power(t, 0.0, w);
            let expected = (t * g.ratio_em * w).abs() * (1.0 - g.efficiency) / if t > 0.0 { 1.0 } else { g.efficiency };
            assert!(loss > 0.0 && (loss - expected).abs() < 1e-9, "{t}: {loss} vs {expected}");
        }
    }
}
