//! The guard every instance function goes through, the three functions that take no instance,
//! and [`export_fmi2!`](crate::export_fmi2), which writes a model's whole C surface.

use super::calls::Call;
use super::instance::Instance;
use super::logger::{LogCategory, Logger};
use super::registry::{self, Slot};
use super::state_machine::ModelState;
use super::status::{FmiError, Status};
use crate::model::Model;
use fmi_sys::fmi2::*;
use std::ffi::{CString, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::ptr::null_mut;
use std::sync::{Arc, Mutex, TryLockError};

/// The one guard: live-instance lookup (never a dereference of the importer's pointer), the
/// instance's lock, the allowed states, logging of the call and of its error, and
/// `catch_unwind`, so that no panic crosses the C boundary. A refused call leaves the instance as
/// it was; a failure or a panic puts it in the error state.
///
/// # Safety
/// `body` may dereference the raw pointers of its call as FMI 2.0 defines them.
pub unsafe fn guard<M: Model>(
    c: fmi2Component,
    call: Call,
    arguments: &dyn Fn() -> String,
    body: impl FnOnce(&mut Instance<M>) -> Result<(), FmiError>,
) -> fmi2Status {
    let Some(slot) = registry::lookup::<M>(c) else {
        return Status::Error.code(); // not a live instance of this FMU: nothing to log to
    };
    let name = call.name();
    let logger = &slot.logger;
    let mut inst = match slot.instance.try_lock() {
        Ok(inst) => inst,
        Err(TryLockError::Poisoned(poisoned)) => poisoned.into_inner(),
        Err(TryLockError::WouldBlock) => {
            logger.log(
                Status::Error,
                LogCategory::StatusError,
                &format!("{name}: refused: another call on this instance has not returned (an instance must not be called from two threads at once or from its own logger)"),
            );
            return Status::Error.code();
        }
    };
    let allowed = call.allowed();
    if !allowed.contains(inst.state) {
        let message = if allowed.is_empty() {
            format!("{name}: this FMU implements FMI 2.0 Co-Simulation only; Model Exchange functions are refused")
        } else {
            format!("{name} is not allowed in state {:?} (FMI 2.0 section 4.2.4)", inst.state)
        };
        logger.log(Status::Error, LogCategory::StatusError, &message);
        return Status::Error.code();
    }
    if logger.is_enabled(LogCategory::Calls) {
        logger.log(Status::Ok, LogCategory::Calls, &arguments());
    }
    inst.warned = false;
    let status = match catch_unwind(AssertUnwindSafe(|| body(&mut inst))) {
        Ok(Ok(())) if inst.warned => Status::Warning,
        Ok(Ok(())) => Status::Ok,
        Ok(Err(e)) => {
            if e.enters_error_state {
                inst.state = ModelState::Error;
            }
            logger.log(e.status, LogCategory::of_status(e.status), &format!("{name}: {}", e.message));
            e.status
        }
        Err(panic) => {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            inst.state = ModelState::Error;
            logger.log(
                Status::Error,
                LogCategory::StatusError,
                &format!("{name}: internal error ({what}); the instance is now in the error state"),
            );
            Status::Error
        }
    };
    if inst.free_requested {
        drop(inst);
        registry::unregister(c);
    }
    status.code()
}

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
    let name = unsafe { super::ffi::optional_string(instance_name) };
    let c_name = name.as_deref().and_then(|n| CString::new(n).ok()).unwrap_or_else(|| c"?".to_owned());
    let logger = Arc::new(Logger::new(&callbacks, c_name, logging_on));
    let fail = |message: &str| {
        logger.log(Status::Error, LogCategory::StatusError, &format!("fmi2Instantiate: {message}"));
        null_mut()
    };
    if name.as_ref().is_none_or(|n| n.is_empty()) {
        return fail("instanceName must be a non-empty string");
    }
    if fmu_type != fmi2Type_fmi2CoSimulation {
        return fail("fmuType must be fmi2CoSimulation: this FMU implements FMI 2.0 Co-Simulation only");
    }
    let given_guid = unsafe { super::ffi::optional_string(fmu_guid) }.unwrap_or_default();
    match Instance::<M>::new(logger.clone(), &given_guid) {
        Ok(instance) => registry::register(registry::reserve(), Slot { logger, instance: Mutex::new(instance) }),
        Err(e) => fail(&e.message),
    }
}

/// The error of a status query that has no answer.
pub fn status_not_available(kind: fmi2StatusKind) -> FmiError {
    FmiError::discard(format!("status kind {kind} is not available: fmi2DoStep never returns fmi2Pending"))
}

/// Exports model `$model` as an FMI 2.0 Co-Simulation library: every function of the standard,
/// each checked against the header's signature at compile time. Invoke it once, at the root of
/// the crate that is built as the FMU's `cdylib` (behind a cargo feature, so that two models
/// can still be linked into one test or tool binary).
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

            $crate::fmi2_functions!(__fmi2_export_functions { M });
        }
    };
}
