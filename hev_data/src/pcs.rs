//! `[pcs]`: the predictive charging strategy (thesis §3.4, SPEC §5 `strategy = 2`): the
//! dynamic-programming problem over a known drive cycle (grid, step, final SOC, penalties)
//! and what the quasistatic model (`hev_pcs`) assumes the ICE delivers while it is on.
//!
//! The thesis gives the grid (N_χ = 64, §3.4.3) and the final SOC (= SOC_min); the rest is
//! designed and each entry says why (docs/pcs.md).

use serde::Deserialize;

use crate::{DataError, Quantity};

/// Parameters of the predictive charging strategy.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pcs {
    /// Number of SOC grid points N_χ in [SOC_min, SOC_max] (`pcs_soc_grid`) [1].
    pub soc_grid: Quantity,
    /// DP step Δt (`pcs_dt`) [s].
    pub dt: Quantity,
    /// Final SOC the schedule must reach (`pcs_soc_final`) [1].
    pub soc_final: Quantity,
    /// The planned final SOC must lie within ± this of `soc_final`, else the problem is
    /// reported infeasible [1].
    pub final_soc_tolerance: Quantity,
    /// Terminal cost g_N (3.84) per unit of |SOC_N − soc_final| [kg of fuel].
    pub final_soc_penalty: Quantity,
    /// Cost Φ (3.84)/(3.85) of an infeasible state/control combination [kg of fuel].
    pub infeasible_penalty: Quantity,
    /// Fuel-equivalent cost of one ICE start (0: no start penalty) [kg].
    pub start_penalty: Quantity,
    /// Time after a start before the generator delivers the power of the ICE's operating
    /// point (start routine and speed ramp): the quasistatic model books the start step's
    /// generator power only for the rest of the step (0: no start transient; > 0 adds the
    /// ICE state as a second DP state) [s].
    pub start_time: Quantity,
    /// Time after a start before the ICE burns the fuel of its operating point: the
    /// quasistatic model books the start step's fuel only for the rest of the step. Shorter
    /// than `start_time`, because the engine burns fuel while it speeds the shaft up to the
    /// engine-speed line before the generator takes its power. Optional; absent (data files
    /// before issue #12's measurement) it is `start_time` [s].
    #[serde(default)]
    pub start_fuel_time: Option<Quantity>,
    /// Charging power the ICE adds to the drive demand while on (eCVT-optimal line) [W].
    pub charge_power: Quantity,
    /// Battery temperature for U_oc(SOC) and R_i(SOC) of (3.101) [degC].
    pub battery_temperature: Quantity,
    /// 0: the thesis's series-only quasistatic model (§3.4.4.2, "combined mode hardly ever
    /// occurs"); 1: with the HCU's parallel mode where its map engages it [1].
    #[serde(default = "default_parallel_mode")]
    pub parallel_mode: Quantity,
}

// Default for data files written before issue #12 (the value of data/hev_default.toml).
fn default_parallel_mode() -> Quantity {
    Quantity { value: 1.0, unit: "1".into(), source: "default: the model with parallel mode (before issue #12)".into() }
}

impl Pcs {
    /// The fuel's start transient [s]: `start_fuel_time`, or `start_time` where the data
    /// file has none.
    pub fn fuel_start_time(&self) -> f64 {
        self.start_fuel_time.as_ref().map_or(self.start_time.value, |t| t.value)
    }

    /// Checks units, plausible ranges and sources; `section` is the TOML table name.
    pub fn check(&self, section: &str) -> Result<(), DataError> {
        let k = |name: &str| format!("{section}.{name}");
        self.soc_grid.check_whole(&k("soc_grid"), "1", 2.0, 65536.0, "a whole number")?;
        self.dt.check(&k("dt"), "s", 0.01, 60.0)?;
        self.soc_final.check(&k("soc_final"), "1", 0.0, 1.0)?;
        self.final_soc_tolerance.check(&k("final_soc_tolerance"), "1", 1e-6, 0.2)?;
        self.final_soc_penalty.check(&k("final_soc_penalty"), "kg", 0.0, 1e6)?;
        self.infeasible_penalty.check(&k("infeasible_penalty"), "kg", 1.0, 1e9)?;
        self.start_penalty.check(&k("start_penalty"), "kg", 0.0, 1.0)?;
        self.start_time.check(&k("start_time"), "s", 0.0, 10.0)?;
        if let Some(t) = &self.start_fuel_time {
            t.check(&k("start_fuel_time"), "s", 0.0, 10.0)?;
        }
        self.charge_power.check(&k("charge_power"), "W", 0.0, 100e3)?;
        self.battery_temperature.check(&k("battery_temperature"), "degC", -40.0, 60.0)?;
        self.parallel_mode.check_whole(&k("parallel_mode"), "1", 0.0, 1.0, "0 or 1")?;
        if self.infeasible_penalty.value <= self.final_soc_penalty.value {
            return Err(DataError(format!(
                "{} {} kg must exceed {} {} kg (an infeasible point must cost more than any final-SOC miss)",
                k("infeasible_penalty"),
                self.infeasible_penalty.value,
                k("final_soc_penalty"),
                self.final_soc_penalty.value
            )));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use crate::test_support::replace;
    use crate::VehicleData;

    #[test]
    fn defaults_follow_the_spec() {
        let p = VehicleData::default_data().unwrap().pcs;
        assert_eq!(p.soc_grid.value, 64.0);
        assert_eq!(p.dt.value, 1.0);
        assert_eq!(p.soc_final.value, 0.3);
        // Not in the SPEC: issue #12's start cost (data file), 2 g per start.
        assert_eq!(p.start_penalty.value, 0.002);
    }

    #[test]
    fn the_fuel_start_transient_is_its_own_or_start_time() {
        let p = VehicleData::default_data().unwrap().pcs;
        assert_eq!(p.fuel_start_time(), p.start_fuel_time.as_ref().unwrap().value);
        assert!(p.fuel_start_time() < p.start_time.value, "fuel flows during the speed ramp");
        let text = crate::DEFAULT_TOML;
        let line = text.lines().find(|l| l.starts_with("start_fuel_time")).unwrap();
        let without = VehicleData::from_toml(&text.replace(line, ""), "x.toml").unwrap().pcs;
        assert_eq!(without.start_fuel_time, None);
        assert_eq!(without.fuel_start_time(), without.start_time.value);
        let e = VehicleData::from_toml(
            &replace("start_fuel_time = { value = 0.84", "start_fuel_time = { value = 11.0"),
            "x.toml",
        )
        .unwrap_err();
        assert!(e.0.contains("pcs.start_fuel_time: 11 s is outside"), "{e}");
    }

    #[test]
    fn errors_name_the_key() {
        let cases = [
            ("soc_grid = { value = 64.0", "soc_grid = { value = 64.5", "pcs.soc_grid: 64.5 is not a whole number"),
            ("soc_grid = { value = 64.0", "soc_grid = { value = 1.0", "pcs.soc_grid: 1 1 is outside"),
            ("dt = { value = 1.0, unit = \"s\"", "dt = { value = 1.0, unit = \"ms\"", "pcs.dt: unit 'ms' given"),
            (
                "infeasible_penalty = { value = 1000.0",
                "infeasible_penalty = { value = 5.0",
                "must exceed pcs.final_soc_penalty",
            ),
            ("charge_power = { value = 20000.0", "charge_power = { value = -1.0", "pcs.charge_power: -1 W is outside"),
        ];
        for (from, to, msg) in cases {
            let e = VehicleData::from_toml(&replace(from, to), "x.toml").unwrap_err();
            assert!(e.0.contains(msg), "{to}: {e}");
        }
    }
}
