//! FMI 3.0's table of allowed states (section 3.2 for Model Exchange, 4.2 for Co-Simulation,
//! without event mode in Co-Simulation, clocks, configuration mode and early return) as the
//! named sets of [`fmi3_functions!`](crate::fmi3_functions). Step Mode is `StepComplete`.

use crate::state_machine::ModelState::*;
use crate::state_machine::{Allowed, StateSet};

const RUNNING: StateSet = StateSet::of(&[StepComplete, EventMode, ContinuousTimeMode]);

/// fmi3SetDebugLogging, fmi3FreeInstance.
pub const ANY: Allowed = Allowed::both(StateSet::EVERY);
/// fmi3Reset and the FMU-state functions.
pub const ALL_BUT_FATAL: Allowed = Allowed::both(StateSet::EVERY.without(Fatal));
pub const INSTANTIATED: Allowed = Allowed::both(StateSet::of(&[Instantiated]));
pub const INITIALIZATION_MODE: Allowed = Allowed::both(StateSet::of(&[InitializationMode]));
pub const TERMINABLE: Allowed = Allowed::both(RUNNING);
/// Getters: in Instantiated for parameters (outputs are refused until initialization), in Error
/// for diagnostics.
pub const READABLE: Allowed =
    Allowed::both(RUNNING.with(Instantiated).with(InitializationMode).with(Terminated).with(Error));
/// Setters (the instance refuses what a mode does not allow, such as a parameter in
/// Continuous-Time Mode).
pub const WRITABLE: Allowed = Allowed::both(RUNNING.with(Instantiated).with(InitializationMode));
/// fmi3GetDirectionalDerivative, fmi3GetAdjointDerivative (refused by their capability flags).
pub const PARTIAL_DERIVATIVES: Allowed = Allowed::both(RUNNING.with(InitializationMode).with(Terminated));
/// fmi3EnterEventMode: Model Exchange from Continuous-Time Mode; Co-Simulation from Step Mode
/// (refused there: hasEventMode = false).
pub const ENTER_EVENT_MODE: Allowed =
    Allowed { co_simulation: StateSet::of(&[StepComplete]), model_exchange: StateSet::of(&[ContinuousTimeMode]) };
/// Functions of features no model of this layer has (clocks, structural parameters, scheduled
/// execution, Co-Simulation's event mode): allowed everywhere, refused by their body with the
/// reason.
pub const UNSUPPORTED: Allowed = Allowed::both(StateSet::EVERY);

// ----- Co-Simulation only -------------------------------------------------------------------
pub const STEP_MODE: Allowed = Allowed::co_simulation(StateSet::of(&[StepComplete]));
pub const ENTER_STEP_MODE: Allowed = Allowed::co_simulation(StateSet::of(&[InitializationMode, EventMode]));
pub const INPUT_DERIVATIVES: Allowed =
    Allowed::co_simulation(StateSet::of(&[Instantiated, InitializationMode, StepComplete]));
pub const OUTPUT_DERIVATIVES: Allowed = Allowed::co_simulation(StateSet::of(&[StepComplete, Terminated]));

// ----- Model Exchange only ------------------------------------------------------------------
pub const EVENT_MODE: Allowed = Allowed::model_exchange(StateSet::of(&[EventMode]));
pub const CONTINUOUS_TIME_MODE: Allowed = Allowed::model_exchange(StateSet::of(&[ContinuousTimeMode]));
pub const EVENT_OR_CONTINUOUS: Allowed = Allowed::model_exchange(StateSet::of(&[EventMode, ContinuousTimeMode]));
/// fmi3GetContinuousStates, fmi3GetContinuousStateDerivatives, fmi3GetEventIndicators,
/// fmi3GetNominalsOfContinuousStates.
pub const ME_EVALUATION: Allowed =
    Allowed::model_exchange(StateSet::of(&[InitializationMode, EventMode, ContinuousTimeMode, Terminated, Error]));
/// fmi3GetNumberOfContinuousStates, fmi3GetNumberOfEventIndicators.
pub const ME_ANY: Allowed = Allowed::model_exchange(StateSet::EVERY);
