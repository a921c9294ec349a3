//! FMI 3.0's four functions that take no instance, and [`export_fmi3!`](crate::export_fmi3),
//! which writes a model's whole FMI 3.0 C surface.

use crate::instance::Instance;
use crate::logger::{LogCategory, Logger, Sink};
use crate::model::Model;
use crate::registry::{self, Slot};
use crate::state_machine::Interface;
use crate::status::{Fmi, Status};
use fmi_sys::fmi3::*;
use std::ffi::{CString, c_char};
use std::panic::catch_unwind;
use std::ptr::null_mut;
use std::sync::{Arc, Mutex};

pub fn version() -> *const c_char {
    fmi3Version.as_ptr().cast()
}

/// What fmi3InstantiateCoSimulation asks beyond the common arguments.
#[derive(Clone, Copy, Debug)]
pub struct CoSimulationRequest {
    pub event_mode_used: bool,
    pub n_required_intermediate_variables: usize,
}

/// fmi3InstantiateModelExchange (`cs` = None) and fmi3InstantiateCoSimulation for model `M`:
/// checks the instance name, the interface and the instantiation token, then registers a new
/// instance. Errors are logged through the importer's callback (if it gave one: FMI 3.0 allows
/// none) and return NULL.
///
/// # Safety
/// Arguments as FMI 3.0 defines them.
pub unsafe fn instantiate<M: Model>(
    instance_name: fmi3String,
    token: fmi3String,
    logging_on: fmi3Boolean,
    environment: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
    cs: Option<CoSimulationRequest>,
) -> fmi3Instance {
    catch_unwind(|| unsafe {
        instantiate_unguarded::<M>(instance_name, token, logging_on, environment, log_message, cs)
    })
    .unwrap_or(null_mut())
}

unsafe fn instantiate_unguarded<M: Model>(
    instance_name: fmi3String,
    token: fmi3String,
    logging_on: bool,
    environment: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
    cs: Option<CoSimulationRequest>,
) -> fmi3Instance {
    let name = unsafe { crate::ffi::optional_string(instance_name) };
    let c_name = name.as_deref().and_then(|n| CString::new(n).ok()).unwrap_or_else(|| c"?".to_owned());
    let logger = Arc::new(Logger::new(Sink::Fmi3(log_message, environment), c_name, logging_on));
    let function = if cs.is_some() { "fmi3InstantiateCoSimulation" } else { "fmi3InstantiateModelExchange" };
    let fail = |message: &str| {
        logger.log(Status::Error, LogCategory::StatusError, &format!("{function}: {message}"));
        null_mut()
    };
    if name.as_ref().is_none_or(|n| n.trim().is_empty()) {
        return fail("instanceName must be a non-empty string");
    }
    if let Some(request) = cs {
        if request.event_mode_used {
            return fail("eventModeUsed = true, but hasEventMode = false: this FMU steps without event mode");
        }
        if request.n_required_intermediate_variables > 0 {
            return fail("requiredIntermediateVariables given, but providesIntermediateUpdate = false");
        }
    }
    let interface = if cs.is_some() { Interface::CoSimulation } else { Interface::ModelExchange };
    let given = unsafe { crate::ffi::optional_string(token) }.unwrap_or_default();
    match Instance::<M>::new(logger.clone(), interface, Fmi::V3, &given) {
        Ok(instance) => registry::register(registry::reserve(), Slot { logger, instance: Mutex::new(instance) }),
        Err(e) => fail(&e.message),
    }
}

/// fmi3InstantiateScheduledExecution: refused with a message.
///
/// # Safety
/// Arguments as FMI 3.0 defines them.
pub unsafe fn refuse_scheduled_execution(
    instance_name: fmi3String,
    environment: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
) -> fmi3Instance {
    let _ = catch_unwind(|| {
        let name = unsafe { crate::ffi::optional_string(instance_name) }.unwrap_or_default();
        let logger = Logger::new(Sink::Fmi3(log_message, environment), CString::new(name).unwrap_or_default(), true);
        logger.log(
            Status::Error,
            LogCategory::StatusError,
            "fmi3InstantiateScheduledExecution: this FMU offers Co-Simulation and Model Exchange, not Scheduled Execution",
        );
    });
    null_mut()
}

/// Exports model `$model` as an FMI 3.0 library (Co-Simulation, and Model Exchange if the model
/// offers it): every function of the standard, each checked against the header's signature at
/// compile time. [`export_fmi!`](crate::export_fmi) invokes it with its FMI 2.0 counterpart.
#[macro_export]
macro_rules! export_fmi3 {
    ($model:ty) => {
        #[doc(hidden)]
        type __Fmi3ExportModel = $model;

        #[doc(hidden)]
        #[allow(non_snake_case, unused_variables, clippy::missing_safety_doc)]
        pub mod __fmi3_exports {
            use super::__Fmi3ExportModel as M;
            use $crate::fmi_sys::fmi3::*;

            #[unsafe(no_mangle)]
            pub extern "C" fn fmi3GetVersion() -> *const ::std::ffi::c_char {
                $crate::fmi3::export::version()
            }

            /// # Safety
            /// Arguments as FMI 3.0 defines them.
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3InstantiateModelExchange(
                instanceName: fmi3String,
                instantiationToken: fmi3String,
                resourcePath: fmi3String,
                visible: fmi3Boolean,
                loggingOn: fmi3Boolean,
                instanceEnvironment: fmi3InstanceEnvironment,
                logMessage: fmi3LogMessageCallback,
            ) -> fmi3Instance {
                unsafe {
                    $crate::fmi3::export::instantiate::<M>(
                        instanceName,
                        instantiationToken,
                        loggingOn,
                        instanceEnvironment,
                        logMessage,
                        None,
                    )
                }
            }

            /// # Safety
            /// Arguments as FMI 3.0 defines them.
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
                instanceName: fmi3String,
                instantiationToken: fmi3String,
                resourcePath: fmi3String,
                visible: fmi3Boolean,
                loggingOn: fmi3Boolean,
                eventModeUsed: fmi3Boolean,
                earlyReturnAllowed: fmi3Boolean,
                requiredIntermediateVariables: *const fmi3ValueReference,
                nRequiredIntermediateVariables: usize,
                instanceEnvironment: fmi3InstanceEnvironment,
                logMessage: fmi3LogMessageCallback,
                intermediateUpdate: fmi3IntermediateUpdateCallback,
            ) -> fmi3Instance {
                let request = $crate::fmi3::export::CoSimulationRequest {
                    event_mode_used: eventModeUsed,
                    n_required_intermediate_variables: nRequiredIntermediateVariables,
                };
                unsafe {
                    $crate::fmi3::export::instantiate::<M>(
                        instanceName,
                        instantiationToken,
                        loggingOn,
                        instanceEnvironment,
                        logMessage,
                        Some(request),
                    )
                }
            }

            /// # Safety
            /// Arguments as FMI 3.0 defines them.
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
                instanceName: fmi3String,
                instantiationToken: fmi3String,
                resourcePath: fmi3String,
                visible: fmi3Boolean,
                loggingOn: fmi3Boolean,
                instanceEnvironment: fmi3InstanceEnvironment,
                logMessage: fmi3LogMessageCallback,
                clockUpdate: fmi3ClockUpdateCallback,
                lockPreemption: fmi3LockPreemptionCallback,
                unlockPreemption: fmi3UnlockPreemptionCallback,
            ) -> fmi3Instance {
                unsafe {
                    $crate::fmi3::export::refuse_scheduled_execution(instanceName, instanceEnvironment, logMessage)
                }
            }

            const _: fmi3GetVersionTYPE = Some(fmi3GetVersion);
            const _: fmi3InstantiateModelExchangeTYPE = Some(fmi3InstantiateModelExchange);
            const _: fmi3InstantiateCoSimulationTYPE = Some(fmi3InstantiateCoSimulation);
            const _: fmi3InstantiateScheduledExecutionTYPE = Some(fmi3InstantiateScheduledExecution);

            $crate::fmi3_functions!(__fmi_export_functions { M, fmi3, fmi3Instance, code3 });
        }
    };
}
