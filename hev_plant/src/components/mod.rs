//! The plant's components, one per file, each plain Rust usable without FMI: a parameter
//! struct built from its section of the vehicle data file, a serialisable state where the
//! component has one, and the equations of thesis §3.1 as functions.

pub mod axle_load;
pub mod battery;
pub mod chassis;
pub mod clutch;
pub mod driver;
pub mod emg;
pub mod final_drive;
pub mod ice;
pub mod road_load;
pub mod summation_gear;
pub mod tyre;
