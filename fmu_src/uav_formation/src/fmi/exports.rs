//! The `extern "C"` surface: every FMI 2.0 function, each going through one guard that checks
//! the instance pointer, the state machine, NULL arguments, and catches panics, so that no panic
//! ever crosses the C boundary. Signatures are checked against fmi-sys's bindgen types below.

#![allow(non_snake_case)]

use super::build_config::UAVS;
use super::instance::{INSTANCE_MAGIC, Instance};
use super::logger::{LogCategory, Logger};
use super::snapshot::StateHandle;
use super::state_machine::{Call, ModelState};
use super::status::{FmiError, FmiResult, Status};
use crate::variables::{Layout, guid::guid};
use fmi_sys::fmi2::*;
use std::ffi::{CStr, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::ptr::null_mut;

/// The one guard: instance pointer, allowed state, logging of the call and of its error, and
/// `catch_unwind`. A refused call leaves the instance as it was; a panic puts it in the error
/// state.
///
/// # Safety
/// `c` must be NULL or a pointer returned by `fmi2Instantiate` and not yet freed.
unsafe fn guard(c: fmi2Component, call: Call, f: impl FnOnce(&mut Instance) -> FmiResult) -> fmi2Status {
    let Some(inst) = (unsafe { instance(c) }) else {
        return Status::Error.code();
    };
    let name = call.c_name();
    if !call.allowed().contains(inst.state) {
        let message = if call == Call::ModelExchange {
            "model exchange is not supported: this FMU implements FMI 2.0 co-simulation only".to_string()
        } else {
            format!("{name} is not allowed in state {:?} (FMI 2.0 section 4.2.4)", inst.state)
        };
        inst.log(Status::Error, LogCategory::StatusError, &message);
        return Status::Error.code();
    }
    if inst.logger.is_enabled(LogCategory::Calls) {
        inst.log(Status::Ok, LogCategory::Calls, &name);
    }
    match catch_unwind(AssertUnwindSafe(|| f(inst))) {
        Ok(Ok(())) => Status::Ok.code(),
        Ok(Err(e)) => {
            inst.log(e.status, LogCategory::of_status(e.status), &format!("{name}: {}", e.message));
            e.status.code()
        }
        Err(panic) => {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            inst.state = ModelState::Error;
            inst.log(
                Status::Error,
                LogCategory::StatusError,
                &format!("{name}: internal error ({what}); the instance is now in the error state"),
            );
            Status::Error.code()
        }
    }
}

/// # Safety
/// As for [`guard`].
unsafe fn instance<'a>(c: fmi2Component) -> Option<&'a mut Instance> {
    let inst = c as *mut Instance;
    if inst.is_null() {
        return None;
    }
    // SAFETY: the caller promises a live instance; the magic catches most stale pointers.
    let inst = unsafe { &mut *inst };
    (inst.magic == INSTANCE_MAGIC).then_some(inst)
}

/// A C array as a slice; NULL is only accepted for an empty array.
///
/// # Safety
/// `ptr` must point to `n` valid elements when not NULL.
unsafe fn slice<'a, T>(ptr: *const T, n: usize, what: &str) -> FmiResult<&'a [T]> {
    if n == 0 {
        return Ok(&[]);
    }
    if ptr.is_null() {
        return Err(FmiError::error(format!("argument {what} must not be NULL (n = {n})")));
    }
    // SAFETY: non-NULL, and the importer guarantees n elements.
    Ok(unsafe { std::slice::from_raw_parts(ptr, n) })
}

/// # Safety
/// As for [`slice`], for writing.
unsafe fn slice_mut<'a, T>(ptr: *mut T, n: usize, what: &str) -> FmiResult<&'a mut [T]> {
    if n == 0 {
        return Ok(&mut []);
    }
    if ptr.is_null() {
        return Err(FmiError::error(format!("argument {what} must not be NULL (n = {n})")));
    }
    // SAFETY: non-NULL, and the importer guarantees n writable elements.
    Ok(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
}

fn not_null<T>(ptr: *const T, what: &str) -> FmiResult {
    if ptr.is_null() { Err(FmiError::error(format!("argument {what} must not be NULL"))) } else { Ok(()) }
}

// ----- not bound to an instance ----------------------------------------------------------------

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    fmi2TypesPlatform.as_ptr().cast()
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    fmi2Version.as_ptr().cast()
}

/// # Safety
/// Arguments as FMI 2.0 defines them.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    _fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    catch_unwind(|| unsafe { instantiate(instanceName, fmuType, fmuGUID, functions, loggingOn != 0) })
        .unwrap_or(null_mut())
}

/// # Safety
/// As for [`fmi2Instantiate`].
unsafe fn instantiate(
    name: fmi2String,
    fmu_type: fmi2Type,
    fmu_guid: fmi2String,
    functions: *const fmi2CallbackFunctions,
    logging_on: bool,
) -> fmi2Component {
    if functions.is_null() {
        return null_mut();
    }
    // SAFETY: non-NULL; the struct is copied, the importer may free its own.
    let callbacks = unsafe { *functions };
    if callbacks.logger.is_none() {
        return null_mut();
    }
    let given_name = if name.is_null() { None } else { Some(unsafe { CStr::from_ptr(name) }.to_owned()) };
    let logger = Logger::new(&callbacks, given_name.clone().unwrap_or_else(|| c"?".to_owned()), logging_on);
    let fail = |message: &str| {
        logger.log(Status::Error, LogCategory::StatusError, &format!("fmi2Instantiate: {message}"));
        null_mut()
    };
    if given_name.as_ref().is_none_or(|n| n.is_empty()) {
        return fail("instanceName must be a non-empty string");
    }
    if fmu_type != fmi2Type_fmi2CoSimulation {
        return fail("fmuType must be fmi2CoSimulation: this FMU implements co-simulation only");
    }
    let layout = Layout::new(UAVS);
    let expected = guid(&layout);
    let given = if fmu_guid.is_null() {
        String::new()
    } else {
        unsafe { CStr::from_ptr(fmu_guid) }.to_string_lossy().into_owned()
    };
    if given != expected {
        return fail(&format!(
            "fmuGUID {given:?} does not match this binary's GUID {expected}: modelDescription.xml and binary come from different builds"
        ));
    }
    Box::into_raw(Box::new(Instance::new(logger, layout, expected))).cast()
}

/// # Safety
/// `c` as for [`guard`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    let mut free = false;
    unsafe {
        guard(c, Call::FreeInstance, |_| {
            free = true;
            Ok(())
        })
    };
    if free {
        let inst = c as *mut Instance;
        // SAFETY: checked live by the guard; the magic is cleared so a second free is refused.
        unsafe {
            (*inst).magic = 0;
            drop(Box::from_raw(inst));
        }
    }
}

// ----- common functions ------------------------------------------------------------------------

/// # Safety
/// Arguments as FMI 2.0 defines them.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    unsafe {
        guard(c, Call::SetDebugLogging, |inst| {
            let names = slice(categories, nCategories, "categories")?
                .iter()
                .map(|&p| {
                    not_null(p, "categories[k]")?;
                    Ok(CStr::from_ptr(p).to_string_lossy().into_owned())
                })
                .collect::<FmiResult<Vec<String>>>()?;
            inst.set_debug_logging(loggingOn != 0, &names)
        })
    }
}

/// # Safety
/// Arguments as FMI 2.0 defines them.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    toleranceDefined: fmi2Boolean,
    tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    unsafe {
        guard(c, Call::SetupExperiment, |inst| {
            inst.setup_experiment(
                (toleranceDefined != 0).then_some(tolerance),
                startTime,
                (stopTimeDefined != 0).then_some(stopTime),
            )
        })
    }
}

/// # Safety
/// `c` as for [`guard`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    unsafe { guard(c, Call::EnterInitializationMode, |inst| inst.enter_initialization_mode()) }
}

/// # Safety
/// `c` as for [`guard`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    unsafe { guard(c, Call::ExitInitializationMode, |inst| inst.exit_initialization_mode()) }
}

/// # Safety
/// `c` as for [`guard`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    unsafe { guard(c, Call::Terminate, |inst| inst.terminate()) }
}

/// # Safety
/// `c` as for [`guard`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    unsafe { guard(c, Call::Reset, |inst| inst.reset()) }
}

/// # Safety
/// Arrays of `nvr` elements as FMI 2.0 defines them.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe { guard(c, Call::GetReal, |inst| inst.get_real(slice(vr, nvr, "vr")?, slice_mut(value, nvr, "value")?)) }
}

/// # Safety
/// Arrays of `nvr` elements as FMI 2.0 defines them.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe {
        guard(c, Call::GetInteger, |inst| inst.get_integer(slice(vr, nvr, "vr")?, slice_mut(value, nvr, "value")?))
    }
}

/// # Safety
/// Arrays of `nvr` elements as FMI 2.0 defines them.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        guard(c, Call::GetBoolean, |inst| {
            let vrs = slice(vr, nvr, "vr")?;
            let out = slice_mut(value, nvr, "value")?;
            let mut values = vec![false; nvr];
            inst.get_boolean(vrs, &mut values)?;
            for (slot, v) in out.iter_mut().zip(values) {
                *slot = if v { fmi2True as fmi2Boolean } else { fmi2False as fmi2Boolean };
            }
            Ok(())
        })
    }
}

/// # Safety
/// Arrays of `nvr` elements as FMI 2.0 defines them.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    unsafe {
        guard(c, Call::GetString, |inst| {
            let vrs = slice(vr, nvr, "vr")?;
            slice_mut(value, nvr, "value")?;
            vrs.first().map_or(Ok(()), |&vr| Err(inst.string_variable(vr)))
        })
    }
}

/// # Safety
/// Arrays of `nvr` elements as FMI 2.0 defines them.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    unsafe { guard(c, Call::SetReal, |inst| inst.set_real(slice(vr, nvr, "vr")?, slice(value, nvr, "value")?)) }
}

/// # Safety
/// Arrays of `nvr` elements as FMI 2.0 defines them.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    unsafe { guard(c, Call::SetInteger, |inst| inst.set_integer(slice(vr, nvr, "vr")?, slice(value, nvr, "value")?)) }
}

/// # Safety
/// Arrays of `nvr` elements as FMI 2.0 defines them.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    unsafe {
        guard(c, Call::SetBoolean, |inst| {
            let values: Vec<bool> = slice(value, nvr, "value")?.iter().map(|&b| b != 0).collect();
            inst.set_boolean(slice(vr, nvr, "vr")?, &values)
        })
    }
}

/// # Safety
/// Arrays of `nvr` elements as FMI 2.0 defines them.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    unsafe {
        guard(c, Call::SetString, |inst| {
            let vrs = slice(vr, nvr, "vr")?;
            slice(value, nvr, "value")?;
            vrs.first().map_or(Ok(()), |&vr| Err(inst.string_variable(vr)))
        })
    }
}

// ----- FMU states ------------------------------------------------------------------------------

/// # Safety
/// `FMUstate` must point to NULL or to a state of this instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    unsafe {
        guard(c, Call::GetFMUstate, |inst| {
            not_null(FMUstate, "FMUstate")?;
            let existing = (!(*FMUstate).is_null()).then_some(*FMUstate as StateHandle);
            *FMUstate = inst.get_fmu_state(existing)? as fmi2FMUstate;
            Ok(())
        })
    }
}

/// # Safety
/// `FMUstate` must be a state of this instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    unsafe { guard(c, Call::SetFMUstate, |inst| inst.set_fmu_state(FMUstate as StateHandle)) }
}

/// # Safety
/// `FMUstate` must point to a state of this instance (or to NULL: nothing to free).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    unsafe {
        guard(c, Call::FreeFMUstate, |inst| {
            if FMUstate.is_null() || (*FMUstate).is_null() {
                return Ok(());
            }
            inst.free_fmu_state(*FMUstate as StateHandle)?;
            *FMUstate = null_mut();
            Ok(())
        })
    }
}

/// # Safety
/// `FMUstate` must be a state of this instance, `size` writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    unsafe {
        guard(c, Call::SerializedFMUstateSize, |inst| {
            not_null(size, "size")?;
            *size = inst.serialize_fmu_state(FMUstate as StateHandle)?.len();
            Ok(())
        })
    }
}

/// # Safety
/// `serializedState` must have `size` writable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    unsafe {
        guard(c, Call::SerializeFMUstate, |inst| {
            let bytes = inst.serialize_fmu_state(FMUstate as StateHandle)?;
            if size < bytes.len() {
                return Err(FmiError::error(format!(
                    "size = {size} is smaller than fmi2SerializedFMUstateSize = {}",
                    bytes.len()
                )));
            }
            let out = slice_mut(serializedState.cast::<u8>(), bytes.len(), "serializedState")?;
            out.copy_from_slice(&bytes);
            Ok(())
        })
    }
}

/// # Safety
/// `serializedState` must have `size` readable bytes; `FMUstate` writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        guard(c, Call::DeSerializeFMUstate, |inst| {
            not_null(FMUstate, "FMUstate")?;
            let bytes = slice(serializedState.cast::<u8>(), size, "serializedState")?;
            *FMUstate = inst.deserialize_fmu_state(bytes)? as fmi2FMUstate;
            Ok(())
        })
    }
}

/// # Safety
/// `c` as for [`guard`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    _vUnknown_ref: *const fmi2ValueReference,
    _nUnknown: usize,
    _vKnown_ref: *const fmi2ValueReference,
    _nKnown: usize,
    _dvKnown: *const fmi2Real,
    _dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        guard(c, Call::GetDirectionalDerivative, |_| {
            Err(FmiError::error("not supported: providesDirectionalDerivative = false"))
        })
    }
}

// ----- co-simulation ---------------------------------------------------------------------------

/// # Safety
/// `c` as for [`guard`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *const fmi2Real,
) -> fmi2Status {
    unsafe {
        guard(c, Call::SetRealInputDerivatives, |_| {
            Err(FmiError::error("not supported: canInterpolateInputs = false (inputs are held over a step)"))
        })
    }
}

/// # Safety
/// `c` as for [`guard`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        guard(c, Call::GetRealOutputDerivatives, |_| {
            Err(FmiError::error("not supported: maxOutputDerivativeOrder = 0"))
        })
    }
}

/// # Safety
/// `c` as for [`guard`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    unsafe { guard(c, Call::DoStep, |inst| inst.do_step(currentCommunicationPoint, communicationStepSize)) }
}

/// # Safety
/// `c` as for [`guard`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    unsafe { guard(c, Call::CancelStep, |_| Err(FmiError::error("not supported: canRunAsynchronuously = false"))) }
}

fn status_not_available(kind: fmi2StatusKind) -> FmiError {
    FmiError::discard(format!(
        "status kind {kind} is not available: fmi2DoStep never returns fmi2Pending or fmi2Discard"
    ))
}

/// # Safety
/// `value` must be writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Status) -> fmi2Status {
    unsafe {
        guard(c, Call::GetStatus, |_| {
            not_null(value, "value")?;
            Err(status_not_available(s))
        })
    }
}

/// # Safety
/// `value` must be writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status {
    unsafe {
        guard(c, Call::GetRealStatus, |inst| {
            not_null(value, "value")?;
            if s != fmi2StatusKind_fmi2LastSuccessfulTime {
                return Err(status_not_available(s));
            }
            *value = inst.last_successful_time();
            Ok(())
        })
    }
}

/// # Safety
/// `value` must be writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe {
        guard(c, Call::GetIntegerStatus, |_| {
            not_null(value, "value")?;
            Err(status_not_available(s))
        })
    }
}

/// # Safety
/// `value` must be writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        guard(c, Call::GetBooleanStatus, |_| {
            not_null(value, "value")?;
            if s != fmi2StatusKind_fmi2Terminated {
                return Err(status_not_available(s));
            }
            *value = fmi2False as fmi2Boolean; // the FMU never asks to end the simulation
            Ok(())
        })
    }
}

/// # Safety
/// `value` must be writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    unsafe {
        guard(c, Call::GetStringStatus, |_| {
            not_null(value, "value")?;
            Err(status_not_available(s))
        })
    }
}

// ----- model exchange: refused (co-simulation only) ---------------------------------------------

macro_rules! model_exchange_refused {
    ($( $name:ident ( $($arg:ident : $ty:ty),* ) ),* $(,)?) => {$(
        /// Model exchange is not implemented: always fmi2Error with a log message.
        ///
        /// # Safety
        /// `c` as for [`guard`].
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(c: fmi2Component, $($arg: $ty),*) -> fmi2Status {
            $( let _ = $arg; )*
            unsafe { guard(c, Call::ModelExchange, |_| Ok(())) }
        }
    )*};
}

model_exchange_refused!(
    fmi2EnterEventMode(),
    fmi2NewDiscreteStates(_event_info: *mut fmi2EventInfo),
    fmi2EnterContinuousTimeMode(),
    fmi2CompletedIntegratorStep(_no_set_prior: fmi2Boolean, _enter_event_mode: *mut fmi2Boolean, _terminate: *mut fmi2Boolean),
    fmi2SetTime(_time: fmi2Real),
    fmi2SetContinuousStates(_x: *const fmi2Real, _nx: usize),
    fmi2GetDerivatives(_derivatives: *mut fmi2Real, _nx: usize),
    fmi2GetEventIndicators(_indicators: *mut fmi2Real, _ni: usize),
    fmi2GetContinuousStates(_x: *mut fmi2Real, _nx: usize),
    fmi2GetNominalsOfContinuousStates(_x_nominal: *mut fmi2Real, _nx: usize),
);

// ----- every signature checked against the standard's header (via fmi-sys) ---------------------

const _: () = {
    let _: fmi2GetTypesPlatformTYPE = Some(fmi2GetTypesPlatform);
    let _: fmi2GetVersionTYPE = Some(fmi2GetVersion);
    let _: fmi2SetDebugLoggingTYPE = Some(fmi2SetDebugLogging);
    let _: fmi2InstantiateTYPE = Some(fmi2Instantiate);
    let _: fmi2FreeInstanceTYPE = Some(fmi2FreeInstance);
    let _: fmi2SetupExperimentTYPE = Some(fmi2SetupExperiment);
    let _: fmi2EnterInitializationModeTYPE = Some(fmi2EnterInitializationMode);
    let _: fmi2ExitInitializationModeTYPE = Some(fmi2ExitInitializationMode);
    let _: fmi2TerminateTYPE = Some(fmi2Terminate);
    let _: fmi2ResetTYPE = Some(fmi2Reset);
    let _: fmi2GetRealTYPE = Some(fmi2GetReal);
    let _: fmi2GetIntegerTYPE = Some(fmi2GetInteger);
    let _: fmi2GetBooleanTYPE = Some(fmi2GetBoolean);
    let _: fmi2GetStringTYPE = Some(fmi2GetString);
    let _: fmi2SetRealTYPE = Some(fmi2SetReal);
    let _: fmi2SetIntegerTYPE = Some(fmi2SetInteger);
    let _: fmi2SetBooleanTYPE = Some(fmi2SetBoolean);
    let _: fmi2SetStringTYPE = Some(fmi2SetString);
    let _: fmi2GetFMUstateTYPE = Some(fmi2GetFMUstate);
    let _: fmi2SetFMUstateTYPE = Some(fmi2SetFMUstate);
    let _: fmi2FreeFMUstateTYPE = Some(fmi2FreeFMUstate);
    let _: fmi2SerializedFMUstateSizeTYPE = Some(fmi2SerializedFMUstateSize);
    let _: fmi2SerializeFMUstateTYPE = Some(fmi2SerializeFMUstate);
    let _: fmi2DeSerializeFMUstateTYPE = Some(fmi2DeSerializeFMUstate);
    let _: fmi2GetDirectionalDerivativeTYPE = Some(fmi2GetDirectionalDerivative);
    let _: fmi2SetRealInputDerivativesTYPE = Some(fmi2SetRealInputDerivatives);
    let _: fmi2GetRealOutputDerivativesTYPE = Some(fmi2GetRealOutputDerivatives);
    let _: fmi2DoStepTYPE = Some(fmi2DoStep);
    let _: fmi2CancelStepTYPE = Some(fmi2CancelStep);
    let _: fmi2GetStatusTYPE = Some(fmi2GetStatus);
    let _: fmi2GetRealStatusTYPE = Some(fmi2GetRealStatus);
    let _: fmi2GetIntegerStatusTYPE = Some(fmi2GetIntegerStatus);
    let _: fmi2GetBooleanStatusTYPE = Some(fmi2GetBooleanStatus);
    let _: fmi2GetStringStatusTYPE = Some(fmi2GetStringStatus);
    let _: fmi2EnterEventModeTYPE = Some(fmi2EnterEventMode);
    let _: fmi2NewDiscreteStatesTYPE = Some(fmi2NewDiscreteStates);
    let _: fmi2EnterContinuousTimeModeTYPE = Some(fmi2EnterContinuousTimeMode);
    let _: fmi2CompletedIntegratorStepTYPE = Some(fmi2CompletedIntegratorStep);
    let _: fmi2SetTimeTYPE = Some(fmi2SetTime);
    let _: fmi2SetContinuousStatesTYPE = Some(fmi2SetContinuousStates);
    let _: fmi2GetDerivativesTYPE = Some(fmi2GetDerivatives);
    let _: fmi2GetEventIndicatorsTYPE = Some(fmi2GetEventIndicators);
    let _: fmi2GetContinuousStatesTYPE = Some(fmi2GetContinuousStates);
    let _: fmi2GetNominalsOfContinuousStatesTYPE = Some(fmi2GetNominalsOfContinuousStates);
};
