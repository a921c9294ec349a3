//! The layer through its FMI 3.0 C surface, with its test model (x' = -k (x - u), x(0) = 1,
//! solved exactly in Co-Simulation: x(t) = u + (x0 - u) e^(-k t)), in both interfaces.

use crate::test_model::__fmi3_exports::*;
use crate::test_model::Decay;
use crate::variables::Table;
use fmi_sys::fmi3::*;
use std::ffi::{CStr, CString, c_void};
use std::ptr::{null, null_mut};
use std::sync::Mutex;

static MESSAGES: Mutex<Vec<String>> = Mutex::new(Vec::new());

unsafe extern "C" fn log_message(_env: *mut c_void, _status: fmi3Status, _category: fmi3String, message: fmi3String) {
    let text = unsafe { CStr::from_ptr(message) }.to_string_lossy().into_owned();
    if let Ok(mut m) = MESSAGES.lock() {
        m.push(text);
    }
}

fn logged(needle: &str) -> bool {
    MESSAGES.lock().map(|m| m.iter().any(|s| s.contains(needle))).unwrap_or(false)
}

fn vr(name: &str) -> u32 {
    Table::<Decay>::of(2).find(name).expect(name).vr
}

fn instantiate(name: &str, cs: bool, token: &str, event_mode: bool) -> fmi3Instance {
    let (n, t) = (CString::new(name).unwrap(), CString::new(token).unwrap());
    unsafe {
        if cs {
            fmi3InstantiateCoSimulation(
                n.as_ptr(),
                t.as_ptr(),
                null(),
                false,
                false,
                event_mode,
                false,
                null(),
                0,
                null_mut(),
                Some(log_message),
                None,
            )
        } else {
            fmi3InstantiateModelExchange(n.as_ptr(), t.as_ptr(), null(), false, false, null_mut(), Some(log_message))
        }
    }
}

fn token() -> String {
    crate::fmi3::instantiation_token::<Decay>(2)
}

#[test]
fn co_simulation_steps_exactly_and_reports_time() {
    let c = instantiate("cs3", true, &token(), false);
    assert!(!c.is_null());
    unsafe {
        assert_eq!(fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0), fmi3Status_fmi3OK);
        assert_eq!(fmi3ExitInitializationMode(c), fmi3Status_fmi3OK);
        let (mut event, mut terminate, mut early, mut last) = (true, true, true, 0.0);
        let status = fmi3DoStep(c, 0.0, 0.5, true, &mut event, &mut terminate, &mut early, &mut last);
        assert_eq!(status, fmi3Status_fmi3OK);
        assert!(!event && !terminate && !early && last == 0.5);
        let (mut x, mut t) = (f64::NAN, f64::NAN);
        assert_eq!(fmi3GetFloat64(c, &vr("x"), 1, &mut x, 1), fmi3Status_fmi3OK);
        assert!((x - (-0.5f64).exp()).abs() <= f64::EPSILON, "x = e^-0.5 to an ulp: {x}");
        let time_vr = Table::<Decay>::of(2).count();
        assert_eq!(fmi3GetFloat64(c, &time_vr, 1, &mut t, 1), fmi3Status_fmi3OK);
        assert_eq!(t, 0.5, "the independent variable is the FMU's time");
        assert_eq!(fmi3SetFloat64(c, &time_vr, 1, &1.0, 1), fmi3Status_fmi3Error);
        assert!(logged("is time, the independent variable"));
        let mut f = 0.0f32;
        assert_eq!(fmi3GetFloat32(c, &vr("k"), 1, &mut f, 1), fmi3Status_fmi3Error);
        assert!(logged("value reference 0 (k) is a Float64, not a Float32 (this FMU has no Float32 variables)"));
        assert_eq!(fmi3GetFloat64(c, &vr("x"), 1, &mut x, 2), fmi3Status_fmi3Error);
        assert!(logged("nValues = 2 differs from nValueReferences = 1"));
        assert_eq!(fmi3EnterEventMode(c), fmi3Status_fmi3Error);
        assert!(logged("hasEventMode = false"));
        assert_eq!(fmi3SetTime(c, 1.0), fmi3Status_fmi3Error);
        assert!(logged("fmi3SetTime is a Model Exchange function"));
        fmi3FreeInstance(c);
    }
}

#[test]
fn instantiation_checks_token_and_event_mode() {
    assert!(instantiate("bad-token", true, "{00000000-0000-0000-0000-000000000000}", false).is_null());
    assert!(logged("instantiationToken"));
    assert!(instantiate("fmi2-token", true, &crate::fmi2::guid_of::<Decay>(2), false).is_null(), "not FMI 2.0's GUID");
    assert!(instantiate("event-mode", true, &token(), true).is_null());
    assert!(logged("eventModeUsed = true"));
}

/// Model Exchange: the importer owns time and the state; the derivative is -k (x - u) at the
/// state it set, and the time events come every second.
#[test]
fn model_exchange_evaluates_the_state_the_importer_sets() {
    let c = instantiate("me3", false, &token(), false);
    assert!(!c.is_null());
    unsafe {
        let mut nx = 0;
        assert_eq!(fmi3GetNumberOfContinuousStates(c, &mut nx), fmi3Status_fmi3OK);
        assert_eq!(nx, 1);
        assert_eq!(fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0), fmi3Status_fmi3OK);
        assert_eq!(fmi3ExitInitializationMode(c), fmi3Status_fmi3OK);
        let mut flags = [true; 5];
        let mut next = f64::NAN;
        let [a, b, cc, d, e] = &mut flags;
        assert_eq!(fmi3UpdateDiscreteStates(c, a, b, cc, d, e, &mut next), fmi3Status_fmi3OK);
        assert!(flags[4] && next == 1.0, "next time event at 1 s: {flags:?} {next}");
        assert_eq!(fmi3EnterContinuousTimeMode(c), fmi3Status_fmi3OK);
        let (mut x, mut dx) = ([f64::NAN], [f64::NAN]);
        assert_eq!(fmi3GetContinuousStates(c, x.as_mut_ptr(), 1), fmi3Status_fmi3OK);
        assert_eq!(fmi3GetContinuousStateDerivatives(c, dx.as_mut_ptr(), 1), fmi3Status_fmi3OK);
        assert_eq!((x[0], dx[0]), (1.0, -1.0), "x0 = 1, k = 1, u = 0");
        assert_eq!(fmi3SetTime(c, 0.25), fmi3Status_fmi3OK);
        assert_eq!(fmi3SetContinuousStates(c, [0.5].as_ptr(), 1), fmi3Status_fmi3OK);
        assert_eq!(fmi3GetContinuousStateDerivatives(c, dx.as_mut_ptr(), 1), fmi3Status_fmi3OK);
        assert_eq!(dx[0], -0.5);
        let mut elapsed = 0.0;
        assert_eq!(fmi3GetFloat64(c, &vr("elapsed"), 1, &mut elapsed, 1), fmi3Status_fmi3OK);
        assert_eq!(elapsed, 0.25, "outputs follow SetTime");
        assert_eq!(fmi3SetContinuousStates(c, [f64::NAN].as_ptr(), 1), fmi3Status_fmi3Error);
        assert!(logged("is not finite; nothing was set"));
        assert_eq!(fmi3SetContinuousStates(c, [0.5, 0.5].as_ptr(), 2), fmi3Status_fmi3Error);
        assert!(logged("nx = 2, but this FMU has 1 continuous states"));
        assert_eq!(fmi3SetInt32(c, &vr("behaviour"), 1, &0, 1), fmi3Status_fmi3Error);
        assert!(logged("behaviour can change only at an event"));
        let (mut enter, mut stop) = (true, true);
        assert_eq!(fmi3CompletedIntegratorStep(c, true, &mut enter, &mut stop), fmi3Status_fmi3OK);
        assert!(!enter && !stop);
        let (mut ev, mut te, mut ea, mut la) = (false, false, false, 0.0);
        assert_eq!(fmi3DoStep(c, 0.0, 0.1, true, &mut ev, &mut te, &mut ea, &mut la), fmi3Status_fmi3Error);
        assert!(logged("fmi3DoStep is a Co-Simulation function; this instance was instantiated for Model Exchange"));
        assert_eq!(fmi3Terminate(c), fmi3Status_fmi3OK);
        fmi3FreeInstance(c);
    }
}

// ----- the remaining rules of the layer (found by cargo mutants) ---------------------------------

#[test]
fn the_version() {
    assert_eq!(unsafe { CStr::from_ptr(fmi3GetVersion()) }.to_str(), Ok("3.0"));
}

/// A running Model Exchange instance of the test model: initialized at `start` with
/// `behaviour`, in Event Mode.
fn model_exchange(name: &str, start: f64, behaviour: i32) -> fmi3Instance {
    let c = instantiate(name, false, &token(), false);
    assert!(!c.is_null(), "{name}");
    unsafe {
        assert_eq!(fmi3SetInt32(c, &vr("behaviour"), 1, &behaviour, 1), fmi3Status_fmi3OK);
        assert_eq!(fmi3EnterInitializationMode(c, false, 0.0, start, false, 0.0), fmi3Status_fmi3OK);
        let status = fmi3ExitInitializationMode(c);
        let expected = if behaviour == 3 { fmi3Status_fmi3Warning } else { fmi3Status_fmi3OK };
        assert_eq!(status, expected, "{name}: a warning at instantiation with behaviour 3 only");
    }
    c
}

#[test]
fn model_exchange_time_is_model_time_from_the_start_time_on() {
    let c = model_exchange("me3-time", 10.0, 0);
    unsafe {
        assert_eq!(fmi3SetTime(c, f64::NAN), fmi3Status_fmi3Error);
        assert!(logged("time = NaN must be finite and not before startTime = 10"));
        assert_eq!(fmi3SetTime(c, 9.5), fmi3Status_fmi3Error, "before the start time");
        assert!(logged("time = 9.5 must be finite and not before startTime = 10"));
        assert_eq!(fmi3SetTime(c, 10.0), fmi3Status_fmi3OK, "the start time itself");
        let mut elapsed = f64::NAN;
        assert_eq!(fmi3GetFloat64(c, &vr("elapsed"), 1, &mut elapsed, 1), fmi3Status_fmi3OK);
        assert_eq!(elapsed, 0.0);
        assert_eq!(fmi3SetTime(c, 10.25), fmi3Status_fmi3OK);
        assert_eq!(fmi3GetFloat64(c, &vr("elapsed"), 1, &mut elapsed, 1), fmi3Status_fmi3OK);
        assert_eq!(elapsed, 0.25, "the model sees the time since the start");
        let mut flags = [true; 5];
        let mut next = f64::NAN;
        let [a, b, cc, d, e] = &mut flags;
        assert_eq!(fmi3UpdateDiscreteStates(c, a, b, cc, d, e, &mut next), fmi3Status_fmi3OK);
        assert_eq!(next, 11.0, "the next time event (1 s after the start) in model time");
        fmi3FreeInstance(c);
    }
}

#[test]
fn model_exchange_refuses_by_state_not_by_interface() {
    let c = model_exchange("me3-states", 0.0, 0);
    unsafe {
        assert_eq!(fmi3EnterContinuousTimeMode(c), fmi3Status_fmi3OK);
        let mut flags = [false; 5];
        let mut next = 0.0;
        let [a, b, cc, d, e] = &mut flags;
        assert_eq!(fmi3UpdateDiscreteStates(c, a, b, cc, d, e, &mut next), fmi3Status_fmi3Error);
        assert!(logged("fmi3UpdateDiscreteStates is not allowed in state ContinuousTimeMode (FMI 3.0"));
        // A parameter may change only in Event Mode; an input also in Continuous-Time Mode, where
        // the next derivatives see it.
        let mut dx = [f64::NAN];
        assert_eq!(fmi3GetContinuousStateDerivatives(c, dx.as_mut_ptr(), 1), fmi3Status_fmi3OK);
        assert_eq!(dx[0], -1.0, "x = 1, k = 1, u = 0");
        assert_eq!(fmi3SetFloat64(c, &vr("u"), 1, &0.5, 1), fmi3Status_fmi3OK);
        assert_eq!(fmi3GetContinuousStateDerivatives(c, dx.as_mut_ptr(), 1), fmi3Status_fmi3OK);
        assert_eq!(dx[0], -0.5, "-k (x - u) with the new u");
        fmi3FreeInstance(c);
    }
}

#[test]
fn model_exchange_has_no_event_indicators_here() {
    let c = model_exchange("me3-indicators", 0.0, 0);
    unsafe {
        let mut ni = 7;
        assert_eq!(fmi3GetNumberOfEventIndicators(c, &mut ni), fmi3Status_fmi3OK);
        assert_eq!(ni, 0);
        assert_eq!(fmi3GetEventIndicators(c, null_mut(), 0), fmi3Status_fmi3OK);
        let mut z = [0.0];
        assert_eq!(fmi3GetEventIndicators(c, z.as_mut_ptr(), 1), fmi3Status_fmi3Error);
        assert!(logged("ni = 1, but this FMU has 0 event indicators"));
        fmi3FreeInstance(c);
    }
}

/// A warning of the model at an event or after an integrator step returns fmi3Warning (with
/// logging off).
#[test]
fn model_exchange_warnings_return_fmi3_warning() {
    let c = model_exchange("me3-warns", 0.0, 3);
    unsafe {
        let mut flags = [true; 5];
        let mut next = 0.0;
        let [a, b, cc, d, e] = &mut flags;
        assert_eq!(fmi3UpdateDiscreteStates(c, a, b, cc, d, e, &mut next), fmi3Status_fmi3Warning);
        assert_eq!(fmi3EnterContinuousTimeMode(c), fmi3Status_fmi3OK);
        let (mut enter, mut stop) = (true, true);
        assert_eq!(fmi3CompletedIntegratorStep(c, true, &mut enter, &mut stop), fmi3Status_fmi3Warning);
        assert!(!enter && !stop);
        fmi3FreeInstance(c);
    }
}

/// Settings the model cannot run as Model Exchange (the test model's "refuse") are refused when
/// a Model Exchange instance leaves initialization, and only there.
#[test]
fn model_exchange_checks_its_own_parameter_rules() {
    for cs in [false, true] {
        let c = instantiate(&format!("me3-exchange-{cs}"), cs, &token(), false);
        unsafe {
            assert_eq!(fmi3SetInt32(c, &vr("behaviour"), 1, &4, 1), fmi3Status_fmi3OK);
            assert_eq!(fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0), fmi3Status_fmi3OK);
            let expected = if cs { fmi3Status_fmi3OK } else { fmi3Status_fmi3Error };
            assert_eq!(fmi3ExitInitializationMode(c), expected, "Co-Simulation: {cs}");
            fmi3FreeInstance(c);
        }
    }
    assert!(logged(
        "fmi3ExitInitializationMode: invalid parameters for Model Exchange: the step was refused on purpose"
    ));
}

#[test]
fn model_exchange_enters_event_mode_again() {
    let c = model_exchange("me3-event-mode", 0.0, 0);
    unsafe {
        assert_eq!(fmi3EnterContinuousTimeMode(c), fmi3Status_fmi3OK);
        assert_eq!(fmi3SetFloat64(c, &vr("k"), 1, &2.0, 1), fmi3Status_fmi3Error, "no parameter change here");
        assert_eq!(fmi3EnterEventMode(c), fmi3Status_fmi3OK);
        assert_eq!(fmi3SetFloat64(c, &vr("k"), 1, &2.0, 1), fmi3Status_fmi3OK, "but at an event");
        let mut flags = [true; 5];
        let mut next = f64::NAN;
        let [a, b, cc, d, e] = &mut flags;
        assert_eq!(fmi3UpdateDiscreteStates(c, a, b, cc, d, e, &mut next), fmi3Status_fmi3OK);
        assert_eq!(next, 1.0);
        assert_eq!(fmi3EnterEventMode(c), fmi3Status_fmi3Error, "already in Event Mode");
        assert!(logged("fmi3EnterEventMode is not allowed in state EventMode"));
        fmi3FreeInstance(c);
    }
}

#[test]
fn null_flags_of_a_step_are_refused_by_name() {
    let c = instantiate("cs3-null", true, &token(), false);
    unsafe {
        assert_eq!(fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0), fmi3Status_fmi3OK);
        assert_eq!(fmi3ExitInitializationMode(c), fmi3Status_fmi3OK);
        let (mut terminate, mut early, mut last) = (false, false, 0.0);
        let status = fmi3DoStep(c, 0.0, 0.5, true, null_mut(), &mut terminate, &mut early, &mut last);
        assert_eq!(status, fmi3Status_fmi3Error);
        assert!(logged("fmi3DoStep: argument eventHandlingNeeded must not be NULL"));
        let mut elapsed = f64::NAN;
        assert_eq!(fmi3GetFloat64(c, &vr("elapsed"), 1, &mut elapsed, 1), fmi3Status_fmi3OK);
        assert_eq!(elapsed, 0.0, "refused before the step");
        fmi3FreeInstance(c);
    }
}
