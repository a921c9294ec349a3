//! The FMI 2.0 Co-Simulation state machine (FMI 2.0.4 section 4.2.4) as a declarative table:
//! which call is allowed in which state.

use serde::{Deserialize, Serialize};

/// States of a co-simulation slave. `StepInProgress` is never entered (fmi2DoStep is
/// synchronous: canRunAsynchronuously = false), but it is part of the standard's table.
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
    const fn bit(self) -> u16 {
        1 << (self as u16)
    }
}

/// A set of states.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StateSet(u16);

impl StateSet {
    pub const fn of(states: &[ModelState]) -> Self {
        let mut bits = 0;
        let mut k = 0;
        while k < states.len() {
            bits |= states[k].bit();
            k += 1;
        }
        StateSet(bits)
    }
    /// Every state of the machine (`Fatal` is the last variant).
    pub const EVERY: StateSet = StateSet((1 << (ModelState::Fatal as u16 + 1)) - 1);

    pub const fn without(self, s: ModelState) -> Self {
        StateSet(self.0 & !s.bit())
    }
    pub const fn contains(self, s: ModelState) -> bool {
        self.0 & s.bit() != 0
    }
}

/// Every instance function of FMI 2.0 (common, co-simulation, and model-exchange ones, which
/// this co-simulation-only FMU refuses).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Call {
    SetDebugLogging,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFMUstate,
    SetFMUstate,
    FreeFMUstate,
    SerializedFMUstateSize,
    SerializeFMUstate,
    DeSerializeFMUstate,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
    /// Any model-exchange function: never allowed in a co-simulation instance.
    ModelExchange,
}

use ModelState::*;

const ALL_BUT_FATAL: StateSet = StateSet::EVERY.without(Fatal);
/// FreeInstance, Reset and the FMU-state functions: everything but StepInProgress and Fatal.
const SETTLED: StateSet =
    StateSet::of(&[Instantiated, InitializationMode, StepComplete, StepFailed, StepCanceled, Terminated, Error]);
/// Getters (in StepFailed, StepCanceled and Error for diagnostics only).
const READABLE: StateSet =
    StateSet::of(&[InitializationMode, StepComplete, StepFailed, StepCanceled, Terminated, Error]);
const WRITABLE: StateSet = StateSet::of(&[Instantiated, InitializationMode, StepComplete]);

impl Call {
    /// The standard's table of allowed states.
    pub const fn allowed(self) -> StateSet {
        match self {
            Call::SetDebugLogging => ALL_BUT_FATAL,
            Call::FreeInstance | Call::Reset => SETTLED,
            Call::SetupExperiment | Call::EnterInitializationMode => StateSet::of(&[Instantiated]),
            Call::ExitInitializationMode => StateSet::of(&[InitializationMode]),
            Call::Terminate => StateSet::of(&[StepComplete, StepFailed]),
            Call::GetReal | Call::GetInteger | Call::GetBoolean | Call::GetString => READABLE,
            Call::SetReal | Call::SetInteger | Call::SetBoolean | Call::SetString => WRITABLE,
            Call::GetFMUstate
            | Call::SetFMUstate
            | Call::FreeFMUstate
            | Call::SerializedFMUstateSize
            | Call::SerializeFMUstate
            | Call::DeSerializeFMUstate => SETTLED,
            Call::GetDirectionalDerivative => READABLE,
            Call::SetRealInputDerivatives => WRITABLE,
            Call::GetRealOutputDerivatives => {
                StateSet::of(&[StepComplete, StepFailed, StepCanceled, Terminated, Error])
            }
            Call::DoStep => StateSet::of(&[StepComplete]),
            Call::CancelStep => StateSet::of(&[StepInProgress]),
            Call::GetStatus
            | Call::GetRealStatus
            | Call::GetIntegerStatus
            | Call::GetBooleanStatus
            | Call::GetStringStatus => StateSet::of(&[StepComplete, StepInProgress, StepFailed, Terminated]),
            Call::ModelExchange => StateSet::of(&[]),
        }
    }

    /// The C name of the call, for log messages.
    pub fn c_name(self) -> String {
        match self {
            Call::ModelExchange => "a model-exchange function".to_string(),
            Call::GetFMUstate => "fmi2GetFMUstate".to_string(),
            Call::SetFMUstate => "fmi2SetFMUstate".to_string(),
            Call::FreeFMUstate => "fmi2FreeFMUstate".to_string(),
            Call::SerializedFMUstateSize => "fmi2SerializedFMUstateSize".to_string(),
            Call::SerializeFMUstate => "fmi2SerializeFMUstate".to_string(),
            Call::DeSerializeFMUstate => "fmi2DeSerializeFMUstate".to_string(),
            other => format!("fmi2{other:?}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_matches_the_standard_on_key_entries() {
        assert!(Call::DoStep.allowed().contains(StepComplete));
        assert!(!Call::DoStep.allowed().contains(InitializationMode));
        assert!(Call::SetReal.allowed().contains(Instantiated));
        assert!(!Call::GetReal.allowed().contains(Instantiated));
        assert!(!Call::SetReal.allowed().contains(Terminated));
        assert!(Call::Reset.allowed().contains(Error));
        assert!(!Call::FreeInstance.allowed().contains(Fatal));
        assert!(!Call::ModelExchange.allowed().contains(StepComplete));
        assert!(Call::SetDebugLogging.allowed().contains(Error));
        assert!(!Call::SetDebugLogging.allowed().contains(Fatal));
    }
}
