//! The layer exercised through its FMI 2.0 C surface with its test model (first-order decay,
//! x' = -k (x - u), solved exactly), the way a hostile importer would call it: stale and made-up
//! handles, double frees, re-entrant calls, panics and failures inside the model, corrupted
//! serialized states, epoch start times, capability refusals and the logging categories.

use crate::Model;
use crate::registry;
use crate::test_model::__fmi2_exports::*;
use crate::test_model::{Decay, Settings};
use crate::variables::Table;
use fmi_sys::fmi2::*;
use std::ffi::{CStr, CString, c_void};
use std::ptr::{null, null_mut};
use std::sync::Mutex;

// ----- an importer ----------------------------------------------------------------------------

/// Messages as (instance name, level, text), through fmi-sys's C logger and the `log` crate.
static LOG: Mutex<Vec<(String, log::Level, String)>> = Mutex::new(Vec::new());

/// An instance the logger calls back into once (an importer re-entering the FMU from its logger).
static REENTER: Mutex<Option<usize>> = Mutex::new(None);
static REENTERED: Mutex<Vec<fmi2Status>> = Mutex::new(Vec::new());

struct Capture;
impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }
    fn log(&self, r: &log::Record) {
        if let Ok(mut v) = LOG.lock() {
            v.push((r.target().to_string(), r.level(), r.args().to_string()));
        }
        // Only the re-entrancy test's own messages call back (tests log concurrently).
        let target = if r.target() == "reentrant" { REENTER.lock().ok().and_then(|mut t| t.take()) } else { None };
        if let Some(c) = target {
            let mut x = 0.0;
            let status = unsafe { fmi2GetReal(std::ptr::without_provenance_mut(c), &5, 1, &mut x) };
            if let Ok(mut v) = REENTERED.lock() {
                v.push(status);
            }
        }
    }
    fn flush(&self) {}
}
static CAPTURE: Capture = Capture;

fn messages(instance: &str) -> Vec<(log::Level, String)> {
    LOG.lock()
        .map(|v| v.iter().filter(|(n, ..)| n == instance).map(|(_, l, m)| (*l, m.clone())).collect())
        .unwrap_or_default()
}

fn last(instance: &str) -> String {
    messages(instance).last().map(|(_, m)| m.clone()).unwrap_or_default()
}

const OK: fmi2Status = fmi2Status_fmi2OK;
const WARNING: fmi2Status = fmi2Status_fmi2Warning;
const ERROR: fmi2Status = fmi2Status_fmi2Error;

struct Fmu {
    c: fmi2Component,
    name: String,
    _callbacks: Box<fmi2CallbackFunctions>,
}

impl Fmu {
    fn new(name: &str) -> Fmu {
        let _ = log::set_logger(&CAPTURE).map(|()| log::set_max_level(log::LevelFilter::Trace));
        let callbacks = Box::new(fmi2CallbackFunctions {
            logger: Some(fmi_sys::fmi2::logger::callback_logger_handler),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: null_mut(),
        });
        let (n, g) = (CString::new(name).unwrap(), CString::new(crate::fmi2::guid_of::<Decay>(2)).unwrap());
        let c =
            unsafe { fmi2Instantiate(n.as_ptr(), fmi2Type_fmi2CoSimulation, g.as_ptr(), null(), &*callbacks, 0, 0) };
        assert!(!c.is_null(), "instantiate {name}: {:?}", messages(name));
        Fmu { c, name: name.into(), _callbacks: callbacks }
    }
    fn vr(name: &str) -> u32 {
        Table::<Decay>::of(2).find(name).expect(name).vr
    }
    fn real(&self, name: &str) -> f64 {
        let mut x = f64::NAN;
        assert_eq!(unsafe { fmi2GetReal(self.c, &Self::vr(name), 1, &mut x) }, OK, "get {name}: {}", last(&self.name));
        x
    }
    fn set_real(&self, name: &str, x: f64) -> fmi2Status {
        unsafe { fmi2SetReal(self.c, &Self::vr(name), 1, &x) }
    }
    fn set_int(&self, name: &str, x: i32) -> fmi2Status {
        unsafe { fmi2SetInteger(self.c, &Self::vr(name), 1, &x) }
    }
    fn init(&self, start: f64) {
        unsafe {
            assert_eq!(fmi2SetupExperiment(self.c, 0, 0.0, start, 0, 0.0), OK);
            assert_eq!(fmi2EnterInitializationMode(self.c), OK);
            assert_eq!(fmi2ExitInitializationMode(self.c), OK);
        }
    }
    fn step(&self, t: f64, h: f64) -> fmi2Status {
        unsafe { fmi2DoStep(self.c, t, h, 1) }
    }
    fn last(&self) -> String {
        last(&self.name)
    }
    fn serialize(&self) -> Vec<u8> {
        let mut state: fmi2FMUstate = null_mut();
        assert_eq!(unsafe { fmi2GetFMUstate(self.c, &mut state) }, OK);
        let mut size = 0;
        assert_eq!(unsafe { fmi2SerializedFMUstateSize(self.c, state, &mut size) }, OK);
        let mut bytes = vec![0 as fmi2Byte; size];
        assert_eq!(unsafe { fmi2SerializeFMUstate(self.c, state, bytes.as_mut_ptr(), size) }, OK);
        assert_eq!(unsafe { fmi2FreeFMUstate(self.c, &mut state) }, OK);
        bytes.iter().map(|&b| b as u8).collect()
    }
    fn deserialize(&self, bytes: &[u8]) -> (fmi2Status, fmi2FMUstate) {
        let mut state: fmi2FMUstate = null_mut();
        let status = unsafe { fmi2DeSerializeFMUstate(self.c, bytes.as_ptr().cast(), bytes.len(), &mut state) };
        (status, state)
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) };
    }
}

// ----- handles ---------------------------------------------------------------------------------

#[test]
fn handles_are_looked_up_never_dereferenced() {
    let f = Fmu::new("handles");
    assert!(registry::lookup::<Decay>(f.c).is_some(), "registered");
    let made_up =
        [null_mut(), std::ptr::without_provenance_mut::<c_void>(1), std::ptr::without_provenance_mut(0xdead_beef)];
    for c in made_up {
        assert!(registry::lookup::<Decay>(c).is_none());
        assert_eq!(unsafe { fmi2DoStep(c, 0.0, 0.1, 0) }, ERROR);
        assert_eq!(unsafe { fmi2Reset(c) }, ERROR);
        unsafe { fmi2FreeInstance(c) }; // a no-op, not a crash
    }
    assert!(registry::lookup::<Decay>(f.c).is_some(), "nothing was freed by made-up handles");
    // Freed twice: the second call is a no-op; the stale handle is refused from then on.
    let g = Fmu::new("freed");
    let stale = g.c;
    assert_ne!(stale, f.c);
    unsafe { fmi2FreeInstance(stale) };
    assert!(registry::lookup::<Decay>(stale).is_none(), "unregistered");
    unsafe { fmi2FreeInstance(stale) };
    assert_eq!(unsafe { fmi2EnterInitializationMode(stale) }, ERROR);
    std::mem::forget(g); // already freed
    // The live instance is untouched by all of it.
    f.init(0.0);
    assert_eq!(f.step(0.0, 0.1), OK);
}

#[test]
fn a_call_from_the_importers_logger_is_refused_not_raced() {
    let f = Fmu::new("reentrant");
    f.init(0.0);
    *REENTER.lock().unwrap() = Some(f.c.addr());
    // The logger is called while fmi2SetReal holds the instance (its rule error is logged).
    assert_eq!(f.set_real("k", -1.0), ERROR);
    assert_eq!(*REENTERED.lock().unwrap(), vec![ERROR], "the re-entrant fmi2GetReal was refused");
    assert!(messages("reentrant").iter().any(|(_, m)| m.contains("another call on this instance has not returned")));
    assert_eq!(f.real("k"), 1.0, "and the instance works afterwards");
}

// ----- errors inside the model -------------------------------------------------------------------

#[test]
fn a_panic_in_the_model_is_caught_and_ends_in_the_error_state() {
    let f = Fmu::new("panics");
    f.init(0.0);
    assert_eq!(f.set_int("behaviour", 1), OK);
    assert_eq!(f.step(0.0, 0.1), ERROR);
    assert!(f.last().contains("fmi2DoStep: internal error (the model panicked on purpose)"), "{}", f.last());
    assert_eq!(f.step(0.0, 0.1), ERROR, "no step in the error state");
    assert!(f.last().contains("fmi2DoStep is not allowed in state Error"));
    assert_eq!(f.real("x"), 1.0, "getters still work for diagnostics");
    assert_eq!(unsafe { fmi2Reset(f.c) }, OK, "fmi2Reset leaves the error state");
    f.init(0.0);
    assert_eq!(f.step(0.0, 0.1), OK);
}

#[test]
fn a_failure_ends_in_the_error_state_a_refusal_does_not() {
    let f = Fmu::new("failures");
    f.init(0.0);
    assert_eq!(f.set_int("behaviour", 4), OK);
    assert_eq!(f.step(0.0, 0.1), ERROR);
    assert!(f.last().contains("fmi2DoStep: the step was refused on purpose"), "{}", f.last());
    assert_eq!(f.real("elapsed"), 0.0, "a refused step changes nothing");
    assert_eq!(f.set_int("behaviour", 0), OK, "still in StepComplete");
    assert_eq!(f.step(0.0, 0.1), OK);
    assert_eq!(f.set_int("behaviour", 2), OK);
    assert_eq!(f.step(0.1, 0.1), ERROR);
    assert_eq!(f.set_int("behaviour", 0), ERROR, "setters are not allowed in the error state");
}

#[test]
fn a_model_warning_returns_fmi2_warning() {
    let f = Fmu::new("warns");
    f.init(0.0);
    assert_eq!(f.set_int("behaviour", 3), OK);
    assert_eq!(f.step(0.0, 0.1), WARNING, "with logging off the status still says so");
    assert!(!messages("warns").iter().any(|(_, m)| m == "a warning on purpose"), "logStatusWarning is off");
    let warnings = CString::new("logStatusWarning").unwrap();
    assert_eq!(unsafe { fmi2SetDebugLogging(f.c, 1, 1, &warnings.as_ptr()) }, OK);
    assert_eq!(f.step(0.1, 0.1), WARNING);
    assert!(messages("warns").iter().any(|(l, m)| *l == log::Level::Warn && m == "a warning on purpose"));
    assert_eq!(f.set_int("behaviour", 0), OK);
    assert_eq!(f.step(0.2, 0.1), OK, "the next call is OK again");
}

// ----- values and rules --------------------------------------------------------------------------

#[test]
fn sets_are_all_or_nothing_and_tunable_changes_pass_the_cross_rules() {
    let f = Fmu::new("rules");
    let vrs = [Fmu::vr("k"), Fmu::vr("x0")];
    assert_eq!(unsafe { fmi2SetReal(f.c, vrs.as_ptr(), 2, [5.0, f64::NAN].as_ptr()) }, ERROR);
    assert!(
        f.last().contains("x0 = NaN rejected (rule: x0 must be finite); the previous value is kept"),
        "{}",
        f.last()
    );
    assert!(!f.last().contains("fmi2SetReal: fmi2SetReal"), "the function is named once: {}", f.last());
    assert_eq!(f.set_int("behaviour", 9), ERROR);
    assert!(f.last().contains("behaviour is one of 0 = decay, 1 = panic"), "{}", f.last());
    f.init(0.0);
    assert_eq!(f.real("k"), 1.0, "nothing of the refused call was applied");
    assert_eq!(f.set_real("x0", 2.0), ERROR);
    assert!(f.last().contains("x0 is a fixed parameter"));
    assert_eq!(f.set_real("k", 500.0), ERROR, "k > 100 x0 breaks the cross rule");
    assert!(f.last().contains("rejected, nothing changed: k = 500 must not exceed 100 x0 = 1"), "{}", f.last());
    assert_eq!(f.real("k"), 1.0);
    assert_eq!(f.set_real("k", 2.0), OK);
    assert_eq!(f.step(0.0, 0.5), OK);
    assert!((f.real("x") - (-1.0f64).exp()).abs() < 1e-15, "the new k acts: x = exp(-2 * 0.5)");
    let mut s: fmi2String = null();
    assert_eq!(unsafe { fmi2GetString(f.c, &0, 1, &mut s) }, ERROR);
    assert!(f.last().contains("value reference 0 (k) is a Real, not a String (this FMU has no String variables)"));
}

#[test]
fn capabilities_that_are_off_are_refused_by_their_flag() {
    let f = Fmu::new("capabilities");
    f.init(0.0);
    unsafe {
        assert_eq!(fmi2GetDirectionalDerivative(f.c, null(), 0, null(), 0, null(), null_mut()), ERROR);
        assert!(f.last().contains("providesDirectionalDerivative = false"));
        assert_eq!(fmi2SetRealInputDerivatives(f.c, null(), 0, null(), null()), ERROR);
        assert!(f.last().contains("canInterpolateInputs = false"));
        assert_eq!(fmi2GetRealOutputDerivatives(f.c, null(), 0, null(), null_mut()), ERROR);
        assert!(f.last().contains("maxOutputDerivativeOrder = 0"));
        assert_eq!(fmi2CancelStep(f.c), ERROR, "never in StepInProgress");
        assert_eq!(fmi2GetDerivatives(f.c, null_mut(), 0), ERROR);
        assert!(f.last().contains("is a Model Exchange function; this instance was instantiated for Co-Simulation"));
    }
}

#[test]
fn log_categories_switch_calls_events_and_errors() {
    let f = Fmu::new("categories");
    let calls = CString::new("logCalls").unwrap();
    assert_eq!(unsafe { fmi2SetDebugLogging(f.c, 1, 1, &calls.as_ptr()) }, OK);
    f.init(0.0);
    assert_eq!(f.step(0.0, 0.25), OK);
    let log = messages("categories");
    assert!(
        log.iter()
            .any(|(_, m)| m.starts_with("fmi2DoStep(currentCommunicationPoint = 0.0, communicationStepSize = 0.25")),
        "logCalls names the call and its arguments: {log:?}"
    );
    assert!(!log.iter().any(|(_, m)| m.starts_with("stepped to")), "logEvents is still off");
    let events = CString::new("logEvents").unwrap();
    assert_eq!(unsafe { fmi2SetDebugLogging(f.c, 1, 1, &events.as_ptr()) }, OK);
    assert_eq!(f.step(0.25, 0.25), OK);
    assert!(messages("categories").iter().any(|(_, m)| m == "stepped to 0.5"));
    // Errors are logged with logging off, unless their category is switched off explicitly.
    assert_eq!(unsafe { fmi2SetDebugLogging(f.c, 0, 0, null()) }, OK);
    let before = messages("categories").len();
    assert_eq!(f.set_real("k", -1.0), ERROR);
    assert_eq!(messages("categories").len(), before + 1, "the error is logged");
    let errors = CString::new("logStatusError").unwrap();
    assert_eq!(unsafe { fmi2SetDebugLogging(f.c, 0, 1, &errors.as_ptr()) }, OK);
    assert_eq!(f.set_real("k", -1.0), ERROR);
    assert_eq!(messages("categories").len(), before + 1, "switched off: not logged");
    let unknown = CString::new("logEverything").unwrap();
    assert_eq!(unsafe { fmi2SetDebugLogging(f.c, 1, 1, &unknown.as_ptr()) }, ERROR);
}

// ----- time ----------------------------------------------------------------------------------------

/// The model sees elapsed time only: a run started at an epoch time does the same arithmetic as
/// the same run started at 0, whatever the step.
#[test]
fn a_run_does_not_depend_on_where_its_clock_starts() {
    for h in [0.1, 1.0, 2.0] {
        let run = |start: f64| {
            let f = Fmu::new(&format!("epoch-{start}-{h}"));
            f.init(start);
            let mut t = start;
            for k in 1..=50 {
                assert_eq!(f.step(t, h), OK, "{}", f.last());
                t = start + f64::from(k) * h; // as an importer computes it, with its rounding
            }
            (f.real("x"), f.real("elapsed"))
        };
        assert_eq!(run(0.0), run(1.7e9), "h = {h}");
    }
}

#[test]
fn steps_must_be_contiguous_within_one_percent_of_the_step() {
    let f = Fmu::new("contiguous");
    f.init(1.7e9);
    assert_eq!(f.step(1.7e9 + 0.0005, 0.1), OK, "0.5 % of a step off: the importer's rounding");
    assert_eq!(f.step(1.7e9 + 0.3, 0.1), ERROR, "a skipped step is refused");
    assert!(f.last().contains("differs from the FMU's time"), "{}", f.last());
    assert_eq!(f.step(1.7e9 + 0.1, -0.1), ERROR);
    assert_eq!(f.step(1.7e9 + 0.1, f64::INFINITY), ERROR);
}

// ----- FMU states ------------------------------------------------------------------------------------

#[test]
fn a_state_of_another_instance_or_a_freed_one_is_refused() {
    let (f, g) = (Fmu::new("states-f"), Fmu::new("states-g"));
    f.init(0.0);
    g.init(0.0);
    let (mut a, mut b): (fmi2FMUstate, fmi2FMUstate) = (null_mut(), null_mut());
    assert_eq!(unsafe { fmi2GetFMUstate(f.c, &mut a) }, OK);
    assert_eq!(unsafe { fmi2GetFMUstate(g.c, &mut b) }, OK);
    assert_ne!(a, b, "state handles are unique across instances");
    assert_eq!(unsafe { fmi2SetFMUstate(g.c, a) }, ERROR);
    let copy = a;
    assert_eq!(unsafe { fmi2FreeFMUstate(f.c, &mut a) }, OK);
    assert_eq!(unsafe { fmi2SetFMUstate(f.c, copy) }, ERROR, "freed");
    let mut again = copy;
    assert_eq!(unsafe { fmi2FreeFMUstate(f.c, &mut again) }, ERROR);
    assert_eq!(unsafe { fmi2FreeFMUstate(g.c, &mut b) }, OK);
}

/// Every single-byte corruption of a serialized state is either refused with fmi2Error, leaving
/// the instance as it was, or yields a state that passes every check of a live instance (a flip
/// inside a float's mantissa, say) and steps like one; none crashes or wedges the instance.
#[test]
fn every_byte_flip_of_a_serialized_state_is_refused_or_harmless() {
    let f = Fmu::new("flips");
    f.init(0.0);
    assert_eq!(f.step(0.0, 0.5), OK);
    let bytes = f.serialize();
    let reference = (f.real("x"), f.real("elapsed"));
    let (mut refused, mut accepted) = (0, 0);
    for k in 0..bytes.len() {
        for mask in [0x01u8, 0x80, 0xff] {
            let mut bad = bytes.clone();
            bad[k] ^= mask;
            let (status, mut state) = f.deserialize(&bad);
            if status == OK {
                accepted += 1;
                let g = Fmu::new("flips-target");
                assert_eq!(unsafe { fmi2FreeFMUstate(f.c, &mut state) }, OK);
                let (s2, st2) = g.deserialize(&bad);
                assert_eq!(s2, OK);
                assert_eq!(unsafe { fmi2SetFMUstate(g.c, st2) }, OK);
                let mut x = 0.0;
                assert_eq!(unsafe { fmi2GetReal(g.c, &Fmu::vr("x"), 1, &mut x) }, OK);
                assert!(x.is_finite());
            } else {
                refused += 1;
                assert_eq!(status, ERROR);
                assert_eq!((f.real("x"), f.real("elapsed")), reference, "byte {k}: a refused state changes nothing");
            }
        }
    }
    assert!(refused > 0 && accepted > 0, "refused {refused}, accepted {accepted}");
    assert_eq!(f.step(0.5, 0.5), OK, "the instance goes on");
}

#[test]
fn states_that_could_never_have_been_saved_are_refused() {
    use crate::snapshot::{Clock, Snapshot};
    use crate::state_machine::ModelState;
    let f = Fmu::new("tags");
    let guid = crate::fmi2::guid_of::<Decay>(2);
    let good = Snapshot::<Decay> {
        state: ModelState::StepComplete,
        settings: Decay::default_settings(2),
        run: Some(Decay { x: 0.5, elapsed: 1.0, k: 1.0, u: 0.0 }),
        clock: Clock { start: 0.0, stop: None, elapsed: 1.0 },
    };
    assert_eq!(f.deserialize(&good.to_bytes(&guid).unwrap()).0, OK);
    let cases: Vec<(&str, Snapshot<Decay>)> = vec![
        ("StepInProgress", Snapshot { state: ModelState::StepInProgress, ..good.clone() }),
        ("Fatal", Snapshot { state: ModelState::Fatal, ..good.clone() }),
        ("without a run", Snapshot { run: None, ..good.clone() }),
        ("clock", Snapshot { clock: Clock { elapsed: -1.0, ..good.clock }, ..good.clone() }),
        ("clock", Snapshot { clock: Clock { stop: Some(-5.0), ..good.clock }, ..good.clone() }),
        (
            "gains has 3",
            Snapshot { settings: Settings { gains: vec![1.0; 3], ..good.settings.clone() }, ..good.clone() },
        ),
        (
            "k = -1.0 breaks its rule k > 0",
            Snapshot { settings: Settings { k: -1.0, ..good.settings.clone() }, ..good.clone() },
        ),
        (
            "behaviour = 7 breaks its rule",
            Snapshot { settings: Settings { behaviour: 7, ..good.settings.clone() }, ..good.clone() },
        ),
        ("must not exceed", Snapshot { settings: Settings { k: 1e3, ..good.settings.clone() }, ..good.clone() }),
        (
            "failed on purpose",
            Snapshot { run: Some(Decay { x: f64::NAN, elapsed: 1.0, k: 1.0, u: 0.0 }), ..good.clone() },
        ),
        (
            "the run is at 3 s, the clock at 1 s",
            Snapshot { run: Some(Decay { x: 0.5, elapsed: 3.0, k: 1.0, u: 0.0 }), ..good.clone() },
        ),
    ];
    for (why, s) in cases {
        let (status, _) = f.deserialize(&s.to_bytes(&guid).unwrap());
        assert_eq!(status, ERROR, "{why}");
        assert!(f.last().contains(why), "{why}: {}", f.last());
    }
    assert_eq!(f.deserialize(&good.to_bytes("{another GUID}").unwrap()).0, ERROR);
    assert!(f.last().contains("different interface"));
}

// ----- the remaining rules of the layer (found by cargo mutants) ---------------------------------

#[test]
fn versions_and_platform() {
    assert_eq!(unsafe { CStr::from_ptr(fmi2GetVersion()) }.to_str(), Ok("2.0"));
    assert_eq!(unsafe { CStr::from_ptr(fmi2GetTypesPlatform()) }.to_str(), Ok("default"));
}

#[test]
fn setup_experiment_checks_its_times() {
    let f = Fmu::new("setup");
    unsafe {
        assert_eq!(fmi2SetupExperiment(f.c, 0, 0.0, f64::NAN, 0, 0.0), ERROR);
        assert!(f.last().contains("startTime = NaN must be finite"));
        assert_eq!(fmi2SetupExperiment(f.c, 0, 0.0, 5.0, 1, 4.0), ERROR);
        assert!(f.last().contains("stopTime = 4 must be finite and not precede startTime = 5"), "{}", f.last());
        assert_eq!(fmi2SetupExperiment(f.c, 0, 0.0, 5.0, 1, f64::INFINITY), ERROR);
        assert_eq!(fmi2SetupExperiment(f.c, 0, 0.0, 5.0, 0, 4.0), OK, "no stop time: its value is ignored");
        assert_eq!(fmi2SetupExperiment(f.c, 1, 1e-6, 5.0, 1, 5.0), OK, "stop = start is allowed");
        assert_eq!(fmi2EnterInitializationMode(f.c), OK);
        assert_eq!(fmi2ExitInitializationMode(f.c), OK);
        let mut t = 0.0;
        assert_eq!(fmi2GetRealStatus(f.c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut t), OK);
        assert_eq!(t, 5.0, "the start time");
    }
    assert_eq!(f.step(5.0, 0.1), ERROR, "beyond stopTime = 5");
    assert!(f.last().contains("beyond stopTime"));
}

#[test]
fn the_stop_time_can_be_reached_exactly_but_not_passed() {
    let f = Fmu::new("stop");
    unsafe {
        assert_eq!(fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 1, 1.0), OK);
        assert_eq!(fmi2EnterInitializationMode(f.c), OK);
        assert_eq!(fmi2ExitInitializationMode(f.c), OK);
    }
    assert_eq!(f.step(0.0, 0.5), OK);
    assert_eq!(f.step(0.5, 0.5), OK, "ends exactly at the stop time");
    let mut t = 0.0;
    assert_eq!(unsafe { fmi2GetRealStatus(f.c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut t) }, OK);
    assert_eq!(t, 1.0);
    assert_eq!(f.step(1.0, 1e-3), ERROR);
}

#[test]
fn zero_steps_and_tolerances_at_zero() {
    let f = Fmu::new("zero-step");
    f.init(0.0);
    assert_eq!(f.step(0.0, 0.0), ERROR);
    assert!(f.last().contains("communicationStepSize = 0 must be positive and finite"));
    // At t = 0 the tolerance is 1 % of the step: 0.0009 is taken as 0, 0.0011 is not.
    assert_eq!(f.step(0.0011, 0.1), ERROR);
    assert_eq!(f.step(0.0009, 0.1), OK);
    assert_eq!(f.real("elapsed"), 0.1, "the FMU's own clock, not the importer's point");
}

#[test]
fn outputs_in_initialization_mode_follow_the_parameters() {
    let f = Fmu::new("init-outputs");
    unsafe {
        assert_eq!(fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 0, 0.0), OK);
        let mut x = 0.0;
        assert_eq!(fmi2GetReal(f.c, &Fmu::vr("x"), 1, &mut x), ERROR, "no getters in Instantiated");
        assert_eq!(fmi2EnterInitializationMode(f.c), OK);
    }
    assert_eq!(f.real("x"), 1.0, "the run is built on demand from x0");
    assert_eq!(f.set_real("x0", 2.5), OK);
    assert_eq!(f.real("x"), 2.5, "and rebuilt after a set");
    assert_eq!(f.set_real("x", 3.0), ERROR);
    assert!(f.last().contains("x is an output and cannot be set"));
    assert_eq!(f.set_int("behaviour", 3), OK);
    assert_eq!(unsafe { fmi2ExitInitializationMode(f.c) }, WARNING, "a warning while the run is built");
}

#[test]
fn inputs_set_after_initialization_act_at_the_next_step() {
    let f = Fmu::new("inputs");
    f.init(0.0);
    assert_eq!(f.set_real("u", 1.0), OK);
    assert_eq!(f.step(0.0, 1.0), OK);
    assert!((f.real("x") - 1.0).abs() < 1e-15, "x = u + (x0 - u) e^-1 = 1 exactly when x0 = u = 1");
    assert_eq!(f.set_real("u", 3.0), OK);
    assert_eq!(f.step(1.0, 1.0), OK);
    let expected = 3.0 + (1.0 - 3.0) * (-1.0f64).exp();
    assert!((f.real("x") - expected).abs() < 1e-15);
}

#[test]
fn a_too_short_or_foreign_buffer_is_not_a_state() {
    let f = Fmu::new("short");
    for bytes in [&b""[..], b"FMX", b"FMXS", b"FMXT\x03\x00garbage"] {
        assert_eq!(f.deserialize(bytes).0, ERROR, "{bytes:?}");
        assert!(f.last().contains("not a Decay FMU state") || f.last().contains("corrupt"), "{}", f.last());
    }
    // A state of another format version (byte 4, after the magic, is the version's varint) is
    // named as such, whatever follows.
    f.init(0.0);
    let mut bytes = f.serialize();
    assert_eq!(bytes[4], 4, "this layer writes format version 4");
    bytes[4] = 3;
    bytes.truncate(8);
    assert_eq!(f.deserialize(&bytes).0, ERROR);
    assert!(f.last().contains("format version 3, this FMU reads version 4"), "{}", f.last());
}

#[test]
fn logging_on_switches_every_category_logging_off_keeps_errors() {
    use crate::logger::{LogCategory, Logger, Sink};
    let sink = Sink::Fmi2(None, null_mut());
    let on = Logger::new(sink, CString::new("x").unwrap(), true);
    assert!(LogCategory::ALL.iter().all(|&c| on.is_enabled(c)));
    let off = Logger::new(sink, CString::new("y").unwrap(), false);
    let enabled: Vec<_> = LogCategory::ALL.iter().filter(|&&c| off.is_enabled(c)).collect();
    assert_eq!(enabled, [&LogCategory::StatusError, &LogCategory::StatusFatal]);
    off.set(LogCategory::Events, true);
    off.set(LogCategory::StatusFatal, false);
    assert!(off.is_enabled(LogCategory::Events) && !off.is_enabled(LogCategory::StatusFatal));
    // The descriptions (modelDescription.xml's LogCategories) say what the runtime does: the
    // two categories on with logging off are the ones whose description says so.
    let says_on = |c: &&LogCategory| c.description().ends_with("(on unless switched off explicitly)");
    assert_eq!(LogCategory::ALL.iter().filter(says_on).collect::<Vec<_>>(), enabled);
    assert!(LogCategory::Calls.description().contains("function call with its arguments"));
    assert!(LogCategory::StatusWarning.description().contains("Warning or Discard"));
    assert!(LogCategory::Events.description().starts_with("Events of the model"));
    assert_eq!(LogCategory::from_name("logCalls"), Some(LogCategory::Calls));
}

#[test]
fn the_guid_follows_the_interface() {
    let table = Table::<Decay>::of(2);
    let defaults = Decay::default_settings(2);
    let g = crate::variables::guid(&table, &defaults, 2, "fmi2 cs+me");
    assert!(g.starts_with('{') && g.ends_with('}') && g.len() == 38, "{g}");
    assert_eq!(g, crate::fmi2::guid_of::<Decay>(2), "the runtime's GUID is the XML's");
    let other_start = Settings { x0: 2.0, ..defaults.clone() };
    assert_ne!(g, crate::variables::guid(&table, &other_start, 2, "fmi2 cs+me"), "a start value is part of it");
    assert_ne!(g, crate::variables::guid(&Table::<Decay>::of(3), &Decay::default_settings(3), 3, "fmi2 cs+me"));
    assert_ne!(g, crate::fmi3::instantiation_token::<Decay>(2), "so is the FMI version");
    assert_ne!(g, crate::variables::guid(&table, &defaults, 2, "fmi2 cs"), "and the interfaces offered");
    let text = crate::variables::interface_text(&table, &defaults, 2, "fmi2 cs+me");
    assert!(text.starts_with("Decay fmi2 cs+me structure=2\n"), "{text}");
    assert!(text.contains("gain[{i}]|2|Real|Parameter|Fixed|1|Finite\n1.0 1.0 \n"), "{text}");
}

#[test]
fn a_point_exactly_one_percent_of_the_step_off_is_contiguous() {
    let f = Fmu::new("one-percent");
    f.init(0.0);
    // 0.01 * 0.5 is 0.005 exactly in binary (halving is exact): the bound itself.
    assert_eq!(0.01 * 0.5, 0.005);
    assert_eq!(f.step(0.005, 0.5), OK, "{}", f.last());
    assert_eq!(f.step(0.5 + 0.005 + 1e-12, 0.5), ERROR, "past the bound");
    assert!(f.last().contains("differs from the FMU's time 0.5"), "{}", f.last());
}

/// At a large stop time the tolerance of the stop check is 64 ulp of the stop time, not 1 % of
/// a tiny step: a step that ends exactly that far beyond it is still taken.
#[test]
fn a_step_may_end_within_the_tolerance_of_the_stop_time() {
    let stop = 1.7e9;
    let tolerance = 64.0 * f64::EPSILON * stop;
    for (h, expected) in [(tolerance, OK), (2.0 * tolerance, ERROR)] {
        let f = Fmu::new(&format!("stop-tolerance-{expected}"));
        unsafe {
            assert_eq!(fmi2SetupExperiment(f.c, 0, 0.0, stop, 1, stop), OK);
            assert_eq!(fmi2EnterInitializationMode(f.c), OK);
            assert_eq!(fmi2ExitInitializationMode(f.c), OK);
        }
        assert_eq!(f.step(stop, h), expected, "h = {h}: {}", f.last());
    }
}

#[test]
fn computed_variables_cannot_be_set() {
    let f = Fmu::new("locals");
    assert_eq!(f.set_real("der(x)", 0.0), ERROR);
    assert!(f.last().contains("der(x) is computed by the model and cannot be set"), "{}", f.last());
    f.init(0.0);
    assert_eq!(f.set_real("der(x)", 0.0), ERROR);
    assert!(f.last().contains("der(x) is computed by the model and cannot be set"), "{}", f.last());
}

/// Six bytes (magic and a one-byte format version, padded) are a header: a state of another
/// format version is named as such, not taken for foreign bytes.
#[test]
fn the_shortest_header_is_read_as_one() {
    let f = Fmu::new("short-header");
    assert_eq!(f.deserialize(b"FMXS\x02\x00").0, ERROR);
    assert!(f.last().contains("format version 2, this FMU reads version 4"), "{}", f.last());
    assert_eq!(f.deserialize(b"FMXS\x02").0, ERROR);
    assert!(f.last().contains("not a Decay FMU state"), "{}", f.last());
}

/// A restored state in a state that is never saved is refused as such, with or without a run.
#[test]
fn unsaveable_states_are_refused_whether_or_not_they_have_a_run() {
    use crate::snapshot::{Clock, Snapshot};
    use crate::state_machine::ModelState;
    let f = Fmu::new("unsaveable");
    let guid = crate::fmi2::guid_of::<Decay>(2);
    for state in [ModelState::Fatal, ModelState::StepInProgress, ModelState::EventMode] {
        for run in [None, Some(Decay { x: 0.5, elapsed: 0.0, k: 1.0, u: 0.0 })] {
            let s = Snapshot::<Decay> {
                state,
                settings: Decay::default_settings(2),
                run: run.clone(),
                clock: Clock { start: 0.0, stop: None, elapsed: 0.0 },
            };
            assert_eq!(f.deserialize(&s.to_bytes(&guid).unwrap()).0, ERROR);
            let expected = format!("state {state:?} cannot be saved, so it cannot be restored");
            assert!(f.last().contains(&expected), "{state:?}, run {}: {}", run.is_some(), f.last());
        }
    }
}

// ----- found with FmiResult spelled out as Result (cargo mutants does not see through the alias) --

#[test]
fn null_out_pointers_are_refused_by_name() {
    let f = Fmu::new("null-pointers");
    f.init(0.0);
    unsafe {
        assert_eq!(fmi2GetFMUstate(f.c, null_mut()), ERROR);
        assert!(f.last().contains("fmi2GetFMUstate: argument FMUstate must not be NULL"), "{}", f.last());
        assert_eq!(fmi2GetRealStatus(f.c, fmi2StatusKind_fmi2LastSuccessfulTime, null_mut()), ERROR);
        assert!(f.last().contains("argument value must not be NULL"), "{}", f.last());
        assert_eq!(fmi2GetStatus(f.c, fmi2StatusKind_fmi2DoStepStatus, null_mut()), ERROR);
        assert!(f.last().contains("fmi2GetStatus: argument value must not be NULL"), "{}", f.last());
        let (mut x, vr) = (0.0, Fmu::vr("x"));
        assert_eq!(fmi2GetReal(f.c, null(), 1, &mut x), ERROR);
        assert!(f.last().contains("argument vr must not be NULL (n = 1)"), "{}", f.last());
        assert_eq!(fmi2GetReal(f.c, &vr, 1, null_mut()), ERROR);
        assert!(f.last().contains("argument value must not be NULL (n = 1)"), "{}", f.last());
    }
    assert_eq!(f.step(0.0, 0.1), OK, "nothing of it changed the instance");
}

#[test]
fn a_terminated_instance_steps_no_more() {
    let f = Fmu::new("terminated");
    f.init(0.0);
    assert_eq!(f.step(0.0, 0.5), OK);
    assert_eq!(unsafe { fmi2Terminate(f.c) }, OK);
    assert_eq!(f.step(0.5, 0.5), ERROR);
    assert!(f.last().contains("fmi2DoStep is not allowed in state Terminated"), "{}", f.last());
    assert_eq!(f.real("elapsed"), 0.5, "the outputs of the last step can still be read");
    assert_eq!(unsafe { fmi2Terminate(f.c) }, ERROR, "terminated once");
}

/// The test model has no Boolean variables: Boolean calls are refused by value reference, with
/// the variable's name and type.
#[test]
fn booleans_are_refused_on_variables_of_another_type() {
    let f = Fmu::new("booleans");
    f.init(0.0);
    let vr = Fmu::vr("k");
    let mut b: fmi2Boolean = 7;
    unsafe {
        assert_eq!(fmi2GetBoolean(f.c, &vr, 1, &mut b), ERROR);
        assert!(f.last().contains("value reference 0 (k) is a Real, not a Boolean"), "{}", f.last());
        assert_eq!(b, 7, "nothing written");
        assert_eq!(fmi2SetBoolean(f.c, &vr, 1, &1), ERROR);
        assert!(f.last().contains("fmi2SetBoolean: value reference 0 (k) is a Real, not a Boolean"), "{}", f.last());
        assert_eq!(fmi2GetBoolean(f.c, null(), 0, null_mut()), OK, "no variables, nothing to refuse");
    }
    assert_eq!(f.real("k"), 1.0);
}

/// fmi2GetFMUstate with a state this instance handed out overwrites it; with any other it is
/// refused.
#[test]
fn get_fmu_state_overwrites_an_existing_state() {
    let f = Fmu::new("overwrite");
    f.init(0.0);
    let mut state: fmi2FMUstate = null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(f.c, &mut state) }, OK);
    let first = state;
    assert_eq!(f.step(0.0, 0.5), OK);
    assert_eq!(unsafe { fmi2GetFMUstate(f.c, &mut state) }, OK);
    assert_eq!(state, first, "the same handle, overwritten");
    assert_eq!(f.step(0.5, 0.5), OK);
    assert_eq!(unsafe { fmi2SetFMUstate(f.c, state) }, OK);
    assert_eq!(f.real("elapsed"), 0.5, "the state at 0.5 s, not the one at 0");
    let mut made_up: fmi2FMUstate = std::ptr::without_provenance_mut(0x1234_5670);
    assert_eq!(unsafe { fmi2GetFMUstate(f.c, &mut made_up) }, ERROR);
    assert!(f.last().contains("FMUstate was not created by this instance"), "{}", f.last());
    assert_eq!(unsafe { fmi2FreeFMUstate(f.c, &mut state) }, OK);
}
