//! Tests of the 6-DOF aircraft under its autopilot (single UAV) and of the formation flown by it.

use super::aircraft::six_dof::{SixDofAircraft, SixDofState};
use super::aircraft::{Aircraft, Commands, GustNoise, Kinematics, Wind};
use super::angles::wrap;
use super::integrator::rk4_step;
use super::params::InitialCondition;

const V0: f64 = 12.0;
const H: f64 = 0.01;

fn start() -> InitialCondition {
    InitialCondition { north: -250.0, east: 0.0, altitude: 100.0, course: 0.0 }
}

fn level(course: f64) -> Commands {
    Commands::level(V0, course, 100.0)
}

/// Flies one aircraft for `t_end` s at step H; `cmd` gives the commands from time and
/// kinematics (held over each step, as the formation does); `each` sees every step's end.
fn fly(
    ac: &SixDofAircraft,
    mut x: SixDofState,
    wind: Wind,
    t_end: f64,
    cmd: impl Fn(f64, &Kinematics) -> Commands,
    mut each: impl FnMut(f64, &SixDofState, &Kinematics),
) -> SixDofState {
    let steps = (t_end / H).round() as usize;
    for k in 0..steps {
        let t = k as f64 * H;
        x = rk4_step(&x, H, |s| {
            let kin = ac.kinematics(s, &wind);
            ac.derivative(s, &cmd(t, &kin), &wind, &GustNoise::ZERO)
        });
        each(t + H, &x, &ac.kinematics(&x, &wind));
    }
    x
}

/// Last time |e(t)| left `band` (0 if never): the settling time of a recorded error.
fn settling_time(samples: &[(f64, f64)], band: f64) -> f64 {
    samples.iter().rev().find(|(_, e)| e.abs() > band).map_or(0.0, |(t, _)| *t)
}

/// The autopilot's gains and trim, printed for docs/six_dof.md.
#[test]
fn print_design() {
    let ac = SixDofAircraft::zagi(V0).expect("trim");
    eprintln!("trim {:#?}", ac.autopilot.trim);
    eprintln!("transfer functions {:#?}", ac.transfer_functions);
    eprintln!("gains {:#?}", ac.autopilot.gains);
}

/// 120 s of level flight at V0 = 12 m/s and 100 m, in a steady 3.6 m/s wind: within
/// 0.1 m/s and 0.5 m (the bounds). The trimmed start is an exact equilibrium of the
/// closed loop, so without a disturbance only rounding would remain; to make the test
/// say something about the autopilot, the aircraft starts with a body-rate kick
/// (p, q, r) = (0.1, 0.05, 0.05) rad/s and the bounds must hold over the whole 120 s.
#[test]
fn level_flight_holds_v0_and_altitude() {
    let ac = SixDofAircraft::zagi(V0).expect("trim");
    let wind = Wind { north: 2.0, east: -3.0, down: 0.0 };
    let mut x0 = ac.initial_state(&start(), V0, &wind);
    let k0 = ac.kinematics(&x0, &wind);
    assert!((k0.course - 0.0).abs() < 1e-12, "starts on its course in the wind");
    assert!((k0.airspeed - V0).abs() < 1e-12);
    // The trim residual of the full closed loop: every acceleration and integrator rate is zero.
    let d = ac.derivative(&x0, &level(0.0), &wind, &GustNoise::ZERO);
    let residual = d.body.velocity.norm() + d.body.rates.norm() + d.body.position.z.abs();
    assert!(residual < 1e-8, "closed-loop trim residual {residual}");
    x0.body.rates = nalgebra::Vector3::new(0.1, 0.05, 0.05);
    let (mut dv, mut dh): (f64, f64) = (0.0, 0.0);
    fly(
        &ac,
        x0,
        wind,
        120.0,
        |_, _| level(0.0),
        |_, _, k| {
            dv = dv.max((k.airspeed - V0).abs());
            dh = dh.max((k.altitude - 100.0).abs());
        },
    );
    eprintln!("level flight: max |V - V0| = {dv:.4} m/s, max |h - 100| = {dh:.4} m");
    assert!(dv < 0.1 && dh < 0.5, "dv {dv} dh {dh}");
}

/// The closed loop linearised at trim is stable, with the slowest mode decaying at 0.44 1/s
/// (time constant 2.3 s); we require > 0.1 1/s so that every loop settles well within the
/// formation's time scales (tens of seconds).
#[test]
fn closed_loop_is_stable() {
    use super::aircraft::six_dof::linearization::{closed_loop_modes, stability_margin};
    let ac = SixDofAircraft::zagi(V0).expect("trim");
    let mut m = closed_loop_modes(&ac);
    m.sort_by(|a, b| b.re.total_cmp(&a.re));
    eprintln!(
        "augmentation k_beta {:.4} k_r {:.4}; closed-loop modes {m:.4?}",
        ac.autopilot.gains.k_sideslip, ac.autopilot.gains.k_yaw_rate
    );
    assert!(stability_margin(&ac) > 0.1, "{m:?}");
}

/// Why airframe.rs departs from table E.1: with either published C_n_beta (+-0.00040) the
/// wings-level directional stiffness n_beta is negative and the best augmentation within
/// |k| <= 4 leaves an unstable closed-loop mode (margin < 0).
#[test]
fn published_c_n_beta_cannot_be_flown() {
    use super::aircraft::six_dof::airframe::Airframe;
    use super::aircraft::six_dof::gains::AutopilotDesign;
    use super::aircraft::six_dof::linearization::stability_margin;
    for c_n_beta in [-0.0004, 0.0004] {
        let a = Airframe { c_n_beta, ..Airframe::zagi() };
        let ac = SixDofAircraft::new(a, AutopilotDesign::default(), V0).expect("trim");
        let margin = stability_margin(&ac);
        eprintln!("C_n_beta {c_n_beta}: n_beta {:.4} 1/s^2, margin {margin:.4} 1/s", ac.transfer_functions.n_beta);
        assert!(ac.transfer_functions.n_beta < 0.0 && margin < 0.0);
    }
}

/// A step response: errors e(t) = target - y(t) sampled every step, from trimmed level flight.
fn step_response(cmd: Commands, measure: impl Fn(&Kinematics) -> f64, t_end: f64) -> Vec<(f64, f64)> {
    let ac = SixDofAircraft::zagi(V0).expect("trim");
    let wind = Wind::default();
    let x0 = ac.initial_state(&start(), V0, &wind);
    let mut samples = Vec::new();
    fly(&ac, x0, wind, t_end, |_, _| cmd, |t, _, k| samples.push((t, measure(k))));
    samples
}

/// Settling (2 % band) and absence of sustained oscillation. The closed loop's slowest mode
/// decays at sigma > 0.1 1/s (`closed_loop_is_stable`), so any oscillation left after the
/// settling time ts decays by at least exp(-sigma (t_end - 30 - ts)); over the last 30 s of the
/// run we require the error to stay below 0.2 % of the step (a tenth of the settling band), which
/// a sustained oscillation of any visible size would violate.
fn check_step(name: &str, samples: &[(f64, f64)], step: f64) -> f64 {
    let ts = settling_time(samples, 0.02 * step.abs());
    let t_end = samples.last().unwrap().0;
    let tail = samples.iter().filter(|(t, _)| *t > t_end - 30.0).map(|(_, e)| e.abs()).fold(0.0, f64::max);
    let overshoot = samples.iter().map(|(_, e)| -e * step.signum()).fold(0.0, f64::max) / step.abs();
    eprintln!("{name}: 2% settling time {ts:.1} s, overshoot {:.1} %, tail |e| {tail:.2e}", 100.0 * overshoot);
    assert!(ts < t_end - 30.0, "{name} does not settle");
    assert!(tail < 0.002 * step.abs(), "{name}: sustained error {tail}");
    ts
}

#[test]
fn course_step_settles() {
    let step = std::f64::consts::FRAC_PI_2;
    let s = step_response(level(step), |k| wrap(step - k.course), 120.0);
    let ts = check_step("course +90 deg", &s, step);
    assert!(ts < 40.0);
}

#[test]
fn altitude_step_settles() {
    let step = 10.0;
    let cmd = Commands { altitude: 100.0 + step, ..level(0.0) };
    let s = step_response(cmd, |k| 100.0 + step - k.altitude, 120.0);
    let ts = check_step("altitude +10 m", &s, step);
    assert!(ts < 60.0);
}

#[test]
fn airspeed_step_settles() {
    for (name, step) in [("airspeed +1 m/s", 1.0), ("airspeed -1 m/s", -1.0)] {
        let cmd = Commands { airspeed: V0 + step, ..level(0.0) };
        let s = step_response(cmd, |k| V0 + step - k.airspeed, 120.0);
        let ts = check_step(name, &s, step);
        assert!(ts < 60.0);
    }
}

/// Steady orbit under the vector field (model.md section 4) with the course-rate feed-forward:
/// from 300 s to 600 s the radius stays within 2 % of rho = 100 m. The course integrator makes
/// the loop type 2 for the ramp chi_c(t), so the steady radius error should be far below that.
#[test]
fn steady_orbit_radius_within_two_percent() {
    use super::guidance::orbit_commands;
    use super::params::FormationParams;
    use super::phase::orbit_angle;
    let p = FormationParams::defaults(1);
    let ac = SixDofAircraft::zagi(V0).expect("trim");
    let wind = Wind::default();
    let x0 = ac.initial_state(&start(), V0, &wind);
    let cmd = |_: f64, k: &Kinematics| {
        let (phi, d) = orbit_angle(k.north, k.east, (0.0, 0.0));
        orbit_commands(&p, phi, d, k, V0, (0.0, 0.0), &wind).commands
    };
    let (mut lo, mut hi) = (f64::MAX, f64::MIN);
    let (mut dv, mut dh): (f64, f64) = (0.0, 0.0);
    fly(&ac, x0, wind, 600.0, cmd, |t, _, k| {
        if t > 300.0 {
            let d = k.north.hypot(k.east);
            lo = lo.min(d);
            hi = hi.max(d);
            dv = dv.max((k.airspeed - V0).abs());
            dh = dh.max((k.altitude - 100.0).abs());
        }
    });
    eprintln!("orbit: radius in [{lo:.3}, {hi:.3}] m, |V - V0| <= {dv:.4}, |h - 100| <= {dh:.4}");
    assert!((lo - p.rho).abs() < 0.02 * p.rho && (hi - p.rho).abs() < 0.02 * p.rho);
}

// ---- The formation flown by six_dof (model.md sections 6-7) ----

use super::environment::Environment;
use super::params::{AdaptationMode, FormationParams, UavModelKind};
use super::simulation::Simulation;

fn six_dof_params(adaptation: AdaptationMode, lost_uav: i32) -> FormationParams {
    FormationParams { adaptation, lost_uav, uav_model: UavModelKind::SixDof, ..FormationParams::defaults(4) }
}

/// Runs to `t_end` in 1 s communication steps (the default experiment's output interval).
fn run(params: FormationParams, t_end: f64) -> Simulation {
    let mut sim = Simulation::new(params, Environment::default(), 0.0).expect("simulation");
    let mut t = 0.0;
    while t < t_end {
        t = (t + 1.0).min(t_end);
        sim.advance(t, Environment::default());
    }
    sim
}

fn survivors(sim: &Simulation) -> Vec<f64> {
    sim.outputs().uavs.iter().filter(|u| u.alive).map(|u| u.aircraft.motion.airspeed).collect()
}

/// No loss: the three phase-shift errors fall below 1e-2 rad by 900 s (the bound; the
/// formation converges exponentially, so at 900 s they are far below it, see the printout).
#[test]
fn formation_without_loss_converges() {
    let sim = run(six_dof_params(AdaptationMode::Off, 0), 900.0);
    let o = sim.outputs();
    let errors: Vec<f64> = o.uavs.iter().map(|u| u.error_next).collect();
    eprintln!(
        "no loss: errors {errors:?}, speeds {:.4?}, radii {:.3?}",
        survivors(&sim),
        o.uavs.iter().map(|u| u.radius).collect::<Vec<_>>()
    );
    assert!(errors.iter().all(|e| e.abs() < 1e-2), "{errors:?}");
}

/// Analytic post-loss speed (docs/derivation.md): every survivor settles at the interaction
/// x* = (D3 - D2) / 3, so V* = V0 + v_f (2/pi) atan(k_theta (D3 - D2) / 3) = 11.5432088567 m/s.
/// The airspeed loop has integral action, so the survivors' airspeeds equal their commands in
/// steady state; the 0.05 m/s bound is the issue's.
#[test]
fn formation_after_loss_settles_at_analytic_speed() {
    let p = six_dof_params(AdaptationMode::Off, 3);
    let d = p.pattern.clone();
    let v_star = p.v0 + p.v_f * std::f64::consts::FRAC_2_PI * (p.k_theta * (d[2] - d[1]) / 3.0).atan();
    assert!((v_star - 11.5432088567).abs() < 1e-9, "{v_star}");
    let sim = run(p, 900.0);
    let v = survivors(&sim);
    eprintln!("loss of UAV 3, no adaptation: survivors {v:.4?} vs V* = {v_star:.10}");
    assert_eq!(v.len(), 3);
    assert!(v.iter().all(|s| (s - v_star).abs() < 0.05), "{v:?}");
}

/// With adaptation after the loss, the survivors return to V0 = 12 m/s (within 0.05 m/s).
#[test]
fn formation_with_adaptation_returns_to_v0() {
    let sim = run(six_dof_params(AdaptationMode::AfterLoss, 3), 900.0);
    let v = survivors(&sim);
    eprintln!("loss of UAV 3, adaptation after loss: survivors {v:.4?}");
    assert!(v.iter().all(|s| (s - 12.0).abs() < 0.05), "{v:?}");
}

/// Wall time of the default experiment (900 s, 4 UAVs, six_dof, loss of UAV 3 at 300 s with
/// adaptation), printed, not asserted: `cargo test -p uav_formation --release
/// six_dof_default_experiment_wall_time -- --ignored --nocapture`.
#[test]
#[ignore]
fn six_dof_default_experiment_wall_time() {
    let p = FormationParams::defaults(4);
    assert_eq!(p.uav_model, UavModelKind::SixDof, "six_dof is the default");
    let t0 = std::time::Instant::now();
    let sim = run(p, 900.0);
    eprintln!(
        "900 s, 4 UAVs, six_dof: {:.2} s wall time; survivors {:.4?}",
        t0.elapsed().as_secs_f64(),
        survivors(&sim)
    );
}

/// Save/restore: a six_dof formation serialised (postcard) at 150 s and restored continues
/// bit-identically to the uninterrupted run (the autopilot integrators are in the state).
#[test]
fn six_dof_state_round_trips_through_serialization() {
    let p = six_dof_params(AdaptationMode::AfterLoss, 3);
    let mut a = run(p, 150.0);
    let bytes = postcard::to_allocvec(&a).expect("serialise");
    let mut b: Simulation = postcard::from_bytes(&bytes).expect("deserialise");
    assert_eq!(a, b);
    for t in [200.0, 350.0] {
        a.advance(t, Environment::default());
        b.advance(t, Environment::default());
    }
    assert_eq!(a, b);
}
