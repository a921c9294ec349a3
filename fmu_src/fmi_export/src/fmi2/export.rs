//! FMI 2.0's three functions that take no instance, and [`export_fmi2!`](crate::export_fmi2),
//! which writes a model's whole FMI 2.0 C surface.

use crate::instance::Instance;
use crate::logger::{LogCategory, Logger, Sink};
use crate::model::Model;
use crate::registry::{self, Slot};
use crate::state_machine::Interface;
use crate::status::{Fmi, FmiError, Status};
use fmi_sys::fmi2::*;
use std::ffi::{CString, c_char};
use std::panic::catch_unwind;
use std::ptr::null_mut;
use std::sync::{Arc, Mutex};

pub fn types_platform() -> *const c_char {
    fmi2TypesPlatform.as_ptr().cast()
}

pub fn version() -> *const c_char {
    fmi2Version.as_ptr().cast()
}

/// fmi2Instantiate for model `M`: checks the callbacks, the instance name, the interface type
/// and the GUID, then registers a new instance. Errors are logged through the importer's logger
/// (if it gave one) and return NULL.
///
/// # Safety
/// Arguments as FMI 2.0 defines them.
pub unsafe fn instantiate<M: Model>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    fmu_guid: fmi2String,
    functions: *const fmi2CallbackFunctions,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    catch_unwind(|| unsafe {
        instantiate_unguarded::<M>(instance_name, fmu_type, fmu_guid, functions, logging_on != 0)
    })
    .unwrap_or(null_mut())
}

unsafe fn instantiate_unguarded<M: Model>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    fmu_guid: fmi2String,
    functions: *const fmi2CallbackFunctions,
    logging_on: bool,
) -> fmi2Component {
    if functions.is_null() {
        return null_mut();
    }
    // SAFETY: non-NULL; the struct is copied, so the importer may free its own.
    let callbacks = unsafe { *functions };
    if callbacks.logger.is_none() {
        return null_mut(); // FMI 2.0 requires a logger; without one no error could be reported
    }
    let name = unsafe { crate::ffi::optional_string(instance_name) };
    let c_name = name.as_deref().and_then(|n| CString::new(n).ok()).unwrap_or_else(|| c"?".to_owned());
    let logger =
        Arc::new(Logger::new(Sink::Fmi2(callbacks.logger, callbacks.componentEnvironment), c_name, logging_on));
    let fail = |message: &str| {
        logger.log(Status::Error, LogCategory::StatusError, &format!("fmi2Instantiate: {message}"));
        null_mut()
    };
    if name.as_ref().is_none_or(|n| n.is_empty()) {
        return fail("instanceName must be a non-empty string");
    }
    let interface = if fmu_type == fmi2Type_fmi2CoSimulation {
        Interface::CoSimulation
    } else if fmu_type == fmi2Type_fmi2ModelExchange {
        Interface::ModelExchange
    } else {
        return fail(&format!("fmuType = {fmu_type} is neither fmi2ModelExchange nor fmi2CoSimulation"));
    };
    let given_guid = unsafe { crate::ffi::optional_string(fmu_guid) }.unwrap_or_default();
    match Instance::<M>::new(logger.clone(), interface, Fmi::V2, &given_guid) {
        Ok(instance) => registry::register(registry::reserve(), Slot { logger, instance: Mutex::new(instance) }),
        Err(e) => fail(&e.message),
    }
}

/// The error of a status query that has no answer.
pub fn status_not_available(kind: fmi2StatusKind) -> FmiError {
    FmiError::discard(format!("status kind {kind} is not available: fmi2DoStep never returns fmi2Pending"))
}

/// Exports model `$model` as an FMI 2.0 library (Co-Simulation, and Model Exchange if the model
/// offers it): every function of the standard, each checked against the header's signature at
/// compile time. [`export_fmi!`](crate::export_fmi) invokes it with its FMI 3.0 counterpart.
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        #[doc(hidden)]
        type __FmiExportModel = $model;

        #[doc(hidden)]
        #[allow(non_snake_case, unused_variables, clippy::missing_safety_doc)]
        pub mod __fmi2_exports {
            use super::__FmiExportModel as M;
            use $crate::fmi_sys::fmi2::*;

            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2GetTypesPlatform() -> *const ::std::ffi::c_char {
                $crate::fmi2::export::types_platform()
            }

            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2GetVersion() -> *const ::std::ffi::c_char {
                $crate::fmi2::export::version()
            }

            /// # Safety
            /// Arguments as FMI 2.0 defines them.
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Instantiate(
                instanceName: fmi2String,
                fmuType: fmi2Type,
                fmuGUID: fmi2String,
                fmuResourceLocation: fmi2String,
                functions: *const fmi2CallbackFunctions,
                visible: fmi2Boolean,
                loggingOn: fmi2Boolean,
            ) -> fmi2Component {
                unsafe { $crate::fmi2::export::instantiate::<M>(instanceName, fmuType, fmuGUID, functions, loggingOn) }
            }

            const _: fmi2GetTypesPlatformTYPE = Some(fmi2GetTypesPlatform);
            const _: fmi2GetVersionTYPE = Some(fmi2GetVersion);
            const _: fmi2InstantiateTYPE = Some(fmi2Instantiate);

            $crate::fmi2_functions!(__fmi_export_functions { M, fmi2, fmi2Component, code });
        }
    };
}
