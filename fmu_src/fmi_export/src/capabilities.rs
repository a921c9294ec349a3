//! The capability flags of the interfaces: one constant per interface that the XML writer prints
//! (for FMI 2.0 and 3.0) and the runtime obeys (a function a flag turns off returns Error with a
//! log message).

/// The `<CoSimulation>` attributes of FMI 2.0 section 4.3.1.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CoSimulationCapabilities {
    pub needs_execution_tool: bool,
    pub can_handle_variable_communication_step_size: bool,
    pub can_interpolate_inputs: bool,
    pub max_output_derivative_order: u32,
    pub can_run_asynchronuously: bool,
    pub can_be_instantiated_only_once_per_process: bool,
    pub can_not_use_memory_management_functions: bool,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    pub provides_directional_derivative: bool,
}

/// What this layer implements for every model.
pub const CO_SIMULATION: CoSimulationCapabilities = CoSimulationCapabilities {
    needs_execution_tool: false,
    can_handle_variable_communication_step_size: true,
    // Inputs are held over a step (zero-order hold); fmi2SetRealInputDerivatives is refused.
    can_interpolate_inputs: false,
    max_output_derivative_order: 0,
    // fmi2DoStep is synchronous: it never returns fmi2Pending, fmi2CancelStep is refused.
    can_run_asynchronuously: false,
    can_be_instantiated_only_once_per_process: false,
    // Memory comes from Rust's allocator, never from the importer's callbacks.
    can_not_use_memory_management_functions: true,
    can_get_and_set_fmu_state: true,
    can_serialize_fmu_state: true,
    provides_directional_derivative: false,
};

/// The `<ModelExchange>` attributes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ModelExchangeCapabilities {
    pub needs_execution_tool: bool,
    /// The model acts on fmi2/fmi3CompletedIntegratorStep (it checks its warnings there).
    pub needs_completed_integrator_step: bool,
    pub can_be_instantiated_only_once_per_process: bool,
    pub can_not_use_memory_management_functions: bool,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    pub provides_directional_derivative: bool,
}

/// What this layer implements for every model that offers Model Exchange.
pub const MODEL_EXCHANGE: ModelExchangeCapabilities = ModelExchangeCapabilities {
    needs_execution_tool: false,
    needs_completed_integrator_step: true,
    can_be_instantiated_only_once_per_process: false,
    can_not_use_memory_management_functions: true,
    can_get_and_set_fmu_state: true,
    can_serialize_fmu_state: true,
    provides_directional_derivative: false,
};

impl ModelExchangeCapabilities {
    /// FMI 2.0's attributes in the order of the schema.
    pub fn attributes(&self) -> Vec<(&'static str, String)> {
        vec![
            ("needsExecutionTool", self.needs_execution_tool.to_string()),
            ("completedIntegratorStepNotNeeded", (!self.needs_completed_integrator_step).to_string()),
            ("canBeInstantiatedOnlyOncePerProcess", self.can_be_instantiated_only_once_per_process.to_string()),
            ("canNotUseMemoryManagementFunctions", self.can_not_use_memory_management_functions.to_string()),
            ("canGetAndSetFMUstate", self.can_get_and_set_fmu_state.to_string()),
            ("canSerializeFMUstate", self.can_serialize_fmu_state.to_string()),
            ("providesDirectionalDerivative", self.provides_directional_derivative.to_string()),
        ]
    }

    /// FMI 3.0's attributes in the order of the schema.
    pub fn attributes3(&self) -> Vec<(&'static str, String)> {
        vec![
            ("needsExecutionTool", self.needs_execution_tool.to_string()),
            ("canBeInstantiatedOnlyOncePerProcess", self.can_be_instantiated_only_once_per_process.to_string()),
            ("canGetAndSetFMUState", self.can_get_and_set_fmu_state.to_string()),
            ("canSerializeFMUState", self.can_serialize_fmu_state.to_string()),
            ("providesDirectionalDerivatives", self.provides_directional_derivative.to_string()),
            ("providesAdjointDerivatives", "false".to_string()),
            ("providesPerElementDependencies", "false".to_string()),
            ("needsCompletedIntegratorStep", self.needs_completed_integrator_step.to_string()),
            ("providesEvaluateDiscreteStates", "false".to_string()),
        ]
    }
}

impl CoSimulationCapabilities {
    /// FMI 3.0's attributes in the order of the schema. FMI 3.0 adds event mode, early return
    /// and intermediate updates, none of which this layer offers.
    pub fn attributes3(&self) -> Vec<(&'static str, String)> {
        vec![
            ("needsExecutionTool", self.needs_execution_tool.to_string()),
            ("canBeInstantiatedOnlyOncePerProcess", self.can_be_instantiated_only_once_per_process.to_string()),
            ("canGetAndSetFMUState", self.can_get_and_set_fmu_state.to_string()),
            ("canSerializeFMUState", self.can_serialize_fmu_state.to_string()),
            ("providesDirectionalDerivatives", self.provides_directional_derivative.to_string()),
            ("providesAdjointDerivatives", "false".to_string()),
            ("providesPerElementDependencies", "false".to_string()),
            ("providesEvaluateDiscreteStates", "false".to_string()),
            ("canHandleVariableCommunicationStepSize", self.can_handle_variable_communication_step_size.to_string()),
            ("maxOutputDerivativeOrder", self.max_output_derivative_order.to_string()),
            ("providesIntermediateUpdate", "false".to_string()),
            ("mightReturnEarlyFromDoStep", "false".to_string()),
            ("canReturnEarlyAfterIntermediateUpdate", "false".to_string()),
            ("hasEventMode", "false".to_string()),
        ]
    }

    /// FMI 2.0's attributes in the order of the schema, as (name, value) text.
    pub fn attributes(&self) -> Vec<(&'static str, String)> {
        vec![
            ("needsExecutionTool", self.needs_execution_tool.to_string()),
            ("canHandleVariableCommunicationStepSize", self.can_handle_variable_communication_step_size.to_string()),
            ("canInterpolateInputs", self.can_interpolate_inputs.to_string()),
            ("maxOutputDerivativeOrder", self.max_output_derivative_order.to_string()),
            ("canRunAsynchronuously", self.can_run_asynchronuously.to_string()),
            ("canBeInstantiatedOnlyOncePerProcess", self.can_be_instantiated_only_once_per_process.to_string()),
            ("canNotUseMemoryManagementFunctions", self.can_not_use_memory_management_functions.to_string()),
            ("canGetAndSetFMUstate", self.can_get_and_set_fmu_state.to_string()),
            ("canSerializeFMUstate", self.can_serialize_fmu_state.to_string()),
            ("providesDirectionalDerivative", self.provides_directional_derivative.to_string()),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn text<'a>(attributes: &'a [(&'static str, String)]) -> Vec<(&'static str, &'a str)> {
        attributes.iter().map(|(name, value)| (*name, value.as_str())).collect()
    }

    /// The attributes modelDescription.xml carries, as the standards' schemas spell them
    /// (fmi2ModelDescription.xsd with its "canRunAsynchronuously", fmi3ModelDescription.xsd with
    /// its "FMUState"), in schema order, with the values the runtime obeys: FMU states and their
    /// serialization are served, directional derivatives, input interpolation, output derivatives
    /// and asynchronous steps are refused by their flags.
    #[test]
    fn co_simulation_attributes_say_what_the_runtime_does() {
        assert_eq!(
            text(&CO_SIMULATION.attributes()),
            [
                ("needsExecutionTool", "false"),
                ("canHandleVariableCommunicationStepSize", "true"),
                ("canInterpolateInputs", "false"),
                ("maxOutputDerivativeOrder", "0"),
                ("canRunAsynchronuously", "false"),
                ("canBeInstantiatedOnlyOncePerProcess", "false"),
                ("canNotUseMemoryManagementFunctions", "true"),
                ("canGetAndSetFMUstate", "true"),
                ("canSerializeFMUstate", "true"),
                ("providesDirectionalDerivative", "false"),
            ]
        );
        assert_eq!(
            text(&CO_SIMULATION.attributes3()),
            [
                ("needsExecutionTool", "false"),
                ("canBeInstantiatedOnlyOncePerProcess", "false"),
                ("canGetAndSetFMUState", "true"),
                ("canSerializeFMUState", "true"),
                ("providesDirectionalDerivatives", "false"),
                ("providesAdjointDerivatives", "false"),
                ("providesPerElementDependencies", "false"),
                ("providesEvaluateDiscreteStates", "false"),
                ("canHandleVariableCommunicationStepSize", "true"),
                ("maxOutputDerivativeOrder", "0"),
                ("providesIntermediateUpdate", "false"),
                ("mightReturnEarlyFromDoStep", "false"),
                ("canReturnEarlyAfterIntermediateUpdate", "false"),
                ("hasEventMode", "false"),
            ]
        );
    }

    /// FMI 2.0 states the completed-integrator-step flag negated ("NotNeeded"), FMI 3.0 as is:
    /// both say that the importer must call CompletedIntegratorStep (the model checks its
    /// warnings there).
    #[test]
    fn model_exchange_attributes_say_what_the_runtime_does() {
        assert_eq!(
            text(&MODEL_EXCHANGE.attributes()),
            [
                ("needsExecutionTool", "false"),
                ("completedIntegratorStepNotNeeded", "false"),
                ("canBeInstantiatedOnlyOncePerProcess", "false"),
                ("canNotUseMemoryManagementFunctions", "true"),
                ("canGetAndSetFMUstate", "true"),
                ("canSerializeFMUstate", "true"),
                ("providesDirectionalDerivative", "false"),
            ]
        );
        assert_eq!(
            text(&MODEL_EXCHANGE.attributes3()),
            [
                ("needsExecutionTool", "false"),
                ("canBeInstantiatedOnlyOncePerProcess", "false"),
                ("canGetAndSetFMUState", "true"),
                ("canSerializeFMUState", "true"),
                ("providesDirectionalDerivatives", "false"),
                ("providesAdjointDerivatives", "false"),
                ("providesPerElementDependencies", "false"),
                ("needsCompletedIntegratorStep", "true"),
                ("providesEvaluateDiscreteStates", "false"),
            ]
        );
    }
}
