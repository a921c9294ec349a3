//! What a model provides to the FMI layer: one trait, no FFI types.

use crate::variables::{Table, VarSpec};
use serde::Serialize;
use serde::de::DeserializeOwned;
use std::fmt::{self, Debug, Display};

/// The `DefaultExperiment` of modelDescription.xml.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DefaultExperiment {
    pub start_time: f64,
    pub stop_time: f64,
    pub step_size: f64,
}

/// Everything the XML and the documentation page say about a model besides its variables.
#[derive(Clone, Copy, Debug)]
pub struct ModelInfo {
    /// `modelName` and `modelIdentifier` (the library's file stem in the FMU).
    pub name: &'static str,
    /// The cargo package that builds the model's library (`env!("CARGO_PKG_NAME")`).
    pub package: &'static str,
    /// One line for `description`; `{structure}` is replaced by the build's structure.
    pub description: &'static str,
    pub author: &'static str,
    pub license: &'static str,
    pub copyright: &'static str,
    pub default_experiment: DefaultExperiment,
    /// An HTML fragment (paragraphs, lists) for documentation/index.html, above the generated
    /// tables of choices and variables.
    pub documentation: &'static str,
}

/// What a model's messages are about (mapped to the FMI log categories by the layer).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LogKind {
    /// Something that happened in the model (category `logEvents`, status fmi2OK).
    Event,
    /// A condition the user should know of; the call returns fmi2Warning
    /// (category `logStatusWarning`).
    Warning,
}

/// Where a model sends its messages. The layer formats them only if their category is on.
pub trait EventLog {
    fn log(&mut self, kind: LogKind, message: fmt::Arguments<'_>);
}

/// Why a step did not happen.
#[derive(Debug)]
pub enum StepError<E> {
    /// Refused before anything changed (e.g. the step would exceed the work bound): fmi2Error,
    /// the instance stays usable and unchanged.
    Refused(E),
    /// The run cannot continue (e.g. the integration diverged): fmi2Error and the instance
    /// moves to the error state (only getters, fmi2Reset and fmi2FreeInstance remain).
    Failed(E),
}

/// A model the layer can export. `Self` is one run: the state that evolves over time.
///
/// The layer owns the settings (parameters and inputs, as the importer set them), the clock and
/// the state machine; it calls the model only with settings that passed every rule of the table
/// and [`Model::check_settings`]. Time reaches the model as elapsed time since the importer's
/// startTime, so that a run does not depend on where its clock starts.
pub trait Model: Clone + Serialize + DeserializeOwned + Send + 'static {
    /// Every value an importer can set: parameters and inputs.
    type Settings: Clone + Debug + PartialEq + Serialize + DeserializeOwned + Send + 'static;
    /// What is fixed when the binary is built (FMI 2.0 has no structural parameters), e.g. the
    /// number of UAVs; part of the GUID.
    type Structure: Copy + Debug + PartialEq + Display + Send + Sync + 'static;
    /// The model's typed error; its text goes to the importer's logger.
    type Error: Display;

    const INFO: ModelInfo;

    /// The structure this binary was built for.
    fn structure() -> Self::Structure;

    /// The environment variable through which the build tool chooses the structure of the
    /// library it compiles (`None`: the model has one structure).
    const SIZE_VARIABLE: Option<&'static str> = None;

    /// The structure for the build tool's size option (`None`: this binary's).
    fn structure_of_size(size: Option<usize>) -> Result<Self::Structure, String> {
        match size {
            None => Ok(Self::structure()),
            Some(n) => Err(format!("{} has no size to choose (got {n})", Self::INFO.name)),
        }
    }

    /// The variable table for `structure`, in value-reference order.
    fn variables(structure: Self::Structure) -> Vec<VarSpec<Self>>;

    /// The start values.
    fn default_settings(structure: Self::Structure) -> Self::Settings;

    /// Rules between variables (single-variable rules are in the table), checked when
    /// initialization ends, before a tunable change after it, and on restored states.
    fn check_settings(_settings: &Self::Settings) -> Result<(), Self::Error> {
        Ok(())
    }

    /// Restored states only: the settings have the shape of `structure` (vector lengths), so
    /// that the table's accessors can read them.
    fn check_shape(_settings: &Self::Settings, _structure: Self::Structure) -> Result<(), Self::Error> {
        Ok(())
    }

    /// A run from `settings`, starting at the importer's `start_time` (FMI model time).
    fn instantiate(settings: &Self::Settings, start_time: f64, log: &mut dyn EventLog) -> Result<Self, Self::Error>;

    /// A run from `settings` where `previous` was built from earlier settings of the same
    /// instance: before initialization ends, every set of a parameter or input rebuilds the run
    /// (the initial outputs follow them). The default builds anew; a model whose construction is
    /// costly keeps what the changed settings do not touch. The result must be the run
    /// `instantiate` would build.
    fn rebuild(
        previous: Self,
        settings: &Self::Settings,
        start_time: f64,
        log: &mut dyn EventLog,
    ) -> Result<Self, Self::Error> {
        drop(previous);
        Self::instantiate(settings, start_time, log)
    }

    /// Tunable parameters changed between steps (the new settings passed every rule).
    fn retune(&mut self, settings: &Self::Settings);

    /// Advances the run to `elapsed_end` seconds after the start, with the inputs of `settings`
    /// held over the step.
    fn step(
        &mut self,
        settings: &Self::Settings,
        elapsed_end: f64,
        log: &mut dyn EventLog,
    ) -> Result<(), StepError<Self::Error>>;

    /// Restored states only: the run agrees with its settings (lengths, fixed parameters) and
    /// with the layer's clock (`elapsed`, the time since the start the state was saved at), and
    /// holds finite values, so that stepping it cannot misbehave.
    fn check_state(&self, settings: &Self::Settings, elapsed: f64) -> Result<(), Self::Error>;

    // ----- Model Exchange (optional) ---------------------------------------------------------
    //
    // The importer's integrator owns time and the continuous states. The states are the table's
    // rows with `Role::State` (read by their getters, written by their setters, in value-reference
    // order), their derivatives the rows with `Role::Derivative`. The layer calls `evaluate`
    // before it reads outputs or derivatives after time, states or inputs changed.

    /// The model offers Model Exchange (its table has the state and derivative rows).
    const MODEL_EXCHANGE: bool = false;

    /// Settings that Model Exchange cannot run (refused when initialization ends), e.g. noise
    /// that is tied to the model's own integration grid.
    fn check_exchange(_settings: &Self::Settings) -> Result<(), Self::Error> {
        Ok(())
    }

    /// Model Exchange: from now on the run is at `elapsed` seconds after the start, under the
    /// inputs of `settings`, with the continuous states as last set; outputs follow.
    fn evaluate(&mut self, _settings: &Self::Settings, _elapsed: f64) {}

    /// Model Exchange: the derivatives of the continuous states at the evaluated point, in
    /// state-vector order.
    fn derivatives(&mut self, _dx: &mut [f64]) {}

    /// Model Exchange: an event instant at the evaluated point: acts on what is due (time events,
    /// discrete inputs) and returns the next time event, as elapsed time, if there is one.
    fn event_update(
        &mut self,
        _settings: &Self::Settings,
        _log: &mut dyn EventLog,
    ) -> Result<Option<f64>, Self::Error> {
        Ok(None)
    }

    /// Model Exchange: the value references that the derivative of state `k` (state-vector
    /// order) depends on, among the states and inputs, for ModelStructure; `None`: on all.
    fn dependencies(_structure: Self::Structure, _table: &Table<Self>, _k: usize) -> Option<Vec<u32>> {
        None
    }

    /// Model Exchange: the importer accepted an integrator step ending at the evaluated point
    /// (the model may warn here, as it does after a co-simulation step).
    fn completed_integrator_step(&mut self, _settings: &Self::Settings, _log: &mut dyn EventLog) {}
}
