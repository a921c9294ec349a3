//! Misuse and fault suite, parts 1 and 2 (docs/misuse.md), against the built FMUs in
//! `target/fmu/`, each library loaded with libloading from a temp-extracted copy of its `.fmu`:
//!
//! - `random_call_sequences_keep_the_state_machine`: seeded random sequences of FMI calls
//!   (proptest, which shrinks a failing sequence to a minimal one) over all 41 functions that
//!   take an instance, with NULL pointers, zero and garbage lengths, wrong value references,
//!   NaN/inf/huge values, negative, zero and huge step sizes, FMU states with valid, stale,
//!   foreign and made-up handles, corrupted serialized states, re-instantiation, double frees
//!   and fmi2Reset in any state. A reference model of the FMI 2.0 Co-Simulation state machine
//!   (FMI 2.0.4 section 4.2.4, written here independently of the layer's list) decides for each
//!   call whether it must be refused; after every call the instance's state is probed from
//!   outside and compared with the model, a refused call must leave the serialized FMU state
//!   bit for bit as it was, and every fmi2Error must come with a logged message (unless the
//!   sequence switched logStatusError off, which the model tracks).
//! - `byte_flips_of_serialized_states_are_refused_or_harmless`: flips bytes of serialized states
//!   of UavFormation (kinematic, 30 s; a seeded random subset of flips) and MovingTarget (a
//!   circle, 30 s; every byte): each is refused with every variable unchanged bit for bit, or
//!   accepted, restored and stepped without a crash or a hang.
//!
//! A crash kills the test process; a hang is caught by a watchdog (no call may take longer than
//! FUZZ_HANG_SECONDS). Environment: FUZZ_SEQUENCES (default 500, split over both FMUs),
//! FUZZ_SEED (default 20260), FUZZ_FLIPS (default 2000 flips of UavFormation's state),
//! FUZZ_HANG_SECONDS (default 30), FUZZ_TRACE=1 (print every operation before it runs: the last
//! line names the call of a crash), FUZZ_LENIENT=1 (a panic the FMU caught and reported as an
//! internal error is only counted and printed; by default it fails the run), FUZZ_FLIP_UAV_MODEL=2
//! (flip a six_dof state of UavFormation instead of a kinematic one).

use fmi_sys::fmi2::*;
use proptest::collection::vec;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestError, TestRng, TestRunner};
use std::cell::RefCell;
use std::collections::BTreeMap;
use std::ffi::{CStr, CString, c_char};
use std::io::Read;
use std::path::PathBuf;
use std::ptr::{null, null_mut};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

const OK: fmi2Status = fmi2Status_fmi2OK;
const WARNING: fmi2Status = fmi2Status_fmi2Warning;
const DISCARD: fmi2Status = fmi2Status_fmi2Discard;
const ERROR: fmi2Status = fmi2Status_fmi2Error;
const FATAL: fmi2Status = fmi2Status_fmi2Fatal;
const PENDING: fmi2Status = fmi2Status_fmi2Pending;

fn status_name(s: fmi2Status) -> String {
    match s {
        OK => "fmi2OK".into(),
        WARNING => "fmi2Warning".into(),
        DISCARD => "fmi2Discard".into(),
        ERROR => "fmi2Error".into(),
        FATAL => "fmi2Fatal".into(),
        PENDING => "fmi2Pending".into(),
        other => format!("{other} (not an fmi2Status)"),
    }
}

fn env_u64(name: &str, default: u64) -> u64 {
    match std::env::var(name) {
        Ok(v) => v.trim().parse().unwrap_or_else(|_| panic!("{name}={v:?} is not a number")),
        Err(_) => default,
    }
}

fn comp(c: usize) -> fmi2Component {
    std::ptr::without_provenance_mut(c)
}

/// SplitMix64: the test's own seeded generator for flips and garbage bytes.
fn splitmix(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

// ----- the FMUs ------------------------------------------------------------------------------

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Ty {
    Real,
    Integer,
    Boolean,
    String,
}

#[derive(Clone, Debug)]
struct Var {
    name: String,
    vr: u32,
    ty: Ty,
    causality: String,
    variability: String,
    start: Option<String>,
}

/// One FMU: its library, loaded from a temp-extracted copy of the `.fmu`, and its variables.
struct Fmu {
    name: &'static str,
    lib: Fmi2Binding,
    guid: CString,
    vars: Vec<Var>,
    _dir: tempfile::TempDir,
}

fn fmu_path(name: &str) -> PathBuf {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target").join("fmu").join(format!("{name}.fmu"));
    assert!(path.is_file(), "{} is missing: build it with `cargo run --release --bin build_fmu`", path.display());
    path
}

fn parse_model_description(xml: &str) -> (String, Vec<Var>) {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_str(xml);
    let (mut guid, mut vars, mut current) = (None, Vec::new(), None::<Var>);
    loop {
        match reader.read_event().expect("modelDescription.xml parses") {
            Event::Start(e) | Event::Empty(e) => {
                let attrs: BTreeMap<String, String> = e
                    .attributes()
                    .map(|a| {
                        let a = a.expect("an attribute");
                        let value = a.normalized_value(quick_xml::XmlVersion::Implicit1_0).expect("a value");
                        (a.key.0.to_string(), value.into_owned())
                    })
                    .collect();
                let get = |k: &str| attrs.get(k).cloned().unwrap_or_default();
                match e.name().0 {
                    "fmiModelDescription" => guid = attrs.get("guid").cloned(),
                    "ScalarVariable" => {
                        current = Some(Var {
                            name: get("name"),
                            vr: get("valueReference").parse().expect("a value reference"),
                            ty: Ty::Real,
                            causality: attrs.get("causality").cloned().unwrap_or_else(|| "local".into()),
                            variability: attrs.get("variability").cloned().unwrap_or_else(|| "continuous".into()),
                            start: None,
                        })
                    }
                    element @ ("Real" | "Integer" | "Enumeration" | "Boolean" | "String") => {
                        if let Some(mut v) = current.take() {
                            v.ty = match element {
                                "Real" => Ty::Real,
                                "Integer" | "Enumeration" => Ty::Integer,
                                "Boolean" => Ty::Boolean,
                                _ => Ty::String,
                            };
                            v.start = attrs.get("start").cloned();
                            vars.push(v);
                        }
                    }
                    _ => {}
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    (guid.expect("a guid"), vars)
}

impl Fmu {
    fn load(name: &'static str) -> Fmu {
        let path = fmu_path(name);
        let dir = tempfile::Builder::new().prefix(&format!("fuzz-{name}-")).tempdir().expect("a temp dir");
        let mut zip = zip::ZipArchive::new(std::fs::File::open(&path).expect("open the FMU")).expect("a zip archive");
        let mut read = |entry: &str| {
            let mut bytes = Vec::new();
            zip.by_name(entry)
                .unwrap_or_else(|e| panic!("{entry} in {}: {e}", path.display()))
                .read_to_end(&mut bytes)
                .expect("read from the FMU");
            bytes
        };
        let xml = String::from_utf8(read("modelDescription.xml")).expect("UTF-8");
        let so = dir.path().join(format!("{name}.so"));
        std::fs::write(&so, read(&format!("binaries/linux64/{name}.so"))).expect("write the library");
        let (guid, vars) = parse_model_description(&xml);
        // SAFETY: the FMU's library; its initializers are Rust's and fmi-sys's.
        let library =
            unsafe { libloading::Library::new(&so) }.unwrap_or_else(|e| panic!("dlopen {}: {e}", so.display()));
        // SAFETY: the symbols have the FMI 2.0 signatures (tests/symbols.rs, checked at build time).
        let lib = unsafe { Fmi2Binding::from_library(library) }.expect("the FMI 2.0 functions");
        Fmu { name, lib, guid: CString::new(guid).expect("a guid"), vars, _dir: dir }
    }

    fn var(&self, name: &str) -> &Var {
        self.vars.iter().find(|v| v.name == name).unwrap_or_else(|| panic!("{} has no variable {name}", self.name))
    }

    fn of(&self, ty: Ty) -> Vec<&Var> {
        self.vars.iter().filter(|v| v.ty == ty).collect()
    }

    fn by_vr(&self, vr: u32) -> Option<&Var> {
        self.vars.iter().find(|v| v.vr == vr)
    }

    fn max_vr(&self) -> u32 {
        self.vars.iter().map(|v| v.vr).max().unwrap_or(0)
    }

    fn is_uav_formation(&self) -> bool {
        self.name == "UavFormation"
    }

    /// A valid instance, or 0.
    fn instantiate(&self, name: &str, logging_on: bool) -> usize {
        let n = CString::new(name).expect("a name");
        let cb = callbacks();
        // SAFETY: valid strings and callbacks (copied by the FMU).
        let c = unsafe {
            self.lib.fmi2Instantiate(
                n.as_ptr(),
                fmi2Type_fmi2CoSimulation,
                self.guid.as_ptr(),
                null(),
                &cb,
                0,
                i32::from(logging_on),
            )
        };
        c.addr()
    }

    /// fmi2SetupExperiment(start 0, no stop), fmi2EnterInitializationMode, fmi2ExitInitializationMode.
    fn initialize(&self, c: usize) -> Result<(), String> {
        // SAFETY: calls on a live instance with scalar arguments.
        let s = unsafe {
            [
                self.lib.fmi2SetupExperiment(comp(c), 0, 0.0, 0.0, 0, 0.0),
                self.lib.fmi2EnterInitializationMode(comp(c)),
                self.lib.fmi2ExitInitializationMode(comp(c)),
            ]
        };
        if s == [OK; 3] { Ok(()) } else { Err(format!("{}: initialization returned {s:?}", self.name)) }
    }

    /// The state a live instance is in, decided from outside by three calls that change nothing:
    /// fmi2SetReal and fmi2GetReal with nvr = 0 and fmi2GetRealStatus(fmi2LastSuccessfulTime),
    /// which the standard allows in different sets of states. None: not a live instance.
    fn probe(&self, c: usize) -> Result<Option<(St, f64)>, String> {
        let mut t = f64::NAN;
        // SAFETY: empty arrays and a valid out-pointer.
        let (set, get, time) = unsafe {
            (
                self.lib.fmi2SetReal(comp(c), null(), 0, null()),
                self.lib.fmi2GetReal(comp(c), null(), 0, null_mut()),
                self.lib.fmi2GetRealStatus(comp(c), fmi2StatusKind_fmi2LastSuccessfulTime, &mut t),
            )
        };
        let state = match (set == OK, get == OK, time == OK) {
            (false, false, false) => None,
            (true, false, false) => Some(St::Instantiated),
            (true, true, false) => Some(St::InitializationMode),
            (true, true, true) => Some(St::StepComplete),
            (false, true, true) => Some(St::Terminated),
            (false, true, false) => Some(St::Error),
            _ => {
                let shown = [set, get, time].map(status_name);
                return Err(format!(
                    "the probe calls (set, get, time) returned {shown:?}: no FMI 2.0 state allows that"
                ));
            }
        };
        Ok(state.map(|s| (s, t)))
    }

    /// The instance's whole FMU state as bytes (fmi2GetFMUstate + fmi2SerializeFMUstate), or None.
    fn snapshot(&self, c: usize) -> Option<Vec<u8>> {
        let mut state: fmi2FMUstate = null_mut();
        // SAFETY: out-pointers to locals; a buffer of the size the FMU asked for.
        unsafe {
            if self.lib.fmi2GetFMUstate(comp(c), &mut state) != OK {
                return None;
            }
            let mut size = 0;
            let mut bytes = None;
            if self.lib.fmi2SerializedFMUstateSize(comp(c), state, &mut size) == OK {
                let mut buf = vec![0u8; size];
                if self.lib.fmi2SerializeFMUstate(comp(c), state, buf.as_mut_ptr().cast(), size) == OK {
                    bytes = Some(buf);
                }
            }
            self.lib.fmi2FreeFMUstate(comp(c), &mut state);
            bytes
        }
    }

    /// Every Real, Integer and Boolean variable, as bits (None where the getter refuses).
    fn all_values(&self, c: usize) -> Vec<Option<u64>> {
        let mut out = Vec::with_capacity(self.vars.len());
        for v in &self.vars {
            // SAFETY: one value reference and a matching out-value.
            let value = unsafe {
                match v.ty {
                    Ty::Real => {
                        let mut x = 0.0;
                        (self.lib.fmi2GetReal(comp(c), &v.vr, 1, &mut x) == OK).then(|| x.to_bits())
                    }
                    Ty::Integer => {
                        let mut x = 0;
                        (self.lib.fmi2GetInteger(comp(c), &v.vr, 1, &mut x) == OK).then_some(x as u32 as u64)
                    }
                    Ty::Boolean => {
                        let mut x = 0;
                        (self.lib.fmi2GetBoolean(comp(c), &v.vr, 1, &mut x) == OK).then_some(x as u32 as u64)
                    }
                    Ty::String => None,
                }
            };
            out.push(value);
        }
        out
    }

    fn serialize(&self, c: usize) -> Result<(usize, Vec<u8>), String> {
        let mut state: fmi2FMUstate = null_mut();
        let mut size = 0;
        // SAFETY: out-pointers to locals; a buffer of the size the FMU asked for.
        unsafe {
            if self.lib.fmi2GetFMUstate(comp(c), &mut state) != OK
                || self.lib.fmi2SerializedFMUstateSize(comp(c), state, &mut size) != OK
            {
                return Err(format!("{}: cannot get the FMU state", self.name));
            }
            let mut buf = vec![0u8; size];
            if self.lib.fmi2SerializeFMUstate(comp(c), state, buf.as_mut_ptr().cast(), size) != OK {
                return Err(format!("{}: cannot serialize the FMU state", self.name));
            }
            Ok((state.addr(), buf))
        }
    }
}

// ----- the importer's logger -----------------------------------------------------------------

/// Messages per instance name: fmi-sys's C logger (a variadic that formats with vsnprintf)
/// forwards them to the `log` crate with the instance name as the target.
#[derive(Default)]
struct Logged {
    errors: u64,
    all: u64,
    /// Messages of a panic the FMU caught ("internal error (...)"): the instance is in the error
    /// state, nothing crashed, but the model met a state it does not handle.
    internal: u64,
    last: String,
}

static LOG: Mutex<BTreeMap<String, Logged>> = Mutex::new(BTreeMap::new());

struct Capture;
impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }
    fn log(&self, r: &log::Record) {
        let mut log = LOG.lock().unwrap_or_else(|p| p.into_inner());
        let e = log.entry(r.target().to_string()).or_default();
        e.all += 1;
        if r.level() == log::Level::Error {
            e.errors += 1;
        }
        e.last = r.args().to_string();
        if e.last.contains("internal error (") {
            e.internal += 1;
        }
    }
    fn flush(&self) {}
}
static CAPTURE: Capture = Capture;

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

/// (error messages so far, the last message) of an instance.
fn logged(name: &str) -> (u64, String) {
    let log = LOG.lock().unwrap_or_else(|p| p.into_inner());
    log.get(name).map(|l| (l.errors, l.last.clone())).unwrap_or_default()
}

/// Caught panics of an instance so far, and the last message.
fn internal_errors(name: &str) -> (u64, String) {
    let log = LOG.lock().unwrap_or_else(|p| p.into_inner());
    log.get(name).map(|l| (l.internal, l.last.clone())).unwrap_or_default()
}

fn forget(name: &str) {
    LOG.lock().unwrap_or_else(|p| p.into_inner()).remove(name);
}

// ----- the watchdog --------------------------------------------------------------------------

/// What a supervised run is doing, for the watchdog.
#[derive(Default)]
struct Progress {
    ticks: AtomicU64,
    current: Mutex<String>,
}

impl Progress {
    fn tick(&self) {
        self.ticks.fetch_add(1, Ordering::Relaxed);
    }
    fn doing(&self, what: String) {
        *self.current.lock().unwrap_or_else(|p| p.into_inner()) = what;
        self.tick();
    }
}

/// Runs `body` on its own thread and fails the test if it stops making progress for
/// FUZZ_HANG_SECONDS (an FMU call that does not return), naming the call in progress.
fn supervised<T: Send + 'static>(what: &str, body: impl FnOnce(Arc<Progress>) -> T + Send + 'static) -> T {
    let progress = Arc::new(Progress::default());
    let p = progress.clone();
    let worker = std::thread::Builder::new().name(what.into()).spawn(move || body(p)).expect("a thread");
    let limit = Duration::from_secs(env_u64("FUZZ_HANG_SECONDS", 30));
    let (mut seen, mut since) = (u64::MAX, Instant::now());
    loop {
        if worker.is_finished() {
            return worker.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic));
        }
        std::thread::sleep(Duration::from_millis(20));
        let ticks = progress.ticks.load(Ordering::Relaxed);
        if ticks != seen {
            (seen, since) = (ticks, Instant::now());
        } else if since.elapsed() > limit {
            let current = progress.current.lock().unwrap_or_else(|p| p.into_inner()).clone();
            panic!("HANG: {what} made no progress for {limit:?}; in progress: {current}");
        }
    }
}

// ----- the reference model: FMI 2.0 Co-Simulation state machine -------------------------------

/// The states a synchronous co-simulation slave can be in (stepInProgress, stepFailed and
/// stepCanceled need an asynchronous fmi2DoStep, which this FMU does not offer; fatal is never
/// entered by this FMU, and nothing but free would be allowed there).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum St {
    Instantiated,
    InitializationMode,
    StepComplete,
    Terminated,
    Error,
}

/// The 41 functions that take an instance.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum F {
    SetDebugLogging,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFMUstate,
    SetFMUstate,
    FreeFMUstate,
    SerializedFMUstateSize,
    SerializeFMUstate,
    DeSerializeFMUstate,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
    EnterEventMode,
    NewDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    SetTime,
    SetContinuousStates,
    GetDerivatives,
    GetEventIndicators,
    GetContinuousStates,
    GetNominalsOfContinuousStates,
}

impl F {
    const ALL: [F; 41] = [
        F::SetDebugLogging,
        F::FreeInstance,
        F::SetupExperiment,
        F::EnterInitializationMode,
        F::ExitInitializationMode,
        F::Terminate,
        F::Reset,
        F::GetReal,
        F::GetInteger,
        F::GetBoolean,
        F::GetString,
        F::SetReal,
        F::SetInteger,
        F::SetBoolean,
        F::SetString,
        F::GetFMUstate,
        F::SetFMUstate,
        F::FreeFMUstate,
        F::SerializedFMUstateSize,
        F::SerializeFMUstate,
        F::DeSerializeFMUstate,
        F::GetDirectionalDerivative,
        F::SetRealInputDerivatives,
        F::GetRealOutputDerivatives,
        F::DoStep,
        F::CancelStep,
        F::GetStatus,
        F::GetRealStatus,
        F::GetIntegerStatus,
        F::GetBooleanStatus,
        F::GetStringStatus,
        F::EnterEventMode,
        F::NewDiscreteStates,
        F::EnterContinuousTimeMode,
        F::CompletedIntegratorStep,
        F::SetTime,
        F::SetContinuousStates,
        F::GetDerivatives,
        F::GetEventIndicators,
        F::GetContinuousStates,
        F::GetNominalsOfContinuousStates,
    ];

    fn c_name(self) -> String {
        format!("fmi2{self:?}")
    }
}

/// FMI 2.0.4 section 4.2.4, the table of the functions of a co-simulation slave and the states
/// they may be called in, for the columns (instantiated, initializationMode, stepComplete,
/// terminated, error). A call outside its states must return fmi2Error and change nothing.
fn allowed(f: F, s: St) -> bool {
    use F::*;
    const ALL: [bool; 5] = [true; 5];
    let row: [bool; 5] = match f {
        SetDebugLogging | FreeInstance | Reset => ALL,
        SetupExperiment | EnterInitializationMode => [true, false, false, false, false],
        ExitInitializationMode => [false, true, false, false, false],
        Terminate | DoStep => [false, false, true, false, false],
        GetReal | GetInteger | GetBoolean | GetString | GetDirectionalDerivative => [false, true, true, true, true],
        SetReal | SetInteger | SetBoolean | SetString | SetRealInputDerivatives => [true, true, true, false, false],
        GetFMUstate | SetFMUstate | FreeFMUstate | SerializedFMUstateSize | SerializeFMUstate | DeSerializeFMUstate => {
            ALL
        }
        GetRealOutputDerivatives => [false, false, true, true, true],
        GetStatus | GetRealStatus | GetIntegerStatus | GetBooleanStatus | GetStringStatus => {
            [false, false, true, true, false]
        }
        // stepInProgress only / Model Exchange only: never in a synchronous co-simulation slave.
        CancelStep
        | EnterEventMode
        | NewDiscreteStates
        | EnterContinuousTimeMode
        | CompletedIntegratorStep
        | SetTime
        | SetContinuousStates
        | GetDerivatives
        | GetEventIndicators
        | GetContinuousStates
        | GetNominalsOfContinuousStates => [false; 5],
    };
    row[match s {
        St::Instantiated => 0,
        St::InitializationMode => 1,
        St::StepComplete => 2,
        St::Terminated => 3,
        St::Error => 4,
    }]
}

/// Calls that never change the model's state (the serialized FMU state), whatever they return.
fn read_only(f: F, s: St) -> bool {
    use F::*;
    match f {
        // In initialization mode a getter of an output builds the run from the parameters.
        GetReal | GetInteger | GetBoolean | GetString => s != St::InitializationMode,
        SetDebugLogging
        | GetFMUstate
        | FreeFMUstate
        | SerializedFMUstateSize
        | SerializeFMUstate
        | DeSerializeFMUstate
        | GetDirectionalDerivative
        | SetRealInputDerivatives
        | GetRealOutputDerivatives
        | CancelStep
        | GetStatus
        | GetRealStatus
        | GetIntegerStatus
        | GetBooleanStatus
        | GetStringStatus => true,
        _ => matches!(
            f,
            EnterEventMode
                | NewDiscreteStates
                | EnterContinuousTimeMode
                | CompletedIntegratorStep
                | SetTime
                | SetContinuousStates
                | GetDerivatives
                | GetEventIndicators
                | GetContinuousStates
                | GetNominalsOfContinuousStates
        ),
    }
}

/// The reference table agrees with the layer's own list on every reachable state.
#[test]
fn the_reference_table_is_the_layers_table() {
    use fmi_export::fmi2::Call;
    use fmi_export::state_machine::{Interface, ModelState};
    let states = [
        (St::Instantiated, ModelState::Instantiated),
        (St::InitializationMode, ModelState::InitializationMode),
        (St::StepComplete, ModelState::StepComplete),
        (St::Terminated, ModelState::Terminated),
        (St::Error, ModelState::Error),
    ];
    assert_eq!(Call::ALL.len(), F::ALL.len());
    for f in F::ALL {
        let call = Call::ALL.iter().find(|c| c.name() == f.c_name()).unwrap_or_else(|| panic!("{}", f.c_name()));
        for (s, m) in states {
            assert_eq!(allowed(f, s), call.allowed().permits(Interface::CoSimulation, m), "{} in {s:?}", f.c_name());
        }
    }
}

// ----- the operations of a sequence ----------------------------------------------------------

/// One generated operation. Small numbers select the ordinary case (proptest shrinks towards
/// them); `t` selects the component: 0..=3 a live instance of the sequence, 4 a freed one,
/// 5 an instance of another copy of the same library, 6 one of the other FMU, 7.. made up.
#[derive(Clone, Debug)]
enum Op {
    Instantiate { variant: u8, logging_on: bool },
    FreeInstance { t: u8 },
    SetDebugLogging { t: u8, on: i32, cats: Vec<u8>, layout: u8 },
    SetupExperiment { t: u8, tolerance: Option<u8>, start: (u8, u64), stop: Option<(u8, u64)> },
    Lifecycle { t: u8, which: u8 },
    Get { t: u8, ty: u8, vrs: Vec<(u8, u32)>, layout: u8, x: u32 },
    Set { t: u8, ty: u8, vrs: Vec<(u8, u32)>, values: Vec<(u8, u64)>, layout: u8, x: u32 },
    GetState { t: u8, mode: u8, h: (u8, u8) },
    SetState { t: u8, h: (u8, u8) },
    FreeState { t: u8, mode: u8, h: (u8, u8) },
    StateSize { t: u8, h: (u8, u8), null: bool },
    Serialize { t: u8, h: (u8, u8), size: u8 },
    Deserialize { t: u8, kind: u8, pick: u8, bits: u64, size: u8 },
    Derivatives { t: u8, which: u8, layout: u8 },
    DoStep { t: u8, at: u8, h: u8, bits: u64, no_set: bool },
    CancelStep { t: u8 },
    Status { t: u8, which: u8, kind: u8, null: bool },
    ModelExchange { t: u8, which: u8, null: bool },
    Platform,
}

#[derive(Clone, Debug)]
struct Sequence {
    init_first: bool,
    logging_on: bool,
    ops: Vec<Op>,
}

fn target() -> impl Strategy<Value = u8> {
    prop_oneof![14 => 0u8..4, 1 => Just(4u8), 1 => 5u8..7, 1 => 7u8..13]
}

fn handle() -> impl Strategy<Value = (u8, u8)> {
    (prop_oneof![6 => Just(0u8), 1 => 1u8..5], any::<u8>())
}

fn value_refs() -> impl Strategy<Value = Vec<(u8, u32)>> {
    vec((prop_oneof![12 => Just(0u8), 2 => Just(1u8), 1 => 2u8..5], any::<u32>()), 0..6)
}

fn layout() -> impl Strategy<Value = u8> {
    prop_oneof![12 => Just(0u8), 1 => 1u8..8]
}

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        2 => (prop_oneof![4 => Just(0u8), 1 => 1u8..10], any::<bool>())
            .prop_map(|(variant, logging_on)| Op::Instantiate { variant, logging_on }),
        1 => target().prop_map(|t| Op::FreeInstance { t }),
        2 => (target(), prop_oneof![Just(0), Just(1), Just(2), Just(-1)], vec(0u8..8, 0..4), prop_oneof![6 => Just(0u8), 1 => 1u8..4])
            .prop_map(|(t, on, cats, layout)| Op::SetDebugLogging { t, on, cats, layout }),
        3 => (target(), proptest::option::of(0u8..5), (prop_oneof![6 => Just(0u8), 1 => 1u8..10], any::<u64>()),
              proptest::option::of((0u8..8, any::<u64>())))
            .prop_map(|(t, tolerance, start, stop)| Op::SetupExperiment { t, tolerance, start, stop }),
        12 => (target(), prop_oneof![4 => Just(0u8), 4 => Just(1u8), 1 => Just(2u8), 1 => Just(3u8)])
            .prop_map(|(t, which)| Op::Lifecycle { t, which }),
        6 => (target(), prop_oneof![4 => Just(0u8), 2 => Just(1u8), 2 => Just(2u8), 1 => Just(3u8)], value_refs(), layout(), any::<u32>())
            .prop_map(|(t, ty, vrs, layout, x)| Op::Get { t, ty, vrs, layout, x }),
        6 => (target(), prop_oneof![4 => Just(0u8), 2 => Just(1u8), 2 => Just(2u8), 1 => Just(3u8)], value_refs(),
              vec((0u8..16, any::<u64>()), 1..4), layout(), any::<u32>())
            .prop_map(|(t, ty, vrs, values, layout, x)| Op::Set { t, ty, vrs, values, layout, x }),
        3 => (target(), prop_oneof![4 => Just(0u8), 1 => 1u8..3], handle())
            .prop_map(|(t, mode, h)| Op::GetState { t, mode, h }),
        3 => (target(), handle()).prop_map(|(t, h)| Op::SetState { t, h }),
        2 => (target(), prop_oneof![4 => Just(0u8), 1 => 1u8..3], handle())
            .prop_map(|(t, mode, h)| Op::FreeState { t, mode, h }),
        1 => (target(), handle(), any::<bool>()).prop_map(|(t, h, null)| Op::StateSize { t, h, null }),
        2 => (target(), handle(), prop_oneof![4 => Just(0u8), 1 => 1u8..6])
            .prop_map(|(t, h, size)| Op::Serialize { t, h, size }),
        3 => (target(), prop_oneof![3 => Just(0u8), 1 => 1u8..9], any::<u8>(), any::<u64>(), prop_oneof![6 => Just(0u8), 1 => 1u8..4])
            .prop_map(|(t, kind, pick, bits, size)| Op::Deserialize { t, kind, pick, bits, size }),
        1 => (target(), 0u8..3, 0u8..3).prop_map(|(t, which, layout)| Op::Derivatives { t, which, layout }),
        16 => (target(), prop_oneof![12 => Just(0u8), 1 => 1u8..8], prop_oneof![10 => 0u8..3, 1 => Just(3u8), 2 => 4u8..11], any::<u64>(), any::<bool>())
            .prop_map(|(t, at, h, bits, no_set)| Op::DoStep { t, at, h, bits, no_set }),
        1 => target().prop_map(|t| Op::CancelStep { t }),
        2 => (target(), 0u8..5, 0u8..6, any::<bool>()).prop_map(|(t, which, kind, null)| Op::Status { t, which, kind, null }),
        1 => (target(), 0u8..10, any::<bool>()).prop_map(|(t, which, null)| Op::ModelExchange { t, which, null }),
        1 => Just(Op::Platform),
    ]
}

fn sequence() -> impl Strategy<Value = Sequence> {
    (prop_oneof![4 => Just(true), 1 => Just(false)], any::<bool>(), vec(op(), 1..48))
        .prop_map(|(init_first, logging_on, ops)| Sequence { init_first, logging_on, ops })
}

// ----- running a sequence against the reference model ----------------------------------------

#[derive(Default, Clone)]
struct Stats {
    sequences: u64,
    calls: u64,
    helper_calls: u64,
    refused_by_state: u64,
    refused_other: u64,
    ok: u64,
    warnings: u64,
    discards: u64,
    dead_handle_calls: u64,
    instances: u64,
    steps_taken: u64,
    work_bound_refusals: u64,
    states_restored: u64,
    corrupt_states_accepted: u64,
    violations: u64,
    /// Panics the FMU caught and reported as "internal error" (the instance went to the error state).
    caught_panics: u64,
    first_panic: String,
    slowest: Duration,
    slowest_call: String,
    /// Per function (in `F::ALL` order): calls on a live instance, of those allowed in its state,
    /// of those fmi2OK.
    coverage: Vec<[u64; 3]>,
}

/// What a campaign over one FMU holds across its sequences: the FMU, a second copy of the same
/// library and the other FMU, each with a live instance whose handles are foreign here.
struct Env {
    fmu: Fmu,
    twin: Fmu,
    other: Fmu,
    /// (library, instance, its time): instances of `twin` and `other`.
    foreign: Vec<(usize, usize, f64)>,
    foreign_states: Vec<usize>,
    twin_blob: Vec<u8>,
    other_blob: Vec<u8>,
    progress: Arc<Progress>,
    stats: RefCell<Stats>,
}

impl Env {
    fn new(name: &'static str, other: &'static str, progress: Arc<Progress>) -> Result<Env, String> {
        let (fmu, twin, other) = (Fmu::load(name), Fmu::load(name), Fmu::load(other));
        let mut env = Env {
            fmu,
            twin,
            other,
            foreign: Vec::new(),
            foreign_states: Vec::new(),
            twin_blob: Vec::new(),
            other_blob: Vec::new(),
            progress,
            stats: RefCell::default(),
        };
        for k in 0..2 {
            let lib = if k == 0 { &env.twin } else { &env.other };
            let c = lib.instantiate(&format!("foreign-{}-{k}", env.fmu.name), false);
            if c == 0 {
                return Err(format!("cannot instantiate {}", lib.name));
            }
            lib.initialize(c)?;
            // SAFETY: a live instance.
            let s = unsafe { lib.lib.fmi2DoStep(comp(c), 0.0, 0.1, 1) };
            if s != OK {
                return Err(format!("{}: the first step returned {}", lib.name, status_name(s)));
            }
            let (state, blob) = lib.serialize(c)?;
            let time = lib.probe(c)?.map(|(_, t)| t).unwrap_or(f64::NAN);
            env.foreign.push((k, c, time));
            env.foreign_states.push(state);
            if k == 0 { env.twin_blob = blob } else { env.other_blob = blob }
        }
        Ok(env)
    }

    fn lib(&self, k: usize) -> &Fmu {
        if k == 0 { &self.twin } else { &self.other }
    }
}

#[derive(Debug)]
struct Inst {
    c: usize,
    name: String,
    st: Option<St>,
    err_log: bool,
    time: f64,
    /// FMU states this instance handed out and has not freed, with the state each saved (None:
    /// not known, e.g. a corrupted serialized state that was accepted).
    states: Vec<(usize, Option<St>)>,
}

/// The states the reference model allows after an allowed call, given its status.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Next {
    Same,
    To(St),
    SameOrError,
    Any,
    Freed,
}

/// A call in progress.
struct Ctx {
    f: F,
    c: usize,
    idx: Option<usize>,
    pre: St,
    allowed: bool,
    snap: Option<Vec<u8>>,
    errors: u64,
    internal: u64,
    started: Instant,
}

impl Ctx {
    /// The call is on a live instance in a state that allows it: its argument checks apply.
    fn must(&self) -> bool {
        self.allowed && self.idx.is_some()
    }
}

struct Run<'e> {
    env: &'e Env,
    seq: u64,
    insts: Vec<Inst>,
    freed_states: Vec<usize>,
    blobs: Vec<(Vec<u8>, Option<St>)>,
    made: u32,
}

fn check(ok: bool, why: impl FnOnce() -> String) -> Result<(), String> {
    if ok { Ok(()) } else { Err(why()) }
}

/// One of the special or ordinary Reals of a choice.
fn real_value(kind: u8, bits: u64, start: f64) -> f64 {
    match kind % 16 {
        0 | 14 => start,
        1 => start * (1.0 + 1e-3) + 1e-3,
        2 => f64::NAN,
        3 => f64::INFINITY,
        4 => f64::NEG_INFINITY,
        5 => 0.0,
        6 => -0.0,
        7 => f64::MAX,
        8 => -f64::MAX,
        9 => 1e300,
        10 => 5e-324,
        11 => -1.0,
        12 => (bits as f64 / u64::MAX as f64) * 2000.0 - 1000.0,
        13 => f64::from_bits(bits),
        _ => start * 0.5,
    }
}

fn int_value(kind: u8, bits: u64, start: i32) -> i32 {
    match kind % 10 {
        0 | 9 => start,
        1 => start.wrapping_add(1),
        2 => start.wrapping_sub(1),
        3 => 0,
        4 => -1,
        5 => i32::MIN,
        6 => i32::MAX,
        7 => bits as i32,
        _ => (bits % 10) as i32,
    }
}

fn bool_value(kind: u8, bits: u64) -> i32 {
    match kind % 6 {
        0 => 0,
        1 => 1,
        2 => 2,
        3 => -1,
        4 => 255,
        _ => bits as i32,
    }
}

fn time_value(kind: u8, bits: u64) -> f64 {
    [0.0, 1.7e9, -10.0, 1e300, f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 100.0, f64::from_bits(bits), 5.0]
        [usize::from(kind % 10)]
}

fn stop_value(kind: u8, bits: u64, start: f64) -> f64 {
    [start + 900.0, start + 5.0, start - 1.0, f64::NAN, f64::INFINITY, start, f64::from_bits(bits), start + 0.5]
        [usize::from(kind % 8)]
}

impl<'e> Run<'e> {
    fn fmu(&self) -> &'e Fmu {
        &self.env.fmu
    }

    fn lib(&self) -> &'e Fmi2Binding {
        &self.env.fmu.lib
    }

    fn live(&self) -> Vec<usize> {
        (0..self.insts.len()).filter(|&i| self.insts[i].st.is_some()).collect()
    }

    /// The component of target choice `t`, and the index of the live instance it is (if any).
    fn resolve(&self, t: u8) -> (usize, Option<usize>) {
        let live = self.live();
        let freed: Vec<usize> = self.insts.iter().filter(|i| i.st.is_none()).map(|i| i.c).collect();
        match t {
            0..=3 if !live.is_empty() => {
                let i = live[usize::from(t) % live.len()];
                (self.insts[i].c, Some(i))
            }
            0..=4 => (freed.get(usize::from(t) % freed.len().max(1)).copied().unwrap_or(0), None),
            5 | 6 => (self.env.foreign[usize::from(t - 5)].1, None),
            _ => {
                let state = self.insts.iter().flat_map(|i| i.states.first()).map(|s| s.0).next();
                let made_up = [0, 1, 0xdead_beef, usize::MAX, 16, state.unwrap_or(8)];
                (made_up[usize::from(t - 7) % made_up.len()], None)
            }
        }
    }

    /// The FMU-state handle of choice `h` for instance `idx`: (handle, whether it is one of its own).
    fn resolve_state(&self, idx: Option<usize>, c: usize, (kind, pick): (u8, u8)) -> (usize, Option<usize>) {
        let pick = usize::from(pick);
        match (kind % 5, idx) {
            (0, Some(i)) if !self.insts[i].states.is_empty() => {
                let k = pick % self.insts[i].states.len();
                return (self.insts[i].states[k].0, Some(k));
            }
            (1, _) => {
                let others: Vec<usize> = (0..self.insts.len())
                    .filter(|&j| Some(j) != idx)
                    .flat_map(|j| self.insts[j].states.iter().map(|s| s.0))
                    .collect();
                if !others.is_empty() {
                    return (others[pick % others.len()], None);
                }
            }
            (2, _) if !self.freed_states.is_empty() => {
                return (self.freed_states[pick % self.freed_states.len()], None);
            }
            (3, _) => return (self.env.foreign_states[pick % self.env.foreign_states.len()], None),
            _ => {}
        }
        let made_up = [0, 1, 0xdead_beef, usize::MAX, c, 8];
        (made_up[pick % made_up.len()], None)
    }

    fn helper(&self, n: u64) {
        self.env.stats.borrow_mut().helper_calls += n;
    }

    fn begin(&mut self, f: F, t: u8) -> Ctx {
        let (c, idx) = self.resolve(t);
        let pre = idx.and_then(|i| self.insts[i].st).unwrap_or(St::Error);
        let allowed = idx.is_some() && allowed(f, pre);
        let snap = idx.and_then(|_| self.fmu().snapshot(c));
        let errors = idx.map_or(0, |i| logged(&self.insts[i].name).0);
        let internal = idx.map_or(0, |i| internal_errors(&self.insts[i].name).0);
        if idx.is_some() {
            self.helper(4);
        }
        if std::env::var_os("FUZZ_TRACE").is_some() {
            eprintln!("    {} on {c:#x} ({idx:?}, {pre:?}, allowed {allowed})", f.c_name());
        }
        Ctx { f, c, idx, pre, allowed, snap, errors, internal, started: Instant::now() }
    }

    fn finish(&mut self, ctx: Ctx, status: Option<fmi2Status>, next: Next) -> Result<(), String> {
        let elapsed = ctx.started.elapsed();
        let f = ctx.f;
        {
            let mut stats = self.env.stats.borrow_mut();
            stats.calls += 1;
            match status {
                Some(OK) => stats.ok += 1,
                Some(WARNING) => stats.warnings += 1,
                Some(DISCARD) => stats.discards += 1,
                Some(ERROR) if ctx.idx.is_some() && !ctx.allowed => stats.refused_by_state += 1,
                Some(ERROR) if ctx.idx.is_some() => stats.refused_other += 1,
                _ => {}
            }
            if ctx.idx.is_none() {
                stats.dead_handle_calls += 1;
            } else {
                let k = F::ALL.iter().position(|&g| g == f).unwrap_or_default();
                stats.coverage.resize(F::ALL.len(), [0; 3]);
                let row = &mut stats.coverage[k];
                row[0] += 1;
                row[1] += u64::from(ctx.allowed);
                row[2] += u64::from(status == Some(OK));
            }
            if elapsed > stats.slowest {
                stats.slowest = elapsed;
                stats.slowest_call = format!("{} in {:?}", f.c_name(), ctx.pre);
            }
        }
        self.env.progress.tick();
        if let Some(s) = status {
            check(s <= PENDING, || format!("{} returned {s}, which is not an fmi2Status", f.c_name()))?;
            check(s != FATAL && s != PENDING, || format!("{} returned {}", f.c_name(), status_name(s)))?;
        }
        let Some(i) = ctx.idx else {
            // A freed, foreign or made-up component: refused, whatever the call.
            return check(status.is_none_or(|s| s == ERROR), || {
                format!(
                    "{} on {:#x}, which is no live instance of {}, returned {}",
                    f.c_name(),
                    ctx.c,
                    self.fmu().name,
                    status_name(status.unwrap_or(OK))
                )
            });
        };
        let pre = ctx.pre;
        let name = self.insts[i].name.clone();
        let (errors, last) = logged(&name);
        let (internal, _) = internal_errors(&name);
        if internal > ctx.internal {
            let mut stats = self.env.stats.borrow_mut();
            stats.caught_panics += internal - ctx.internal;
            if stats.first_panic.is_empty() {
                stats.first_panic = format!("sequence {}: {} in {:?}: {last}", self.seq, f.c_name(), ctx.pre);
            }
        }
        let probed = self.fmu().probe(ctx.c)?;
        self.helper(3);
        let actual = probed.map(|(s, _)| s);
        let shown = |s: Option<fmi2Status>| s.map_or("(void)".into(), status_name);
        if status == Some(ERROR) {
            let new = errors - ctx.errors;
            if self.insts[i].err_log {
                check(new > 0, || format!("{} in {pre:?} returned fmi2Error but logged no error message", f.c_name()))?;
            } else {
                check(new == 0, || format!("{} logged an error with logStatusError switched off: {last}", f.c_name()))?;
            }
        }
        if !ctx.allowed {
            check(status == Some(ERROR), || {
                format!("STATE MACHINE: {} in state {pre:?} must be refused, returned {}", f.c_name(), shown(status))
            })?;
            check(actual == Some(pre), || {
                format!("STATE MACHINE: the refused {} moved the instance from {pre:?} to {actual:?}", f.c_name())
            })?;
            let after = self.fmu().snapshot(ctx.c);
            self.helper(4);
            return check(after == ctx.snap, || {
                format!("the refused {} in {pre:?} changed the instance's FMU state", f.c_name())
            });
        }
        let expected = match next {
            Next::Same => actual == Some(pre),
            Next::To(s) => actual == Some(s),
            Next::SameOrError => actual == Some(pre) || actual == Some(St::Error),
            Next::Any => actual.is_some(),
            Next::Freed => actual.is_none(),
        };
        check(expected, || {
            format!(
                "STATE MACHINE: {} in {pre:?} returned {} and left the instance in {actual:?}, the model expects {next:?}; last message logged for the instance: {last}",
                f.c_name(),
                shown(status)
            )
        })?;
        let unchanged = actual == Some(pre) && (matches!(status, Some(ERROR | DISCARD)) || read_only(f, pre));
        if unchanged {
            let after = self.fmu().snapshot(ctx.c);
            self.helper(4);
            check(after == ctx.snap, || {
                format!("{} in {pre:?} returned {} but changed the instance's FMU state", f.c_name(), shown(status))
            })?;
        }
        match probed {
            None => self.kill(i),
            Some((s, t)) => {
                self.insts[i].st = Some(s);
                if matches!(s, St::StepComplete | St::Terminated) {
                    self.insts[i].time = t;
                }
            }
        }
        Ok(())
    }

    fn kill(&mut self, i: usize) {
        let inst = &mut self.insts[i];
        inst.st = None;
        self.freed_states.extend(inst.states.drain(..).map(|s| s.0));
    }

    fn known_handle(&self, h: usize) -> bool {
        self.freed_states.contains(&h)
            || self.env.foreign_states.contains(&h)
            || self.insts.iter().any(|i| i.c == h || i.states.iter().any(|s| s.0 == h))
    }

    fn exec(&mut self, op: &Op) -> Result<(), String> {
        let lib = self.lib();
        match op {
            Op::Instantiate { variant, logging_on } => self.instantiate(*variant, *logging_on),
            Op::FreeInstance { t } => {
                let ctx = self.begin(F::FreeInstance, *t);
                // SAFETY: any handle: the FMU looks it up, never dereferences it.
                unsafe { lib.fmi2FreeInstance(comp(ctx.c)) };
                self.finish(ctx, None, Next::Freed)
            }
            Op::SetDebugLogging { t, on, cats, layout } => {
                let names =
                    ["logEvents", "logCalls", "logStatusWarning", "logStatusError", "logStatusFatal", "logNothing", ""];
                let strings: Vec<CString> = names.iter().map(|n| CString::new(*n).expect("no NUL")).collect();
                let ptrs: Vec<*const c_char> =
                    cats.iter().map(|&k| if k >= 7 { null() } else { strings[usize::from(k)].as_ptr() }).collect();
                let (n, p) = match layout % 4 {
                    0 => (ptrs.len(), if ptrs.is_empty() { null() } else { ptrs.as_ptr() }),
                    1 => (0, null()),
                    2 => (ptrs.len().max(1), null()),
                    _ => (usize::MAX, null()),
                };
                let ctx = self.begin(F::SetDebugLogging, *t);
                // SAFETY: n valid string pointers (or NULL entries), or a NULL array.
                let s = unsafe { lib.fmi2SetDebugLogging(comp(ctx.c), *on, n, p) };
                if ctx.must() {
                    let valid = n == 0 || (!p.is_null() && cats.iter().all(|&k| k < 5));
                    check((s == OK) == valid, || {
                        format!("fmi2SetDebugLogging({on}, {n}, {cats:?}) returned {} (valid: {valid})", status_name(s))
                    })?;
                    if s == OK {
                        let inst = &mut self.insts[ctx.idx.unwrap_or_default()];
                        if n == 0 {
                            inst.err_log = true; // all categories, or errors and fatal errors only
                        } else if cats.contains(&3) {
                            inst.err_log = *on != 0;
                        }
                    }
                }
                self.finish(ctx, Some(s), Next::Same)
            }
            Op::SetupExperiment { t, tolerance, start, stop } => {
                let tol = tolerance.map(|k| [1e-6, 0.0, -1.0, f64::NAN, f64::INFINITY][usize::from(k % 5)]);
                let start = time_value(start.0, start.1);
                let stop = stop.map(|(k, b)| stop_value(k, b, start));
                let ctx = self.begin(F::SetupExperiment, *t);
                // SAFETY: scalar arguments.
                let s = unsafe {
                    lib.fmi2SetupExperiment(
                        comp(ctx.c),
                        i32::from(tol.is_some()),
                        tol.unwrap_or(f64::NAN),
                        start,
                        i32::from(stop.is_some()),
                        stop.unwrap_or(f64::NAN),
                    )
                };
                if ctx.must() {
                    let valid = start.is_finite() && stop.is_none_or(|stop| stop.is_finite() && stop >= start);
                    check((s == OK) == valid, || {
                        format!("fmi2SetupExperiment(start {start}, stop {stop:?}) returned {}", status_name(s))
                    })?;
                }
                self.finish(ctx, Some(s), Next::Same)
            }
            Op::Lifecycle { t, which } => {
                let f = [F::EnterInitializationMode, F::ExitInitializationMode, F::Terminate, F::Reset]
                    [usize::from(which % 4)];
                let ctx = self.begin(f, *t);
                let c = comp(ctx.c);
                // SAFETY: no arguments but the component.
                let s = unsafe {
                    match f {
                        F::EnterInitializationMode => lib.fmi2EnterInitializationMode(c),
                        F::ExitInitializationMode => lib.fmi2ExitInitializationMode(c),
                        F::Terminate => lib.fmi2Terminate(c),
                        _ => lib.fmi2Reset(c),
                    }
                };
                // Success may come with a warning (fmi2ExitInitializationMode builds the run, which
                // can warn, e.g. of a UAV that cannot fly its orbit); it may also be refused for
                // invalid parameters.
                let success = matches!(s, OK | WARNING);
                if ctx.must() && f != F::ExitInitializationMode {
                    check(success, || {
                        format!("{} in {:?} must succeed, returned {}", f.c_name(), ctx.pre, status_name(s))
                    })?;
                }
                if ctx.must() && f == F::ExitInitializationMode {
                    check(success || s == ERROR, || format!("{} returned {}", f.c_name(), status_name(s)))?;
                }
                let next = match (success, f) {
                    (true, F::EnterInitializationMode) => Next::To(St::InitializationMode),
                    (true, F::ExitInitializationMode) => Next::To(St::StepComplete),
                    (true, F::Terminate) => Next::To(St::Terminated),
                    (true, _) => Next::To(St::Instantiated),
                    _ => Next::Same,
                };
                if let (true, F::Reset, Some(i)) = (success, f, ctx.idx) {
                    self.insts[i].time = 0.0;
                }
                self.finish(ctx, Some(s), next)
            }
            Op::Get { t, ty, vrs, layout, x } => self.get_or_set(*t, *ty, vrs, None, *layout, *x),
            Op::Set { t, ty, vrs, values, layout, x } => self.get_or_set(*t, *ty, vrs, Some(values), *layout, *x),
            Op::GetState { t, mode, h } => {
                let ctx = self.begin(F::GetFMUstate, *t);
                let (given, own) = self.resolve_state(ctx.idx, ctx.c, *h);
                let mut state: fmi2FMUstate = match mode % 3 {
                    2 => std::ptr::without_provenance_mut(given),
                    _ => null_mut(),
                };
                let ptr: *mut fmi2FMUstate = if mode % 3 == 1 { null_mut() } else { &mut state };
                // SAFETY: NULL or a pointer to a local.
                let s = unsafe { lib.fmi2GetFMUstate(comp(ctx.c), ptr) };
                let out = state.addr();
                if ctx.must() {
                    let i = ctx.idx.unwrap_or_default();
                    if ptr.is_null() {
                        check(s == ERROR, || format!("fmi2GetFMUstate(NULL) returned {}", status_name(s)))?;
                    } else if mode % 3 != 2 || given == 0 {
                        check(s == OK && out != 0 && !self.known_handle(out), || {
                            format!("fmi2GetFMUstate(&NULL) returned {} with handle {out:#x}", status_name(s))
                        })?;
                        self.insts[i].states.push((out, Some(ctx.pre)));
                    } else if let Some(k) = own {
                        check(s == OK && out == given, || {
                            format!(
                                "fmi2GetFMUstate over its own state {given:#x} returned {} and {out:#x}",
                                status_name(s)
                            )
                        })?;
                        self.insts[i].states[k].1 = Some(ctx.pre);
                    } else {
                        check(s == ERROR && out == given, || {
                            format!(
                                "fmi2GetFMUstate over the foreign state {given:#x} returned {} and {out:#x}",
                                status_name(s)
                            )
                        })?;
                    }
                }
                self.finish(ctx, Some(s), Next::Same)
            }
            Op::SetState { t, h } => {
                let ctx = self.begin(F::SetFMUstate, *t);
                let (given, own) = self.resolve_state(ctx.idx, ctx.c, *h);
                // SAFETY: a handle, looked up by the FMU.
                let s = unsafe { lib.fmi2SetFMUstate(comp(ctx.c), std::ptr::without_provenance_mut(given)) };
                let mut next = Next::Same;
                if ctx.must() {
                    let i = ctx.idx.unwrap_or_default();
                    if let Some(k) = own {
                        check(s == OK, || format!("fmi2SetFMUstate of its own state returned {}", status_name(s)))?;
                        next = self.insts[i].states[k].1.map_or(Next::Any, Next::To);
                        self.env.stats.borrow_mut().states_restored += 1;
                    } else {
                        check(s == ERROR, || {
                            format!("fmi2SetFMUstate({given:#x}), not its own state, returned {}", status_name(s))
                        })?;
                    }
                }
                self.finish(ctx, Some(s), next)
            }
            Op::FreeState { t, mode, h } => {
                let ctx = self.begin(F::FreeFMUstate, *t);
                let (given, own) = self.resolve_state(ctx.idx, ctx.c, *h);
                let mut state: fmi2FMUstate =
                    if mode % 3 == 0 { std::ptr::without_provenance_mut(given) } else { null_mut() };
                let ptr: *mut fmi2FMUstate = if mode % 3 == 1 { null_mut() } else { &mut state };
                // SAFETY: NULL or a pointer to a local.
                let s = unsafe { lib.fmi2FreeFMUstate(comp(ctx.c), ptr) };
                if ctx.must() {
                    let i = ctx.idx.unwrap_or_default();
                    if ptr.is_null() || mode % 3 == 2 || given == 0 {
                        check(s == OK, || format!("fmi2FreeFMUstate of NULL returned {}", status_name(s)))?;
                    } else if let Some(k) = own {
                        check(s == OK && state.is_null(), || {
                            format!(
                                "fmi2FreeFMUstate of its own state returned {} ({:#x})",
                                status_name(s),
                                state.addr()
                            )
                        })?;
                        let (h, _) = self.insts[i].states.remove(k);
                        self.freed_states.push(h);
                    } else {
                        check(s == ERROR && state.addr() == given, || {
                            format!("fmi2FreeFMUstate({given:#x}), not its own state, returned {}", status_name(s))
                        })?;
                    }
                }
                self.finish(ctx, Some(s), Next::Same)
            }
            Op::StateSize { t, h, null } => {
                let ctx = self.begin(F::SerializedFMUstateSize, *t);
                let (given, own) = self.resolve_state(ctx.idx, ctx.c, *h);
                let mut size = usize::MAX;
                let ptr: *mut usize = if *null { null_mut() } else { &mut size };
                // SAFETY: NULL or a pointer to a local.
                let s = unsafe {
                    lib.fmi2SerializedFMUstateSize(comp(ctx.c), std::ptr::without_provenance_mut(given), ptr)
                };
                if ctx.must() {
                    let valid = own.is_some() && !null;
                    check((s == OK) == valid && (!valid || (size > 0 && size < 1 << 28)), || {
                        format!(
                            "fmi2SerializedFMUstateSize({given:#x}, own {own:?}, null {null}) returned {} ({size})",
                            status_name(s)
                        )
                    })?;
                }
                self.finish(ctx, Some(s), Next::Same)
            }
            Op::Serialize { t, h, size } => {
                let ctx = self.begin(F::SerializeFMUstate, *t);
                let (given, own) = self.resolve_state(ctx.idx, ctx.c, *h);
                let handle: fmi2FMUstate = std::ptr::without_provenance_mut(given);
                let mut needed = 64;
                if let Some(_k) = own {
                    // SAFETY: a pointer to a local.
                    if unsafe { lib.fmi2SerializedFMUstateSize(comp(ctx.c), handle, &mut needed) } != OK {
                        return Err("fmi2SerializedFMUstateSize of its own state failed".into());
                    }
                    self.helper(1);
                }
                let mut buf = vec![0u8; needed + 128];
                let (ptr, n) = match size % 6 {
                    0 => (buf.as_mut_ptr(), needed),
                    1 => (buf.as_mut_ptr(), needed - 1),
                    2 => (buf.as_mut_ptr(), 0),
                    3 => (buf.as_mut_ptr(), needed + 128),
                    4 => (buf.as_mut_ptr(), usize::MAX), // the FMU writes only the bytes of the state
                    _ => (null_mut(), needed),
                };
                // SAFETY: a buffer of at least the state's size (or NULL).
                let s = unsafe { lib.fmi2SerializeFMUstate(comp(ctx.c), handle, ptr.cast(), n) };
                if ctx.must() {
                    let valid = own.is_some() && !ptr.is_null() && n >= needed;
                    check((s == OK) == valid, || {
                        format!(
                            "fmi2SerializeFMUstate({given:#x}, own {own:?}, size {n} of {needed}) returned {}",
                            status_name(s)
                        )
                    })?;
                    if let (OK, Some(k)) = (s, own) {
                        let saved = self.insts[ctx.idx.unwrap_or_default()].states[k].1;
                        buf.truncate(needed);
                        self.blobs.push((buf, saved));
                    }
                }
                self.finish(ctx, Some(s), Next::Same)
            }
            Op::Deserialize { t, kind, pick, bits, size } => self.deserialize(*t, *kind, *pick, *bits, *size),
            Op::Derivatives { t, which, layout } => {
                let f = [F::GetDirectionalDerivative, F::SetRealInputDerivatives, F::GetRealOutputDerivatives]
                    [usize::from(which % 3)];
                let reals: Vec<u32> = self.fmu().of(Ty::Real).iter().take(2).map(|v| v.vr).collect();
                let (vr, order, mut value) = (reals.clone(), [1i32; 2], [0.0f64; 2]);
                let (n, vrp, op, vp): (usize, *const u32, *const i32, *mut f64) = match layout % 3 {
                    0 => (0, null(), null(), null_mut()),
                    1 => (vr.len(), vr.as_ptr(), order.as_ptr(), value.as_mut_ptr()),
                    _ => (3, null(), null(), null_mut()),
                };
                let ctx = self.begin(f, *t);
                let c = comp(ctx.c);
                // SAFETY: n valid elements or NULL; the FMU refuses before it reads any.
                let s = unsafe {
                    match f {
                        F::GetDirectionalDerivative => lib.fmi2GetDirectionalDerivative(c, vrp, n, vrp, n, vp, vp),
                        F::SetRealInputDerivatives => lib.fmi2SetRealInputDerivatives(c, vrp, n, op, vp),
                        _ => lib.fmi2GetRealOutputDerivatives(c, vrp, n, op, vp),
                    }
                };
                if ctx.must() {
                    check(s == ERROR, || format!("{} (capability off) returned {}", f.c_name(), status_name(s)))?;
                }
                self.finish(ctx, Some(s), Next::Same)
            }
            Op::DoStep { t, at, h, bits, no_set } => self.do_step(*t, *at, *h, *bits, *no_set),
            Op::CancelStep { t } => {
                let ctx = self.begin(F::CancelStep, *t);
                // SAFETY: no arguments but the component.
                let s = unsafe { lib.fmi2CancelStep(comp(ctx.c)) };
                self.finish(ctx, Some(s), Next::Same)
            }
            Op::Status { t, which, kind, null } => {
                let f = [F::GetStatus, F::GetRealStatus, F::GetIntegerStatus, F::GetBooleanStatus, F::GetStringStatus]
                    [usize::from(which % 5)];
                let kind = [0, 1, 2, 3, 99, u32::MAX][usize::from(kind % 6)];
                let ctx = self.begin(f, *t);
                let c = comp(ctx.c);
                let (mut st, mut r, mut i, mut b, mut s_): (fmi2Status, f64, i32, i32, fmi2String) =
                    (0, 0.0, 0, 0, std::ptr::null());
                // SAFETY: NULL or pointers to locals.
                let s = unsafe {
                    match f {
                        F::GetStatus => lib.fmi2GetStatus(c, kind, if *null { null_mut() } else { &mut st }),
                        F::GetRealStatus => lib.fmi2GetRealStatus(c, kind, if *null { null_mut() } else { &mut r }),
                        F::GetIntegerStatus => {
                            lib.fmi2GetIntegerStatus(c, kind, if *null { null_mut() } else { &mut i })
                        }
                        F::GetBooleanStatus => {
                            lib.fmi2GetBooleanStatus(c, kind, if *null { null_mut() } else { &mut b })
                        }
                        _ => lib.fmi2GetStringStatus(c, kind, if *null { null_mut() } else { &mut s_ }),
                    }
                };
                if ctx.must() {
                    check(matches!(s, OK | DISCARD | ERROR), || format!("{} returned {}", f.c_name(), status_name(s)))?;
                }
                self.finish(ctx, Some(s), Next::Same)
            }
            Op::ModelExchange { t, which, null } => {
                let f = [
                    F::EnterEventMode,
                    F::NewDiscreteStates,
                    F::EnterContinuousTimeMode,
                    F::CompletedIntegratorStep,
                    F::SetTime,
                    F::SetContinuousStates,
                    F::GetDerivatives,
                    F::GetEventIndicators,
                    F::GetContinuousStates,
                    F::GetNominalsOfContinuousStates,
                ][usize::from(which % 10)];
                let mut info = fmi2EventInfo::default();
                let (mut a, mut b) = (0, 0);
                let mut x = [0.0f64; 4];
                let xp = if *null { null_mut() } else { x.as_mut_ptr() };
                let ctx = self.begin(f, *t);
                let c = comp(ctx.c);
                // SAFETY: NULL or pointers to locals of the given sizes.
                let s = unsafe {
                    match f {
                        F::EnterEventMode => lib.fmi2EnterEventMode(c),
                        F::NewDiscreteStates => {
                            lib.fmi2NewDiscreteStates(c, if *null { null_mut() } else { &mut info })
                        }
                        F::EnterContinuousTimeMode => lib.fmi2EnterContinuousTimeMode(c),
                        F::CompletedIntegratorStep => lib.fmi2CompletedIntegratorStep(c, 0, &mut a, &mut b),
                        F::SetTime => lib.fmi2SetTime(c, 1.0),
                        F::SetContinuousStates => lib.fmi2SetContinuousStates(c, xp, 4),
                        F::GetDerivatives => lib.fmi2GetDerivatives(c, xp, 4),
                        F::GetEventIndicators => lib.fmi2GetEventIndicators(c, xp, 4),
                        F::GetContinuousStates => lib.fmi2GetContinuousStates(c, xp, 4),
                        _ => lib.fmi2GetNominalsOfContinuousStates(c, xp, 4),
                    }
                };
                self.finish(ctx, Some(s), Next::Same)
            }
            Op::Platform => {
                // SAFETY: no arguments; static strings.
                let (p, v) =
                    unsafe { (CStr::from_ptr(lib.fmi2GetTypesPlatform()), CStr::from_ptr(lib.fmi2GetVersion())) };
                self.env.stats.borrow_mut().calls += 2;
                check(p == c"default" && v == c"2.0", || format!("fmi2GetTypesPlatform {p:?}, fmi2GetVersion {v:?}"))
            }
        }
    }

    fn instantiate(&mut self, variant: u8, logging_on: bool) -> Result<(), String> {
        let valid = matches!(variant, 0 | 8);
        if valid && self.live().len() >= 4 {
            return Ok(());
        }
        self.made += 1;
        let name = format!("{}-s{}-i{}", self.fmu().name, self.seq, self.made);
        let c_name = CString::new(name.clone()).expect("no NUL");
        let mut cb = callbacks();
        if variant == 7 {
            cb.logger = None;
        }
        let wrong_guid = c"{00000000-0000-0000-0000-000000000000}";
        let guid = self.fmu().guid.as_ptr();
        let cs = fmi2Type_fmi2CoSimulation;
        let (n, ty, g, cbp): (*const c_char, fmi2Type, *const c_char, *const fmi2CallbackFunctions) = match variant {
            1 => (null(), cs, guid, &cb),
            2 => (c"".as_ptr(), cs, guid, &cb),
            // An fmuType that is neither interface (MovingTarget offers Model Exchange, so that is no
            // longer an invalid argument for every FMU; the layer tests cover Model Exchange).
            3 => (c_name.as_ptr(), 7, guid, &cb),
            4 => (c_name.as_ptr(), cs, wrong_guid.as_ptr(), &cb),
            5 => (c_name.as_ptr(), cs, null(), &cb),
            6 => (c_name.as_ptr(), cs, guid, null()),
            9 => (c_name.as_ptr(), 7, guid, &cb),
            _ => (c_name.as_ptr(), cs, guid, &cb),
        };
        let resource = if variant == 8 { c"file:///nonexistent/resources/".as_ptr() } else { null() };
        let started = Instant::now();
        // SAFETY: strings and callbacks valid for the call (or NULL); the FMU copies the callbacks.
        let c = unsafe {
            self.lib().fmi2Instantiate(n, ty, g, resource, cbp, i32::from(variant == 8), i32::from(logging_on))
        }
        .addr();
        {
            let mut stats = self.env.stats.borrow_mut();
            stats.calls += 1;
            stats.instances += u64::from(c != 0);
            if started.elapsed() > stats.slowest {
                stats.slowest = started.elapsed();
                stats.slowest_call = "fmi2Instantiate".into();
            }
        }
        if !valid {
            if c != 0 {
                // SAFETY: the instance just made.
                unsafe { self.lib().fmi2FreeInstance(comp(c)) };
                return Err(format!("fmi2Instantiate variant {variant} (invalid arguments) returned an instance"));
            }
            return Ok(());
        }
        check(c != 0, || format!("a valid fmi2Instantiate returned NULL: {}", logged(&name).1))?;
        check(!self.known_handle(c), || format!("fmi2Instantiate returned {c:#x}, a handle handed out before"))?;
        let probed = self.fmu().probe(c)?;
        check(probed.map(|p| p.0) == Some(St::Instantiated), || format!("a new instance probes as {probed:?}"))?;
        self.insts.push(Inst { c, name, st: Some(St::Instantiated), err_log: true, time: 0.0, states: Vec::new() });
        Ok(())
    }

    fn value_refs(&self, ty: Ty, choices: &[(u8, u32)]) -> Vec<u32> {
        let fmu = self.fmu();
        let of = fmu.of(ty);
        choices
            .iter()
            .map(|&(k, x)| match k {
                0 if !of.is_empty() => of[x as usize % of.len()].vr,
                0 | 1 => fmu.vars[x as usize % fmu.vars.len()].vr,
                2 => fmu.max_vr() + 1,
                3 => u32::MAX,
                _ => x,
            })
            .collect()
    }

    /// fmi2Get*/fmi2Set* of `ty` (0 Real, 1 Integer, 2 Boolean, 3 String): `values` is None for a get.
    fn get_or_set(
        &mut self,
        t: u8,
        ty: u8,
        choices: &[(u8, u32)],
        values: Option<&Vec<(u8, u64)>>,
        layout: u8,
        x: u32,
    ) -> Result<(), String> {
        let ty = [Ty::Real, Ty::Integer, Ty::Boolean, Ty::String][usize::from(ty % 4)];
        let fmu = self.fmu();
        let mut vrs = self.value_refs(ty, choices);
        let (n, vr_null, value_null) = match layout % 8 {
            0 => (vrs.len(), false, false),
            1 => (0, false, false),
            2 => (0, true, true),
            3 => (vrs.len().max(1), true, false),
            4 => (vrs.len(), false, true),
            5 => ([usize::MAX, 1 << 40, 3][x as usize % 3], true, true),
            6 => (vrs.len() / 2, false, false),
            _ => {
                // A large valid buffer of value references, most of them of another type or unknown.
                vrs = (0..512u32).map(|k| x.wrapping_add(k.wrapping_mul(7)) % (fmu.max_vr() + 3)).collect();
                (512, false, false)
            }
        };
        let len = vrs.len().max(n.min(4096)).max(1);
        vrs.resize(len, 0);
        let start = |vr: u32| fmu.by_vr(vr).and_then(|v| v.start.clone()).unwrap_or_default();
        let pick = |k: usize| values.map(|v| v[k % v.len()]).unwrap_or_default();
        let mut reals: Vec<f64> =
            (0..len).map(|k| real_value(pick(k).0, pick(k).1, start(vrs[k]).parse().unwrap_or(0.0))).collect();
        let mut ints: Vec<i32> =
            (0..len).map(|k| int_value(pick(k).0, pick(k).1, start(vrs[k]).parse().unwrap_or(0))).collect();
        let mut bools: Vec<i32> = (0..len).map(|k| bool_value(pick(k).0, pick(k).1)).collect();
        let texts = [c"", c"abc", c"%s%n%x"];
        let mut strings: Vec<fmi2String> = (0..len)
            .map(|k| if pick(k).0 % 4 == 3 { null() } else { texts[usize::from(pick(k).0 % 4)].as_ptr() })
            .collect();
        let f = match (ty, values.is_some()) {
            (Ty::Real, false) => F::GetReal,
            (Ty::Integer, false) => F::GetInteger,
            (Ty::Boolean, false) => F::GetBoolean,
            (Ty::String, false) => F::GetString,
            (Ty::Real, true) => F::SetReal,
            (Ty::Integer, true) => F::SetInteger,
            (Ty::Boolean, true) => F::SetBoolean,
            (Ty::String, true) => F::SetString,
        };
        let ctx = self.begin(f, t);
        let c = comp(ctx.c);
        let vp: *const u32 = if vr_null { null() } else { vrs.as_ptr() };
        macro_rules! arr {
            ($v:expr) => {
                if value_null { null_mut() } else { $v.as_mut_ptr() }
            };
        }
        // SAFETY: each array is NULL or holds at least n elements (n beyond the buffers only with
        // both arrays NULL, which the FMU must refuse before it reads anything).
        let s = unsafe {
            match f {
                F::GetReal => self.lib().fmi2GetReal(c, vp, n, arr!(reals)),
                F::GetInteger => self.lib().fmi2GetInteger(c, vp, n, arr!(ints)),
                F::GetBoolean => self.lib().fmi2GetBoolean(c, vp, n, arr!(bools)),
                F::GetString => self.lib().fmi2GetString(c, vp, n, arr!(strings)),
                F::SetReal => self.lib().fmi2SetReal(c, vp, n, arr!(reals)),
                F::SetInteger => self.lib().fmi2SetInteger(c, vp, n, arr!(ints)),
                F::SetBoolean => self.lib().fmi2SetBoolean(c, vp, n, arr!(bools)),
                _ => self.lib().fmi2SetString(c, vp, n, arr!(strings)),
            }
        };
        if ctx.must() {
            let used = &vrs[..n.min(len)];
            let wrong = used.iter().find(|&&vr| fmu.by_vr(vr).is_none_or(|v| v.ty != ty));
            let unsettable = values.is_some().then(|| {
                used.iter()
                    .filter_map(|&vr| fmu.by_vr(vr))
                    .find(|v| v.causality == "output" || (v.variability == "fixed" && ctx.pre == St::StepComplete))
            });
            let must_fail = n > 0 && (vr_null || value_null || wrong.is_some() || unsettable.flatten().is_some());
            if n == 0 {
                check(s == OK, || format!("{} with nvr = 0 returned {}", f.c_name(), status_name(s)))?;
            } else if must_fail {
                check(s == ERROR, || {
                    format!(
                        "{}(nvr {n}, NULL vr {vr_null}, NULL values {value_null}, wrong {wrong:?}, unsettable {:?}) returned {}",
                        f.c_name(),
                        unsettable.flatten().map(|v| &v.name),
                        status_name(s)
                    )
                })?;
            } else {
                // A getter of an output in initialization mode builds the run, which may warn.
                check(matches!(s, OK | WARNING | ERROR), || format!("{} returned {}", f.c_name(), status_name(s)))?;
            }
        }
        self.finish(ctx, Some(s), Next::Same)
    }

    fn deserialize(&mut self, t: u8, kind: u8, pick: u8, bits: u64, size: u8) -> Result<(), String> {
        #[derive(PartialEq, Debug)]
        enum Want {
            Ok,
            Refused,
            Either,
        }
        let mut rng = bits;
        let any_blob = |run: &Self| -> (Vec<u8>, Option<St>) {
            if run.blobs.is_empty() {
                (run.env.twin_blob.clone(), Some(St::StepComplete))
            } else {
                run.blobs[usize::from(pick) % run.blobs.len()].clone()
            }
        };
        let (mut bytes, mut want, saved) = match kind % 9 {
            0 => {
                let (b, s) = any_blob(self);
                (b, Want::Ok, s)
            }
            1 => (self.env.twin_blob.clone(), Want::Ok, Some(St::StepComplete)),
            2 => (self.env.other_blob.clone(), Want::Refused, None),
            3 | 4 => (Vec::new(), Want::Refused, None),
            5 => {
                let (mut b, _) = any_blob(self);
                b.truncate(bits as usize % b.len());
                (b, Want::Either, None)
            }
            6 => {
                let (mut b, _) = any_blob(self);
                let k = bits as usize % b.len();
                b[k] ^= 1 + ((bits >> 32) % 255) as u8;
                (b, Want::Either, None)
            }
            7 => {
                let n = (splitmix(&mut rng) % 64) as usize;
                let b: Vec<u8> = (0..n).map(|_| splitmix(&mut rng) as u8).collect();
                let want = if b.starts_with(b"FMXS") { Want::Either } else { Want::Refused };
                (b, want, None)
            }
            _ => {
                let n = (splitmix(&mut rng) % 200) as usize;
                let mut b = b"FMXS".to_vec();
                b.extend((0..n).map(|_| splitmix(&mut rng) as u8));
                (b, Want::Either, None)
            }
        };
        let null_bytes = kind % 9 == 4;
        let n = match size % 4 {
            0 | 3 => bytes.len(),
            1 => {
                want = Want::Either;
                bytes.len() / 2
            }
            _ => 0,
        };
        if n == 0 || size % 4 == 3 {
            want = Want::Refused;
        }
        let n = if null_bytes { 100 } else { n };
        if bytes.is_empty() {
            bytes.push(0); // a valid pointer even for an empty state
        }
        let mut state: fmi2FMUstate = null_mut();
        let out: *mut fmi2FMUstate = if size % 4 == 3 { null_mut() } else { &mut state };
        let ctx = self.begin(F::DeSerializeFMUstate, t);
        let bp: *const fmi2Byte = if null_bytes { null() } else { bytes.as_ptr().cast() };
        // SAFETY: n bytes (or NULL) and NULL or a pointer to a local.
        let s = unsafe { self.lib().fmi2DeSerializeFMUstate(comp(ctx.c), bp, n, out) };
        if ctx.must() {
            let h = state.addr();
            match want {
                Want::Ok => check(s == OK, || {
                    format!("fmi2DeSerializeFMUstate of an intact state returned {}", status_name(s))
                })?,
                Want::Refused => check(s == ERROR, || {
                    format!("fmi2DeSerializeFMUstate (kind {kind}, {n} bytes) returned {}", status_name(s))
                })?,
                Want::Either => {
                    check(s == OK || s == ERROR, || format!("fmi2DeSerializeFMUstate returned {}", status_name(s)))?
                }
            }
            if s == OK {
                check(h != 0 && !self.known_handle(h), || format!("fmi2DeSerializeFMUstate handed out {h:#x}"))?;
                if want == Want::Either {
                    self.env.stats.borrow_mut().corrupt_states_accepted += 1;
                }
                let saved = if want == Want::Ok { saved } else { None };
                self.insts[ctx.idx.unwrap_or_default()].states.push((h, saved));
            }
        }
        self.finish(ctx, Some(s), Next::Same)
    }

    fn do_step(&mut self, t: u8, at: u8, h: u8, bits: u64, no_set: bool) -> Result<(), String> {
        let mut ctx = self.begin(F::DoStep, t);
        let now = ctx.idx.map_or(0.0, |i| self.insts[i].time);
        let u = bits as f64 / u64::MAX as f64;
        let mut hv = match h % 11 {
            0 => 1e-6 + u * (2.0 - 1e-6),
            1 => 1e-6 * 2e6f64.powf(u),
            2 => 0.1,
            3 => [1e12, 1e20, 1e100, 1e300, f64::MAX][(bits % 5) as usize],
            4 => 0.0,
            5 => -0.0,
            6 => [-0.1, -1e300][(bits % 2) as usize],
            7 => f64::NAN,
            8 => f64::INFINITY,
            9 => f64::NEG_INFINITY,
            _ => 5e-324,
        };
        // UavFormation: accepted steps stay cheap (at most 2000 internal steps); a huge step must be
        // refused by the work bound (max_internal_steps), quickly.
        let mut bound = None;
        if ctx.must() && self.fmu().is_uav_formation() {
            let fmu = self.fmu();
            let (mut step, mut max) = (f64::NAN, 0);
            // SAFETY: one value reference and a local each.
            let ok = unsafe {
                fmu.lib.fmi2GetReal(comp(ctx.c), &fmu.var("step_size").vr, 1, &mut step) == OK
                    && fmu.lib.fmi2GetInteger(comp(ctx.c), &fmu.var("max_internal_steps").vr, 1, &mut max) == OK
            };
            self.helper(2);
            if ok {
                if hv > 0.0 && hv <= 2.0 && hv / step > 2000.0 {
                    hv = 2000.0 * step;
                }
                bound = Some((step, max));
            }
        }
        let tv = match at % 8 {
            0 => now,
            1 => now + 0.004 * hv.abs().min(1.0),
            2 => now + 5.0 * hv,
            3 => now - 1.0,
            4 => f64::NAN,
            5 => f64::INFINITY,
            6 => f64::from_bits(bits.rotate_left(17)),
            _ => 0.0,
        };
        ctx.started = Instant::now();
        // SAFETY: scalar arguments.
        let s = unsafe { self.lib().fmi2DoStep(comp(ctx.c), tv, hv, i32::from(no_set)) };
        let took = ctx.started.elapsed();
        if ctx.must() {
            check(matches!(s, OK | WARNING | ERROR), || format!("fmi2DoStep returned {}", status_name(s)))?;
            if !(hv > 0.0 && hv.is_finite() && tv.is_finite()) {
                check(s == ERROR, || format!("fmi2DoStep({tv}, {hv}) returned {}", status_name(s)))?;
            }
            let beyond = |&(step, max): &(f64, i32)| hv > 0.0 && hv.is_finite() && (hv / step).ceil() > f64::from(max);
            if let Some((step, max)) = bound.filter(beyond) {
                check(s == ERROR && took < Duration::from_secs(1), || {
                    format!(
                        "WORK BOUND: fmi2DoStep(h = {hv}) with step_size {step}, max_internal_steps {max} returned {} after {took:?}",
                        status_name(s)
                    )
                })?;
                self.env.stats.borrow_mut().work_bound_refusals += 1;
            }
            if matches!(s, OK | WARNING) {
                self.env.stats.borrow_mut().steps_taken += 1;
            }
        }
        let next = match s {
            OK | WARNING => Next::To(St::StepComplete),
            ERROR => Next::SameOrError,
            _ => Next::Any,
        };
        self.finish(ctx, Some(s), next)
    }

    /// Frees every live instance and checks that none is left and that a fresh one works.
    fn teardown(&mut self) -> Result<(), String> {
        let lib = self.lib();
        for i in self.live() {
            // SAFETY: a live instance.
            unsafe { lib.fmi2FreeInstance(comp(self.insts[i].c)) };
            self.kill(i);
        }
        for inst in &self.insts {
            check(self.fmu().probe(inst.c)?.is_none(), || {
                format!("{} is still live after fmi2FreeInstance", inst.name)
            })?;
            // SAFETY: a freed handle: a no-op.
            unsafe { lib.fmi2FreeInstance(comp(inst.c)) };
        }
        self.helper(4 * self.insts.len() as u64);
        let name = format!("{}-s{}-fresh", self.fmu().name, self.seq);
        let c = self.fmu().instantiate(&name, false);
        check(c != 0, || format!("a fresh instance after the sequence: NULL ({})", logged(&name).1))?;
        let fresh = (|| {
            self.fmu().initialize(c)?;
            let out = self.fmu().vars.iter().find(|v| v.causality == "output" && v.ty == Ty::Real).map(|v| v.vr);
            let mut x = f64::NAN;
            // SAFETY: a live instance, one value reference and a local.
            let (s, g) = unsafe {
                (lib.fmi2DoStep(comp(c), 0.0, 0.01, 1), lib.fmi2GetReal(comp(c), &out.unwrap_or(0), 1, &mut x))
            };
            check(matches!(s, OK | WARNING) && g == OK && x.is_finite(), || {
                format!(
                    "a fresh instance after the sequence: step {}, get {} ({x}): {}",
                    status_name(s),
                    status_name(g),
                    logged(&name).1
                )
            })
        })();
        // SAFETY: the fresh instance.
        unsafe { lib.fmi2FreeInstance(comp(c)) };
        self.helper(7);
        fresh?;
        check(self.fmu().probe(c)?.is_none(), || "the fresh instance is still live after fmi2FreeInstance".into())?;
        for &(k, fc, time) in &self.env.foreign {
            let probed = self.env.lib(k).probe(fc)?;
            check(probed.is_some_and(|(s, t)| s == St::StepComplete && t.to_bits() == time.to_bits()), || {
                format!("the foreign instance of {} changed: {probed:?}", self.env.lib(k).name)
            })?;
        }
        forget(&name);
        for inst in &self.insts {
            forget(&inst.name);
        }
        Ok(())
    }
}

fn run_sequence(env: &Env, seq: &Sequence) -> Result<(), String> {
    let number = {
        let mut stats = env.stats.borrow_mut();
        stats.sequences += 1;
        stats.sequences
    };
    let mut run = Run { env, seq: number, insts: Vec::new(), freed_states: Vec::new(), blobs: Vec::new(), made: 0 };
    let trace = std::env::var_os("FUZZ_TRACE").is_some();
    let result = (|| {
        run.instantiate(0, seq.logging_on)?;
        if seq.init_first {
            for op in [
                Op::SetupExperiment { t: 0, tolerance: None, start: (0, 0), stop: None },
                Op::Lifecycle { t: 0, which: 0 },
                Op::Lifecycle { t: 0, which: 1 },
            ] {
                run.exec(&op)?;
            }
        }
        for (k, op) in seq.ops.iter().enumerate() {
            env.progress.doing(format!("{} sequence {number} operation {k}: {op:?}", env.fmu.name));
            if trace {
                eprintln!("{} sequence {number} op {k}: {op:?}", env.fmu.name);
            }
            run.exec(op).map_err(|e| format!("operation {k} ({op:?}): {e}"))?;
        }
        Ok(())
    })();
    let teardown = run.teardown();
    if result.is_err() || teardown.is_err() {
        env.stats.borrow_mut().violations += 1;
    }
    result.and(teardown)
}

/// The fuzz campaign over one FMU: `cases` sequences from `seed`.
fn campaign(name: &'static str, other: &'static str, cases: u32, seed: u64, progress: Arc<Progress>) -> Stats {
    progress.doing(format!("{name}: loading the libraries and the foreign instances"));
    let env = Env::new(name, other, progress).unwrap_or_else(|e| panic!("{name}: {e}"));
    let mut s = name.bytes().fold(seed, |h, b| h.rotate_left(5) ^ u64::from(b));
    let key: Vec<u8> = (0..4).flat_map(|_| splitmix(&mut s).to_le_bytes()).collect();
    let config = Config {
        cases,
        failure_persistence: None,
        max_shrink_iters: 2000,
        rng_algorithm: RngAlgorithm::ChaCha,
        ..Config::default()
    };
    let mut runner = TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &key));
    let result = runner.run(&sequence(), |seq| run_sequence(&env, &seq).map_err(TestCaseError::fail));
    match result {
        Ok(()) => {}
        Err(TestError::Fail(why, seq)) => {
            panic!("{name} (FUZZ_SEED={seed}): {why}\nminimal failing sequence (after shrinking): {seq:#?}")
        }
        Err(TestError::Abort(why)) => panic!("{name} (FUZZ_SEED={seed}): aborted: {why}"),
    }
    env.stats.into_inner()
}

fn report(name: &str, s: &Stats, took: Duration) {
    println!(
        "fuzz_calls {name}: {} sequences, {} calls ({} ok, {} warnings, {} discards, {} refused by the state machine, \
         {} refused for their arguments, {} on freed/foreign/made-up handles), {} helper calls, {} instances, \
         {} steps taken, {} huge steps refused by the work bound, {} FMU states restored, {} corrupted serialized states \
         accepted, {} caught panics, {} state-machine violations, slowest call {:?} ({}), {:.1} s",
        s.sequences,
        s.calls,
        s.ok,
        s.warnings,
        s.discards,
        s.refused_by_state,
        s.refused_other,
        s.dead_handle_calls,
        s.helper_calls,
        s.instances,
        s.steps_taken,
        s.work_bound_refusals,
        s.states_restored,
        s.corrupt_states_accepted,
        s.caught_panics,
        s.violations,
        s.slowest,
        s.slowest_call,
        took.as_secs_f64()
    );
    if !s.first_panic.is_empty() {
        println!("fuzz_calls {name}: first caught panic: {}", s.first_panic);
    }
    let rows: Vec<String> = F::ALL
        .iter()
        .zip(&s.coverage)
        .map(|(f, [calls, allowed, ok])| format!("{} {calls}/{allowed}/{ok}", f.c_name()))
        .collect();
    println!(
        "fuzz_calls {name} coverage (calls on a live instance / allowed in its state / fmi2OK): {}",
        rows.join(", ")
    );
}

#[test]
fn random_call_sequences_keep_the_state_machine() {
    let total = env_u64("FUZZ_SEQUENCES", 500);
    let seed = env_u64("FUZZ_SEED", 20260);
    let uav = u32::try_from(total.div_ceil(2)).expect("FUZZ_SEQUENCES fits in u32");
    let target = u32::try_from(total / 2).expect("FUZZ_SEQUENCES fits in u32");
    println!("fuzz_calls: FUZZ_SEQUENCES={total} FUZZ_SEED={seed}");
    let results = supervised("fuzz_calls", move |progress| {
        let mut out = Vec::new();
        for (name, other, cases) in [("UavFormation", "MovingTarget", uav), ("MovingTarget", "UavFormation", target)] {
            let started = Instant::now();
            let stats = campaign(name, other, cases, seed, progress.clone());
            out.push((name, stats, started.elapsed()));
        }
        out
    });
    let mut totals = (0, 0, 0, 0);
    for (name, stats, took) in &results {
        report(name, stats, *took);
        totals.0 += stats.sequences;
        totals.1 += stats.calls;
        totals.2 += stats.refused_by_state;
        totals.3 += stats.violations;
    }
    println!(
        "fuzz_calls total: {} sequences, {} calls, {} refused by the state machine, {} violations, crashes 0, hangs 0",
        totals.0, totals.1, totals.2, totals.3
    );
    assert_eq!(totals.3, 0);
    let panics: u64 = results.iter().map(|r| r.1.caught_panics).sum();
    assert!(
        std::env::var_os("FUZZ_LENIENT").is_some() || panics == 0,
        "{panics} caught panics (FUZZ_LENIENT=1 to only count them)"
    );
    if totals.0 >= 200 {
        for (name, stats, _) in &results {
            for (f, row) in F::ALL.iter().zip(&stats.coverage) {
                assert!(row[0] > 0, "{name}: the sequences never called {} on a live instance", f.c_name());
            }
        }
    }
}

// ----- byte flips of serialized states ---------------------------------------------------------

#[derive(Default, Debug)]
struct Flips {
    flips: u64,
    refused: u64,
    accepted: u64,
    restored: u64,
    steps_ok: u64,
    steps_error: u64,
    caught_panics: u64,
    panics: Vec<String>,
    slowest: Duration,
    slowest_call: String,
}

impl Flips {
    fn note(&mut self, took: Duration, what: impl FnOnce() -> String) {
        if took > self.slowest {
            self.slowest = took;
            self.slowest_call = what();
        }
    }
}

/// Flips `count` (pos, mask) pairs of the serialized state of `c` (at time `time`): each must be
/// refused with every variable unchanged bit for bit, or accepted, restored and stepped.
fn flip_campaign(fmu: &Fmu, c: usize, name: &str, flips: &[(usize, u8)], progress: &Progress) -> Result<Flips, String> {
    let (original, bytes) = fmu.serialize(c)?;
    let original: fmi2FMUstate = std::ptr::without_provenance_mut(original);
    let reference = fmu.all_values(c);
    let time = fmu.probe(c)?.map(|p| p.1).unwrap_or(f64::NAN);
    let mut out = Flips::default();
    let lib = &fmu.lib;
    for &(pos, mask) in flips {
        progress.doing(format!("{}: byte {pos} of {} ^ {mask:#04x}", fmu.name, bytes.len()));
        let mut bad = bytes.clone();
        bad[pos] ^= mask;
        out.flips += 1;
        let mut state: fmi2FMUstate = null_mut();
        let started = Instant::now();
        // SAFETY: the bytes and a pointer to a local.
        let s = unsafe { lib.fmi2DeSerializeFMUstate(comp(c), bad.as_ptr().cast(), bad.len(), &mut state) };
        out.note(started.elapsed(), || format!("fmi2DeSerializeFMUstate, byte {pos} ^ {mask:#04x}"));
        match s {
            ERROR => {
                out.refused += 1;
                let now = fmu.all_values(c);
                check(now == reference, || format!("byte {pos} ^ {mask:#04x}: refused, but the variables changed"))?;
                let probed = fmu.probe(c)?;
                check(probed.is_some_and(|(s, t)| s == St::StepComplete && t.to_bits() == time.to_bits()), || {
                    format!("byte {pos} ^ {mask:#04x}: refused, but the instance is now {probed:?}")
                })?;
            }
            OK => {
                out.accepted += 1;
                // SAFETY: a state this instance just handed out.
                let set = unsafe { lib.fmi2SetFMUstate(comp(c), state) };
                check(set == OK, || {
                    format!("byte {pos} ^ {mask:#04x}: accepted but fmi2SetFMUstate returned {}", status_name(set))
                })?;
                out.restored += 1;
                let restored = fmu.all_values(c);
                let mut t = fmu.probe(c)?.map_or(0.0, |p| p.1);
                if !t.is_finite() {
                    t = 0.0;
                }
                for _ in 0..3 {
                    progress.doing(format!("{}: byte {pos} ^ {mask:#04x}, fmi2DoStep({t}, 0.01)", fmu.name));
                    let started = Instant::now();
                    // SAFETY: scalar arguments.
                    let s = unsafe { lib.fmi2DoStep(comp(c), t, 0.01, 0) };
                    out.note(started.elapsed(), || format!("fmi2DoStep after byte {pos} ^ {mask:#04x}"));
                    match s {
                        OK | WARNING => {
                            out.steps_ok += 1;
                            t = fmu.probe(c)?.map_or(t, |p| p.1);
                        }
                        ERROR => {
                            out.steps_error += 1;
                            let (internal, last) = internal_errors(name);
                            if internal > out.caught_panics {
                                out.caught_panics = internal;
                                if out.panics.len() < 5 {
                                    let changed = changed_variables(fmu, &reference, &restored);
                                    out.panics.push(format!("byte {pos} ^ {mask:#04x} ({changed}): {last}"));
                                }
                            }
                        }
                        other => {
                            return Err(format!(
                                "byte {pos} ^ {mask:#04x}: fmi2DoStep returned {}",
                                status_name(other)
                            ));
                        }
                    }
                }
                // SAFETY: states of this instance.
                let (free, back) =
                    unsafe { (lib.fmi2FreeFMUstate(comp(c), &mut state), lib.fmi2SetFMUstate(comp(c), original)) };
                check(free == OK && back == OK, || format!("byte {pos} ^ {mask:#04x}: free {free}, restore {back}"))?;
                check(fmu.all_values(c) == reference, || {
                    format!("byte {pos} ^ {mask:#04x}: the original state did not come back")
                })?;
            }
            other => {
                return Err(format!(
                    "byte {pos} ^ {mask:#04x}: fmi2DeSerializeFMUstate returned {}",
                    status_name(other)
                ));
            }
        }
    }
    Ok(out)
}

/// The variables whose values differ between two readings of `all_values`.
fn changed_variables(fmu: &Fmu, before: &[Option<u64>], after: &[Option<u64>]) -> String {
    let show = |v: &Var, x: Option<u64>| match (v.ty, x) {
        (_, None) => "refused".to_string(),
        (Ty::Real, Some(b)) => format!("{}", f64::from_bits(b)),
        (_, Some(b)) => format!("{}", b as u32 as i32),
    };
    let changed: Vec<String> = fmu
        .vars
        .iter()
        .zip(before.iter().zip(after))
        .filter(|(_, (a, b))| a != b)
        .map(|(v, (a, b))| format!("{} {} -> {}", v.name, show(v, *a), show(v, *b)))
        .collect();
    if changed.is_empty() {
        "no variable changed".into()
    } else {
        format!("restored state differs in {}", changed.join(", "))
    }
}

#[test]
fn byte_flips_of_serialized_states_are_refused_or_harmless() {
    let seed = env_u64("FUZZ_SEED", 20260);
    let count = env_u64("FUZZ_FLIPS", 2000);
    let uav_model = i32::try_from(env_u64("FUZZ_FLIP_UAV_MODEL", 1)).expect("1 kinematic or 2 six_dof");
    let results = supervised("byte_flips", move |progress| -> Result<Vec<(String, usize, Flips, Duration)>, String> {
        let mut out = Vec::new();
        // UavFormation: kinematic (FUZZ_FLIP_UAV_MODEL=2: six_dof), 30 s in steps of 0.1 s.
        let uav = Fmu::load("UavFormation");
        let c = uav.instantiate("flips-UavFormation", false);
        check(c != 0, || "instantiate UavFormation".into())?;
        // SAFETY: one value reference and value each.
        let set = unsafe { uav.lib.fmi2SetInteger(comp(c), &uav.var("uav_model").vr, 1, &uav_model) };
        check(set == OK, || format!("uav_model = {uav_model}: {}", status_name(set)))?;
        uav.initialize(c)?;
        for k in 0..300 {
            // SAFETY: scalar arguments.
            let s = unsafe { uav.lib.fmi2DoStep(comp(c), f64::from(k) * 0.1, 0.1, 1) };
            check(s == OK, || format!("UavFormation step {k}: {}", status_name(s)))?;
        }
        let len = uav.serialize(c)?.1.len();
        let mut rng = seed;
        let flips: Vec<(usize, u8)> = (0..count)
            .map(|_| ((splitmix(&mut rng) % len as u64) as usize, 1 + (splitmix(&mut rng) % 255) as u8))
            .collect();
        let started = Instant::now();
        let result = flip_campaign(&uav, c, "flips-UavFormation", &flips, &progress)?;
        out.push(("UavFormation".into(), len, result, started.elapsed()));
        // SAFETY: the instance.
        unsafe { uav.lib.fmi2FreeInstance(comp(c)) };

        // MovingTarget: on a circle, 30 s in steps of 0.1 s; every byte flipped with 0xff.
        let mt = Fmu::load("MovingTarget");
        let c = mt.instantiate("flips-MovingTarget", false);
        check(c != 0, || "instantiate MovingTarget".into())?;
        // SAFETY: one value reference and value each.
        let set = unsafe { mt.lib.fmi2SetInteger(comp(c), &mt.var("motion").vr, 1, &2) };
        check(set == OK, || format!("motion = 2 (circle): {}", status_name(set)))?;
        mt.initialize(c)?;
        for k in 0..300 {
            // SAFETY: scalar arguments.
            let s = unsafe { mt.lib.fmi2DoStep(comp(c), f64::from(k) * 0.1, 0.1, 1) };
            check(s == OK, || format!("MovingTarget step {k}: {}", status_name(s)))?;
        }
        let len = mt.serialize(c)?.1.len();
        let flips: Vec<(usize, u8)> = (0..len).map(|k| (k, 0xff)).collect();
        let started = Instant::now();
        let result = flip_campaign(&mt, c, "flips-MovingTarget", &flips, &progress)?;
        out.push(("MovingTarget".into(), len, result, started.elapsed()));
        // SAFETY: the instance.
        unsafe { mt.lib.fmi2FreeInstance(comp(c)) };
        Ok(out)
    })
    .unwrap_or_else(|e| panic!("byte flips (FUZZ_SEED={seed}): {e}"));
    for (name, len, f, took) in results {
        println!(
            "byte_flips {name}: state of {len} bytes, {} flips, {} refused (variables unchanged), {} accepted \
             ({} restored, {} steps OK/Warning, {} steps Error, {} caught panics), crashes 0, hangs 0, slowest call {:?} ({}), \
             {:.1} s",
            f.flips,
            f.refused,
            f.accepted,
            f.restored,
            f.steps_ok,
            f.steps_error,
            f.caught_panics,
            f.slowest,
            f.slowest_call,
            took.as_secs_f64()
        );
        for p in &f.panics {
            println!("byte_flips {name}: caught panic after {p}");
        }
        assert!(f.refused > 0, "{name}: some flips must be refused");
        assert!(
            std::env::var_os("FUZZ_LENIENT").is_some() || f.caught_panics == 0,
            "{name}: caught panics (FUZZ_LENIENT=1 to only count them)"
        );
    }
}

/// Known defect, found by the byte-flip campaign (FUZZ_SEED=20260: UavFormation, byte 698 ^ 0x42 of
/// the kinematic state at 30 s; with FUZZ_FLIPS=20000 also byte 690): the kinematic aircraft's
/// constants, among them the bank-angle limit `max_roll` (45 degrees) and the climb-rate limit
/// `max_climb_rate` (2.5 m/s), are part of the serialized run but not checked when a state is
/// restored. Corrupted to a finite value that makes a limit negative (tan(max_roll) < 0, or
/// max_climb_rate < 0) they pass fmi2DeSerializeFMUstate, and the next fmi2DoStep panics in
/// `f64::clamp` (min > max); the layer catches the panic and returns fmi2Error with the instance
/// in the error state (no crash). Expected: such a state is refused, or it steps without an
/// internal error. Run with `-- --ignored`.
#[test]
fn a_restored_state_with_corrupted_aircraft_limits_is_refused_or_steps() {
    let uav = Fmu::load("UavFormation");
    let cases = [("max_roll", 45f64.to_radians(), 0x42u8), ("max_climb_rate", 2.5, 0x80)];
    let mut failures = Vec::new();
    for (what, value, mask) in cases {
        let name = format!("known-defect-{what}");
        let c = uav.instantiate(&name, false);
        assert_ne!(c, 0);
        // SAFETY: calls on a live instance with a local value or scalars.
        unsafe {
            assert_eq!(uav.lib.fmi2SetInteger(comp(c), &uav.var("uav_model").vr, 1, &1), OK);
            uav.initialize(c).expect("initialize");
            for k in 0..10 {
                assert_eq!(uav.lib.fmi2DoStep(comp(c), f64::from(k) * 0.1, 0.1, 1), OK);
            }
        }
        let (_, mut bytes) = uav.serialize(c).expect("serialize");
        let pattern = value.to_le_bytes();
        let at: Vec<usize> = (0..bytes.len() - 8).filter(|&k| bytes[k..k + 8] == pattern).collect();
        assert_eq!(at.len(), 1, "{what} = {value} once in the serialized state");
        bytes[at[0] + 7] ^= mask; // the most significant byte: sign and exponent
        let corrupted = f64::from_le_bytes(bytes[at[0]..at[0] + 8].try_into().expect("8 bytes"));
        let mut state: fmi2FMUstate = null_mut();
        // SAFETY: the bytes and pointers to locals.
        let s = unsafe { uav.lib.fmi2DeSerializeFMUstate(comp(c), bytes.as_ptr().cast(), bytes.len(), &mut state) };
        if s == OK {
            // SAFETY: a state of this instance; scalar arguments.
            let (set, step) =
                unsafe { (uav.lib.fmi2SetFMUstate(comp(c), state), uav.lib.fmi2DoStep(comp(c), 1.0, 0.1, 1)) };
            assert_eq!(set, OK);
            let (panics, last) = internal_errors(&name);
            if panics > 0 {
                failures
                    .push(format!("{what} = {corrupted}: accepted, fmi2DoStep returned {}: {last}", status_name(step)));
            }
        }
        // SAFETY: the instance.
        unsafe { uav.lib.fmi2FreeInstance(comp(c)) };
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
