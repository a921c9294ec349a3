//! [`Call`]: the FMI 3.0 functions that take an instance, generated from the one list in
//! `functions.rs`, with the standard's table of allowed states.

crate::fmi3_functions!(__fmi_define_calls { fmi3, "FMI 3.0 sections 3.2 and 4.2" });

#[cfg(test)]
mod tests {
    use super::Call;
    use crate::state_machine::Interface::{CoSimulation as Cs, ModelExchange as Me};
    use crate::state_machine::ModelState::*;

    /// Spot checks of the table against FMI 3.0 sections 3.2 and 4.2 (the full table is the
    /// list).
    #[test]
    fn table_matches_the_standard_on_key_entries() {
        assert_eq!(Call::ALL.len(), 71, "75 FMI 3.0 functions, 4 of which take no instance");
        let ok = |c: Call, i, s| c.allowed().permits(i, s);
        assert!(ok(Call::fmi3DoStep, Cs, StepComplete) && !ok(Call::fmi3DoStep, Cs, InitializationMode));
        assert!(ok(Call::fmi3EnterInitializationMode, Cs, Instantiated));
        assert!(!ok(Call::fmi3EnterInitializationMode, Cs, InitializationMode));
        assert!(ok(Call::fmi3SetFloat64, Me, ContinuousTimeMode) && !ok(Call::fmi3SetFloat64, Cs, Terminated));
        assert!(ok(Call::fmi3GetFloat64, Cs, Terminated) && ok(Call::fmi3GetFloat64, Cs, Error));
        assert!(ok(Call::fmi3FreeInstance, Cs, Fatal), "FMI 3.0 frees even a fatal instance");
        assert!(ok(Call::fmi3Terminate, Me, EventMode) && !ok(Call::fmi3Terminate, Cs, InitializationMode));
        for state in crate::state_machine::ModelState::ALL {
            assert!(!ok(Call::fmi3SetTime, Cs, state) && !ok(Call::fmi3GetContinuousStates, Cs, state));
            assert!(!ok(Call::fmi3DoStep, Me, state));
        }
        assert!(ok(Call::fmi3UpdateDiscreteStates, Me, EventMode));
        assert!(ok(Call::fmi3GetContinuousStateDerivatives, Me, InitializationMode));
        assert!(ok(Call::fmi3SetContinuousStates, Me, ContinuousTimeMode));
        assert!(!ok(Call::fmi3SetContinuousStates, Me, EventMode));
        assert_eq!(Call::fmi3DoStep.name(), "fmi3DoStep");
    }
}
