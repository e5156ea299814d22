//! The vehicle data file: one TOML file holding every parameter of the plant and the
//! controller, each entry with its value, its unit and its source.
//!
//! ```toml
//! [vehicle]
//! mass = { value = 1800.0, unit = "kg", source = "Honda: curb mass 1,724 kg + 75 kg driver" }
//! ```
//!
//! Loading checks that every key is present, that no unknown key is there, that each unit
//! is the one the key is documented with, and that each value lies in its plausible range;
//! every error names the file and the key (`battery.capacity: unit 'kWh' given, 'A.h'
//! expected`). The default file is `data/hev_default.toml`, shipped in both FMUs'
//! `resources/`.

pub mod battery;
pub mod chassis;
pub mod driveability;
pub mod driveline;
pub mod driver;
pub mod engine;
pub mod lag;
pub mod machine;
pub mod overrides;
pub mod pcs;
pub mod strategy;
pub mod tables;
#[cfg(test)]
mod test_support;
pub mod tyre;
pub mod vehicle;

pub use battery::Battery;
pub use chassis::Chassis;
pub use driveability::Driveability;
pub use driveline::Driveline;
pub use driver::Driver;
pub use engine::{Engine, Fuel};
pub use machine::ElectricMachine;
pub use pcs::Pcs;
pub use strategy::StrategyParameters;
pub use tyre::Tyre;
pub use vehicle::Vehicle;

use std::path::Path;

use serde::Deserialize;

/// One documented scalar: value, unit, and where the number comes from.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Quantity {
    pub value: f64,
    pub unit: String,
    /// A public source, or "assumption: <one-line reason>".
    pub source: String,
}

impl Quantity {
    /// Checks the unit, that the value is finite and within `[min, max]`, and that a source
    /// is given; errors name `key`.
    pub fn check(&self, key: &str, unit: &str, min: f64, max: f64) -> Result<(), DataError> {
        overrides::record_range(key, min, max);
        if self.unit != unit {
            return Err(DataError(format!("{key}: unit '{}' given, '{unit}' expected", self.unit)));
        }
        if !self.value.is_finite() || self.value < min || self.value > max {
            return Err(DataError(format!(
                "{key}: {} {} is outside the plausible range [{min}, {max}] {unit}",
                self.value, self.unit
            )));
        }
        if self.source.trim().is_empty() {
            return Err(DataError(format!("{key}: no source given (a reference, or 'assumption: <reason>')")));
        }
        Ok(())
    }

    /// [`Self::check`], and that the value is a whole number (a count or a switch); `what`
    /// names the allowed values in the error ("a whole number", "0 or 1").
    pub fn check_whole(&self, key: &str, unit: &str, min: f64, max: f64, what: &str) -> Result<(), DataError> {
        self.check(key, unit, min, max)?;
        if self.value.fract() != 0.0 {
            return Err(DataError(format!("{key}: {} is not {what}", self.value)));
        }
        Ok(())
    }
}

/// The whole data file.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleData {
    /// A one-line name of the data set.
    pub name: String,
    pub vehicle: Vehicle,
    pub battery: Battery,
    /// Traction machine EMG_II (EM).
    pub traction_machine: ElectricMachine,
    /// Generator machine EMG_I (EG), coupled to the ICE.
    pub generator_machine: ElectricMachine,
    pub engine: Engine,
    pub fuel: Fuel,
    pub driveline: Driveline,
    pub tyre: Tyre,
    pub chassis: Chassis,
    pub driver: Driver,
    /// The controller's rule-based operating strategy (thesis §3.2).
    pub strategy: StrategyParameters,
    /// The predictive charging strategy (thesis §3.4).
    pub pcs: Pcs,
    /// The driveability controller (thesis §3.3).
    pub driveability: Driveability,
}

/// The default communication step of the FMUs and the master [s]: 1 ms (SPEC §10).
/// The FMUs' default experiments, the master's configuration and the step for which the
/// controller precomputes its lag factors use it (the plant's internal step is its own
/// parameter, `h_internal`).
pub const DEFAULT_STEP: f64 = 1e-3;

/// File name of the default data set in `data/` and in each FMU's `resources/`.
pub const DEFAULT_FILE_NAME: &str = "hev_default.toml";

/// The default data set as shipped, compiled in for tests and tools.
pub const DEFAULT_TOML: &str = include_str!("../../data/hev_default.toml");

/// What is wrong with a data file (the message names the file, the key and the rule).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct DataError(pub String);

impl VehicleData {
    /// Parses and checks a data file's text; `origin` names it in error messages.
    pub fn from_toml(text: &str, origin: &str) -> Result<Self, DataError> {
        let data: VehicleData = toml::from_str(text).map_err(|e| {
            let line = e.span().and_then(|span| text.get(..span.start)).map(|before| before.matches('\n').count() + 1);
            match line {
                Some(line) => DataError(format!("{origin}:{line}: {}", e.message())),
                None => DataError(format!("{origin}: {}", e.message())),
            }
        })?;
        data.check(origin)?;
        Ok(data)
    }

    /// Reads and checks a data file.
    pub fn from_file(path: &Path) -> Result<Self, DataError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| DataError(format!("cannot read vehicle data file {}: {e}", path.display())))?;
        Self::from_toml(&text, &path.display().to_string())
    }

    /// The default data set (compiled in).
    pub fn default_data() -> Result<Self, DataError> {
        Self::from_toml(DEFAULT_TOML, DEFAULT_FILE_NAME)
    }

    /// Checks every section: units, ranges, sources and the relations between entries.
    pub fn check(&self, origin: &str) -> Result<(), DataError> {
        let in_file = |e: DataError| DataError(format!("{origin}: {}", e.0));
        self.vehicle.check("vehicle").map_err(in_file)?;
        self.battery.check("battery").map_err(in_file)?;
        self.traction_machine.check("traction_machine").map_err(in_file)?;
        self.generator_machine.check("generator_machine").map_err(in_file)?;
        self.engine.check("engine").map_err(in_file)?;
        self.fuel.check("fuel").map_err(in_file)?;
        self.driveline.check("driveline").map_err(in_file)?;
        self.tyre.check("tyre").map_err(in_file)?;
        self.chassis.check("chassis").map_err(in_file)?;
        self.driver.check("driver").map_err(in_file)?;
        self.strategy.check("strategy").map_err(in_file)?;
        self.pcs.check("pcs").map_err(in_file)?;
        self.driveability.check("driveability").map_err(in_file)?;
        Ok(())
    }

    /// Nominal pack voltage [V].
    pub fn battery_voltage_nominal(&self) -> f64 {
        self.battery.cells_series.value * self.battery.cell_voltage_nominal.value
    }

    /// Nominal pack energy [J].
    pub fn battery_energy_nominal(&self) -> f64 {
        self.battery_voltage_nominal() * self.battery.capacity.value * 3600.0
    }
}

/// The data set an FMU uses: the file `param_file` if it is not empty (a path, absolute or
/// relative to the working directory of the importing process), else the default file at
/// `default_path` (the FMU's resources), which may be unavailable for the reason given.
pub fn load_for_fmu(
    param_file: &str,
    default_path: Result<std::path::PathBuf, String>,
) -> Result<VehicleData, DataError> {
    if param_file.is_empty() {
        let path = default_path.map_err(|why| DataError(format!("param_file is empty and {why}")))?;
        VehicleData::from_file(&path)
    } else {
        VehicleData::from_file(Path::new(param_file)).map_err(|e| DataError(format!("param_file: {e}")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_data_loads_and_matches_the_spec() {
        let d = VehicleData::default_data().unwrap();
        // SPEC §6 / thesis Table 3.1.
        assert_eq!(d.battery.power_charge_max.value, -50e3);
        assert_eq!(d.battery.power_discharge_max.value, 80e3);
        assert_eq!(d.battery.current_charge_max.value, -148.0);
        assert_eq!(d.battery.current_discharge_max.value, 300.0);
        assert_eq!((d.battery.soc_min.value, d.battery.soc_max.value), (0.3, 0.95));
        assert_eq!(d.traction_machine.power_max.value, 124e3);
        assert_eq!(d.traction_machine.torque_max.value, 307.0);
        // Pack energy 6.7 kWh within 1 %.
        let kwh = d.battery_energy_nominal() / 3.6e6;
        assert!((kwh - 6.7).abs() < 0.067, "{kwh} kWh");
        // 80 kW at <= 300 A needs >= 267 V: the nominal pack voltage must clear it.
        assert!(d.battery_voltage_nominal() * 300.0 > 80e3);
        // Corner speed of the traction machine = P / T, about 3860 rpm.
        let corner_rpm = d.traction_machine.power_max.value / d.traction_machine.torque_max.value * 60.0
            / (2.0 * std::f64::consts::PI);
        assert!((corner_rpm - 3860.0).abs() < 20.0, "{corner_rpm}");
    }

    use crate::test_support::replace;

    #[test]
    fn wrong_unit_names_key() {
        let text = replace("unit = \"A.h\"", "unit = \"mAh\"");
        let e = VehicleData::from_toml(&text, "x.toml").unwrap_err();
        assert_eq!(e.0, "x.toml: battery.capacity: unit 'mAh' given, 'A.h' expected");
    }

    #[test]
    fn out_of_range_names_key() {
        let text = replace("value = 124000.0", "value = 124.0");
        let e = VehicleData::from_toml(&text, "x.toml").unwrap_err();
        assert!(e.0.contains("traction_machine.power_max: 124 W is outside"), "{e}");
    }

    #[test]
    fn missing_and_unknown_keys_are_named() {
        let lines: Vec<&str> = DEFAULT_TOML.lines().filter(|l| !l.starts_with("wheelbase")).collect();
        let e = VehicleData::from_toml(&lines.join("\n"), "x.toml").unwrap_err();
        assert!(e.0.contains("missing field `wheelbase`"), "{e}");
        assert!(e.0.starts_with("x.toml:"), "{e}");
        let text = replace("[fuel]", "[fuel]\noctane = { value = 95.0, unit = \"1\", source = \"x\" }");
        let e = VehicleData::from_toml(&text, "x.toml").unwrap_err();
        assert!(e.0.contains("unknown field `octane`"), "{e}");
    }

    #[test]
    fn malformed_file_is_an_error_not_a_panic() {
        for text in ["", "[vehicle", "name = 3", "\u{0}\u{1}"] {
            assert!(VehicleData::from_toml(text, "x.toml").is_err(), "{text:?}");
        }
        let e = VehicleData::from_file(Path::new("/nonexistent/hev.toml")).unwrap_err();
        assert!(e.0.contains("cannot read vehicle data file /nonexistent/hev.toml"));
    }

    #[test]
    fn relations_are_checked() {
        let text = replace("soc_min = { value = 0.3", "soc_min = { value = 0.96");
        let e = VehicleData::from_toml(&text, "x.toml").unwrap_err();
        assert!(e.0.contains("battery.soc_min 0.96 must be below"), "{e}");
    }
}
