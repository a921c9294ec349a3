//! FMI 2.0's table of allowed states (section 4.2.4 for Co-Simulation, 3.2.3 for Model
//! Exchange) as the named sets that [`fmi2_functions!`](crate::fmi2_functions) assigns to each
//! function. Co-Simulation and Model Exchange states are disjoint past initialization (Step
//! Complete and friends vs. Event and Continuous-Time Mode), so a common function has one set
//! for both interfaces.

use crate::state_machine::ModelState::*;
use crate::state_machine::{Allowed, StateSet};

const ALL_BUT_FATAL_STATES: StateSet = StateSet::EVERY.without(Fatal);
const SETTLED_STATES: StateSet = ALL_BUT_FATAL_STATES.without(StepInProgress);

pub const ALL_BUT_FATAL: Allowed = Allowed::both(ALL_BUT_FATAL_STATES);
/// fmi2FreeInstance, fmi2Reset and the FMU-state functions: all but StepInProgress and Fatal.
pub const SETTLED: Allowed = Allowed::both(SETTLED_STATES);
/// Getters (in StepFailed, StepCanceled and Error for diagnostics only).
pub const READABLE: Allowed = Allowed::both(SETTLED_STATES.without(Instantiated));
/// Setters: Co-Simulation before a step, Model Exchange in Event and Continuous-Time Mode (the
/// instance refuses what a mode does not allow, such as a parameter in Continuous-Time Mode).
pub const WRITABLE: Allowed =
    Allowed::both(StateSet::of(&[Instantiated, InitializationMode, StepComplete, EventMode, ContinuousTimeMode]));
pub const INSTANTIATED: Allowed = Allowed::both(StateSet::of(&[Instantiated]));
pub const INITIALIZATION_MODE: Allowed = Allowed::both(StateSet::of(&[InitializationMode]));
pub const TERMINABLE: Allowed = Allowed::both(StateSet::of(&[StepComplete, StepFailed, EventMode, ContinuousTimeMode]));

// ----- Co-Simulation only -------------------------------------------------------------------
pub const CS_WRITABLE: Allowed =
    Allowed::co_simulation(StateSet::of(&[Instantiated, InitializationMode, StepComplete]));
pub const STEP_COMPLETE: Allowed = Allowed::co_simulation(StateSet::of(&[StepComplete]));
pub const STEP_IN_PROGRESS: Allowed = Allowed::co_simulation(StateSet::of(&[StepInProgress]));
/// fmi2GetRealOutputDerivatives.
pub const AFTER_A_STEP: Allowed =
    Allowed::co_simulation(StateSet::of(&[StepComplete, StepFailed, StepCanceled, Terminated, Error]));
/// fmi2GetStatus and friends.
pub const STATUS_QUERY: Allowed =
    Allowed::co_simulation(StateSet::of(&[StepComplete, StepInProgress, StepFailed, Terminated]));

// ----- Model Exchange only ------------------------------------------------------------------
pub const EVENT_MODE: Allowed = Allowed::model_exchange(StateSet::of(&[EventMode]));
pub const CONTINUOUS_TIME_MODE: Allowed = Allowed::model_exchange(StateSet::of(&[ContinuousTimeMode]));
pub const EVENT_OR_CONTINUOUS: Allowed = Allowed::model_exchange(StateSet::of(&[EventMode, ContinuousTimeMode]));
/// fmi2GetContinuousStates, fmi2GetEventIndicators.
pub const ME_STATES: Allowed =
    Allowed::model_exchange(StateSet::of(&[InitializationMode, EventMode, ContinuousTimeMode, Terminated, Error]));
pub const ME_DERIVATIVES: Allowed =
    Allowed::model_exchange(StateSet::of(&[EventMode, ContinuousTimeMode, Terminated, Error]));
pub const ME_NOMINALS: Allowed =
    Allowed::model_exchange(StateSet::of(&[Instantiated, EventMode, ContinuousTimeMode, Terminated, Error]));
