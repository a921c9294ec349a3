//! [`Call`]: the FMI 2.0 functions that take an instance, generated from the one list in
//! `functions.rs`, with the standard's table of allowed states.

crate::fmi2_functions!(__fmi2_define_calls {});

#[cfg(test)]
mod tests {
    use super::Call;
    use crate::fmi2::state_machine::ModelState::*;

    /// Spot checks of the table against FMI 2.0.4 section 4.2.4 (the full table is the list).
    #[test]
    fn table_matches_the_standard_on_key_entries() {
        assert_eq!(Call::ALL.len(), 41, "44 FMI 2.0 functions, 3 of which take no instance");
        assert!(Call::fmi2DoStep.allowed().contains(StepComplete));
        assert!(!Call::fmi2DoStep.allowed().contains(InitializationMode));
        assert!(Call::fmi2SetReal.allowed().contains(Instantiated));
        assert!(!Call::fmi2GetReal.allowed().contains(Instantiated));
        assert!(Call::fmi2GetReal.allowed().contains(Error));
        assert!(!Call::fmi2SetReal.allowed().contains(Terminated));
        assert!(Call::fmi2Reset.allowed().contains(Error));
        assert!(!Call::fmi2FreeInstance.allowed().contains(Fatal));
        assert!(!Call::fmi2FreeInstance.allowed().contains(StepInProgress));
        assert!(Call::fmi2FreeInstance.allowed().contains(Terminated));
        assert!(Call::fmi2SetTime.allowed().is_empty());
        assert!(Call::fmi2SetDebugLogging.allowed().contains(Error));
        assert!(!Call::fmi2SetDebugLogging.allowed().contains(Fatal));
        assert!(Call::fmi2Terminate.allowed().contains(StepFailed));
        assert!(!Call::fmi2Terminate.allowed().contains(InitializationMode));
        assert!(Call::fmi2CancelStep.allowed().contains(StepInProgress));
        assert_eq!(Call::fmi2DoStep.name(), "fmi2DoStep");
    }
}
