//! `fmi_export`: a model-agnostic FMI 2.0 Co-Simulation layer.
//!
//! The Reference FMUs keep one framework (`fmi2Functions.c`, `model.h`) apart from a folder per
//! model; this crate is that framework in Rust. A model implements [`Model`] (its variable table,
//! default settings, instantiate, step, tunable-parameter changes and content checks of restored
//! states) and knows nothing of FFI; one line, [`export_fmi2!`], turns it into a library with the
//! complete FMI 2.0 C surface:
//!
//! - [`fmi2`]: the guarded `extern "C"` surface generated from one declarative list of the FMI
//!   functions ([`fmi2_functions!`]: signature, allowed states and body of each function, once),
//!   the state-machine table, logging through the importer's callback, FMU states with
//!   counter handles and content-checked serialization, and a thread-safe registry of live
//!   instances (the only global state), so that a stale or foreign handle is refused, never used.
//! - [`variables`]: the variable table machinery (value references, rules, units, choices, start
//!   values, the GUID); `model_description` writes modelDescription.xml and the documentation
//!   page from the same table.
//! - [`capabilities`]: the one constant of capability flags that both the XML and the runtime read.

pub mod capabilities;
pub mod finite;
pub mod fmi2;
pub mod model;
pub mod variables;

pub use capabilities::{CO_SIMULATION, CoSimulationCapabilities};
pub use model::{DefaultExperiment, EventLog, LogKind, Model, ModelInfo, StepError};

#[doc(hidden)]
pub use fmi_sys;
#[doc(hidden)]
pub use paste;
