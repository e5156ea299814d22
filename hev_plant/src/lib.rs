//! The plant of the HEV (thesis §3.1) as plain Rust, usable without FMI: one module per
//! component in [`components`], assembled into equations of motion and integrated in
//! [`plant`]; [`outputs`] derives every output from the state. The FMU `hev_vehicle` wraps
//! [`plant::Plant`].

pub mod components;
pub mod outputs;
pub mod plant;

pub use outputs::{IcePhase, PlantOutputs};
pub use plant::{DriverMode, EnergyAudit, Plant, PlantInputs, PlantState};
