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

/// `value` is the number docs/six_dof.md prints as `doc`: within half a unit of its last printed
/// digit, the rounding the document applied. The design is deterministic (no seed, no
/// iteration-count dependence beyond the trim's 1e-15 residual), so no other margin is needed.
fn assert_documented(name: &str, value: f64, doc: &str) {
    let quoted: f64 = doc.parse().expect("a number");
    let decimals = doc.split('.').nth(1).map_or(0, str::len);
    let half_unit = 0.5 * 10f64.powi(-(decimals as i32));
    // 1e-12 relative: the quoted decimal itself is not exactly representable.
    assert!(
        (value - quoted).abs() <= half_unit + 1e-12 * quoted.abs(),
        "{name} = {value}, docs/six_dof.md says {doc} (+-{half_unit})"
    );
}

/// docs/six_dof.md's trim, transfer-function and gain tables (release build, V0 = 12 m/s): every
/// printed number, to the digits printed, and every design rule of the autopilot table applied
/// to the printed transfer functions (to rounding, 1e-12 relative: the rules are closed formulas).
#[test]
fn design_matches_docs_six_dof_md() {
    let ac = SixDofAircraft::zagi(V0).expect("trim");
    let (t, tf, g) = (&ac.autopilot.trim, &ac.transfer_functions, &ac.autopilot.gains);
    // "alpha* = theta* = 0.17999 rad (10.3 deg), delta_e* = -0.38575 rad, delta_t* = 0.92854,
    // beta* = delta_a* = 0; residual 1.2e-15 (required < 1e-8)".
    assert_documented("alpha*", t.alpha, "0.17999");
    assert_documented("alpha* (deg)", t.alpha.to_degrees(), "10.3");
    assert_eq!(t.theta, t.alpha, "level flight: theta* = alpha*");
    assert_documented("delta_e*", t.deflections.elevator, "-0.38575");
    assert_documented("delta_t*", t.deflections.throttle, "0.92854");
    // beta* and delta_a* are zero by symmetry; Gauss-Newton leaves them at rounding level
    // (measured 5e-27, 8e-28), far below the 1e-8 residual the trim is required to reach.
    assert!(t.beta.abs() < 1e-8 && t.deflections.aileron.abs() < 1e-8, "{t:?}");
    assert!(t.residual < 1e-8, "trim residual {}", t.residual);
    for (name, value, doc) in [
        ("a_phi1", tf.a_phi1, "5.578"),
        ("a_phi2", tf.a_phi2, "49.31"),
        ("a_theta1", tf.a_theta1, "2.608"),
        ("a_theta2", tf.a_theta2, "76.91"),
        ("a_theta3", tf.a_theta3, "-44.10"),
        ("a_V1", tf.a_v1, "0.7267"),
        ("a_V2", tf.a_v2, "9.481"),
        ("n_beta", tf.n_beta, "0.6764"),
        ("n_r", tf.n_r, "-0.04357"),
        ("roll k_d", g.kd_roll, "0.1335"),
        ("roll omega", g.omega_roll, "8.60"),
        ("course k_p", g.kp_course, "2.105"),
        ("course k_i", g.ki_course, "0.905"),
        ("course omega", g.omega_course, "0.860"),
        ("pitch k_d", g.kd_pitch, "-0.3529"),
        ("pitch omega", g.omega_pitch, "12.85"),
        ("pitch K_DC", g.pitch_dc_gain, "0.534"),
        ("altitude k_p", g.kp_altitude, "0.2673"),
        ("altitude k_i", g.ki_altitude, "0.1145"),
        ("altitude omega", g.omega_altitude, "0.857"),
        ("airspeed k_p", g.kp_airspeed, "0.1343"),
        ("airspeed k_i", g.ki_airspeed, "0.1055"),
        ("k_beta", g.k_sideslip, "0.625"),
        ("k_r", g.k_yaw_rate, "-0.750"),
    ] {
        assert_documented(name, value, doc);
    }
    // The design rules of the table, from its design choices (zeta 0.707 or 1, W_chi 10, W_h 15,
    // omega_V 1 rad/s, delta_a^max 30 deg / e_phi^max 20 deg, delta_e^max 20 deg / e_theta^max 10 deg).
    let same = |name: &str, value: f64, rule: f64| {
        assert!((value - rule).abs() <= 1e-12 * rule.abs(), "{name}: {value} vs design rule {rule}");
    };
    let (vg, gravity) = (V0, super::aircraft::kinematic::GRAVITY);
    assert_eq!((g.kp_roll, g.kp_pitch), (1.5, -2.0), "k_p = delta^max / e^max (sign of a_theta3)");
    same("roll omega", g.omega_roll, (tf.a_phi2 * g.kp_roll).sqrt());
    same("roll k_d", g.kd_roll, (2.0 * 0.707 * g.omega_roll - tf.a_phi1) / tf.a_phi2);
    same("course omega", g.omega_course, g.omega_roll / 10.0);
    same("course k_p", g.kp_course, 2.0 * g.omega_course * vg / gravity);
    same("course k_i", g.ki_course, g.omega_course.powi(2) * vg / gravity);
    same("pitch omega", g.omega_pitch, (tf.a_theta2 + g.kp_pitch * tf.a_theta3).sqrt());
    same("pitch k_d", g.kd_pitch, (2.0 * 0.707 * g.omega_pitch - tf.a_theta1) / tf.a_theta3);
    same("pitch K_DC", g.pitch_dc_gain, g.kp_pitch * tf.a_theta3 / (tf.a_theta2 + g.kp_pitch * tf.a_theta3));
    same("altitude omega", g.omega_altitude, g.omega_pitch / 15.0);
    same("altitude k_i", g.ki_altitude, g.omega_altitude.powi(2) / (g.pitch_dc_gain * V0));
    same("altitude k_p", g.kp_altitude, 2.0 * g.omega_altitude / (g.pitch_dc_gain * V0));
    same("airspeed k_i", g.ki_airspeed, 1.0 / tf.a_v2);
    same("airspeed k_p", g.kp_airspeed, (2.0 - tf.a_v1) / tf.a_v2);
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
    // docs/six_dof.md reports the measured peaks (deterministic run): 0.011 m/s and 0.010 m.
    assert_documented("level flight max |V - V0|", dv, "0.011");
    assert_documented("level flight max |h - 100|", dh, "0.0095");
}

/// The closed loop linearised at trim is stable, with the slowest mode decaying at 0.443 1/s
/// (time constant 2.3 s, docs/six_dof.md); we require > 0.1 1/s so that every loop settles well
/// within the formation's time scales (tens of seconds).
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
    assert_documented("slowest closed-loop mode", m[0].re, "-0.443");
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
        // Without the augmentation (k_beta = k_r = 0) the nose diverges from the course.
        let mut bare = ac.clone();
        (bare.autopilot.gains.k_sideslip, bare.autopilot.gains.k_yaw_rate) = (0.0, 0.0);
        let diverging = -stability_margin(&bare);
        eprintln!(
            "C_n_beta {c_n_beta}: n_beta {:.4} 1/s^2, margin {margin:.4} 1/s, unaugmented eigenvalue {diverging:+.4} 1/s",
            ac.transfer_functions.n_beta
        );
        assert!(ac.transfer_functions.n_beta < 0.0 && margin < 0.0);
        // docs/six_dof.md: "n_beta = -0.188 and -0.031 1/s^2", "closed-loop eigenvalue +0.437 1/s
        // with -0.0004, +0.187 with +0.0004", "best margins -0.278 and -0.140 1/s".
        let (n_beta, eigenvalue, best) =
            if c_n_beta < 0.0 { ("-0.188", "0.437", "-0.278") } else { ("-0.031", "0.187", "-0.140") };
        assert_documented("n_beta", ac.transfer_functions.n_beta, n_beta);
        assert_documented("unaugmented eigenvalue", diverging, eigenvalue);
        assert_documented("best margin", margin, best);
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

/// Settling (2 % band), overshoot and the absence of a sustained error, checked against
/// docs/six_dof.md.
///
/// - Settling time: the last sample outside the 2 % band, a multiple of H; it must be the
///   documented sample (within H/2; the continuous crossing lies within H after it).
/// - Overshoot: the largest sampled excursion past the target, documented to 0.01 %; it must agree
///   within half that unit. Sampling cannot move it further: between samples the peak of a smooth
///   response exceeds the sampled one by at most max|e''| H^2 / 8, < 1e-5 of the step for these
///   loops (|e''| <= omega^2 |step| with omega <= 0.86 rad/s for course and altitude; the airspeed
///   loop's 1 rad/s gives the same order).
/// - Tail: after settling the error decays at least at the slowest closed-loop rate
///   sigma = 0.443 1/s (`closed_loop_is_stable`), so over the last 30 s it is below
///   0.02 |step| exp(-sigma (t_end - 30 - ts)) (< 1e-14 |step| for every step here), i.e. at the
///   rounding floor; measured <= 4.5e-13 |step| (airspeed). We require 1e-10 |step| on top of the
///   exponential: 200 times the floor, and 1e7 times tighter than the 0.2 % this used to allow.
fn check_step(name: &str, samples: &[(f64, f64)], step: f64, documented_ts: &str, documented_overshoot: &str) {
    const SLOWEST_MODE: f64 = 0.443;
    let ts = settling_time(samples, 0.02 * step.abs());
    let t_end = samples.last().unwrap().0;
    let tail = samples.iter().filter(|(t, _)| *t > t_end - 30.0).map(|(_, e)| e.abs()).fold(0.0, f64::max);
    let overshoot = samples.iter().map(|(_, e)| -e * step.signum()).fold(0.0, f64::max) / step.abs();
    let tail_bound = step.abs() * (0.02 * (-SLOWEST_MODE * (t_end - 30.0 - ts)).exp() + 1e-10);
    eprintln!(
        "{name}: 2% settling time {ts:.2} s, overshoot {:.4} %, tail |e| {tail:.2e} (bound {tail_bound:.2e})",
        100.0 * overshoot
    );
    assert!(ts < t_end - 30.0, "{name} does not settle");
    assert!(tail < tail_bound, "{name}: sustained error {tail}");
    let doc_ts: f64 = documented_ts.parse().expect("seconds");
    assert!((ts - doc_ts).abs() <= 0.5 * H, "{name}: settling time {ts} s, docs/six_dof.md says {documented_ts} s");
    assert_documented(&format!("{name} overshoot (%)"), 100.0 * overshoot, documented_overshoot);
}

#[test]
fn course_step_settles() {
    let step = std::f64::consts::FRAC_PI_2;
    let s = step_response(level(step), |k| wrap(step - k.course), 120.0);
    check_step("course +90 deg", &s, step, "13.41", "11.08");
}

#[test]
fn altitude_step_settles() {
    let step = 10.0;
    let cmd = Commands { altitude: 100.0 + step, ..level(0.0) };
    let s = step_response(cmd, |k| 100.0 + step - k.altitude, 120.0);
    check_step("altitude +10 m", &s, step, "8.79", "2.14");
}

#[test]
fn airspeed_step_settles() {
    for (name, step, ts, overshoot) in
        [("airspeed +1 m/s", 1.0, "2.51", "1.31"), ("airspeed -1 m/s", -1.0, "4.66", "20.63")]
    {
        let cmd = Commands { airspeed: V0 + step, ..level(0.0) };
        let s = step_response(cmd, |k| V0 + step - k.airspeed, 120.0);
        check_step(name, &s, step, ts, overshoot);
    }
}

/// Steady orbit under the vector field (model.md section 4) with the course-rate feed-forward,
/// from 300 s to 600 s: radius rho, airspeed V0 and altitude h_c, to far better than the 2 % the
/// specification asks for.
///
/// Why and how well. A steady orbit of the closed loop is a relative equilibrium: the aircraft,
/// autopilot and vector field are invariant under rotation about the vertical through the
/// target, so the aircraft flies a circle about it, where the course is tangent, chi = phi + pi/2.
/// The course integrator is stationary only if e_chi = 0, i.e. atan(k_orbit (d - rho) / rho) = 0:
/// d = rho exactly; likewise the airspeed and altitude integrators pin V = V0 and h = h_c.
/// What is left:
/// - the transient from the start 250 m out, which decays at least at the slowest closed-loop rate
///   0.443 1/s and the vector field's V k_orbit / rho = 0.48 1/s: after 300 s, e^-130 of it;
/// - RK4: the only motion in steady orbit is the rotation at omega = V0 / rho = 0.12 1/s, so the
///   discrete relative equilibrium differs from the exact one by the global-error scale
///   (omega H)^4 = 2.1e-12 relative: rho (omega H)^4 = 2.1e-10 m, V0 (omega H)^4 = 2.5e-11 m/s,
///   h_c (omega H)^4 = 2.1e-10 m;
/// - rounding: measured max |d - rho| 9.3e-12 m, |V - V0| 1.9e-12 m/s, |h - h_c| 1.6e-12 m.
///
/// Bounds: 5 times the RK4 scale: 1e-9 m, 1e-10 m/s, 1e-9 m.
#[test]
fn steady_orbit_holds_rho_v0_and_altitude() {
    use super::guidance::orbit_commands;
    use super::params::FormationParams;
    use super::phase::orbit_position;
    let p = FormationParams::defaults(1);
    let ac = SixDofAircraft::zagi(V0).expect("trim");
    let wind = Wind::default();
    let x0 = ac.initial_state(&start(), V0, &wind);
    let cmd = |_: f64, k: &Kinematics| {
        let orbit = orbit_position(k.north, k.east, (0.0, 0.0));
        orbit_commands(&p, &orbit, k, V0, (0.0, 0.0), &wind, SixDofAircraft::STEERING).commands
    };
    let (mut dr, mut dv, mut dh): (f64, f64, f64) = (0.0, 0.0, 0.0);
    fly(&ac, x0, wind, 600.0, cmd, |t, _, k| {
        if t > 300.0 {
            dr = dr.max((k.north.hypot(k.east) - p.rho).abs());
            dv = dv.max((k.airspeed - V0).abs());
            dh = dh.max((k.altitude - p.altitude_cmd).abs());
        }
    });
    let rk4 = ((V0 / p.rho) * H).powi(4);
    eprintln!("orbit: max |d - rho| {dr:.2e} m, |V - V0| {dv:.2e} m/s, |h - h_c| {dh:.2e} m; RK4 scale {rk4:.2e}");
    assert!(dr < 5.0 * rk4 * p.rho, "radius error {dr} m");
    assert!(dv < 5.0 * rk4 * V0, "airspeed error {dv} m/s");
    assert!(dh < 5.0 * rk4 * p.altitude_cmd, "altitude error {dh} m");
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
    run_sampling(params, t_end, &[], |_| 0.0).0
}

/// The same, recording `measure` at the communication points `marks`.
fn run_sampling(
    params: FormationParams,
    t_end: f64,
    marks: &[f64],
    measure: impl Fn(&Simulation) -> f64,
) -> (Simulation, Vec<f64>) {
    let mut sim = Simulation::new(params, Environment::default(), 0.0).expect("simulation");
    let mut recorded = Vec::new();
    let mut t = 0.0;
    while t < t_end {
        t = (t + 1.0).min(t_end);
        sim.advance(t, Environment::default());
        if marks.contains(&t) {
            recorded.push(measure(&sim));
        }
    }
    (sim, recorded)
}

fn survivors(sim: &Simulation) -> Vec<f64> {
    sim.outputs().uavs.iter().filter(|u| u.alive).map(|u| u.aircraft.motion.airspeed).collect()
}

fn max_speed_error(sim: &Simulation, v: f64) -> f64 {
    survivors(sim).iter().map(|s| (s - v).abs()).fold(0.0, f64::max)
}

fn max_phase_error(sim: &Simulation) -> f64 {
    sim.outputs().max_error()
}

/// sigma = v_f (2/pi) k_theta / rho (docs/derivation.md section 3): the unit of the linearized
/// phase dynamics, 0.0637 1/s for the defaults.
fn sigma(p: &FormationParams) -> f64 {
    p.v_f * std::f64::consts::FRAC_2_PI * p.k_theta / p.rho
}

/// The formation's tolerances come from its linear decay (docs/derivation.md section 3). The
/// idealized phase model decays at rate lambda sigma (lambda the slowest eigenvalue of the link
/// Laplacian); the aircraft's lags and the radius dynamics change that slightly: measured
/// 0.893 sigma after the loss (6-DOF, 500-800 s), 0.93 sigma kinematic, 1.01 times
/// (2 - sqrt 2) sigma without a loss. We require at least RATE_MARGIN = 0.8 of the idealized
/// rate between two times in the linear regime, i.e. e(t2) <= e(t1) exp(-0.8 lambda sigma (t2 - t1)):
/// twice the largest measured slowdown.
const RATE_MARGIN: f64 = 0.8;

/// The rounding floor of the 6-DOF formation in steady state: the survivors' airspeeds jitter by
/// 0.9e-12..2.6e-12 m/s about V* (measured every 300 s from 900 s to 3600 s, no trend), some
/// thousand ulps of 12 m/s (the kinematic formation's floor is 3e-14). The exact equilibrium itself
/// carries no RK4 bias: all survivors fly the same speed V* (equal interactions, whose sum is
/// fixed), so each is a rotated copy of the others and the step size only changes how fast the
/// rigid pattern rotates. FLOOR = 1e-10 m/s leaves a margin of 40 over the largest jitter seen.
const FLOOR: f64 = 1e-10;

/// No loss: the errors decay at the slowest rate of the 4-agent chain, (2 - sqrt 2) sigma =
/// 0.0373 1/s (measured 0.0378 1/s from 600 s to 900 s; the first ~400 s are nonlinear: errors up
/// to pi and a saturated atan). From the error at 600 s (9.5e-8 rad) that allows
/// 9.5e-8 exp(-0.8 0.0373 300) = 1.2e-11 rad at 900 s; measured 1.1e-12 rad (README: "errors fall
/// to 1e-12 rad").
#[test]
fn formation_without_loss_converges() {
    let p = six_dof_params(AdaptationMode::Off, 0);
    let rate = (2.0 - std::f64::consts::SQRT_2) * sigma(&p);
    let (sim, e) = run_sampling(p, 900.0, &[600.0, 900.0], max_phase_error);
    let o = sim.outputs();
    let bound = e[0] * (-RATE_MARGIN * rate * 300.0).exp();
    eprintln!(
        "no loss: max |error| {:.2e} at 600 s, {:.2e} at 900 s (bound {bound:.2e}; observed rate {:.4} 1/s vs {rate:.4}); \
         speeds {:.4?}, radii {:.3?}",
        e[0],
        e[1],
        (e[0] / e[1]).ln() / 300.0,
        survivors(&sim),
        o.uavs.iter().map(|u| u.radius).collect::<Vec<_>>()
    );
    assert!(e[0] < 1e-6, "600 s is in the linear regime: {}", e[0]);
    assert!(e[1] < bound, "errors at 900 s: {} rad, linear decay allows {bound}", e[1]);
}

/// Analytic post-loss speed (docs/derivation.md): every survivor settles at the interaction
/// x* = (D3 - D2) / 3, so V* = V0 + v_f (2/pi) atan(k_theta (D3 - D2) / 3) = 11.5432088567 m/s.
/// The airspeed loop has integral action, so the survivors' airspeeds equal their commands in
/// steady state.
///
/// Tolerance: the 3-agent chain's slowest rate is sigma (Laplacian eigenvalues 1 and 3): from
/// 500 s (7.0e-4 m/s off, after the saturated transient) to 800 s the deviation must fall by
/// exp(-0.8 sigma 300 s) at least (measured: 0.893 sigma, to 2.6e-11 m/s); at 900 s the
/// exponential leaves < 1e-13 m/s and the speeds sit at the rounding floor: FLOOR = 1e-10 m/s
/// (measured 2.6e-12 m/s; the 0.05 m/s this used to allow is the acceptance criterion).
#[test]
fn formation_after_loss_settles_at_analytic_speed() {
    let p = six_dof_params(AdaptationMode::Off, 3);
    let d = p.pattern.clone();
    let v_star = p.v0 + p.v_f * std::f64::consts::FRAC_2_PI * (p.k_theta * (d[2] - d[1]) / 3.0).atan();
    assert!((v_star - 11.5432088567).abs() < 1e-10, "{v_star}");
    let rate = sigma(&p);
    let (sim, dev) = run_sampling(p, 900.0, &[500.0, 800.0], |s| max_speed_error(s, v_star));
    let v = survivors(&sim);
    let bound = dev[0] * (-RATE_MARGIN * rate * 300.0).exp();
    eprintln!(
        "loss of UAV 3, no adaptation: survivors {v:.13?} vs V* = {v_star:.13}; deviation {:.2e} at 500 s, \
         {:.2e} at 800 s (bound {bound:.2e}, observed rate {:.4} 1/s vs sigma {rate:.4})",
        dev[0],
        dev[1],
        (dev[0] / dev[1]).ln() / 300.0
    );
    assert_eq!(v.len(), 3);
    assert!(dev[0] < 1e-2, "500 s is past the saturated transient: {}", dev[0]);
    assert!(dev[1] < bound, "deviation at 800 s {} m/s, linear decay allows {bound}", dev[1]);
    assert!(v.iter().all(|s| (s - v_star).abs() < FLOOR), "{v:?}");
}

/// With adaptation after the loss, the survivors return to V0 = 12 m/s. With tau_p a_s = 0.0637
/// 1/s (= sigma for the defaults) the linearized system of 2 shifts and 4 copies has eigenvalues
/// -4, -2, -1, -1 (times sigma) and two zeros along which every error vanishes
/// (docs/derivation.md section 3), so the speeds converge at least at sigma: from 450 s
/// (3.5e-5 m/s off) to 650 s the deviation must fall by exp(-0.8 sigma 200 s) (measured: sigma
/// itself, to 1.0e-10 m/s); at 900 s the speeds are at the rounding floor (measured 2.6e-12 m/s).
#[test]
fn formation_with_adaptation_returns_to_v0() {
    let p = six_dof_params(AdaptationMode::AfterLoss, 3);
    let rate = sigma(&p);
    let (sim, dev) = run_sampling(p, 900.0, &[450.0, 650.0], |s| max_speed_error(s, 12.0));
    let v = survivors(&sim);
    let bound = dev[0] * (-RATE_MARGIN * rate * 200.0).exp();
    eprintln!(
        "loss of UAV 3, adaptation after loss: survivors {v:.13?}; deviation {:.2e} at 450 s, {:.2e} at 650 s \
         (bound {bound:.2e}, observed rate {:.4} 1/s)",
        dev[0],
        dev[1],
        (dev[0] / dev[1]).ln() / 200.0
    );
    assert!(dev[0] < 1e-3, "450 s is in the linear regime: {}", dev[0]);
    assert!(dev[1] < bound, "deviation at 650 s {} m/s, linear decay allows {bound}", dev[1]);
    assert!(v.iter().all(|s| (s - 12.0).abs() < FLOOR), "{v:?}");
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
