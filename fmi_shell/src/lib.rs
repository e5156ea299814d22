//! A generic FMI 2.0 co-simulation shell.
//!
//! A model is plain Rust implementing [`Model`]: a static variable table ([`FmuInfo`]), a
//! `configure` step that builds the model from its parameters (and data files), an
//! `initialize` that computes the initial state and outputs, and a `do_step`. The shell does
//! everything FMI: the C ABI ([`export_fmu!`]), the call-sequence state machine, value
//! references and type/causality checks, logging through the importer's callback, FMU state
//! get/set/serialise, resource-location URIs, and the generated `modelDescription.xml`
//! ([`description`]) and documentation.
//!
//! Layering, as in the Modelica Reference-FMUs: [`ffi`] is the thin C layer (null checks,
//! string conversion, `catch_unwind`); [`instance::Instance`] is the safe state machine that
//! unit tests drive directly; the model knows nothing of FMI.
//!
//! The same model is also served as FMI 3.0 co-simulation ([`fmi3`], `export_fmi3!`): the
//! same instance, variable table and FMU states behind the `fmi3…` C API.

pub mod description;
pub mod ffi;
pub mod fmi3;
pub mod instance;
pub mod logger;
pub mod package;
pub mod state;
pub mod units;
pub mod uri;
pub mod variables;

use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use serde::Serialize;

pub use logger::{Category, Logger, Status};
pub use variables::{
    boolean_var, integer_var, real_var, string_var, BooleanVar, Causality, Initial, IntegerVar, Kind, RealVar, Start,
    StringVar, Values, Variability, Variable,
};

/// Static facts about an FMU: identity, capabilities the shell provides, and its variables.
#[derive(Clone, Copy, Debug)]
pub struct FmuInfo {
    /// `modelIdentifier`: the binary's file name and the FMU's archive name.
    pub model_identifier: &'static str,
    pub model_name: &'static str,
    pub description: &'static str,
    pub version: &'static str,
    pub author: &'static str,
    pub license: &'static str,
    /// The variable table; the value reference of a variable is its index here.
    pub variables: &'static [Variable],
    /// `<DefaultExperiment>`: start, stop, step size [s].
    pub default_experiment: (f64, f64, f64),
    /// Files of the FMU's `resources/` folder: (name in the archive, path relative to the
    /// workspace root when packaging).
    pub resources: &'static [(&'static str, &'static str)],
    /// Extra HTML for `documentation/index.html` (what the model computes, its status).
    pub documentation_html: &'static str,
}

#[cfg(test)]
impl FmuInfo {
    /// The identity of the shell's test models: `model_identifier` (also the model name),
    /// version 1, author and licence "test", a 1 s default experiment at 0.1 s, no resources
    /// and no extra documentation.
    pub(crate) const fn test_model(
        model_identifier: &'static str,
        description: &'static str,
        variables: &'static [Variable],
    ) -> FmuInfo {
        FmuInfo {
            model_identifier,
            model_name: model_identifier,
            description,
            version: "1",
            author: "test",
            license: "test",
            variables,
            default_experiment: (0.0, 1.0, 0.1),
            resources: &[],
            documentation_html: "",
        }
    }
}

/// An error of the model (bad parameter, unreadable data file, failed step). The message is
/// logged through the FMI logger and should name the variable, key or file at fault.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ModelError(pub String);

impl std::fmt::Display for ModelError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ModelError {}

impl ModelError {
    pub fn new(message: impl Into<String>) -> Self {
        ModelError(message.into())
    }
}

/// What the importer told the FMU about its surroundings.
pub struct Environment<'a> {
    /// The unzipped `resources/` folder, if the resource location could be resolved.
    pub resource_dir: Option<&'a Path>,
    /// Why the resource location could not be used, if it could not.
    pub resource_problem: Option<&'a str>,
    pub log: &'a Logger,
}

impl Environment<'_> {
    /// The path of the resource file `name`, or an error saying why there is none.
    pub fn resource(&self, name: &str) -> Result<PathBuf, ModelError> {
        match (self.resource_dir, self.resource_problem) {
            (Some(dir), _) => Ok(dir.join(name)),
            (None, Some(problem)) => Err(ModelError(format!("cannot locate resource '{name}': {problem}"))),
            (None, None) => Err(ModelError(format!(
                "cannot locate resource '{name}': fmi2Instantiate was given no resource location"
            ))),
        }
    }
}

/// A model the shell can serve as an FMI 2.0 co-simulation FMU.
pub trait Model: Sized + 'static {
    /// The dynamic state: everything `do_step` changes besides the variable values. It is
    /// what `fmi2GetFMUstate` saves and `fmi2SerializeFMUstate` writes.
    type State: Clone + Serialize + DeserializeOwned;

    /// Identity and variable table.
    const INFO: FmuInfo;

    /// Version of the serialised [`Self::State`] layout; a state written with another
    /// version is rejected. Raise it when the layout changes.
    const STATE_VERSION: u32 = 1;

    /// Builds the model from the parameter values (reads data files). Called when
    /// initialisation values are first needed and again whenever a parameter has changed.
    fn configure(values: &Values, env: &Environment<'_>) -> Result<Self, ModelError>;

    /// The state at the start time `t0` and the initial values of the calculated outputs,
    /// written into `io`.
    fn initialize(&self, t0: f64, io: &mut Values, log: &Logger) -> Result<Self::State, ModelError>;

    /// Advances the model from `t` to `t + h`: reads inputs from `io`, writes outputs to it.
    fn do_step(&self, state: &mut Self::State, t: f64, h: f64, io: &mut Values, log: &Logger)
        -> Result<(), ModelError>;
}
