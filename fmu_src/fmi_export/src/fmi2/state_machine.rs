//! The FMI 2.0 Co-Simulation state machine (FMI 2.0.4 section 4.2.4) as data: the states, sets
//! of states, and the named sets that [`fmi2_functions!`](crate::fmi2_functions) assigns to each
//! function. `Call::allowed` is generated from that one list.

use serde::{Deserialize, Serialize};

/// States of a co-simulation slave. `StepInProgress`, `StepFailed` and `StepCanceled` are never
/// entered (fmi2DoStep is synchronous: canRunAsynchronuously = false), but they are part of the
/// standard's table.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum ModelState {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepInProgress,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
    Fatal,
}

impl ModelState {
    pub const ALL: [ModelState; 9] = [
        ModelState::Instantiated,
        ModelState::InitializationMode,
        ModelState::StepComplete,
        ModelState::StepInProgress,
        ModelState::StepFailed,
        ModelState::StepCanceled,
        ModelState::Terminated,
        ModelState::Error,
        ModelState::Fatal,
    ];

    const fn bit(self) -> u16 {
        1 << (self as u16)
    }
}

/// A set of states.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StateSet(u16);

impl StateSet {
    pub const EMPTY: StateSet = StateSet(0);
    pub const EVERY: StateSet = StateSet::of(&ModelState::ALL);

    pub const fn of(states: &[ModelState]) -> Self {
        let mut bits = 0;
        let mut k = 0;
        while k < states.len() {
            bits |= states[k].bit();
            k += 1;
        }
        StateSet(bits)
    }

    pub const fn without(self, state: ModelState) -> Self {
        StateSet(self.0 & !state.bit())
    }

    pub const fn contains(self, state: ModelState) -> bool {
        self.0 & state.bit() != 0
    }

    pub const fn is_empty(self) -> bool {
        self.0 == 0
    }
}

/// The named sets of the function list.
pub mod sets {
    use super::ModelState::*;
    use super::StateSet;

    pub const ALL_BUT_FATAL: StateSet = StateSet::EVERY.without(Fatal);
    /// fmi2FreeInstance, fmi2Reset and the FMU-state functions: all but StepInProgress and Fatal.
    pub const SETTLED: StateSet = ALL_BUT_FATAL.without(StepInProgress);
    /// Getters (in StepFailed, StepCanceled and Error for diagnostics only).
    pub const READABLE: StateSet = SETTLED.without(Instantiated);
    /// Setters (and fmi2SetRealInputDerivatives).
    pub const WRITABLE: StateSet = StateSet::of(&[Instantiated, InitializationMode, StepComplete]);
    pub const INSTANTIATED: StateSet = StateSet::of(&[Instantiated]);
    pub const INITIALIZATION_MODE: StateSet = StateSet::of(&[InitializationMode]);
    pub const STEP_COMPLETE: StateSet = StateSet::of(&[StepComplete]);
    pub const STEP_IN_PROGRESS: StateSet = StateSet::of(&[StepInProgress]);
    /// fmi2Terminate.
    pub const STEP_COMPLETE_OR_FAILED: StateSet = StateSet::of(&[StepComplete, StepFailed]);
    /// fmi2GetRealOutputDerivatives.
    pub const AFTER_A_STEP: StateSet = StateSet::of(&[StepComplete, StepFailed, StepCanceled, Terminated, Error]);
    /// fmi2GetStatus and friends.
    pub const STATUS_QUERY: StateSet = StateSet::of(&[StepComplete, StepInProgress, StepFailed, Terminated]);
    /// The Model Exchange functions: never allowed in a co-simulation instance.
    pub const MODEL_EXCHANGE: StateSet = StateSet::EMPTY;
}
