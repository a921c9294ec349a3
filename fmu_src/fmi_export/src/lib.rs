//! `fmi_export`: a model-agnostic FMI export layer: FMI 2.0 and FMI 3.0, Co-Simulation and
//! Model Exchange, from one model trait.
//!
//! The Reference FMUs keep one framework (`fmi2Functions.c`, `fmi3Functions.c`, `model.h`)
//! apart from a folder per model; this crate is that framework in Rust. A model implements
//! [`Model`] (its variable table, default settings, instantiate, step, tunable-parameter changes,
//! content checks of restored states and, for Model Exchange, its derivatives and time events)
//! and knows nothing of FFI; one line, [`export_fmi!`], turns it into a library with the complete
//! FMI 2.0 and FMI 3.0 C surfaces (their function names do not collide, so one binary serves
//! both archives):
//!
//! - [`fmi2`] and [`fmi3`]: each version's one declarative list of its functions (signature,
//!   allowed states and body of each, once), from which the exports, the version's table of
//!   allowed states and compile-time signature checks are generated.
//! - Shared by both versions: the [`guard`] every call goes through, the [`instance`] (state
//!   machine, settings, run, clock, FMU states, Model Exchange), [`state_machine`], [`logger`],
//!   [`snapshot`] and the thread-safe [`registry`] of live instances (the only global state), so
//!   that a stale or foreign handle is refused, never used.
//! - [`variables`]: the variable table machinery (value references, rules, units, choices, start
//!   values, continuous states, the GUID); `model_description` writes modelDescription.xml (FMI
//!   2.0 and 3.0) and the documentation page from the same table.
//! - [`capabilities`]: the constants of capability flags that both the XML and the runtime read.

pub mod capabilities;
mod exports;
pub mod ffi;
pub mod finite;
pub mod fmi2;
pub mod fmi3;
pub mod guard;
pub mod instance;
pub mod logger;
pub mod model;
pub mod registry;
pub mod snapshot;
pub mod state_machine;
pub mod status;
#[cfg(test)]
mod test_model;
pub mod variables;

pub use capabilities::{CO_SIMULATION, CoSimulationCapabilities, MODEL_EXCHANGE, ModelExchangeCapabilities};
pub use model::{DefaultExperiment, EventLog, LogKind, Model, ModelInfo, StepError};
pub use status::Fmi;

use variables::{Table, guid};

/// The interfaces an archive of model `M` carries (part of its GUID).
pub fn interfaces<M: Model>() -> &'static str {
    if M::MODEL_EXCHANGE { "cs+me" } else { "cs" }
}

/// The GUID (FMI 2.0) or instantiation token (FMI 3.0) of model `M` built for `structure`, as
/// modelDescription.xml states it and instantiation checks it.
pub fn guid_of<M: Model>(structure: M::Structure, fmi: Fmi) -> String {
    let interface = format!("{} {}", fmi.prefix(), interfaces::<M>());
    guid(&Table::<M>::of(structure), &M::default_settings(structure), structure, &interface)
}

/// Exports model `$model` as FMI 2.0 and FMI 3.0 (Co-Simulation, and Model Exchange if the model
/// offers it). Invoke it once, at the root of the crate that is built as the FMU's `cdylib`
/// (behind a cargo feature, so that two models can still be linked into one test or tool
/// binary).
#[macro_export]
macro_rules! export_fmi {
    ($model:ty) => {
        $crate::export_fmi2!($model);
        $crate::export_fmi3!($model);
    };
}

#[doc(hidden)]
pub use fmi_sys;
#[doc(hidden)]
pub use paste;
