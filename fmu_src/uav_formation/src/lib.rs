//! UavFormation: the decentralized fault-tolerant UAV circular formation of T. Muslimov,
//! "Adaptation Strategy for a Distributed Autonomous UAV Formation in Case of Aircraft Loss",
//! as an FMI 2.0 Co-Simulation FMU.
//!
//! Two layers that never mix, and no FFI in either:
//! - [`model`]: pure Rust: the formation, its aircraft and the loss scenario;
//! - [`fmu`]: the model as the FMI layer sees it ([`fmi_export::Model`]): settings, the one
//!   variable table, start values, rules and what a step does.
//!
//! The C surface comes from the model-agnostic `fmi_export` crate, exported by the one line
//! below when the crate is built as the FMU library (`--features fmu`, which `build_fmu` sets)
//! and in this crate's own tests.

pub mod fmu;
pub mod model;

pub use fmu::UavFormation;

#[cfg(any(test, feature = "fmu"))]
fmi_export::export_fmi!(crate::fmu::UavFormation);
