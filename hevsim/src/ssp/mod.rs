//! The coupled system as an SSP 1.0 package (System Structure and Parameterization,
//! Modelica Association, 2019): `hev_system.ssp` holds `SystemStructure.ssd` (both FMUs as
//! components, the connections of `data/connections.txt`, the cycle inputs as system
//! connectors, units, a default experiment) and one SSV parameter set per controller layout
//! plus the shipped vehicle data, all under `resources/`.
//!
//! - [`write`]: builds the package from the two FMUs and the connection list (`hev-ssp`,
//!   run by `scripts/build-fmus`); same inputs, same bytes;
//! - [`read`]: opens a package for `hevsim run --ssp FILE [--parameter-set NAME]`,
//!   validating every component, connection and parameter against the FMUs' descriptions.
//!
//! Parameter names in the SSV files are qualified by the component (`hcu.strategy`,
//! `plant.soc_init`): the sets are bound to the system (SSP 1.0 parameter bindings of
//! a system address the connectors of its elements as `element.connector`).

use std::path::Path;

pub mod read;
pub mod write;

/// The package file `scripts/build-fmus` writes to `target/fmu/`.
pub const PACKAGE_FILE: &str = "hev_system.ssp";
/// The system structure description at the package root (SSP 1.0 §4).
pub const SSD_FILE: &str = "SystemStructure.ssd";
/// Name of the system in the SSD.
pub const SYSTEM_NAME: &str = "hev_system";
/// The parameter set of the shipped vehicle data (bound before the layout).
pub const VEHICLE_SET: &str = "vehicle";
/// The layout the SSD binds by default.
pub const DEFAULT_LAYOUT: &str = "initial";
/// The drive cycle the PCS layout plans over, shipped in the package.
pub const PCS_CYCLE: &str = "resources/wltc_3b.csv";

pub const NS_SSD: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
pub const NS_SSC: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
pub const NS_SSV: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";
/// Namespace of libcosim's (Open Simulation Platform) step-size annotation.
pub const NS_OSP: &str = "http://opensimulationplatform.com/SSP/OSPAnnotations";

/// The system inputs, each fed from the drive cycle into one FMU input: (system connector,
/// component name, FMU input). The master's stimulus writes exactly these.
pub const SYSTEM_INPUTS: &[(&str, &str, &str)] =
    &[("v_cycle", "plant", "v_cycle"), ("grade", "plant", "grade"), ("v_limit", "hcu", "v_limit")];

/// System outputs the package exposes (for tools that record only system connectors, such
/// as fmu-manipulation-toolbox's container): (system connector, component, FMU output).
pub const SYSTEM_OUTPUTS: &[(&str, &str, &str)] = &[
    ("v_veh", "plant", "v_veh"),
    ("soc", "plant", "soc"),
    ("fuel_mass", "plant", "fuel_mass"),
    ("distance", "plant", "distance"),
];

pub use crate::layout::Layout;
use crate::layout::{AUTO, ECO, INITIAL, NORMAL, PCS, SPORTY};

/// Every layout, one SSV parameter set each (the same mapping as `hevsim run --strategy N
/// --style S`).
pub const LAYOUTS: &[Layout] = &[INITIAL, ECO, NORMAL, SPORTY, AUTO, PCS];

/// A typed parameter value (SSV 1.0 `ssv:Real` … `ssv:String`).
#[derive(Clone, Debug, PartialEq)]
pub enum SsvValue {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
}

impl SsvValue {
    /// The SSV element name of the type.
    pub fn type_name(&self) -> &'static str {
        match self {
            SsvValue::Real(_) => "Real",
            SsvValue::Integer(_) => "Integer",
            SsvValue::Boolean(_) => "Boolean",
            SsvValue::String(_) => "String",
        }
    }

    /// The value as the `value` attribute writes it (reals round-trip exactly).
    pub fn text(&self) -> String {
        match self {
            SsvValue::Real(x) => format!("{x:?}"),
            SsvValue::Integer(i) => i.to_string(),
            SsvValue::Boolean(b) => b.to_string(),
            SsvValue::String(s) => s.clone(),
        }
    }
}

/// One named parameter set: `(component.variable, value, unit)` in file order.
#[derive(Clone, Debug, PartialEq)]
pub struct ParameterSet {
    pub name: String,
    pub parameters: Vec<(String, SsvValue, Option<String>)>,
}

/// A layout's parameter set. `pcs_cycle_file` names the package's WLTC file
/// (relative to the package root; `hevsim run --ssp` makes it absolute).
pub fn parameter_set(layout: &Layout) -> ParameterSet {
    let mut p = vec![
        ("hcu.strategy".to_owned(), SsvValue::Integer(layout.strategy), None),
        ("hcu.style_mode".to_owned(), SsvValue::Integer(i32::from(layout.style.is_some())), None),
        ("hcu.style_fixed".to_owned(), SsvValue::Real(layout.style.unwrap_or(0.5)), Some("1".to_owned())),
    ];
    if layout.strategy == 2 {
        p.push(("hcu.pcs_cycle_file".to_owned(), SsvValue::String(PCS_CYCLE.to_owned()), None));
    }
    ParameterSet { name: layout.key.to_owned(), parameters: p }
}

/// The layout called `name`.
pub fn layout(name: &str) -> Option<&'static Layout> {
    LAYOUTS.iter().find(|l| l.key == name)
}

/// Path of a parameter set's SSV file inside the package.
pub fn ssv_path(set: &str) -> String {
    format!("resources/{set}.ssv")
}

/// The model description inside an `.fmu` archive.
pub fn fmu_description(path: &Path, bytes: &[u8]) -> Result<crate::model_description::ModelDescription, String> {
    let mut zip = zip::ZipArchive::new(std::io::Cursor::new(bytes))
        .map_err(|e| format!("{}: not a zip archive: {e}", path.display()))?;
    let mut xml = String::new();
    std::io::Read::read_to_string(
        &mut zip
            .by_name("modelDescription.xml")
            .map_err(|e| format!("{}: no modelDescription.xml: {e}", path.display()))?,
        &mut xml,
    )
    .map_err(|e| format!("{}: modelDescription.xml: {e}", path.display()))?;
    crate::model_description::ModelDescription::parse(&xml, &format!("{}/modelDescription.xml", path.display()))
}
