//! The states of an instance, for every FMI version and interface the layer serves, as data:
//! [`ModelState`], sets of states, and [`Allowed`], the entry of one function in a version's
//! table (`fmi2::sets`, `fmi3::sets`). The guard checks every call against its entry.

use serde::{Deserialize, Serialize};

/// The states of FMI 2.0 (co-simulation section 4.2.4, model exchange section 3.2.3) and FMI 3.0
/// (section 3.2, without clocks, configuration mode and early return). FMI 3.0's Step Mode is
/// `StepComplete`. `StepInProgress`, `StepFailed` and `StepCanceled` are never entered (a step is
/// synchronous), but they are part of FMI 2.0's table.
///
/// The order is part of the serialized FMU state: new states go at the end.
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
    /// Model exchange: an event instant (after initialization, and at every time event).
    EventMode,
    /// Model exchange: the importer's integrator moves time and the continuous states.
    ContinuousTimeMode,
}

impl ModelState {
    pub const ALL: [ModelState; 11] = [
        ModelState::Instantiated,
        ModelState::InitializationMode,
        ModelState::StepComplete,
        ModelState::StepInProgress,
        ModelState::StepFailed,
        ModelState::StepCanceled,
        ModelState::Terminated,
        ModelState::Error,
        ModelState::Fatal,
        ModelState::EventMode,
        ModelState::ContinuousTimeMode,
    ];

    const fn bit(self) -> u16 {
        1 << (self as u16)
    }

    /// After initialization and before termination: the run exists and evolves.
    pub fn is_running(self) -> bool {
        matches!(self, ModelState::StepComplete | ModelState::EventMode | ModelState::ContinuousTimeMode)
    }
}

/// The interface an instance was created for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Interface {
    CoSimulation,
    ModelExchange,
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

    pub const fn with(self, state: ModelState) -> Self {
        StateSet(self.0 | state.bit())
    }

    pub const fn contains(self, state: ModelState) -> bool {
        self.0 & state.bit() != 0
    }

    pub const fn is_empty(self) -> bool {
        self.0 == 0
    }
}

/// The entry of one function in a version's table: the states it is allowed in, for each
/// interface (a co-simulation function is never allowed in a model-exchange instance and the
/// other way round, even in states both share, such as Initialization Mode).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Allowed {
    pub co_simulation: StateSet,
    pub model_exchange: StateSet,
}

impl Allowed {
    /// The same states for both interfaces.
    pub const fn both(states: StateSet) -> Self {
        Allowed { co_simulation: states, model_exchange: states }
    }
    pub const fn co_simulation(states: StateSet) -> Self {
        Allowed { co_simulation: states, model_exchange: StateSet::EMPTY }
    }
    pub const fn model_exchange(states: StateSet) -> Self {
        Allowed { co_simulation: StateSet::EMPTY, model_exchange: states }
    }

    pub const fn states(self, interface: Interface) -> StateSet {
        match interface {
            Interface::CoSimulation => self.co_simulation,
            Interface::ModelExchange => self.model_exchange,
        }
    }

    pub const fn permits(self, interface: Interface, state: ModelState) -> bool {
        self.states(interface).contains(state)
    }
}

#[cfg(test)]
mod tests {
    use super::ModelState::*;
    use super::*;

    /// `with` and `without` add and remove one state whether or not the set holds it already.
    #[test]
    fn with_and_without_are_idempotent() {
        let set = StateSet::of(&[EventMode, Terminated]);
        assert_eq!(set.with(EventMode), set, "adding a member keeps it");
        assert!(set.with(EventMode).contains(EventMode));
        assert_eq!(set.with(Error), StateSet::of(&[EventMode, Terminated, Error]));
        assert_eq!(set.without(Error), set, "removing a non-member changes nothing");
        assert_eq!(set.without(EventMode).without(EventMode), StateSet::of(&[Terminated]));
        assert!(StateSet::EMPTY.is_empty() && !set.is_empty());
        assert!(ModelState::ALL.iter().all(|&s| StateSet::EVERY.contains(s) && !StateSet::EMPTY.contains(s)));
    }
}
