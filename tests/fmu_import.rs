//! The packaged FMU loaded through rust-fmi's importer (`fmi` crate), as a Rust master would:
//! its modelDescription.xml agrees with the variable table, it steps, and its error paths and
//! FMU states behave through a real dynamic library load.

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};
use fmi::traits::{FmiImport, FmiInstance, FmiStatus};
use fmi_export::fmi2::guid_of;
use fmi_export::variables::Table;
use std::f64::consts::FRAC_2_PI;
use std::path::PathBuf;
use std::sync::Mutex;
use uav_formation::UavFormation;
use uav_formation::fmu::Uavs;
use uav_formation::model::params::FormationParams;

/// Messages the FMU logged (fmi's C logger forwards them to the `log` crate).
static RECORDS: Mutex<Vec<String>> = Mutex::new(Vec::new());
struct Capture;
impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }
    fn log(&self, r: &log::Record) {
        if let Ok(mut v) = RECORDS.lock() {
            v.push(format!("{}: {}", r.target(), r.args()));
        }
    }
    fn flush(&self) {}
}
static CAPTURE: Capture = Capture;

fn fmu_path() -> PathBuf {
    let path = std::env::var_os("UAVFORMATION_FMU").map(PathBuf::from).unwrap_or_else(|| {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target").join("fmu").join("UavFormation.fmu")
    });
    assert!(path.is_file(), "{} is missing: build it with `cargo run --release --bin build_fmu`", path.display());
    path
}

fn import() -> Fmi2Import {
    let _ = log::set_logger(&CAPTURE).map(|()| log::set_max_level(log::LevelFilter::Trace));
    fmi::import::from_path::<Fmi2Import>(fmu_path()).expect("import the FMU")
}

fn vr(import: &Fmi2Import, name: &str) -> u32 {
    import.model_description().model_variable_by_name(name).expect(name).value_reference
}

fn real(inst: &mut InstanceCS, vr: u32) -> f64 {
    let mut x = [f64::NAN];
    inst.get_real(&[vr], &mut x).expect("get_real");
    x[0]
}

/// Runs `inst` from `t` for `steps` steps of `h`.
fn step(inst: &mut InstanceCS, t: f64, steps: u32, h: f64) -> f64 {
    for k in 0..steps {
        inst.do_step(t + f64::from(k) * h, h, true).expect("do_step");
    }
    t + f64::from(steps) * h
}

#[test]
fn model_description_is_the_variable_table() {
    let import = import();
    let md = import.model_description();
    let table = Table::<UavFormation>::of(Uavs(4));
    assert_eq!(md.guid, guid_of::<UavFormation>(Uavs(4)));
    assert_eq!(md.model_variables.variables.len(), table.count() as usize);
    for v in table.iter() {
        let sv = md.model_variable_by_name(&v.name()).expect("listed");
        assert_eq!(sv.value_reference, v.vr, "{}", v.name());
    }
    let cs = md.co_simulation.as_ref().expect("co-simulation");
    assert_eq!(cs.model_identifier, "UavFormation");
}

/// model.md sections 1-3 and docs/derivation.md: after UAV 3 of the chain is lost, the survivors
/// settle at V* = V0 + v_f (2/pi) atan(k_theta (D3 - D2) / 3). After a saturated phase of about
/// 100 s the deviation decays at the measured 0.059 1/s (sigma = v_f (2/pi) k_theta / rho = 0.064
/// 1/s in the idealized phase model), leaving ~1e-13 m/s at 900 s: 1e-9 m/s is a margin of 1e4
/// (the acceptance criterion is 0.01 m/s).
#[test]
fn loss_without_adaptation_reaches_the_analytic_speed() {
    let import = import();
    let mut inst = import.instantiate_cs("analytic", false, true).expect("instantiate");
    inst.set_integer(&[vr(&import, "adaptation")], &[0]).expect("adaptation off");
    inst.set_integer(&[vr(&import, "lost_uav")], &[3]).expect("the paper's loss");
    inst.set_integer(&[vr(&import, "uav_model")], &[1]).expect("kinematic");
    FmiInstance::enter_initialization_mode(&mut inst, None, 0.0, Some(900.0)).expect("init");
    FmiInstance::exit_initialization_mode(&mut inst).expect("exit init");
    step(&mut inst, 0.0, 9000, 0.1);
    let p = FormationParams::defaults(4);
    let expected = p.v0 + p.v_f * FRAC_2_PI * (p.k_theta * (p.pattern[2] - p.pattern[1]) / 3.0).atan();
    for i in [1, 2, 4] {
        let v = real(&mut inst, vr(&import, &format!("uav[{i}].airspeed")));
        assert!((v - expected).abs() < 1e-9, "uav[{i}] {v} vs {expected}");
    }
    let mut alive = [1];
    inst.get_boolean(&[vr(&import, "uav[3].alive")], &mut alive).expect("alive");
    assert_eq!(alive, [0]);
}

#[test]
fn errors_are_reported_and_change_nothing() {
    let import = import();
    let mut inst = import.instantiate_cs("refusals", false, true).expect("instantiate");
    let tau_p = vr(&import, "tau_p");
    assert!(inst.set_real(&[tau_p], &[1.5]).is_err());
    assert!(inst.do_step(0.0, 0.1, true).is_err(), "doStep before initialization");
    FmiInstance::enter_initialization_mode(&mut inst, None, 0.0, None).expect("init");
    assert_eq!(real(&mut inst, tau_p), 0.1);
    let mut x = [0.0];
    assert!(inst.get_real(&[123_456], &mut x).is_err());
    let log = RECORDS.lock().map(|v| v.join("\n")).unwrap_or_default();
    assert!(log.contains("refusals: fmi2SetReal: tau_p = 1.5 rejected (rule: 0 < tau_p < 1)"), "{log}");
    assert!(log.contains("refusals: fmi2DoStep is not allowed in state Instantiated"), "{log}");
}

#[test]
fn fmu_state_round_trips_through_the_importer() {
    let import = import();
    let mut a = import.instantiate_cs("state-a", false, false).expect("instantiate");
    a.set_integer(&[vr(&import, "lost_uav")], &[3]).expect("the paper's loss");
    FmiInstance::enter_initialization_mode(&mut a, None, 0.0, None).expect("init");
    FmiInstance::exit_initialization_mode(&mut a).expect("exit");
    let t = step(&mut a, 0.0, 2995, 0.1);
    let saved = a.get_fmu_state().expect("get state");
    let bytes = a.serialize_fmu_state(&saved).expect("serialize");
    let north: Vec<u32> = (1..=4).map(|i| vr(&import, &format!("uav[{i}].north"))).collect();
    step(&mut a, t, 100, 0.1);
    let mut first = [0.0; 4];
    a.get_real(&north, &mut first).expect("get");

    let mut b = import.instantiate_cs("state-b", false, false).expect("instantiate");
    let restored = b.deserialize_fmu_state(&bytes).expect("deserialize");
    b.set_fmu_state(&restored).ok().expect("set state");
    step(&mut b, t, 100, 0.1);
    let mut second = [0.0; 4];
    b.get_real(&north, &mut second).expect("get");
    assert_eq!(first, second, "bit-identical across the loss at 300 s");
}

/// MovingTarget through the same importer: its modelDescription is its table, it steps, and a
/// state round trip through bytes continues exactly (closed-form positions: the position at t
/// is the same whichever way t was reached).
#[test]
fn moving_target_through_the_importer() {
    use moving_target::MovingTarget;
    use moving_target::fmu::WaypointSlots;
    let _ = log::set_logger(&CAPTURE).map(|()| log::set_max_level(log::LevelFilter::Trace));
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target").join("fmu").join("MovingTarget.fmu");
    let import = fmi::import::from_path::<Fmi2Import>(&path).expect("import MovingTarget.fmu");
    let md = import.model_description();
    assert_eq!(md.guid, guid_of::<MovingTarget>(WaypointSlots(8)));
    assert_eq!(md.model_variables.variables.len(), Table::<MovingTarget>::of(WaypointSlots(8)).count() as usize);
    let mut inst = import.instantiate_cs("target", false, true).expect("instantiate");
    inst.set_integer(&[vr(&import, "motion")], &[2]).expect("circle");
    inst.set_real(&[vr(&import, "radius"), vr(&import, "speed")], &[50.0, 5.0]).expect("radius, speed");
    FmiInstance::enter_initialization_mode(&mut inst, None, 0.0, None).expect("init");
    FmiInstance::exit_initialization_mode(&mut inst).expect("exit init");
    let t = step(&mut inst, 0.0, 100, 0.1);
    let saved = inst.get_fmu_state().expect("get state");
    let bytes = inst.serialize_fmu_state(&saved).expect("serialize");
    step(&mut inst, t, 57, 0.1);
    let (n, e) = (vr(&import, "north"), vr(&import, "east"));
    let mut first = [0.0; 2];
    inst.get_real(&[n, e], &mut first).expect("get");
    // Clockwise circle from the origin on course 0: centre (0, 50), angle 5/50 t.
    let chi = 0.1 * (t + 5.7);
    assert!(
        (first[0] - 50.0 * chi.sin()).abs() < 1e-9 && (first[1] - 50.0 * (1.0 - chi.cos())).abs() < 1e-9,
        "{first:?}"
    );
    let mut other = import.instantiate_cs("target-2", false, false).expect("instantiate");
    let restored = other.deserialize_fmu_state(&bytes).expect("deserialize");
    other.set_fmu_state(&restored).ok().expect("set state");
    step(&mut other, t, 57, 0.1);
    let mut second = [0.0; 2];
    other.get_real(&[n, e], &mut second).expect("get");
    assert_eq!(first, second);
}
