//! UavFormation's C surface exercised the way an importer calls it (the test build exports it
//! through `fmi_export`): lifecycle, state machine, error paths (each must return fmi2Error with
//! a message naming the variable and the rule), FMU states. Log messages reach the test through
//! fmi-sys's C logger, which forwards them to the `log` crate.

use super::{UAVS, UavFormation};
use crate::__fmi2_exports::*;
use fmi_export::fmi2::guid_of;
use fmi_export::variables::{Table, VarType};
use fmi_sys::fmi2::*;
use std::ffi::CString;
use std::ptr::{null, null_mut};
use std::sync::Mutex;

/// Log records as (instance name, message); each test uses its own instance names.
static RECORDS: Mutex<Vec<(String, String)>> = Mutex::new(Vec::new());

struct Capture;
impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }
    fn log(&self, r: &log::Record) {
        if let Ok(mut v) = RECORDS.lock() {
            v.push((r.target().to_string(), r.args().to_string()));
        }
    }
    fn flush(&self) {}
}
static CAPTURE: Capture = Capture;

fn messages(instance: &str) -> Vec<String> {
    RECORDS
        .lock()
        .map(|v| v.iter().filter(|(t, _)| t == instance).map(|(_, m)| m.clone()).collect())
        .unwrap_or_default()
}

fn callbacks() -> fmi2CallbackFunctions {
    let _ = log::set_logger(&CAPTURE).map(|()| log::set_max_level(log::LevelFilter::Trace));
    fmi2CallbackFunctions {
        logger: Some(fmi_sys::fmi2::logger::callback_logger_handler),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: null_mut(),
    }
}

const OK: fmi2Status = fmi2Status_fmi2OK;
const ERROR: fmi2Status = fmi2Status_fmi2Error;

/// An instance and the value references by name.
struct Fmu {
    c: fmi2Component,
    name: String,
    table: Table<UavFormation>,
    _callbacks: Box<fmi2CallbackFunctions>,
}

const N: usize = UAVS.0;

fn this_guid() -> String {
    guid_of::<UavFormation>(UAVS)
}

impl Fmu {
    fn new(name: &str) -> Fmu {
        Self::with_guid(name, &this_guid()).expect("instantiate")
    }

    fn with_guid(name: &str, guid: &str) -> Option<Fmu> {
        Self::instantiate(name, guid, fmi2Type_fmi2CoSimulation)
    }

    /// A Model Exchange instance.
    fn model_exchange(name: &str) -> Fmu {
        Self::instantiate(name, &this_guid(), fmi2Type_fmi2ModelExchange)
            .unwrap_or_else(|| panic!("instantiate: {:?}", messages(name)))
    }

    fn instantiate(name: &str, guid: &str, kind: fmi2Type) -> Option<Fmu> {
        let cb = Box::new(callbacks());
        let (n, g) = (CString::new(name).unwrap(), CString::new(guid).unwrap());
        let c = unsafe { fmi2Instantiate(n.as_ptr(), kind, g.as_ptr(), null(), &*cb, 0, 0) };
        (!c.is_null()).then(|| Fmu { c, name: name.into(), table: Table::of(UAVS), _callbacks: cb })
    }

    fn vr(&self, name: &str) -> u32 {
        self.table.find(name).unwrap_or_else(|| panic!("no variable {name}")).vr
    }

    fn set_real(&self, name: &str, x: f64) -> fmi2Status {
        unsafe { fmi2SetReal(self.c, &self.vr(name), 1, &x) }
    }
    fn set_int(&self, name: &str, x: i32) -> fmi2Status {
        unsafe { fmi2SetInteger(self.c, &self.vr(name), 1, &x) }
    }
    fn set_bool(&self, name: &str, x: bool) -> fmi2Status {
        let x = x as fmi2Boolean;
        unsafe { fmi2SetBoolean(self.c, &self.vr(name), 1, &x) }
    }
    fn real(&self, name: &str) -> f64 {
        let mut x = f64::NAN;
        assert_eq!(unsafe { fmi2GetReal(self.c, &self.vr(name), 1, &mut x) }, OK, "get {name}");
        x
    }
    fn int(&self, name: &str) -> i32 {
        let mut x = -99;
        assert_eq!(unsafe { fmi2GetInteger(self.c, &self.vr(name), 1, &mut x) }, OK, "get {name}");
        x
    }
    /// Every Real as its bit pattern: "bit-identical" literally (and NaN, which the continuous
    /// states report with the 6-DOF aircraft, equals itself).
    fn reals(&self) -> Vec<u64> {
        let vrs: Vec<u32> =
            self.table.iter().filter(|v| v.spec.access.var_type() == VarType::Real).map(|v| v.vr).collect();
        let mut out = vec![0.0; vrs.len()];
        assert_eq!(unsafe { fmi2GetReal(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) }, OK);
        out.into_iter().map(f64::to_bits).collect()
    }
    fn init(&self) {
        unsafe {
            assert_eq!(fmi2SetupExperiment(self.c, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!(fmi2EnterInitializationMode(self.c), OK);
            assert_eq!(fmi2ExitInitializationMode(self.c), OK);
        }
    }
    /// Steps of `h` from `t` to `t_end`; returns the time reached.
    fn run(&self, t: f64, t_end: f64, h: f64) -> f64 {
        let mut k = 0u32;
        let mut now = t;
        while now < t_end - 1e-9 {
            assert_eq!(unsafe { fmi2DoStep(self.c, now, h, 1) }, OK, "step at {now}");
            k += 1;
            now = t + f64::from(k) * h;
        }
        now
    }
    fn last_message(&self) -> String {
        messages(&self.name).last().cloned().unwrap_or_default()
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) };
    }
}

#[test]
fn versions() {
    let v = unsafe { std::ffi::CStr::from_ptr(fmi2GetVersion()) };
    assert_eq!(v.to_str(), Ok("2.0"));
    let p = unsafe { std::ffi::CStr::from_ptr(fmi2GetTypesPlatform()) };
    assert_eq!(p.to_str(), Ok("default"));
}

#[test]
fn instantiate_refuses_wrong_guid_type_and_missing_callbacks() {
    assert!(Fmu::with_guid("guid-test", "{00000000-0000-0000-0000-000000000000}").is_none());
    assert!(messages("guid-test").iter().any(|m| m.contains("fmuGUID")), "{:?}", messages("guid-test"));

    let cb = callbacks();
    let (n, g) = (CString::new("type-test").unwrap(), CString::new(this_guid()).unwrap());
    let c = unsafe { fmi2Instantiate(n.as_ptr(), 7, g.as_ptr(), null(), &cb, 0, 0) };
    assert!(c.is_null());
    assert!(messages("type-test").iter().any(|m| m.contains("fmuType = 7 is neither")), "{:?}", messages("type-test"));

    let c = unsafe { fmi2Instantiate(n.as_ptr(), fmi2Type_fmi2CoSimulation, g.as_ptr(), null(), null(), 0, 0) };
    assert!(c.is_null());
    let c = unsafe { fmi2Instantiate(null(), fmi2Type_fmi2CoSimulation, g.as_ptr(), null(), &cb, 0, 0) };
    assert!(c.is_null());
}

#[test]
fn null_component_is_an_error_everywhere() {
    let mut x = 0.0;
    unsafe {
        assert_eq!(fmi2DoStep(null_mut(), 0.0, 0.1, 0), ERROR);
        assert_eq!(fmi2GetReal(null_mut(), &0, 1, &mut x), ERROR);
        assert_eq!(fmi2EnterInitializationMode(null_mut()), ERROR);
        assert_eq!(fmi2Reset(null_mut()), ERROR);
        fmi2FreeInstance(null_mut());
    }
}

#[test]
fn state_machine_refuses_calls_out_of_order() {
    let f = Fmu::new("order");
    let mut x = 0.0;
    unsafe {
        assert_eq!(fmi2DoStep(f.c, 0.0, 0.1, 0), ERROR);
        assert!(f.last_message().contains("fmi2DoStep is not allowed in state Instantiated"), "{}", f.last_message());
        assert_eq!(fmi2GetReal(f.c, &f.vr("V0"), 1, &mut x), ERROR);
        assert_eq!(fmi2ExitInitializationMode(f.c), ERROR);
        assert_eq!(fmi2SetTime(f.c, 1.0), ERROR);
        assert!(
            f.last_message()
                .contains("fmi2SetTime is a Model Exchange function; this instance was instantiated for Co-Simulation")
        );
    }
    f.init();
    unsafe {
        assert_eq!(fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 0, 0.0), ERROR);
        assert_eq!(fmi2Terminate(f.c), OK);
        assert_eq!(fmi2DoStep(f.c, 0.0, 0.1, 0), ERROR);
        assert_eq!(fmi2SetReal(f.c, &f.vr("wind_north"), 1, &1.0), ERROR);
        assert_eq!(fmi2Reset(f.c), OK);
    }
    f.init();
    assert_eq!(f.run(0.0, 1.0, 0.5), 1.0);
}

#[test]
fn invalid_values_are_refused_by_name_and_rule_and_change_nothing() {
    let f = Fmu::new("rules");
    let cases: [(&str, f64, &str); 5] = [
        ("tau_p", 1.5, "0 < tau_p < 1"),
        ("tau_p", 0.0, "0 < tau_p < 1"),
        ("rho", -1.0, "rho > 0"),
        ("step_size", f64::NAN, "step_size must be finite"),
        ("wind_east", f64::INFINITY, "wind_east must be finite"),
    ];
    for (name, value, rule) in cases {
        assert_eq!(f.set_real(name, value), ERROR, "{name} = {value}");
        let m = f.last_message();
        assert!(m.contains(name) && m.contains(rule), "{name}: {m}");
    }
    assert_eq!(f.set_int("lost_uav", N as i32 + 1), ERROR);
    assert!(f.last_message().contains("lost_uav"));
    assert_eq!(f.set_int("topology", 3), ERROR);
    assert!(f.last_message().contains("1 = chain, 2 = ring"), "{}", f.last_message());
    assert_eq!(f.set_int("orbit_direction", 0), ERROR);
    // Atomic: one bad value in a call rejects the whole call.
    let vrs = [f.vr("tau_p"), f.vr("rho")];
    assert_eq!(unsafe { fmi2SetReal(f.c, vrs.as_ptr(), 2, [0.5, -3.0].as_ptr()) }, ERROR);
    unsafe { fmi2EnterInitializationMode(f.c) };
    assert_eq!(f.real("tau_p"), 0.1, "previous value kept");
    assert_eq!(f.real("rho"), 100.0);
    assert_eq!(f.int("lost_uav"), 0, "previous value kept");
    // Kinds of variable and of value reference.
    let mut x = 0.0;
    assert_eq!(f.set_real("uav[1].north", 1.0), ERROR);
    assert!(f.last_message().contains("uav[1].north is an output"));
    assert_eq!(unsafe { fmi2GetReal(f.c, &f.vr("uav[1].alive"), 1, &mut x) }, ERROR);
    assert!(f.last_message().contains("not a Real"));
    assert_eq!(unsafe { fmi2GetReal(f.c, &999_999, 1, &mut x) }, ERROR);
    assert!(f.last_message().contains("unknown value reference 999999"));
    assert_eq!(unsafe { fmi2GetReal(f.c, null(), 1, &mut x) }, ERROR);
    assert!(f.last_message().contains("argument vr must not be NULL"));
    assert_eq!(unsafe { fmi2GetReal(f.c, null(), 0, null_mut()) }, OK);
    let mut s: fmi2String = null();
    assert_eq!(unsafe { fmi2GetString(f.c, &f.vr("V0"), 1, &mut s) }, ERROR);
    assert!(f.last_message().contains("no String variables"));
}

#[test]
fn rules_between_parameters_and_after_initialization() {
    let f = Fmu::new("cross");
    assert_eq!(f.set_real("V_min", 12.5), OK);
    unsafe {
        assert_eq!(fmi2EnterInitializationMode(f.c), OK);
        assert_eq!(fmi2ExitInitializationMode(f.c), ERROR);
    }
    assert!(f.last_message().contains("V0 = 12 must lie within [V_min, V_max]"), "{}", f.last_message());
    assert_eq!(f.set_real("V_min", 10.0), OK);
    assert_eq!(unsafe { fmi2ExitInitializationMode(f.c) }, OK);
    // After initialization: fixed parameters are refused, tunable ones are checked and applied.
    assert_eq!(f.set_real("rho", 50.0), ERROR);
    assert!(f.last_message().contains("rho is a fixed parameter"));
    assert_eq!(f.set_real("V_max", 11.0), ERROR);
    assert_eq!(f.real("V_max"), 14.0);
    assert_eq!(f.set_real("tau_p", 0.3), OK);
    assert_eq!(f.real("tau_p"), 0.3);
    // Steps must be contiguous, positive, and not beyond stopTime.
    unsafe {
        assert_eq!(fmi2DoStep(f.c, 5.0, 0.1, 0), ERROR);
        assert!(f.last_message().contains("differs from the FMU's time 0"));
        assert_eq!(fmi2DoStep(f.c, 0.0, -0.1, 0), ERROR);
        assert_eq!(fmi2DoStep(f.c, 0.0, 0.0, 0), ERROR);
    }
    let g = Fmu::new("stop");
    unsafe {
        assert_eq!(fmi2SetupExperiment(g.c, 0, 0.0, 0.0, 1, 1.0), OK);
        assert_eq!(fmi2EnterInitializationMode(g.c), OK);
        assert_eq!(fmi2ExitInitializationMode(g.c), OK);
        assert_eq!(fmi2DoStep(g.c, 0.0, 1.0, 0), OK);
        assert_eq!(fmi2DoStep(g.c, 1.0, 0.5, 0), ERROR);
        assert!(g.last_message().contains("beyond stopTime"));
    }
}

#[test]
fn reset_restores_the_start_values() {
    let f = Fmu::new("reset");
    assert_eq!(f.set_real("tau_p", 0.5), OK);
    f.init();
    f.run(0.0, 1.0, 0.1);
    assert_eq!(unsafe { fmi2Reset(f.c) }, OK);
    unsafe { fmi2EnterInitializationMode(f.c) };
    assert_eq!(f.real("tau_p"), 0.1);
    assert_eq!(f.real("uav[1].north"), -250.0);
}

#[test]
fn fmu_states_restore_and_serialize_bit_for_bit() {
    let f = Fmu::new("states");
    assert_eq!(f.set_int("lost_uav", 3), OK, "the paper's loss at 300 s");
    f.init();
    f.run(0.0, 299.0, 0.5);
    let mut saved: fmi2FMUstate = null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(f.c, &mut saved) }, OK);
    let first_end = f.run(299.0, 310.0, 0.5);
    let first = f.reals();
    assert_eq!(f.int("alive_count"), N as i32 - 1, "the loss at 300 s is inside the continuation");
    assert_eq!(unsafe { fmi2SetFMUstate(f.c, saved) }, OK);
    assert_eq!(f.int("alive_count"), N as i32);
    assert_eq!(f.run(299.0, 310.0, 0.5), first_end);
    assert_eq!(f.reals(), first, "restore + continue is bit-identical");

    let mut size = 0usize;
    assert_eq!(unsafe { fmi2SerializedFMUstateSize(f.c, saved, &mut size) }, OK);
    let mut bytes = vec![0 as fmi2Byte; size];
    assert_eq!(unsafe { fmi2SerializeFMUstate(f.c, saved, bytes.as_mut_ptr(), size) }, OK);
    let g = Fmu::new("states-2");
    let mut restored: fmi2FMUstate = null_mut();
    let status = unsafe { fmi2DeSerializeFMUstate(g.c, bytes.as_ptr(), size, &mut restored) };
    assert_eq!(status, OK, "{}", g.last_message());
    assert_eq!(unsafe { fmi2SetFMUstate(g.c, restored) }, OK);
    g.run(299.0, 310.0, 0.5);
    assert_eq!(g.reals(), first, "deserialized into a second instance: bit-identical");

    // A state of another instance, a corrupt buffer, a double free: refused, no crash.
    assert_eq!(unsafe { fmi2SetFMUstate(g.c, saved) }, ERROR);
    assert!(g.last_message().contains("not created by this instance"));
    bytes[6] ^= 0x55;
    let mut other: fmi2FMUstate = null_mut();
    assert_eq!(unsafe { fmi2DeSerializeFMUstate(g.c, bytes.as_ptr(), size, &mut other) }, ERROR);
    assert_eq!(unsafe { fmi2DeSerializeFMUstate(g.c, b"nonsense".as_ptr().cast(), 8, &mut other) }, ERROR);
    let copy = saved;
    assert_eq!(unsafe { fmi2FreeFMUstate(f.c, &mut saved) }, OK);
    assert!(saved.is_null());
    let mut stale = copy;
    assert_eq!(unsafe { fmi2FreeFMUstate(f.c, &mut stale) }, ERROR);
    assert_eq!(unsafe { fmi2SetFMUstate(f.c, copy) }, ERROR);
}

#[test]
fn failed_input_is_latched_and_logged() {
    let f = Fmu::new("failed");
    assert_eq!(f.set_int("lost_uav", 0), OK);
    let cat = CString::new("logEvents").unwrap();
    assert_eq!(unsafe { fmi2SetDebugLogging(f.c, 1, 1, &cat.as_ptr()) }, OK);
    f.init();
    f.run(0.0, 10.0, 1.0);
    assert_eq!(f.set_bool("uav[2].failed", true), OK);
    f.run(10.0, 11.0, 1.0);
    assert!(messages("failed").iter().any(|m| m.contains("t = 10: UAV 2 lost")), "{:?}", messages("failed"));
    assert_eq!(f.set_bool("uav[2].failed", false), OK);
    f.run(11.0, 12.0, 1.0);
    assert_eq!(f.int("alive_count"), N as i32 - 1, "latched");
    let bad = CString::new("logNonsense").unwrap();
    assert_eq!(unsafe { fmi2SetDebugLogging(f.c, 1, 1, &bad.as_ptr()) }, ERROR);
    assert!(f.last_message().contains("unknown log category \"logNonsense\""));
}

#[test]
fn status_queries() {
    let f = Fmu::new("status");
    f.init();
    f.run(0.0, 2.0, 1.0);
    let (mut t, mut b, mut s) = (0.0, 1 as fmi2Boolean, 0 as fmi2Status);
    unsafe {
        assert_eq!(fmi2GetRealStatus(f.c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut t), OK);
        assert_eq!(fmi2GetBooleanStatus(f.c, fmi2StatusKind_fmi2Terminated, &mut b), OK);
        assert_eq!(fmi2GetStatus(f.c, fmi2StatusKind_fmi2DoStepStatus, &mut s), fmi2Status_fmi2Discard);
        assert_eq!(fmi2CancelStep(f.c), ERROR);
        assert_eq!(fmi2GetDirectionalDerivative(f.c, null(), 0, null(), 0, null(), null_mut()), ERROR);
    }
    assert_eq!((t, b), (2.0, 0));
}

#[test]
fn instances_on_threads_share_nothing() {
    let run = |name: &'static str| {
        std::thread::spawn(move || {
            let f = Fmu::new(name);
            f.init();
            f.run(0.0, 320.0, 0.5);
            f.reals()
        })
    };
    let (a, b) = (run("thread-a"), run("thread-b"));
    let (a, b) = (a.join().expect("thread a"), b.join().expect("thread b"));
    assert_eq!(a, b);
}

#[test]
fn a_speed_the_six_dof_cannot_trim_is_refused_at_initialization() {
    let f = Fmu::new("untrimmable");
    assert_eq!(f.set_int("uav_model", 2), OK);
    assert_eq!(f.set_real("V_max", 25.0), OK);
    assert_eq!(f.set_real("V0", 20.0), OK);
    unsafe {
        assert_eq!(fmi2EnterInitializationMode(f.c), OK);
        assert_eq!(fmi2ExitInitializationMode(f.c), ERROR);
    }
    assert!(f.last_message().contains("V0 = 20: no wings-level trim"), "{}", f.last_message());
    assert_eq!(f.set_real("V0", 12.0), OK, "still in initialization mode: fix and retry");
    assert_eq!(unsafe { fmi2ExitInitializationMode(f.c) }, OK);
}

/// An airspeed whose trim equations overflow (V0 = 1e200 within V_max = 1e300: the parameter
/// rules allow it) is refused the same way, promptly: the trim's Newton step used to hand a NaN
/// Jacobian to nalgebra's SVD, which has no iteration limit, and initialization hung.
#[test]
fn an_airspeed_whose_trim_overflows_is_refused_instead_of_hanging() {
    let f = Fmu::new("overflowing");
    assert_eq!(f.set_int("uav_model", 2), OK);
    assert_eq!(f.set_real("V_max", 1e300), OK);
    assert_eq!(f.set_real("V0", 1e200), OK);
    unsafe {
        assert_eq!(fmi2EnterInitializationMode(f.c), OK);
        assert_eq!(fmi2ExitInitializationMode(f.c), ERROR);
    }
    assert!(f.last_message().contains("no wings-level trim"), "{}", f.last_message());
}

// ----- time, work and corrupted states (the misuse suite's UavFormation cases) -------------------

impl Fmu {
    fn start(&self, start: f64, uav_model: i32) {
        assert_eq!(self.set_int("uav_model", uav_model), OK);
        unsafe {
            assert_eq!(fmi2SetupExperiment(self.c, 0, 0.0, start, 0, 0.0), OK);
            assert_eq!(fmi2EnterInitializationMode(self.c), OK);
            assert_eq!(fmi2ExitInitializationMode(self.c), OK);
        }
    }
}

/// The same run (no scheduled loss) started at t = 0 and at a Unix-epoch time gives the same
/// outputs: the formation integrates in elapsed time, so the arithmetic is identical, bit for bit
/// (the requirement is 1e-9 m), for both aircraft and steps of 0.1, 1 and 2 s.
#[test]
fn a_run_started_at_an_epoch_time_equals_the_run_started_at_zero() {
    for uav_model in [1, 2] {
        for h in [0.1, 1.0, 2.0] {
            let run = |start: f64| {
                let f = Fmu::new(&format!("epoch-{uav_model}-{h}-{start}"));
                f.start(start, uav_model);
                let steps = (20.0 / h) as u32;
                for k in 0..steps {
                    let t = start + f64::from(k) * h;
                    assert_eq!(unsafe { fmi2DoStep(f.c, t, h, 1) }, OK, "{}", f.last_message());
                }
                f.reals()
            };
            assert_eq!(run(0.0), run(1.7e9), "uav_model {uav_model}, h = {h}");
        }
    }
}

#[test]
fn a_step_beyond_the_work_bound_is_refused_at_once_and_changes_nothing() {
    let f = Fmu::new("unbounded");
    f.start(0.0, 1);
    let before = f.reals();
    assert_eq!(unsafe { fmi2DoStep(f.c, 0.0, 1e300, 1) }, ERROR);
    let m = f.last_message();
    assert!(m.contains("more than max_internal_steps = 1000000: raise max_internal_steps"), "{m}");
    assert_eq!(f.reals(), before);
    // The bound is a tunable parameter: raised, a longer step is taken.
    assert_eq!(unsafe { fmi2DoStep(f.c, 0.0, 20_000.0, 1) }, ERROR, "2e6 internal steps > 1e6");
    assert_eq!(f.set_int("max_internal_steps", 3_000_000), OK);
    assert_eq!(f.set_int("max_internal_steps", 0), ERROR, "at least one step");
    assert_eq!(unsafe { fmi2DoStep(f.c, 0.0, 1.0, 1) }, OK);
}

/// A serialized state whose step size was patched to 0, negative or tiny: 0 and negative break
/// the rule 0 < step_size < 1 and are refused when deserialized; 1e-300 passes the rule but its
/// next step needs ~1e299 internal steps, which the work bound refuses at once (it used to hang).
#[test]
fn a_patched_step_size_is_refused_or_bounded() {
    let f = Fmu::new("patched");
    f.start(0.0, 1);
    let mut saved: fmi2FMUstate = null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(f.c, &mut saved) }, OK);
    let mut size = 0usize;
    assert_eq!(unsafe { fmi2SerializedFMUstateSize(f.c, saved, &mut size) }, OK);
    let mut bytes = vec![0u8; size];
    assert_eq!(unsafe { fmi2SerializeFMUstate(f.c, saved, bytes.as_mut_ptr().cast(), size) }, OK);
    let pattern = 0.01f64.to_le_bytes();
    let places: Vec<usize> = (0..bytes.len() - 8).filter(|&k| bytes[k..k + 8] == pattern).collect();
    assert!(!places.is_empty(), "the step size is in the state");
    for (value, refused) in [(0.0, true), (-0.01, true), (1e-300, false)] {
        let mut patched = bytes.clone();
        for &k in &places {
            patched[k..k + 8].copy_from_slice(&f64::to_le_bytes(value));
        }
        let mut state: fmi2FMUstate = null_mut();
        let status = unsafe { fmi2DeSerializeFMUstate(f.c, patched.as_ptr().cast(), size, &mut state) };
        if refused {
            assert_eq!(status, ERROR, "step_size = {value}");
            assert!(f.last_message().contains("step_size"), "{}", f.last_message());
        } else {
            assert_eq!(status, OK);
            assert_eq!(unsafe { fmi2SetFMUstate(f.c, state) }, OK);
            assert_eq!(unsafe { fmi2DoStep(f.c, 0.0, 0.1, 1) }, ERROR, "refused, not a hang");
            assert!(f.last_message().contains("max_internal_steps"));
        }
    }
}

/// The log tells the loss before its detection, both at the loss time.
#[test]
fn the_loss_is_logged_before_its_detection() {
    let f = Fmu::new("event-order");
    assert_eq!(f.set_int("lost_uav", 3), OK);
    let cat = CString::new("logEvents").unwrap();
    assert_eq!(unsafe { fmi2SetDebugLogging(f.c, 1, 1, &cat.as_ptr()) }, OK);
    f.start(0.0, 1);
    f.run(0.0, 301.0, 0.1);
    let log: Vec<String> = messages("event-order").into_iter().filter(|m| m.starts_with("t = ")).collect();
    assert_eq!(log, ["t = 300: UAV 3 lost", "t = 300: loss of UAV 3 detected, its neighbours re-linked"]);
}

/// A target faster than the aircraft can orbit: fmi2DoStep returns fmi2Warning once per UAV and
/// logs why; the formation goes on.
#[test]
fn an_unorbitable_target_is_a_warning_once_per_uav() {
    let f = Fmu::new("too-fast");
    let cat = CString::new("logStatusWarning").unwrap();
    assert_eq!(unsafe { fmi2SetDebugLogging(f.c, 1, 1, &cat.as_ptr()) }, OK);
    f.start(0.0, 1);
    assert_eq!(f.set_real("target_velocity_north", 16.0), OK);
    assert_eq!(unsafe { fmi2DoStep(f.c, 0.0, 0.1, 1) }, fmi2Status_fmi2Warning);
    assert_eq!(unsafe { fmi2DoStep(f.c, 0.1, 0.1, 1) }, OK, "once, not at every step");
    let warnings: Vec<String> =
        messages("too-fast").into_iter().filter(|m| m.contains("cannot orbit the target")).collect();
    assert_eq!(warnings.len(), N, "{warnings:?}");
}

/// A diverging integration (the 6-DOF at a 0.9 s internal step, far beyond its stability limit)
/// ends in the error state: the step reports where, further steps are refused, getters still
/// answer for diagnostics, and fmi2Reset starts over.
#[test]
fn a_diverged_integration_ends_in_the_error_state_and_reset_recovers() {
    let f = Fmu::new("diverges");
    assert_eq!(f.set_real("step_size", 0.9), OK);
    f.start(0.0, 2);
    let mut t = 0.0;
    let status = loop {
        let s = unsafe { fmi2DoStep(f.c, t, 1.0, 1) };
        t += 1.0;
        if s != OK || t > 120.0 {
            break s;
        }
    };
    assert_eq!(status, ERROR, "diverged within 120 s");
    let m = f.last_message();
    assert!(m.contains("fmi2DoStep: the integration diverged before t = ") && m.contains("is not finite"), "{m}");
    assert_eq!(unsafe { fmi2DoStep(f.c, t, 1.0, 1) }, ERROR);
    assert!(f.last_message().contains("fmi2DoStep is not allowed in state Error"));
    let mut x = 0.0;
    assert_eq!(unsafe { fmi2GetReal(f.c, &f.vr("uav[1].north"), 1, &mut x) }, OK, "getters answer in Error");
    assert_eq!(f.set_real("V0", 12.5), ERROR, "setters do not");
    assert_eq!(unsafe { fmi2Reset(f.c) }, OK);
    f.start(0.0, 2);
    assert_eq!(unsafe { fmi2DoStep(f.c, 0.0, 1.0, 1) }, OK, "the default step size flies again");
}

/// Model Exchange through the C surface: the state vector, the derivative vector and the event
/// indicators are the table's variables (`uav[i].x.*`, `der(uav[i].x.*)`, `uav[i].z.*`) in the
/// same order, bit for bit, at a point the importer set; six_dof is refused with the reason.
#[test]
fn model_exchange_vectors_are_the_tables_variables() {
    let f = Fmu::model_exchange("me-vectors");
    let (c, table) = (f.c, &f.table);
    let vr = |name: &str| f.vr(name);
    let (states, derivatives) = (table.state_references(), table.derivative_references());
    let indicators = table.indicator_references();
    let nx = states.len();
    assert_eq!((nx, derivatives.len(), indicators.len()), (7 * UAVS.0, 7 * UAVS.0, 2 * UAVS.0));
    unsafe {
        // six_dof (the default aircraft) cannot run as Model Exchange: refused when initialization ends.
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi2EnterInitializationMode(c), OK);
        assert_eq!(fmi2ExitInitializationMode(c), ERROR);
        assert!(messages("me-vectors").iter().any(|m| m.contains("six_dof runs in Co-Simulation only")));
        assert_eq!(fmi2SetInteger(c, &vr("uav_model"), 1, &1), OK);
        assert_eq!(fmi2ExitInitializationMode(c), OK);
        let mut info = std::mem::zeroed::<fmi2EventInfo>();
        assert_eq!(fmi2NewDiscreteStates(c, &mut info), OK);
        assert_eq!(fmi2EnterContinuousTimeMode(c), OK);
        let mut x = vec![0.0; nx];
        assert_eq!(fmi2GetContinuousStates(c, x.as_mut_ptr(), nx), OK);
        // Move to a point of the importer's choosing: t = 0.5 s, every state nudged.
        for (k, v) in x.iter_mut().enumerate() {
            *v += 0.01 * (k as f64 + 1.0);
        }
        assert_eq!(fmi2SetTime(c, 0.5), OK);
        assert_eq!(fmi2SetContinuousStates(c, x.as_ptr(), nx), OK);
        let mut back = vec![0.0; nx];
        assert_eq!(fmi2GetReal(c, states.as_ptr(), nx, back.as_mut_ptr()), OK);
        assert_eq!(back, x, "the state variables are the state vector");
        let (mut dx, mut dvars) = (vec![f64::NAN; nx], vec![f64::NAN; nx]);
        assert_eq!(fmi2GetDerivatives(c, dx.as_mut_ptr(), nx), OK);
        assert_eq!(fmi2GetReal(c, derivatives.as_ptr(), nx, dvars.as_mut_ptr()), OK);
        let bits = |v: &[f64]| v.iter().map(|d| d.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&dx), bits(&dvars), "the derivative vector is the der() variables, in state order");
        // der(north) of UAV 1 is its ground velocity's north component V cos(chi) (no wind).
        let (v, chi) = (x[states.iter().position(|&s| s == vr("uav[1].x.airspeed")).unwrap()], x[4 * UAVS.0]);
        assert_eq!(dx[0], v * chi.cos());
        let (mut z, mut zvars) = (vec![f64::NAN; indicators.len()], vec![f64::NAN; indicators.len()]);
        assert_eq!(fmi2GetEventIndicators(c, z.as_mut_ptr(), z.len()), OK);
        assert_eq!(fmi2GetReal(c, indicators.as_ptr(), z.len(), zvars.as_mut_ptr()), OK);
        assert_eq!(bits(&z), bits(&zvars));
        assert!(z.iter().all(|&z| (0.0..=std::f64::consts::PI).contains(&z)), "errors inside (-pi, pi]: {z:?}");
        let mut nominal = vec![0.0; nx];
        assert_eq!(fmi2GetNominalsOfContinuousStates(c, nominal.as_mut_ptr(), nx), OK);
        assert_eq!(nominal[0], 100.0, "positions are of the orbit radius' size");
        assert_eq!(fmi2GetDerivatives(c, dx.as_mut_ptr(), nx - 1), ERROR);
    }
}

/// Model Exchange warns of an unorbitable target at the integrator's completed steps, once per
/// UAV (as fmi2DoStep does in co-simulation): the target becomes faster than the aircraft
/// between two points, then two completed steps.
#[test]
fn model_exchange_warns_of_an_unorbitable_target_once_per_uav() {
    let f = Fmu::model_exchange("me-too-fast");
    let (c, vr) = (f.c, |name: &str| f.vr(name));
    let warnings = || messages("me-too-fast").into_iter().filter(|m| m.contains("cannot orbit the target")).count();
    let cat = CString::new("logStatusWarning").unwrap();
    unsafe {
        assert_eq!(fmi2SetDebugLogging(c, 1, 1, &cat.as_ptr()), OK);
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi2EnterInitializationMode(c), OK);
        assert_eq!(fmi2SetInteger(c, &vr("uav_model"), 1, &1), OK);
        assert_eq!(fmi2ExitInitializationMode(c), OK);
        let mut info = std::mem::zeroed::<fmi2EventInfo>();
        assert_eq!(fmi2NewDiscreteStates(c, &mut info), OK);
        assert_eq!(fmi2EnterContinuousTimeMode(c), OK);
        let (mut enter, mut stop) = (1, 1);
        let before = warnings();
        // The target speeds up between two of the integrator's points.
        assert_eq!(fmi2SetReal(c, &vr("target_velocity_north"), 1, &16.0), OK);
        assert_eq!(fmi2SetTime(c, 0.01), OK);
        assert_eq!(fmi2CompletedIntegratorStep(c, 1, &mut enter, &mut stop), fmi2Status_fmi2Warning);
        assert_eq!((enter, stop), (0, 0), "no event, no termination");
        assert_eq!(warnings() - before, N, "one warning per UAV");
        assert_eq!(fmi2SetTime(c, 0.02), OK);
        assert_eq!(fmi2CompletedIntegratorStep(c, 1, &mut enter, &mut stop), OK, "once, not at every step");
        assert_eq!(warnings() - before, N);
    }
}
