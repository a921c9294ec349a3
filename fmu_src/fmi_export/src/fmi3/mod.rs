//! The FMI 3.0 surface (Co-Simulation and Model Exchange): the function list, its table of
//! allowed states, instantiation and the generated exports. The variables keep their FMI 2.0
//! value references; FMI 3.0's independent variable `time` comes after them.

pub mod calls;
pub mod export;
mod functions;
pub mod sets;
#[cfg(test)]
mod tests;

pub use calls::Call;

use crate::model::Model;
use crate::status::Fmi;

/// The instantiation token of model `M` built for `structure`, as modelDescription.xml states it
/// and fmi3Instantiate* checks it.
pub fn instantiation_token<M: Model>(structure: M::Structure) -> String {
    crate::guid_of::<M>(structure, Fmi::V3)
}
