//! The hot paths allocate nothing once they run (docs/performance.md): after a few warm-up
//! steps, which size the state's scratch buffers, an importer's loop of co-simulation steps (set
//! the inputs, fmi2DoStep, get every output) or of Model Exchange evaluations (set time and
//! states, get derivatives, event indicators and outputs, complete the integrator step) calls
//! the allocator not once, with either aircraft model (and the 6-DOF's gusts), every output
//! type read (FMI 2.0's int Booleans converted without a buffer), through FMI 2.0 and FMI 3.0;
//! neither does the formation's `advance` of a large formation on one thread (range by range
//! over windows) nor on a thread pool, but for rayon's own now and then.
//!
//! The count is of every allocation in this test process (a counting global allocator), on any
//! thread: this binary has no test harness (`harness = false`: libtest's threads would allocate
//! beside the counted calls), `main` is the test, and the C surface is exported into it from the
//! same code as the FMU library's (`fmi_export::export_fmi!`).

use fmi_export::variables::{Causality, Table, VarType};
use fmi_sys::fmi2::*;
use std::alloc::{GlobalAlloc, Layout, System};
use std::ffi::CString;
use std::ptr::{null, null_mut};
use std::sync::atomic::{AtomicUsize, Ordering};
use uav_formation::UavFormation;
use uav_formation::fmu::UAVS;
use uav_formation::model::environment::Environment;
use uav_formation::model::params::{FormationParams, UavModelKind};
use uav_formation::model::simulation::Simulation;

fmi_export::export_fmi!(uav_formation::UavFormation);
use __fmi2_exports::*;
use __fmi3_exports::*;
use fmi_sys::fmi3 as f3;

/// The system allocator, counting allocations and reallocations.
struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: every call is forwarded to the system allocator with its arguments unchanged.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// The allocations `run` makes.
fn allocations_of(run: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    run();
    ALLOCATIONS.load(Ordering::SeqCst) - before
}

const OK: fmi2Status = fmi2Status_fmi2OK;
const KINEMATIC: i32 = 1;
const SIX_DOF: i32 = 2;
const MODERATE_GUSTS: i32 = 2;

/// An initialized instance of `kind` with the Integer parameters `integers` (by name), and the
/// value references an importer's loop uses, looked up before the counts (a lookup by name makes
/// the names it compares): the outputs of each type, the target's position and the Boolean
/// `failed` inputs.
struct Instance {
    c: fmi2Component,
    table: Table<UavFormation>,
    outputs: Vec<u32>,
    integer_outputs: Vec<u32>,
    boolean_outputs: Vec<u32>,
    target: [u32; 2],
    failed: Vec<u32>,
    /// false for every `failed` input.
    healthy: Vec<fmi2Boolean>,
    _callbacks: Box<fmi2CallbackFunctions>,
}

impl Instance {
    fn new(kind: fmi2Type, integers: &[(&str, i32)]) -> Instance {
        let callbacks = Box::new(fmi2CallbackFunctions {
            logger: Some(fmi_sys::fmi2::logger::callback_logger_handler),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: null_mut(),
        });
        let guid = CString::new(fmi_export::fmi2::guid_of::<UavFormation>(UAVS)).expect("a GUID");
        let name = CString::new("allocations").expect("a name");
        let c = unsafe { fmi2Instantiate(name.as_ptr(), kind, guid.as_ptr(), null(), &*callbacks, 0, 0) };
        assert!(!c.is_null(), "instantiate");
        let table = Table::<UavFormation>::of(UAVS);
        let of = |causality: Causality, var_type: VarType| -> Vec<u32> {
            let rows = table.iter().filter(|v| v.spec.causality == causality && v.spec.access.var_type() == var_type);
            rows.map(|v| v.vr).collect()
        };
        let (outputs, integer_outputs) =
            (of(Causality::Output, VarType::Real), of(Causality::Output, VarType::Integer));
        let (boolean_outputs, failed) =
            (of(Causality::Output, VarType::Boolean), of(Causality::Input, VarType::Boolean));
        assert!(!boolean_outputs.is_empty() && !failed.is_empty() && !integer_outputs.is_empty());
        let (target, healthy) = ([0; 2], vec![0; failed.len()]);
        let mut f = Instance {
            c,
            table,
            outputs,
            integer_outputs,
            boolean_outputs,
            target,
            failed,
            healthy,
            _callbacks: callbacks,
        };
        f.target = [f.vr("target_north"), f.vr("target_east")];
        unsafe {
            assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!(fmi2EnterInitializationMode(c), OK);
            for &(name, x) in integers {
                assert_eq!(fmi2SetInteger(c, &f.vr(name), 1, &x), OK, "{name} = {x}");
            }
            assert_eq!(fmi2ExitInitializationMode(c), OK);
        }
        f
    }

    fn vr(&self, name: &str) -> u32 {
        self.table.find(name).unwrap_or_else(|| panic!("no variable {name}")).vr
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) };
    }
}

/// Where an importer's loop reads the outputs (Real, Integer, Boolean).
struct Outputs(Vec<f64>, Vec<i32>, Vec<fmi2Boolean>);

impl Outputs {
    fn of(f: &Instance) -> Outputs {
        Outputs(vec![0.0; f.outputs.len()], vec![0; f.integer_outputs.len()], vec![0; f.boolean_outputs.len()])
    }

    /// Every output, each type in one call.
    fn read(&mut self, f: &Instance) {
        unsafe {
            assert_eq!(fmi2GetReal(f.c, f.outputs.as_ptr(), f.outputs.len(), self.0.as_mut_ptr()), OK);
            let ints = &f.integer_outputs;
            assert_eq!(fmi2GetInteger(f.c, ints.as_ptr(), ints.len(), self.1.as_mut_ptr()), OK);
            let bools = &f.boolean_outputs;
            assert_eq!(fmi2GetBoolean(f.c, bools.as_ptr(), bools.len(), self.2.as_mut_ptr()), OK);
        }
    }
}

/// Co-simulation steps of 0.1 s from `t0`: the inputs set (the target's position, every
/// `failed` flag false), the step, every output read, as an importer's loop does.
fn co_simulation_steps(f: &Instance, t0: f64, steps: u32, out: &mut Outputs) {
    for k in 0..steps {
        let t = t0 + 0.1 * f64::from(k);
        let position = [10.0 * (0.01 * t).sin(), -5.0];
        unsafe {
            assert_eq!(fmi2SetReal(f.c, f.target.as_ptr(), 2, position.as_ptr()), OK);
            assert_eq!(fmi2SetBoolean(f.c, f.failed.as_ptr(), f.failed.len(), f.healthy.as_ptr()), OK);
            assert_eq!(fmi2DoStep(f.c, t, 0.1, 1), OK, "step at {t}");
        }
        out.read(f);
    }
}

/// Model Exchange: `steps` explicit Euler steps of 0.01 s from `t0` of the importer's own
/// integrator, each evaluating the derivatives, event indicators and outputs and completing the
/// step. `x`, `dx` and `z` are the importer's vectors (state, derivative, indicators).
fn exchange_steps(f: &Instance, t0: f64, steps: u32, vectors: (&mut [f64], &mut [f64], &mut [f64]), out: &mut Outputs) {
    let (x, dx, z) = vectors;
    let (mut enter, mut stop) = (0, 0);
    for k in 0..steps {
        let t = t0 + 0.01 * f64::from(k);
        unsafe {
            assert_eq!(fmi2SetTime(f.c, t), OK);
            assert_eq!(fmi2SetContinuousStates(f.c, x.as_ptr(), x.len()), OK);
            assert_eq!(fmi2GetDerivatives(f.c, dx.as_mut_ptr(), dx.len()), OK);
            assert_eq!(fmi2GetEventIndicators(f.c, z.as_mut_ptr(), z.len()), OK);
        }
        out.read(f);
        unsafe {
            assert_eq!(fmi2CompletedIntegratorStep(f.c, 1, &mut enter, &mut stop), OK);
        }
        assert_eq!((enter, stop), (0, 0), "no event at {t}");
        for (x, d) in x.iter_mut().zip(dx.iter()) {
            *x += 0.01 * d;
        }
    }
}

/// FMI 3.0 co-simulation: an initialized instance with the Int32 parameters `integers`, then
/// `steps` steps of 0.1 s from `t0` after `warm_up` steps, as `co_simulation_steps` (the target's
/// position and every `failed` flag set, fmi3DoStep, every Float64, Int32 and Boolean output
/// read): the allocations of the counted steps.
fn fmi3_co_simulation_allocations(integers: &[(&str, i32)], warm_up: u32, steps: u32) -> usize {
    let token = CString::new(fmi_export::fmi3::instantiation_token::<UavFormation>(UAVS)).expect("a token");
    let name = CString::new("allocations3").expect("a name");
    let c = unsafe {
        fmi3InstantiateCoSimulation(
            name.as_ptr(),
            token.as_ptr(),
            null(),
            false,
            false,
            false,
            false,
            null(),
            0,
            null_mut(),
            None,
            None,
        )
    };
    assert!(!c.is_null(), "fmi3 instantiate");
    let table = Table::<UavFormation>::of(UAVS);
    let of = |causality: Causality, var_type: VarType| -> Vec<u32> {
        let rows = table.iter().filter(|v| v.spec.causality == causality && v.spec.access.var_type() == var_type);
        rows.map(|v| v.vr).collect()
    };
    let vr = |name: &str| table.find(name).unwrap_or_else(|| panic!("no variable {name}")).vr;
    let (reals, ints, bools) = (
        of(Causality::Output, VarType::Real),
        of(Causality::Output, VarType::Integer),
        of(Causality::Output, VarType::Boolean),
    );
    let failed = of(Causality::Input, VarType::Boolean);
    let (target, healthy) = ([vr("target_north"), vr("target_east")], vec![false; failed.len()]);
    let (mut r, mut i, mut b) = (vec![0.0; reals.len()], vec![0; ints.len()], vec![false; bools.len()]);
    const OK3: f3::fmi3Status = f3::fmi3Status_fmi3OK;
    unsafe {
        assert_eq!(fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0), OK3);
        for &(name, x) in integers {
            assert_eq!(fmi3SetInt32(c, &vr(name), 1, &x, 1), OK3, "{name} = {x}");
        }
        assert_eq!(fmi3ExitInitializationMode(c), OK3);
    }
    let mut run = |from: u32, count: u32| {
        for k in from..from + count {
            let t = 0.1 * f64::from(k);
            let position = [10.0 * (0.01 * t).sin(), -5.0];
            let (mut event, mut terminate, mut early, mut last) = (false, false, false, 0.0);
            unsafe {
                assert_eq!(fmi3SetFloat64(c, target.as_ptr(), 2, position.as_ptr(), 2), OK3);
                assert_eq!(fmi3SetBoolean(c, failed.as_ptr(), failed.len(), healthy.as_ptr(), healthy.len()), OK3);
                let status = fmi3DoStep(c, t, 0.1, true, &mut event, &mut terminate, &mut early, &mut last);
                assert_eq!(status, OK3, "fmi3 step at {t}");
                assert_eq!(fmi3GetFloat64(c, reals.as_ptr(), reals.len(), r.as_mut_ptr(), r.len()), OK3);
                assert_eq!(fmi3GetInt32(c, ints.as_ptr(), ints.len(), i.as_mut_ptr(), i.len()), OK3);
                assert_eq!(fmi3GetBoolean(c, bools.as_ptr(), bools.len(), b.as_mut_ptr(), b.len()), OK3);
            }
        }
    };
    run(0, warm_up);
    let count = allocations_of(|| run(warm_up, steps));
    unsafe { fmi3FreeInstance(c) };
    count
}

fn main() {
    let cases = [
        ("kinematic", &[("uav_model", KINEMATIC)][..]),
        ("six_dof", &[("uav_model", SIX_DOF)][..]),
        ("six_dof in moderate gusts", &[("uav_model", SIX_DOF), ("gusts", MODERATE_GUSTS)][..]),
    ];
    for (name, integers) in cases {
        let f = Instance::new(fmi2Type_fmi2CoSimulation, integers);
        let mut out = Outputs::of(&f);
        co_simulation_steps(&f, 0.0, 3, &mut out); // sizes the buffers
        let count = allocations_of(|| co_simulation_steps(&f, 0.3, 50, &mut out));
        assert_eq!(count, 0, "{name}: 50 co-simulation steps allocated {count} times");
    }

    for (name, integers) in cases {
        let count = fmi3_co_simulation_allocations(integers, 3, 50);
        assert_eq!(count, 0, "FMI 3.0, {name}: 50 co-simulation steps allocated {count} times");
    }

    let f = Instance::new(fmi2Type_fmi2ModelExchange, &[("uav_model", KINEMATIC)]);
    let nx = f.table.state_references().len();
    let (mut x, mut dx, mut z) = (vec![0.0; nx], vec![0.0; nx], vec![0.0; f.table.indicator_references().len()]);
    let mut out = Outputs::of(&f);
    let mut info = unsafe { std::mem::zeroed::<fmi2EventInfo>() };
    unsafe {
        assert_eq!(fmi2NewDiscreteStates(f.c, &mut info), OK);
        assert_eq!(fmi2EnterContinuousTimeMode(f.c), OK);
        assert_eq!(fmi2GetContinuousStates(f.c, x.as_mut_ptr(), nx), OK);
    }
    exchange_steps(&f, 0.0, 3, (&mut x, &mut dx, &mut z), &mut out);
    let count = allocations_of(|| exchange_steps(&f, 0.03, 200, (&mut x, &mut dx, &mut z), &mut out));
    assert_eq!(count, 0, "200 Model Exchange steps allocated {count} times");

    // One thread at a size whose step runs range by range over windows (the cached step).
    let params = FormationParams { uav_model: UavModelKind::Kinematic, ..FormationParams::defaults(4100) };
    let env = Environment::default();
    let mut sim = Simulation::new(params, env, 0.0).unwrap_or_else(|e| panic!("4100 UAVs: {e}"));
    sim.advance(0.3, env);
    let count = allocations_of(|| {
        for k in 1..=20 {
            assert!(sim.advance(0.3 + 0.1 * f64::from(k), env).is_empty(), "no event");
        }
    });
    assert_eq!(count, 0, "20 advances of 4100 UAVs on one thread allocated {count} times");

    // The pooled step at a size where it takes windows (ranges of 256 UAVs on two threads).
    let params = FormationParams { threads: 2, uav_model: UavModelKind::Kinematic, ..FormationParams::defaults(1024) };
    let mut sim = Simulation::new(params, env, 0.0).unwrap_or_else(|e| panic!("1024 UAVs on two threads: {e}"));
    sim.advance(0.3, env);
    let steps = 130u32;
    let count = allocations_of(|| {
        for k in 1..=steps {
            assert!(sim.advance(0.3 + 0.1 * f64::from(k), env).is_empty(), "no event");
        }
    });
    // An allocation of the formation's in every advance would make `steps` at least; rayon's
    // own come now and then: its queue of jobs from outside the pool (one per `advance`) takes
    // a block of 63 at a time (crossbeam-deque's injector: 2 in these 130 advances on a quiet
    // machine), and on a busy one a few more (5 in one run of the test suite, which the bound
    // of one per 63 advances failed).
    assert!((count as u32) < steps, "{steps} pooled advances allocated {count} times: one per advance or more");
    println!(
        "allocations: none in co-simulation steps (3 cases, FMI 2.0 and 3.0), none in Model Exchange steps, none in \
         one-thread advances of 4100 UAVs, {count} in {steps} pooled advances"
    );
}
