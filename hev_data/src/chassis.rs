//! `[chassis]`: axle-load geometry and the hub-pitch model (thesis (3.33)–(3.37), (3.51)–(3.63)).
//!
//! Mass, wheelbase, dynamic radius and g are in `[vehicle]`. Suspension, damper and tyre
//! rates are per wheel (one side of an axle, as in the thesis); unsprung masses are per
//! axle (both sides, the thesis's m_f, m_r). The sprung body's mass is what remains of the
//! vehicle mass after the unsprung masses and the seat mass.

use serde::Deserialize;

use crate::{DataError, Quantity};

/// Parameters of the `chassis` section.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Chassis {
    /// Share of the static weight on the front axle (flat road), = l_r/l [1].
    pub front_axle_load_share: Quantity,
    /// Height of the vehicle's centre of gravity above the road, h_COG [m].
    pub cog_height: Quantity,
    /// Unsprung mass of the front axle (both sides), m_f [kg].
    pub unsprung_mass_front: Quantity,
    /// Unsprung mass of the rear axle (both sides), m_r [kg].
    pub unsprung_mass_rear: Quantity,
    /// Pitch inertia Θ_c of the sprung body about its own centre of gravity (seat mass
    /// excluded) [kg.m2].
    pub pitch_inertia: Quantity,
    /// Linear rate c_f,0 of one front suspension spring, at the wheel (3.62) [N/m].
    pub spring_rate_front: Quantity,
    /// Linear rate c_r,0 of one rear suspension spring, at the wheel (3.62) [N/m].
    pub spring_rate_rear: Quantity,
    /// Travel z_ap = −z_am from the static position up to which the spring is linear (3.62) [m].
    pub spring_linear_travel: Quantity,
    /// Travel z_dp = −z_dm at which the spring rate has doubled (3.62) [m].
    pub spring_double_rate_travel: Quantity,
    /// Low-speed damping coefficient d_f,0 of one front damper, at the wheel (3.63) [N.s/m].
    pub damper_front: Quantity,
    /// Low-speed damping coefficient d_r,0 of one rear damper, at the wheel (3.63) [N.s/m].
    pub damper_rear: Quantity,
    /// Damper degression p_c = p_r (3.63) [s/m].
    pub damper_degression: Quantity,
    /// Vertical stiffness c_Tire of one tyre (3.56) [N/m].
    pub tyre_vertical_stiffness: Quantity,
    /// Share of the pitch moment reacted by the suspension linkage (lumped anti-dive /
    /// anti-lift / anti-squat) instead of the springs [1].
    pub anti_pitch: Quantity,
    /// Seat mass m_s: the occupant mass carried by the seat cushion [kg].
    pub seat_mass: Quantity,
    /// Longitudinal position l_s of the seat relative to the vehicle's centre of gravity,
    /// positive forward [m].
    pub seat_position: Quantity,
    /// Height of the seat mass above the road [m].
    pub seat_height: Quantity,
    /// Vertical stiffness of the seat cushion [N/m].
    pub seat_stiffness: Quantity,
    /// Vertical damping of the seat cushion [N.s/m].
    pub seat_damping: Quantity,
}

impl Chassis {
    /// Checks units, plausible ranges and sources; `section` is the TOML table name.
    ///
    /// The mass ranges keep unsprung + seat masses ≤ 420 kg, below the smallest vehicle mass
    /// `[vehicle]` accepts (500 kg), so the sprung body always has a positive mass.
    pub fn check(&self, section: &str) -> Result<(), DataError> {
        let k = |name: &str| format!("{section}.{name}");
        self.front_axle_load_share.check(&k("front_axle_load_share"), "1", 0.3, 0.75)?;
        self.cog_height.check(&k("cog_height"), "m", 0.3, 1.5)?;
        self.unsprung_mass_front.check(&k("unsprung_mass_front"), "kg", 10.0, 150.0)?;
        self.unsprung_mass_rear.check(&k("unsprung_mass_rear"), "kg", 10.0, 150.0)?;
        self.pitch_inertia.check(&k("pitch_inertia"), "kg.m2", 200.0, 20000.0)?;
        self.spring_rate_front.check(&k("spring_rate_front"), "N/m", 5e3, 3e5)?;
        self.spring_rate_rear.check(&k("spring_rate_rear"), "N/m", 5e3, 3e5)?;
        self.spring_linear_travel.check(&k("spring_linear_travel"), "m", 0.0, 0.2)?;
        self.spring_double_rate_travel.check(&k("spring_double_rate_travel"), "m", 0.005, 0.3)?;
        self.damper_front.check(&k("damper_front"), "N.s/m", 100.0, 2e4)?;
        self.damper_rear.check(&k("damper_rear"), "N.s/m", 100.0, 2e4)?;
        self.damper_degression.check(&k("damper_degression"), "s/m", 0.0, 20.0)?;
        self.tyre_vertical_stiffness.check(&k("tyre_vertical_stiffness"), "N/m", 5e4, 1e6)?;
        self.anti_pitch.check(&k("anti_pitch"), "1", 0.0, 0.95)?;
        self.seat_mass.check(&k("seat_mass"), "kg", 10.0, 120.0)?;
        self.seat_position.check(&k("seat_position"), "m", -2.0, 2.0)?;
        self.seat_height.check(&k("seat_height"), "m", 0.2, 1.5)?;
        self.seat_stiffness.check(&k("seat_stiffness"), "N/m", 1e3, 5e5)?;
        self.seat_damping.check(&k("seat_damping"), "N.s/m", 10.0, 2e4)?;
        if self.spring_double_rate_travel.value <= self.spring_linear_travel.value {
            return Err(DataError(format!(
                "{section}.spring_double_rate_travel {} must exceed {section}.spring_linear_travel {}",
                self.spring_double_rate_travel.value, self.spring_linear_travel.value
            )));
        }
        Ok(())
    }

    /// Distances l_f (front axle) and l_r (rear axle) of the vehicle's centre of gravity
    /// from the axles for a wheelbase l: l_r = share·l, l_f = l − l_r [m].
    pub fn axle_distances(&self, wheelbase: f64) -> (f64, f64) {
        let l_r = self.front_axle_load_share.value * wheelbase;
        (wheelbase - l_r, l_r)
    }
}

#[cfg(test)]
mod tests {
    use crate::test_support::replace;
    use crate::VehicleData;

    #[test]
    fn default_geometry_from_wheelbase_and_share() {
        let d = VehicleData::default_data().unwrap();
        let (l_f, l_r) = d.chassis.axle_distances(d.vehicle.wheelbase.value);
        // 0.6 x 2.775 m = 1.665 m; 2.775 - 1.665 = 1.110 m.
        assert!((l_r - 1.665).abs() < 1e-12 && (l_f - 1.11).abs() < 1e-12, "{l_f} {l_r}");
        assert!((l_f + l_r - 2.775).abs() < 1e-12);
    }

    #[test]
    fn travel_order_is_checked() {
        let text = replace("spring_double_rate_travel = { value = 0.07", "spring_double_rate_travel = { value = 0.03");
        let e = VehicleData::from_toml(&text, "x.toml").unwrap_err();
        assert!(
            e.0.contains("chassis.spring_double_rate_travel 0.03 must exceed chassis.spring_linear_travel 0.04"),
            "{e}"
        );
    }

    #[test]
    fn out_of_range_names_key() {
        let text = replace("anti_pitch = { value = 0.6", "anti_pitch = { value = 1.0");
        let e = VehicleData::from_toml(&text, "x.toml").unwrap_err();
        assert!(e.0.contains("chassis.anti_pitch: 1 1 is outside"), "{e}");
        let text = replace(
            "damper_degression = { value = 1.5, unit = \"s/m\"",
            "damper_degression = { value = 1.5, unit = \"1\"",
        );
        let e = VehicleData::from_toml(&text, "x.toml").unwrap_err();
        assert!(e.0.contains("chassis.damper_degression: unit '1' given, 's/m' expected"), "{e}");
    }
}
