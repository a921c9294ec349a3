//! The FMI 2.0 surface (Co-Simulation and Model Exchange): the function list, its table of
//! allowed states, instantiation and the generated exports.

pub mod calls;
pub mod export;
mod functions;
pub mod sets;
#[cfg(test)]
mod tests;

pub use calls::Call;

use crate::model::Model;
use crate::status::Fmi;

/// The GUID of model `M` built for `structure`, as modelDescription.xml states it and
/// fmi2Instantiate checks it.
pub fn guid_of<M: Model>(structure: M::Structure) -> String {
    crate::guid_of::<M>(structure, Fmi::V2)
}
