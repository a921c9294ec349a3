//! [`Call`]: the FMI 2.0 functions that take an instance, generated from the one list in
//! `functions.rs`, with the standard's table of allowed states.

crate::fmi2_functions!(__fmi_define_calls { fmi2, "FMI 2.0.4 sections 3.2.3 and 4.2.4" });

#[cfg(test)]
mod tests {
    use super::Call;
    use crate::state_machine::Interface::{CoSimulation as Cs, ModelExchange as Me};
    use crate::state_machine::ModelState::*;

    /// Spot checks of the table against FMI 2.0.4 sections 4.2.4 (co-simulation) and 3.2.3
    /// (model exchange); the full table is the list.
    #[test]
    fn table_matches_the_standard_on_key_entries() {
        assert_eq!(Call::ALL.len(), 41, "44 FMI 2.0 functions, 3 of which take no instance");
        let ok = |c: Call, i, s| c.allowed().permits(i, s);
        assert!(ok(Call::fmi2DoStep, Cs, StepComplete));
        assert!(!ok(Call::fmi2DoStep, Cs, InitializationMode));
        assert!(ok(Call::fmi2SetReal, Cs, Instantiated));
        assert!(!ok(Call::fmi2GetReal, Cs, Instantiated));
        assert!(ok(Call::fmi2GetReal, Cs, Error));
        assert!(!ok(Call::fmi2SetReal, Cs, Terminated));
        assert!(ok(Call::fmi2Reset, Cs, Error));
        assert!(!ok(Call::fmi2FreeInstance, Cs, Fatal));
        assert!(!ok(Call::fmi2FreeInstance, Cs, StepInProgress));
        assert!(ok(Call::fmi2FreeInstance, Cs, Terminated));
        assert!(ok(Call::fmi2SetDebugLogging, Cs, Error));
        assert!(!ok(Call::fmi2SetDebugLogging, Cs, Fatal));
        assert!(ok(Call::fmi2Terminate, Cs, StepFailed));
        assert!(!ok(Call::fmi2Terminate, Cs, InitializationMode));
        assert!(ok(Call::fmi2CancelStep, Cs, StepInProgress));
        // Model Exchange functions are never allowed in a co-simulation instance, in any state.
        for state in crate::state_machine::ModelState::ALL {
            assert!(!ok(Call::fmi2SetTime, Cs, state) && !ok(Call::fmi2GetDerivatives, Cs, state));
            assert!(!ok(Call::fmi2DoStep, Me, state) && !ok(Call::fmi2GetRealStatus, Me, state));
        }
        assert!(ok(Call::fmi2SetTime, Me, EventMode) && ok(Call::fmi2SetTime, Me, ContinuousTimeMode));
        assert!(!ok(Call::fmi2SetTime, Me, InitializationMode));
        assert!(ok(Call::fmi2SetContinuousStates, Me, ContinuousTimeMode));
        assert!(!ok(Call::fmi2SetContinuousStates, Me, EventMode));
        assert!(ok(Call::fmi2NewDiscreteStates, Me, EventMode));
        assert!(!ok(Call::fmi2NewDiscreteStates, Me, ContinuousTimeMode));
        assert!(ok(Call::fmi2GetContinuousStates, Me, InitializationMode));
        assert!(!ok(Call::fmi2GetDerivatives, Me, InitializationMode));
        assert!(ok(Call::fmi2GetNominalsOfContinuousStates, Me, Instantiated));
        assert!(ok(Call::fmi2Terminate, Me, ContinuousTimeMode) && !ok(Call::fmi2Terminate, Me, InitializationMode));
        assert!(ok(Call::fmi2GetReal, Me, ContinuousTimeMode));
        assert_eq!(Call::fmi2DoStep.name(), "fmi2DoStep");
    }
}
