//! `[strategy]`: the rule-based operating strategy of the controller (thesis §3.2, strategy
//! 0 of SPEC §5): the quasistatic pedal map with its hysteresis and SOC variants (Fig.
//! 3.16/3.17), the braking/recuperation strategy (Fig. 3.18), the component controller units
//! (ICE start/stop, battery limits, §3.2.3) and the series-mode eCVT control.
//!
//! The thesis prints none of these numbers; each entry says how it was chosen. The mode
//! map curves are pedal thresholds over vehicle speed:
//!
//! ```toml
//! [strategy.series_pedal_rising_high_soc]    # electric -> series above this pedal
//! x_unit = "m/s"
//! y_unit = "1"
//! ```

use serde::Deserialize;

use crate::tables::Curve;
use crate::{DataError, Quantity};

/// Parameters of the operating strategy.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StrategyParameters {
    /// Below this speed (and with the accelerator released) the vehicle is at a standstill [m/s].
    pub standstill_speed: Quantity,
    /// Pedal changes smaller than this do not count as a pedal movement (rate sign) [1].
    pub pedal_deadband: Quantity,
    /// Brake pedal above which the recuperation mode is selected [1].
    pub brake_pedal_threshold: Quantity,
    /// Below this SOC the low-SOC map (Fig. 3.17) is used [1].
    pub soc_low_map_enter: Quantity,
    /// Above this SOC the high-SOC map (Fig. 3.16) is used again [1].
    pub soc_low_map_exit: Quantity,
    /// Electric → series above this accelerator pedal, rising pedal, high SOC [m/s → 1].
    pub series_pedal_rising_high_soc: Curve,
    /// Series → electric below this accelerator pedal, falling pedal, high SOC [m/s → 1].
    pub series_pedal_falling_high_soc: Curve,
    /// Electric → series, rising pedal, low SOC [m/s → 1].
    pub series_pedal_rising_low_soc: Curve,
    /// Series → electric, falling pedal, low SOC [m/s → 1].
    pub series_pedal_falling_low_soc: Curve,
    /// The initial layout's (strategy 0's) electric → series border at high SOC [m/s → 1];
    /// without it the initial layout uses `series_pedal_rising_high_soc` as strategies 1 and
    /// 2 do. Give both initial-layout borders or neither.
    #[serde(default)]
    pub initial_series_pedal_rising_high_soc: Option<Curve>,
    /// The initial layout's series → electric border at high SOC [m/s → 1].
    #[serde(default)]
    pub initial_series_pedal_falling_high_soc: Option<Curve>,
    /// Parallel mode may be entered from this speed up [m/s].
    pub parallel_speed_enter_min: Quantity,
    /// Parallel mode may be entered up to this speed [m/s].
    pub parallel_speed_enter_max: Quantity,
    /// Parallel mode is left below this speed [m/s].
    pub parallel_speed_exit_min: Quantity,
    /// Parallel mode is left above this speed [m/s].
    pub parallel_speed_exit_max: Quantity,
    /// Parallel mode may be entered with the accelerator between this ... [1]
    pub parallel_pedal_enter_min: Quantity,
    /// ... and this [1].
    pub parallel_pedal_enter_max: Quantity,
    /// Parallel mode is left below this accelerator pedal [1].
    pub parallel_pedal_exit_min: Quantity,
    /// Parallel mode is left above this accelerator pedal [1].
    pub parallel_pedal_exit_max: Quantity,
    /// Parallel mode is entered only while |a| stays below this ("steady" speed) [m/s2].
    pub parallel_accel_max: Quantity,
    /// Recuperation torque at the wheels, constant below the corner speed (Fig. 3.18) [N.m].
    pub recuperation_torque_max: Quantity,
    /// Speed up to which the recuperation torque is constant; above it the torque is limited
    /// by the power recuperation_torque_max · corner speed / r (Fig. 3.18) [m/s].
    pub recuperation_corner_speed: Quantity,
    /// Below this speed the recuperation torque fades linearly to zero [m/s].
    pub recuperation_fade_speed: Quantity,
    /// Above this SOC the permitted charging power tapers linearly to zero at SOC_max [1].
    pub soc_charge_taper: Quantity,
    /// Relative margin kept from the battery's power and current limits [1].
    pub limit_margin: Quantity,
    /// Accelerator pedal of the kickdown switch p_kickdown of (3.64) [1].
    pub kickdown_pedal: Quantity,
    /// The `after(1, sec)` of TC6 (3.69): time in the hysteresis state before it may stop [s].
    pub hysteresis_time: Quantity,
    /// Minimum time the ICE stays off before the mode map may start it again (the TCs and
    /// the SOC guard may start it at once) [s].
    pub ice_min_off_time: Quantity,
    /// At or below this SOC the ICE is forced on (SOC_min guard) [1].
    pub soc_ice_force_on: Quantity,
    /// The forced-on ICE is released above this SOC [1].
    pub soc_ice_force_release: Quantity,
    /// EG torque that motors the ICE during the start routine [N.m].
    pub start_torque: Quantity,
    /// Largest EG generator torque braking the ICE during the stop routine [N.m].
    pub stop_torque: Quantity,
    /// The stop routine ends (ICE off, EG torque 0) below this ICE speed [rad/s].
    pub stop_speed: Quantity,
    /// SOC the series-mode charging power aims at (charge sustaining) [1].
    pub soc_target: Quantity,
    /// Charging power per unit SOC below soc_target [W].
    pub charge_gain: Quantity,
    /// Largest charging power the ICE adds to the traction demand [W].
    pub charge_power_max: Quantity,
    /// Largest battery discharge share of the series demand above soc_target [W].
    pub discharge_support_max: Quantity,
    /// Smallest ICE power while running in series mode [W].
    pub ice_power_min: Quantity,
    /// Time constant of the filter on the generator power demand [s].
    pub power_demand_filter: Quantity,
    /// Number of points of the eCVT target line derived from the BSFC map [1].
    pub ecvt_line_points: Quantity,
    /// Largest rate of the ICE speed reference [rad/s2].
    pub speed_rate_max: Quantity,
    /// EG speed controller: proportional gain [N.m.s/rad].
    pub eg_speed_gain: Quantity,
    /// EG speed controller: integral gain [N.m/rad].
    pub eg_speed_integral_gain: Quantity,
    /// Largest |ICE speed − clutch speed| at which the clutch is closed [rad/s].
    pub clutch_sync_tolerance: Quantity,
    /// Slip below which the clutch counts as locked [rad/s].
    pub clutch_lock_slip: Quantity,
    /// Time the slip must stay below clutch_lock_slip to count as locked [s].
    pub clutch_lock_time: Quantity,
    /// Rule of the initial layout (strategy 0): 0 = the thesis's free eCVT engine (§4.3: the
    /// ICE power request is not bound to the wheel demand, it charges up to the battery's
    /// charge window); 1 = the load-following, charge-sustaining rule (demand plus
    /// `charge_gain`·(`soc_target` − SOC)), a stronger reference [1].
    #[serde(default = "default_initial_layout_rule")]
    pub initial_layout_rule: Quantity,
    /// The free eCVT engine charges up to the battery's charge window less this [W].
    #[serde(default = "default_initial_charge_margin")]
    pub initial_charge_margin: Quantity,
    /// Minimum off time of the mode map's ICE request in the initial layout [s].
    #[serde(default = "default_initial_ice_min_off_time")]
    pub initial_ice_min_off_time: Quantity,
    /// 1 = charge depleting / charge sustaining (CD-CS) for strategy 1: above `soc_target`
    /// the mode map asks for no ICE (electric driving; only TC1, TC5 and the SOC guard run
    /// it), at and below it the charge-sustaining rule; 0 = the mode map at every SOC [1].
    #[serde(default = "default_charge_depleting")]
    pub charge_depleting: Quantity,
}

// Defaults for data files written before issue #12 (the values of data/hev_default.toml).
fn default_initial_layout_rule() -> Quantity {
    Quantity { value: 0.0, unit: "1".into(), source: "default: thesis §4.3 free eCVT engine".into() }
}
fn default_initial_charge_margin() -> Quantity {
    Quantity { value: 10000.0, unit: "W".into(), source: "default: 5 kW of TC6's band (3.69) + 5 kW".into() }
}
fn default_initial_ice_min_off_time() -> Quantity {
    Quantity {
        value: 1.0,
        unit: "s".into(),
        source: "default: thesis §4.3, the ICE state may change every second".into(),
    }
}

fn default_charge_depleting() -> Quantity {
    Quantity { value: 0.0, unit: "1".into(), source: "default: the mode map at every SOC (no charge depleting)".into() }
}

impl StrategyParameters {
    /// Checks units, plausible ranges, sources and the relations between entries; `section`
    /// is the TOML table name.
    pub fn check(&self, section: &str) -> Result<(), DataError> {
        let k = |name: &str| format!("{section}.{name}");
        self.standstill_speed.check(&k("standstill_speed"), "m/s", 0.0, 5.0)?;
        self.pedal_deadband.check(&k("pedal_deadband"), "1", 0.0, 0.1)?;
        self.brake_pedal_threshold.check(&k("brake_pedal_threshold"), "1", 0.0, 0.5)?;
        self.soc_low_map_enter.check(&k("soc_low_map_enter"), "1", 0.0, 1.0)?;
        self.soc_low_map_exit.check(&k("soc_low_map_exit"), "1", 0.0, 1.0)?;
        for (name, c) in [
            ("series_pedal_rising_high_soc", &self.series_pedal_rising_high_soc),
            ("series_pedal_falling_high_soc", &self.series_pedal_falling_high_soc),
            ("series_pedal_rising_low_soc", &self.series_pedal_rising_low_soc),
            ("series_pedal_falling_low_soc", &self.series_pedal_falling_low_soc),
        ] {
            c.check(&k(name), "m/s", "1", 0.0, 1.0)?;
        }
        let initial = match (&self.initial_series_pedal_rising_high_soc, &self.initial_series_pedal_falling_high_soc) {
            (Some(rising), Some(falling)) => {
                rising.check(&k("initial_series_pedal_rising_high_soc"), "m/s", "1", 0.0, 1.0)?;
                falling.check(&k("initial_series_pedal_falling_high_soc"), "m/s", "1", 0.0, 1.0)?;
                Some((rising, falling, "initial_series_pedal_", "high_soc"))
            }
            (None, None) => None,
            (Some(_), None) | (None, Some(_)) => {
                return Err(DataError(format!(
                    "{section}: give both initial_series_pedal_rising_high_soc and \
                     initial_series_pedal_falling_high_soc (the initial layout's high-SOC map) or neither"
                )))
            }
        };
        // Hysteresis: the falling border lies below the rising one everywhere (checked at
        // the breakpoints of both curves; both are piecewise linear).
        for (rising, falling, prefix, variant) in [
            (&self.series_pedal_rising_high_soc, &self.series_pedal_falling_high_soc, "series_pedal_", "high_soc"),
            (&self.series_pedal_rising_low_soc, &self.series_pedal_falling_low_soc, "series_pedal_", "low_soc"),
        ]
        .into_iter()
        .chain(initial)
        {
            for &v in rising.x.iter().chain(falling.x.iter()) {
                if falling.eval(v) >= rising.eval(v) {
                    return Err(DataError(format!(
                        "{section}.{prefix}falling_{variant} ({}) must lie below {section}.{prefix}rising_{variant} ({}) at {v} m/s (hysteresis)",
                        falling.eval(v),
                        rising.eval(v)
                    )));
                }
            }
        }
        for (name, q) in [
            ("parallel_speed_enter_min", &self.parallel_speed_enter_min),
            ("parallel_speed_enter_max", &self.parallel_speed_enter_max),
            ("parallel_speed_exit_min", &self.parallel_speed_exit_min),
            ("parallel_speed_exit_max", &self.parallel_speed_exit_max),
        ] {
            q.check(&k(name), "m/s", 0.0, 100.0)?;
        }
        for (name, q) in [
            ("parallel_pedal_enter_min", &self.parallel_pedal_enter_min),
            ("parallel_pedal_enter_max", &self.parallel_pedal_enter_max),
            ("parallel_pedal_exit_min", &self.parallel_pedal_exit_min),
            ("parallel_pedal_exit_max", &self.parallel_pedal_exit_max),
        ] {
            q.check(&k(name), "1", 0.0, 1.0)?;
        }
        self.parallel_accel_max.check(&k("parallel_accel_max"), "m/s2", 0.0, 10.0)?;
        self.recuperation_torque_max.check(&k("recuperation_torque_max"), "N.m", 0.0, 10000.0)?;
        self.recuperation_corner_speed.check(&k("recuperation_corner_speed"), "m/s", 0.1, 100.0)?;
        self.recuperation_fade_speed.check(&k("recuperation_fade_speed"), "m/s", 0.0, 10.0)?;
        self.soc_charge_taper.check(&k("soc_charge_taper"), "1", 0.0, 1.0)?;
        self.limit_margin.check(&k("limit_margin"), "1", 0.0, 0.2)?;
        self.kickdown_pedal.check(&k("kickdown_pedal"), "1", 0.5, 1.0)?;
        self.hysteresis_time.check(&k("hysteresis_time"), "s", 0.0, 10.0)?;
        self.ice_min_off_time.check(&k("ice_min_off_time"), "s", 0.0, 60.0)?;
        self.soc_ice_force_on.check(&k("soc_ice_force_on"), "1", 0.0, 1.0)?;
        self.soc_ice_force_release.check(&k("soc_ice_force_release"), "1", 0.0, 1.0)?;
        self.start_torque.check(&k("start_torque"), "N.m", 1.0, 500.0)?;
        self.stop_torque.check(&k("stop_torque"), "N.m", 0.0, 500.0)?;
        self.stop_speed.check(&k("stop_speed"), "rad/s", 0.0, 100.0)?;
        self.soc_target.check(&k("soc_target"), "1", 0.0, 1.0)?;
        self.charge_gain.check(&k("charge_gain"), "W", 0.0, 1e7)?;
        self.charge_power_max.check(&k("charge_power_max"), "W", 0.0, 200e3)?;
        self.discharge_support_max.check(&k("discharge_support_max"), "W", 0.0, 200e3)?;
        self.ice_power_min.check(&k("ice_power_min"), "W", 0.0, 100e3)?;
        self.power_demand_filter.check(&k("power_demand_filter"), "s", 0.0, 10.0)?;
        self.ecvt_line_points.check_whole(&k("ecvt_line_points"), "1", 2.0, 2000.0, "a whole number")?;
        self.speed_rate_max.check(&k("speed_rate_max"), "rad/s2", 1.0, 1e5)?;
        self.eg_speed_gain.check(&k("eg_speed_gain"), "N.m.s/rad", 0.0, 1e3)?;
        self.eg_speed_integral_gain.check(&k("eg_speed_integral_gain"), "N.m/rad", 0.0, 1e5)?;
        self.clutch_sync_tolerance.check(&k("clutch_sync_tolerance"), "rad/s", 0.0, 100.0)?;
        self.clutch_lock_slip.check(&k("clutch_lock_slip"), "rad/s", 0.0, 10.0)?;
        self.clutch_lock_time.check(&k("clutch_lock_time"), "s", 0.0, 5.0)?;
        // A 0/1 switch: its unit, its range and a whole number; `meaning` names the two values.
        let switch = |q: &Quantity, name: &str, meaning: &str| q.check_whole(&k(name), "1", 0.0, 1.0, meaning);
        switch(&self.initial_layout_rule, "initial_layout_rule", "0 (free eCVT engine) or 1 (load following)")?;
        self.initial_charge_margin.check(&k("initial_charge_margin"), "W", 0.0, 200e3)?;
        switch(&self.charge_depleting, "charge_depleting", "0 (mode map) or 1 (charge depleting / charge sustaining)")?;
        self.initial_ice_min_off_time.check(&k("initial_ice_min_off_time"), "s", 0.0, 60.0)?;
        let order = |lo: &Quantity, lo_name: &str, hi: &Quantity, hi_name: &str| {
            if lo.value > hi.value {
                Err(DataError(format!(
                    "{section}.{lo_name} {} must not exceed {section}.{hi_name} {}",
                    lo.value, hi.value
                )))
            } else {
                Ok(())
            }
        };
        order(&self.soc_low_map_enter, "soc_low_map_enter", &self.soc_low_map_exit, "soc_low_map_exit")?;
        order(&self.soc_ice_force_on, "soc_ice_force_on", &self.soc_ice_force_release, "soc_ice_force_release")?;
        order(
            &self.parallel_speed_exit_min,
            "parallel_speed_exit_min",
            &self.parallel_speed_enter_min,
            "parallel_speed_enter_min",
        )?;
        order(
            &self.parallel_speed_enter_min,
            "parallel_speed_enter_min",
            &self.parallel_speed_enter_max,
            "parallel_speed_enter_max",
        )?;
        order(
            &self.parallel_speed_enter_max,
            "parallel_speed_enter_max",
            &self.parallel_speed_exit_max,
            "parallel_speed_exit_max",
        )?;
        order(
            &self.parallel_pedal_exit_min,
            "parallel_pedal_exit_min",
            &self.parallel_pedal_enter_min,
            "parallel_pedal_enter_min",
        )?;
        order(
            &self.parallel_pedal_enter_min,
            "parallel_pedal_enter_min",
            &self.parallel_pedal_enter_max,
            "parallel_pedal_enter_max",
        )?;
        order(
            &self.parallel_pedal_enter_max,
            "parallel_pedal_enter_max",
            &self.parallel_pedal_exit_max,
            "parallel_pedal_exit_max",
        )?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use crate::test_support::replace;
    use crate::VehicleData;

    #[test]
    fn default_strategy_loads() {
        let d = VehicleData::default_data().unwrap();
        assert_eq!(d.strategy.hysteresis_time.value, 1.0);
        assert!(d.strategy.soc_ice_force_on.value > d.battery.soc_min.value);
    }

    #[test]
    fn switches_are_0_or_1() {
        let d = VehicleData::default_data().unwrap();
        assert_eq!((d.strategy.initial_layout_rule.value, d.strategy.charge_depleting.value), (0.0, 0.0));
        let e = VehicleData::from_toml(
            &replace("charge_depleting = { value = 0.0,", "charge_depleting = { value = 0.5,"),
            "x.toml",
        )
        .unwrap_err();
        assert_eq!(
            e.0,
            "x.toml: strategy.charge_depleting: 0.5 is not 0 (mode map) or 1 (charge depleting / charge sustaining)"
        );
        // A data file written before issue #12 (no entry): the default 0.
        let old = replace("charge_depleting = { value = 0.0,", "# charge_depleting = { value = 0.0,");
        assert_eq!(VehicleData::from_toml(&old, "x.toml").unwrap().strategy.charge_depleting.value, 0.0);
    }

    /// The initial layout's high-SOC map: optional (a data file written before it gives
    /// both layouts one map), both borders or neither, and with its own hysteresis check.
    #[test]
    fn initial_layout_map_is_optional_paired_and_checked() {
        let d = VehicleData::default_data().unwrap();
        assert!(d.strategy.initial_series_pedal_rising_high_soc.is_some());
        // A table cut out of the file (up to the blank line after it).
        let cut = |s: &str, table: &str| {
            let a = s.find(table).unwrap();
            let b = a + s[a..].find("\n\n").unwrap() + 2;
            format!("{}{}", &s[..a], &s[b..])
        };
        let rising = "[strategy.initial_series_pedal_rising_high_soc]";
        let falling = "[strategy.initial_series_pedal_falling_high_soc]";
        let without = cut(&cut(crate::DEFAULT_TOML, rising), falling);
        let old = VehicleData::from_toml(&without, "x.toml").unwrap();
        assert!(old.strategy.initial_series_pedal_rising_high_soc.is_none());
        assert!(old.strategy.initial_series_pedal_falling_high_soc.is_none());
        for table in [falling, rising] {
            let one = cut(crate::DEFAULT_TOML, table);
            let e = VehicleData::from_toml(&one, "x.toml").unwrap_err();
            assert!(e.0.contains("give both initial_series_pedal_rising_high_soc and"), "{table}: {}", e.0);
        }
        let above_one = replace("y = [1.0, 0.986, 0.493,", "y = [1.2, 0.986, 0.493,");
        let e = VehicleData::from_toml(&above_one, "x.toml").unwrap_err();
        assert!(e.0.contains("strategy.initial_series_pedal_rising_high_soc"), "{}", e.0);
        let crossed = replace("y = [0.9, 0.492, 0.246, 0.164, 0.123,", "y = [0.9, 0.492, 0.246, 0.164, 0.3,");
        let e = VehicleData::from_toml(&crossed, "x.toml").unwrap_err();
        assert_eq!(
            e.0,
            "x.toml: strategy.initial_series_pedal_falling_high_soc (0.3) must lie below \
             strategy.initial_series_pedal_rising_high_soc (0.247) at 10 m/s (hysteresis)"
        );
    }

    #[test]
    fn errors_name_the_key() {
        let e = VehicleData::from_toml(
            &replace("kickdown_pedal = { value = 0.95, unit = \"1\"", "kickdown_pedal = { value = 0.95, unit = \"%\""),
            "x.toml",
        )
        .unwrap_err();
        assert_eq!(e.0, "x.toml: strategy.kickdown_pedal: unit '%' given, '1' expected");
        let e = VehicleData::from_toml(
            &replace("soc_ice_force_on = { value = 0.33", "soc_ice_force_on = { value = 0.4"),
            "x.toml",
        )
        .unwrap_err();
        assert!(e.0.contains("strategy.soc_ice_force_on 0.4 must not exceed strategy.soc_ice_force_release"), "{e}");
        let e =
            VehicleData::from_toml(&replace("y = [0.48, 0.48, 0.33", "y = [0.48, 0.48, 0.65"), "x.toml").unwrap_err();
        assert!(e.0.contains("strategy.series_pedal_falling_high_soc (0.65) must lie below"), "{e}");
    }
}
