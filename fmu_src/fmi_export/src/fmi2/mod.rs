//! The FMI 2.0 Co-Simulation surface: the function list, the guard and the generated exports,
//! the state machine, the instance, logging, FMU states and the registry of live instances.

pub mod calls;
pub mod export;
pub mod ffi;
mod functions;
pub mod instance;
pub mod logger;
pub mod registry;
pub mod snapshot;
pub mod state_machine;
pub mod status;
#[cfg(test)]
mod tests;

pub use calls::Call;
pub use instance::Instance;
pub use logger::LogCategory;
pub use state_machine::ModelState;
pub use status::{FmiError, FmiResult, Status};

use crate::model::Model;
use crate::variables::{Table, guid};

/// The interface in the GUID's text: FMI 2.0 Co-Simulation.
pub const INTERFACE: &str = "fmi2 cs";

/// The GUID of model `M` built for `structure`, as modelDescription.xml states it and
/// fmi2Instantiate checks it.
pub fn guid_of<M: Model>(structure: M::Structure) -> String {
    guid(&Table::<M>::of(structure), &M::default_settings(structure), structure, INTERFACE)
}
