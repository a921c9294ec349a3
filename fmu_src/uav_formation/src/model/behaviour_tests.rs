//! Model-level behaviour of the formation (kinematic aircraft) that model.md and
//! docs/derivation.md promise: the orbit direction, tunable parameters changed mid-run, rings and
//! chains of other sizes and losses, a target away from the origin, vertical wind.
//!
//! Tolerances. Three sources, each stated where it is used:
//! - linear decay: near an equilibrium the phase errors decay at rate lambda sigma, with
//!   sigma = v_f (2/pi) k_theta / rho (times the atan slope 1 / (1 + (k_theta x*)^2) at a
//!   non-zero equilibrium interaction x*) and lambda the slowest non-zero eigenvalue of the link
//!   Laplacian (docs/derivation.md section 3); the aircraft lags and radius dynamics move the
//!   measured rate by at most 11 % (six_dof_tests.rs), so a decay between two times in the
//!   linear regime is required at RATE_MARGIN = 0.8 of it;
//! - the rounding floor once the exponential is spent: FLOOR for runs without adaptation,
//!   ADAPTING_FLOOR with it;
//! - RK4 where a closed-form trajectory exists (altitude, vertical wind).

use super::environment::Environment;
use super::params::{AdaptationMode, FormationParams, Topology, UavModelKind};
use super::simulation::Simulation;
use std::f64::consts::{FRAC_2_PI, FRAC_PI_2, PI, TAU};

const RATE_MARGIN: f64 = 0.8;

/// Steady-state jitter of the kinematic formation without adaptation: speeds within 5.7e-13 m/s
/// of the equilibrium (the 5-ring; 2.2e-13 for the paper's chain, measured every 300 s up to
/// 3600 s after a loss) and errors within 4.3e-14 rad (N = 2, every 50 s); 1e-11 is 18 times the
/// largest.
const FLOOR: f64 = 1e-11;

/// With adaptation the copies have a neutral family (every error zero, two zero eigenvalues),
/// along which rounding wanders: speeds settle within 3.4e-12 m/s of V0 (measured, tau_p 0.1 and
/// 0.2, tanh and atan); 1e-10 is 30 times that.
const ADAPTING_FLOOR: f64 = 1e-10;

/// Internal step and the steady orbit's RK4 scale: the only motion in steady orbit is the
/// rotation at omega = V / rho, so the discrete orbit's radius differs from rho by about
/// rho (omega h)^4 (2.1e-10 m at 12 m/s): bound 5 times that.
fn radius_bound(p: &FormationParams, airspeed: f64) -> f64 {
    5.0 * p.rho * (airspeed / p.rho * p.step_size).powi(4)
}

fn sigma(p: &FormationParams) -> f64 {
    p.v_f * FRAC_2_PI * p.k_theta / p.rho
}

fn kinematic(n: usize) -> FormationParams {
    FormationParams {
        adaptation: AdaptationMode::Off,
        lost_uav: 0,
        uav_model: UavModelKind::Kinematic,
        ..FormationParams::defaults(n)
    }
}

fn start(p: FormationParams) -> Simulation {
    Simulation::new(p, Environment::default(), 0.0).expect("simulation")
}

/// Advances in 0.5 s communication steps to `t_end` under `env`.
fn advance(sim: &mut Simulation, t_end: f64, env: Environment) {
    while sim.time() < t_end {
        let t = (sim.time() + 0.5).min(t_end);
        sim.advance(t, env);
    }
}

fn run(p: FormationParams, t_end: f64) -> Simulation {
    let mut sim = start(p);
    advance(&mut sim, t_end, Environment::default());
    sim
}

/// docs/derivation.md: x* = (sum over links of (dp_head - dn_tail)) / N_alive,
/// V* = V0 + v_f (2/pi) atan(k_theta x*).
fn analytic_speed(p: &FormationParams, mismatch_sum: f64, alive: usize) -> f64 {
    p.v0 + p.v_f * FRAC_2_PI * (p.k_theta * mismatch_sum / alive as f64).atan()
}

fn speed_error(sim: &Simulation, v: f64) -> f64 {
    sim.outputs().uavs.iter().filter(|u| u.alive).map(|u| (u.aircraft.motion.airspeed - v).abs()).fold(0.0, f64::max)
}

fn max_error(sim: &Simulation) -> f64 {
    sim.outputs().max_error()
}

fn radius_error(sim: &Simulation, rho: f64) -> f64 {
    sim.outputs().uavs.iter().filter(|u| u.alive).map(|u| (u.radius - rho).abs()).fold(0.0, f64::max)
}

/// The decay between two measurements e1 (at t1) and e2 (t2 > t1) is at least RATE_MARGIN of the
/// linear `rate`.
fn assert_decays(what: &str, e1: f64, e2: f64, rate: f64, dt: f64) {
    let bound = e1 * (-RATE_MARGIN * rate * dt).exp();
    eprintln!(
        "{what}: {e1:.2e} -> {e2:.2e} in {dt} s (rate {:.4} 1/s, linear {rate:.4}, bound {bound:.2e})",
        (e1 / e2).ln() / dt
    );
    assert!(e2 < bound, "{what}: {e2} after {dt} s from {e1}; linear decay at {rate} 1/s allows {bound}");
}

/// UAVs on the orbit in index order, UAV i+1 ahead of UAV i by D_i (plus `offset[i]` rad),
/// flying along it in the direction lambda: the start from which a ring reaches its pattern
/// (from the default start line a 4-ring settles at equal errors pi/2, docs/derivation.md
/// section 4).
fn on_orbit(mut p: FormationParams, offset: &[f64]) -> FormationParams {
    let mut phi = 0.0;
    let lambda = p.lambda();
    for (i, init) in p.initial.iter_mut().enumerate() {
        let a = phi + offset[i];
        (init.north, init.east, init.course) = (p.rho * a.cos(), p.rho * a.sin(), a + lambda * FRAC_PI_2);
        phi += lambda * p.pattern[i];
    }
    p
}

// ---------------------------------------------------------------------------------------------
// Orbit direction

/// orbit_direction = -1: counter-clockwise seen from above, so every orbit angle decreases at
/// V0 / rho; the errors vanish and the radius is rho. And the run is the exact mirror image
/// (east -> -east) of the clockwise run from the mirrored start: the phase layer, the vector field
/// and the aircraft are all odd in (east, course, lambda), so the two runs agree to rounding.
#[test]
fn counter_clockwise_formation_is_the_mirror_image_of_the_clockwise_one() {
    let cw = kinematic(4);
    let mut ccw = FormationParams { orbit_direction: -1, ..cw.clone() };
    for init in &mut ccw.initial {
        (init.east, init.course) = (-init.east, -init.course);
    }
    let (mut a, mut b) = (start(cw.clone()), start(ccw.clone()));
    let mut worst_mirror: f64 = 0.0;
    let mut phases_before = Vec::new();
    for t in [300.0, 600.0, 899.0, 900.0] {
        advance(&mut a, t, Environment::default());
        advance(&mut b, t, Environment::default());
        for (u, v) in a.outputs().uavs.iter().zip(&b.outputs().uavs) {
            let (m, n) = (&u.aircraft.motion, &v.aircraft.motion);
            worst_mirror = worst_mirror
                .max((m.north - n.north).abs())
                .max((m.east + n.east).abs())
                .max((m.airspeed - n.airspeed).abs())
                .max((u.error_next - v.error_next).abs());
        }
        if t == 899.0 {
            phases_before = b.outputs().uavs.iter().map(|u| u.phase).collect();
        }
    }
    // Rounding differences (sin/cos of negated arguments, rem_euclid of negated angles) are a few
    // ulp per step and are damped by the stable formation: measured 2.9e-13.
    eprintln!("mirror: largest difference {worst_mirror:.2e}");
    assert!(worst_mirror < 1e-9, "counter-clockwise is not the mirror image: {worst_mirror}");
    // Errors at 900 s: the 4-chain decays at (2 - sqrt 2) sigma from ~1e-4 rad at 400 s
    // (kinematic, tests.rs) to 1e-4 exp(-0.8 0.0373 500) = 3e-11; measured 3.8e-13.
    let error_bound = 3e-11;
    assert!(max_error(&b) < error_bound, "errors {}", max_error(&b));
    let r_bound = radius_bound(&ccw, ccw.v0);
    let r = radius_error(&b, ccw.rho);
    assert!(r < r_bound, "radius off by {r} m");
    // Phases decrease at V0 / rho: over 1 s, -0.12 rad. The orbit rate is V / d: the speed is V0
    // to within the speed law's slope v_f (2/pi) k_theta = 6.4 m/s per rad times |xt| <= 2
    // errors, the radius is rho to within r_bound.
    let tol = 12.8 * error_bound / ccw.rho + ccw.v0 * r_bound / (ccw.rho * ccw.rho);
    for (u, before) in b.outputs().uavs.iter().zip(&phases_before) {
        let step = super::angles::wrap(u.phase - before);
        assert!((step + ccw.v0 / ccw.rho).abs() < tol, "phase step {step} rad in 1 s (tol {tol})");
    }
}

// ---------------------------------------------------------------------------------------------
// Tunable parameters changed mid-run (Simulation::retune)

/// A converged formation (no loss, 900 s) is a rigid pattern: every UAV is a rotated copy of
/// the others. A change of V0 acts on each alike, so the pattern stays (errors at the floor) and
/// the formation cruises at the new V0, on the same radius, at the new rate V0 / rho. The
/// airspeed lag (1 s) and the vector field (0.48 1/s) are spent after 100 s (e^-48).
#[test]
fn retuned_v0_is_the_new_cruise_speed() {
    let mut sim = run(kinematic(4), 900.0);
    let p = FormationParams { v0: 13.0, ..sim.params().clone() };
    sim.retune(p.clone());
    advance(&mut sim, 1000.0, Environment::default());
    let before: Vec<f64> = sim.outputs().uavs.iter().map(|u| u.phase).collect();
    advance(&mut sim, 1001.0, Environment::default());
    eprintln!(
        "V0 12 -> 13: speed error {:.2e}, errors {:.2e}, radius error {:.2e}",
        speed_error(&sim, 13.0),
        max_error(&sim),
        radius_error(&sim, p.rho)
    );
    assert!(speed_error(&sim, 13.0) < FLOOR, "speeds {}", speed_error(&sim, 13.0));
    assert!(max_error(&sim) < FLOOR);
    let r_bound = radius_bound(&p, 13.0);
    assert!(radius_error(&sim, p.rho) < r_bound);
    let tol = 12.8 * FLOOR / p.rho + 13.0 * r_bound / (p.rho * p.rho);
    for (u, b) in sim.outputs().uavs.iter().zip(&before) {
        assert!((super::angles::wrap(u.phase - b) - 0.13).abs() < tol, "orbit rate {}", u.phase - b);
    }
}

/// k_theta changed after the loss moves the post-loss equilibrium to
/// V* = V0 + v_f (2/pi) atan(k_theta' x*), 11.18 m/s for k_theta' = 10. The equilibrium
/// interaction x* = (D3 - D2)/3 does not depend on k_theta (the sum identity), nor do the
/// equilibrium shifts: the settled formation stays where it is, every survivor's command jumps
/// to the new V* at once, and the survivors, rotated copies of one another, follow alike
/// through the airspeed lag (1 s) and the vector field (0.48 1/s): 50 s later, e^-24 of the
/// 0.36 m/s step is left, below the floor.
#[test]
fn retuned_k_theta_moves_the_post_loss_speed() {
    let p = FormationParams { lost_uav: 3, ..kinematic(4) };
    let x_star = (p.pattern[2] - p.pattern[1]) / 3.0;
    let mut sim = run(p.clone(), 900.0);
    let (old, new) = (analytic_speed(&p, 3.0 * x_star, 3), {
        let q = FormationParams { k_theta: 10.0, ..p.clone() };
        analytic_speed(&q, 3.0 * x_star, 3)
    });
    assert!(speed_error(&sim, old) < FLOOR, "settled at the old V* first");
    assert!((old - new).abs() > 0.3, "V* {old} -> {new}");
    sim.retune(FormationParams { k_theta: 10.0, ..sim.params().clone() });
    advance(&mut sim, 901.0, Environment::default());
    assert!(speed_error(&sim, new) < 0.5 * (old - new).abs(), "more than half way after 1 s (lag 1 s)");
    advance(&mut sim, 950.0, Environment::default());
    eprintln!("k_theta 5 -> 10: V* {old:.6} -> {new:.6}, deviation {:.2e} after 50 s", speed_error(&sim, new));
    assert!(speed_error(&sim, new) < FLOOR, "V* {new}: {}", speed_error(&sim, new));
    for u in sim.outputs().uavs.iter().filter(|u| u.alive) {
        assert!((u.interaction - x_star).abs() < FLOOR, "interaction {} vs x* {x_star}", u.interaction);
    }
}

/// Adaptation switched on later: off through the loss (copies untouched, speeds at V*), then
/// `adaptation = always` at 600 s. The copies move from then on and the speeds return to V0;
/// with tau_p a_s = sigma the speeds converge at least at sigma (docs/derivation.md section 3).
/// `after_loss` switched on before any loss leaves the copies alone.
#[test]
fn adaptation_switched_on_later_restores_v0() {
    let p = FormationParams { lost_uav: 3, ..kinematic(4) };
    let v_star = analytic_speed(&p, p.pattern[2] - p.pattern[1], 3);
    let copies = |s: &Simulation| s.outputs().uavs.iter().map(|u| (u.desired_next, u.desired_prev)).collect::<Vec<_>>();
    // After-loss mode before the loss: nothing adapts.
    let mut sim = run(p.clone(), 100.0);
    let initial = copies(&sim);
    sim.retune(FormationParams { adaptation: AdaptationMode::AfterLoss, ..sim.params().clone() });
    advance(&mut sim, 299.5, Environment::default());
    assert_eq!(copies(&sim), initial, "after_loss adapts nothing before a loss");
    sim.retune(FormationParams { adaptation: AdaptationMode::Off, ..sim.params().clone() });
    advance(&mut sim, 600.0, Environment::default());
    assert_eq!(copies(&sim)[1], initial[1], "off: UAV 2 keeps its copies through the loss");
    assert!(speed_error(&sim, v_star) < 1e-5, "at V* before the switch: {}", speed_error(&sim, v_star));
    sim.retune(FormationParams { adaptation: AdaptationMode::Always, ..sim.params().clone() });
    advance(&mut sim, 650.0, Environment::default());
    assert!((sim.outputs().uavs[1].desired_next - p.pattern[1]).abs() > 1e-2, "copies move once switched on");
    let e1 = speed_error(&sim, p.v0);
    advance(&mut sim, 850.0, Environment::default());
    let e2 = speed_error(&sim, p.v0);
    assert_decays("adaptation switched on at 600 s", e1, e2, sigma(&p), 200.0);
    advance(&mut sim, 1200.0, Environment::default());
    assert!(speed_error(&sim, p.v0) < ADAPTING_FLOOR, "speeds {}", speed_error(&sim, p.v0));
    assert!(max_error(&sim) < ADAPTING_FLOOR);
}

/// altitude_cmd 100 -> 150 m at 300 s: the kinematic aircraft climbs at its limit 2.5 m/s
/// (b_h (h_c - h) = 25 m/s is clamped) until 5 m below, 18 s later, then closes the gap at
/// b_h = 0.5 1/s: h = 150 - 5 exp(-0.5 (t - 318 s)). The altitude is decoupled from the
/// horizontal motion, which stays bit-identical to the run without the change.
///
/// Tolerances: during the climb RK4 integrates a constant rate exactly, leaving the rounding of
/// 1000 additions to numbers below 150 m (1000 ulp(128)/2 = 1.4e-11 m): 1e-10 m. After the
/// switch the RK4 step across the kink of the clamp makes a local error of order
/// |jump of h''| h^2 = (b_h 2.5 m/s) (0.01 s)^2 = 1.25e-4 m, which then decays with the altitude
/// error, e^-5 by 328 s: 1e-6 m there; by 500 s e^-91 of it is left, and the floor: 1e-10 m.
#[test]
fn retuned_altitude_is_reached_at_the_climb_limit() {
    let p = kinematic(4);
    let mut sim = run(p.clone(), 300.0);
    let mut reference = sim.clone();
    sim.retune(FormationParams { altitude_cmd: 150.0, ..p.clone() });
    let altitudes = |s: &Simulation| s.outputs().uavs.iter().map(|u| u.aircraft.motion.altitude).collect::<Vec<_>>();
    advance(&mut sim, 310.0, Environment::default());
    for u in &sim.outputs().uavs {
        let a = &u.aircraft;
        assert!((a.motion.altitude - 125.0).abs() < 1e-10, "climbing at 2.5 m/s: {}", a.motion.altitude);
        let pitch = (2.5 / a.motion.airspeed).asin();
        assert!((a.pitch - pitch).abs() < 1e-15, "pitch {} vs asin(2.5 / V) {pitch}", a.pitch);
    }
    advance(&mut sim, 328.0, Environment::default());
    let expected = 150.0 - 5.0 * (-5.0_f64).exp();
    for h in altitudes(&sim) {
        assert!((h - expected).abs() < 1e-6, "h {h} vs {expected}");
    }
    advance(&mut sim, 500.0, Environment::default());
    advance(&mut reference, 500.0, Environment::default());
    for h in altitudes(&sim) {
        assert!((h - 150.0).abs() < 1e-10, "h {h}");
    }
    let horizontal = |s: &Simulation| {
        s.outputs().uavs.iter().map(|u| (u.aircraft.motion.north, u.aircraft.motion.east, u.phase)).collect::<Vec<_>>()
    };
    assert_eq!(horizontal(&sim), horizontal(&reference), "the climb does not touch the horizontal motion");
}

/// The linearized phase dynamics of the adapting chain 1 -> 2 -> 4 left after UAV 3's loss
/// (docs/derivation.md section 3), in deviations z = (p12, p24, dn_1, dp_2, dn_2, dp_4): with
/// the errors en_1 = p12 - dn_1, ep_2 = p12 - dp_2, en_2 = p24 - dn_2, ep_4 = p24 - dp_4 and the
/// interactions x_1 = en_1, x_2 = en_2 - ep_2, x_4 = -ep_4, each shift moves at
/// sigma (x_head - x_tail) (phi_i' = V_i / rho, V_i = V0 + rho sigma x_i to first order) and each
/// copy at alpha e with alpha = a_s tau_p f_sigm'(0) (eq. 4). Returns the eigenvalues' real parts,
/// slowest first.
fn adapting_chain_rates(sigma: f64, alpha: f64) -> Vec<f64> {
    use nalgebra::{Matrix6, RowVector6};
    let row = |c: [f64; 6]| RowVector6::from_row_slice(&c);
    let (en_1, ep_2) = (row([1.0, 0.0, -1.0, 0.0, 0.0, 0.0]), row([1.0, 0.0, 0.0, -1.0, 0.0, 0.0]));
    let (en_2, ep_4) = (row([0.0, 1.0, 0.0, 0.0, -1.0, 0.0]), row([0.0, 1.0, 0.0, 0.0, 0.0, -1.0]));
    let (x_1, x_2, x_4) = (en_1, en_2 - ep_2, -ep_4);
    let rows = [(x_2 - x_1) * sigma, (x_4 - x_2) * sigma, en_1 * alpha, ep_2 * alpha, en_2 * alpha, ep_4 * alpha];
    let mut re: Vec<f64> = Matrix6::from_rows(&rows).complex_eigenvalues().iter().map(|l| l.re).collect();
    re.sort_by(|a, b| b.total_cmp(a));
    re
}

/// docs/derivation.md section 3: with alpha = sigma the eigenvalues are -4, -2, -1, -1 (times
/// sigma) and two zeros (the family of new patterns, along which every error is zero).
#[test]
fn adapting_chain_has_the_documented_eigenvalues() {
    let rates = adapting_chain_rates(1.0, 1.0);
    for (r, documented) in rates.iter().zip([0.0, 0.0, -1.0, -1.0, -2.0, -4.0]) {
        assert!((r - documented).abs() < 1e-7, "{rates:?}"); // a double root: sqrt(eps) accuracy
    }
}

/// tau_p sets the adaptation's pace. The slowest non-zero rate of the linearized adapting chain
/// (`adapting_chain_rates`, alpha = a_s tau_p for atan) is alpha itself for both values here
/// (0.0318 and 0.127 1/s; sigma = 0.0637 1/s), and the speeds' deviation from V0 decays at it
/// (measured 0.0318 and 0.1275 1/s): at least RATE_MARGIN of it and at most 1 / RATE_MARGIN of it,
/// so a law that ignored tau_p, or took it twice, would fail. Windows: after the saturated
/// transient, before the floor. Both end at V0 within the floor (for 0.05: from 1.5e-6 m/s at
/// 700 s, 500 s at 0.8 alpha leave 4e-12 m/s).
#[test]
fn tau_p_sets_the_pace_of_the_adaptation() {
    let mut at_350 = Vec::new();
    for (tau_p, window) in [(0.05, (500.0, 700.0)), (0.2, (400.0, 450.0))] {
        let p = FormationParams { tau_p, lost_uav: 3, adaptation: AdaptationMode::AfterLoss, ..kinematic(4) };
        let rates = adapting_chain_rates(sigma(&p), p.a_s * p.tau_p);
        let slowest = -rates.iter().copied().filter(|r| *r < -1e-9).fold(f64::MIN, f64::max);
        let mut sim = run(p.clone(), 350.0);
        at_350.push(speed_error(&sim, p.v0));
        advance(&mut sim, window.0, Environment::default());
        let e1 = speed_error(&sim, p.v0);
        advance(&mut sim, window.1, Environment::default());
        let e2 = speed_error(&sim, p.v0);
        let dt = window.1 - window.0;
        eprintln!("tau_p {tau_p}: linearized rates {rates:.4?} 1/s, slowest {slowest:.4}");
        assert_decays(&format!("tau_p {tau_p}"), e1, e2, slowest, dt);
        let fastest = e1 * (-slowest * dt / RATE_MARGIN).exp();
        assert!(e2 > fastest, "tau_p {tau_p} decays faster than its adaptation allows: {e2} < {fastest}");
        advance(&mut sim, 1200.0, Environment::default());
        assert!(speed_error(&sim, p.v0) < ADAPTING_FLOOR, "tau_p {tau_p}: {} at 1200 s", speed_error(&sim, p.v0));
    }
    assert!(at_350[1] < at_350[0], "50 s after the loss: tau_p 0.2 {} vs 0.05 {}", at_350[1], at_350[0]);
}

// ---------------------------------------------------------------------------------------------
// Losses, rings and other sizes: the analytic equilibrium speed of docs/derivation.md

/// Runs `p` to `t_end` and checks that the survivors settle at `v_star`: the deviation decays at
/// RATE_MARGIN of `rate` between `t1` and `t2` (both in the linear regime) and ends at the floor.
fn settles_at(what: &str, p: FormationParams, v_star: f64, rate: f64, (t1, t2): (f64, f64), t_end: f64) -> Simulation {
    let mut sim = run(p, t1);
    let e1 = speed_error(&sim, v_star);
    advance(&mut sim, t2, Environment::default());
    let e2 = speed_error(&sim, v_star);
    assert!(e1 < 1e-2, "{what}: not yet linear at {t1} s: {e1}");
    assert_decays(what, e1, e2, rate, t2 - t1);
    advance(&mut sim, t_end, Environment::default());
    let e = speed_error(&sim, v_star);
    eprintln!("{what}: V* = {v_star:.10}, deviation {e:.2e} at {t_end} s");
    assert!(e < FLOOR, "{what}: survivors {e} m/s off V* = {v_star}");
    sim
}

/// The atan slope at the equilibrium scales the linear rate: sigma / (1 + (k_theta x*)^2).
fn rate_at(p: &FormationParams, x_star: f64, laplacian_eigenvalue: f64) -> f64 {
    laplacian_eigenvalue * sigma(p) / (1.0 + (p.k_theta * x_star).powi(2))
}

/// Chain, UAV 2 lost: links 1->3 (dn_1 = D1, dp_3 = D2) and 3->4 (D3, D3): x* = (D2 - D1)/3,
/// V* = 12.16992 m/s, above V0 this time. The 3-agent chain decays at sigma (eigenvalues 1, 3).
#[test]
fn losing_uav_2_of_the_chain_settles_at_the_analytic_speed() {
    let p = FormationParams { lost_uav: 2, ..kinematic(4) };
    let x_star = (p.pattern[1] - p.pattern[0]) / 3.0;
    let v_star = analytic_speed(&p, 3.0 * x_star, 3);
    assert!(v_star > p.v0 + 0.1, "{v_star}");
    let rate = rate_at(&p, x_star, 1.0);
    let sim = settles_at("chain, UAV 2 lost", p, v_star, rate, (500.0, 800.0), 900.0);
    let u = &sim.outputs().uavs;
    // The errors: xt_1 = en_1 = x*, so p13 = D1 + x* and ep_3 = p13 - D2 = -2 x*; xt_3 = x* gives
    // en_3 = -x*, and ep_4 = en_3 (link 3->4 is consistent), xt_4 = -ep_4 = x*. Each error is
    // an equilibrium value plus the floor.
    let expected = [(u[0].error_next, x_star), (u[2].error_prev, -2.0 * x_star), (u[2].error_next, -x_star)];
    for (e, x) in expected.into_iter().chain([(u[3].error_prev, -x_star)]) {
        assert!((e - x).abs() < FLOOR, "{e} vs {x}");
    }
}

/// The formation-wide outputs at that equilibrium (chain, UAV 2 lost, 900 s): the survivors'
/// errors are en_1 = x*, ep_3 = -2 x*, en_3 = -x*, ep_4 = -x* (and no ep_1, no en_4), so
/// E = 1/4 sum (en^2 + ep^2) = 1/4 (1 + 4 + 1 + 1) x*^2 = 7/4 x*^2 (paper eq. 2), and the
/// formation speed, the mean airspeed of the 3 survivors (the lost UAV's frozen airspeed left
/// out), is V*. Tolerances: each error lies within FLOOR of its equilibrium value, so
/// |E - 7/4 x*^2| <= 1/4 sum |e - e*| |e + e*| <= 1/4 (2 sum |e*| + 4 FLOOR) FLOOR
/// = (2.5 x* + FLOOR) FLOOR < FLOOR (x* = pi/117 = 0.027); each airspeed lies within FLOOR of V*,
/// and so does their mean.
#[test]
fn objective_and_formation_speed_at_the_post_loss_equilibrium() {
    let p = FormationParams { lost_uav: 2, ..kinematic(4) };
    let x_star = (p.pattern[1] - p.pattern[0]) / 3.0;
    let v_star = analytic_speed(&p, 3.0 * x_star, 3);
    let sim = run(p, 900.0);
    let o = sim.outputs();
    assert_eq!(o.alive_count, 3);
    assert!((o.uavs[1].aircraft.motion.airspeed - v_star).abs() > 0.1, "the lost UAV flew another speed");
    let objective = 1.75 * x_star * x_star;
    eprintln!(
        "E {:.15e} vs 7/4 x*^2 {objective:.15e}; formation speed {:.15} vs V* {v_star:.15}",
        o.objective, o.formation_speed
    );
    assert!((o.objective - objective).abs() < FLOOR, "E {} vs {objective}", o.objective);
    assert!((o.formation_speed - v_star).abs() < FLOOR, "formation speed {} vs V* {v_star}", o.formation_speed);
}

/// The paper's 4-UAV ring (D4 = 2 pi - D1 - D2 - D3 = 0.0638 rad), started on the orbit in index
/// order. Losing UAV 1 re-links 4 -> 2 with dn_4 = D4 and dp_2 = D1: x* = (D1 - D4)/3 = 0.677 rad,
/// V* = 13.634 m/s; losing UAV 4 re-links 3 -> 1 with dn_3 = D3 and dp_1 = D4:
/// x* = (D4 - D3)/3 = -0.629 rad, V* = 10.392 m/s. These mismatches are large, so the atan is
/// flat there (slope 1/(1 + (k x*)^2) = 0.080 and 0.092) and the approach slow: the 3-agent ring's
/// Laplacian has eigenvalues 3, 3 (and 0, the winding, which cannot change), rate 3 sigma times
/// the slope = 0.015 and 0.018 1/s.
#[test]
fn ring_losing_its_first_or_last_uav_settles_at_the_analytic_speed() {
    let ring = on_orbit(FormationParams { topology: Topology::Ring, ..kinematic(4) }, &[0.0, 0.1, -0.1, 0.05]);
    let d = ring.pattern.clone();
    assert!((d.iter().sum::<f64>() - TAU).abs() < 1e-15);
    for (lost, mismatch) in [(1, d[0] - d[3]), (4, d[3] - d[2])] {
        let p = FormationParams { lost_uav: lost, ..ring.clone() };
        let x_star = mismatch / 3.0;
        let v_star = analytic_speed(&p, mismatch, 3);
        assert!((v_star - p.v0).abs() > 1.0 && v_star > p.v_min && v_star < p.v_max, "{v_star}");
        let rate = rate_at(&p, x_star, 3.0);
        settles_at(&format!("ring, UAV {lost} lost"), p, v_star, rate, (1000.0, 1600.0), 3000.0);
    }
}

/// Rings of 3 and 5 UAVs with uneven patterns (so that a loss is measurable), on the orbit in
/// index order. Without a loss the errors vanish; with one the survivors fly the analytic V*.
/// N = 3, UAV 2 lost: a 2-agent ring 1 -> 3 (dn_1 = D1, dp_3 = D2), 3 -> 1 (D3, D3):
/// x* = (D2 - D1)/2 = 0.15, V* = 12.819 m/s; its one shift mode has eigenvalue 4 (two links
/// between the same agents). N = 5, UAV 3 lost: 2 -> 4 carries (D2, D3): x* = (D3 - D2)/4 =
/// -0.075, V* = 11.543 m/s; the 4-ring's eigenvalues are 2, 2, 4.
#[test]
fn rings_of_three_and_five_settle_at_the_analytic_speed() {
    // (pattern, lost UAV, slowest non-zero Laplacian eigenvalue after the loss, a window in the
    // linear regime after the saturated transient: deviations 1e-4 m/s at its start)
    let cases = [(vec![2.0, 2.3], 2, 4.0, (375.0, 425.0)), (vec![1.2, 1.4, 1.1, 1.3], 3, 2.0, (400.0, 500.0))];
    for (pattern, lost, eigenvalue, window) in cases {
        let n = pattern.len() + 1;
        let mut d = pattern.clone();
        d.push(TAU - pattern.iter().sum::<f64>());
        let base = FormationParams { topology: Topology::Ring, pattern: d.clone(), ..kinematic(n) };
        let ring =
            on_orbit(base, &vec![0.05; n].iter().enumerate().map(|(i, o)| o * (i % 2) as f64).collect::<Vec<_>>());
        // No loss: the pattern is attainable (sum D = 2 pi) and reached. The N-ring's slowest
        // non-zero eigenvalue is 2 - 2 cos(2 pi / N) (1.38 for 5, 3 for 3): rate >= 0.0879 1/s, so
        // 600 s take any error below 1 rad to e^-42: the floor.
        let sim = run(ring.clone(), 600.0);
        assert!(max_error(&sim) < FLOOR, "{n}-ring without loss: {}", max_error(&sim));
        let mismatch = d[lost - 1] - d[lost - 2];
        let p = FormationParams { lost_uav: lost as i32, ..ring };
        let v_star = analytic_speed(&p, mismatch, n - 1);
        assert!((v_star - p.v0).abs() > 0.4, "{v_star}");
        let rate = rate_at(&p, mismatch / (n - 1) as f64, eigenvalue);
        settles_at(&format!("{n}-ring, UAV {lost} lost"), p, v_star, rate, window, 900.0);
    }
}

/// N = 2 (the smallest formation, pattern D1 = pi): one link, Laplacian eigenvalue 2, so the
/// error decays at 2 sigma = 0.127 1/s; from the default start line it is linear by 150 s.
/// Losing UAV 2 leaves UAV 1 alone: no neighbour, interaction 0, V0.
#[test]
fn two_uavs_converge_and_one_survivor_flies_v0() {
    let p = kinematic(2);
    assert_eq!(p.pattern, vec![PI, PI]);
    let mut sim = run(p.clone(), 150.0);
    let e1 = max_error(&sim);
    advance(&mut sim, 250.0, Environment::default());
    let e2 = max_error(&sim);
    assert!(e1 < 1e-3, "{e1}");
    assert_decays("N = 2", e1, e2, 2.0 * sigma(&p), 100.0);
    advance(&mut sim, 900.0, Environment::default());
    assert!(max_error(&sim) < FLOOR && speed_error(&sim, p.v0) < FLOOR);
    let shift = sim.outputs().uavs[0].shift_next;
    assert!((shift - PI).abs() < FLOOR, "opposite sides of the orbit: {shift}");

    let sim = run(FormationParams { lost_uav: 2, ..p }, 900.0);
    let u = &sim.outputs().uavs[0];
    assert_eq!((sim.outputs().alive_count, u.interaction, u.error_next, sim.outputs().objective), (1, 0.0, 0.0, 0.0));
    assert!((u.aircraft.motion.airspeed - 12.0).abs() < FLOOR);
}

// ---------------------------------------------------------------------------------------------
// Inputs: a target away from the origin, vertical wind

/// The model is invariant under translation: with the target at c and every start shifted by c,
/// the run is the original one shifted by c (orbit angles, errors and speeds equal, positions
/// moved by c), to rounding: positions near 400 m instead of 100 m carry 4 times larger rounding,
/// damped by the stable formation (measured 6.0e-12 m). And the UAVs orbit c at radius rho.
#[test]
fn the_formation_orbits_a_target_away_from_the_origin() {
    let c = (300.0, -200.0);
    let p = kinematic(4);
    let mut shifted = p.clone();
    for init in &mut shifted.initial {
        (init.north, init.east) = (init.north + c.0, init.east + c.1);
    }
    let env = Environment { target_north: c.0, target_east: c.1, ..Environment::default() };
    let mut a = start(p.clone());
    let mut b = Simulation::new(shifted, env, 0.0).expect("simulation");
    let mut worst: f64 = 0.0;
    for t in [100.0, 300.0, 900.0] {
        advance(&mut a, t, Environment::default());
        advance(&mut b, t, env);
        for (u, v) in a.outputs().uavs.iter().zip(&b.outputs().uavs) {
            let (m, n) = (&u.aircraft.motion, &v.aircraft.motion);
            worst = worst
                .max((m.north + c.0 - n.north).abs())
                .max((m.east + c.1 - n.east).abs())
                .max(super::angles::wrap(u.phase - v.phase).abs() * p.rho)
                .max((u.radius - v.radius).abs())
                .max((u.error_next - v.error_next).abs() * p.rho);
        }
    }
    eprintln!("target at {c:?}: largest difference from the shifted original {worst:.2e} m");
    assert!(worst < 1e-9, "{worst}");
    for u in &b.outputs().uavs {
        let d = (u.aircraft.motion.north - c.0).hypot(u.aircraft.motion.east - c.1);
        assert!((d - p.rho).abs() < radius_bound(&p, p.v0), "distance to the target {d}");
    }
}

/// A steady downward wind w_d (kinematic model): h' = b_h (h_c - h) - w_d, so the aircraft settle
/// at h_c - w_d / b_h = 98 m for 1 m/s, along h = 98 + 2 exp(-b_h t); the horizontal motion is
/// untouched (bit-identical to the calm run). RK4 on the exponential: global relative error
/// (b_h t) (b_h h)^4 / 120 = 2.6e-11 at t = 10 s, times the 2 m amplitude: 1e-10 m.
#[test]
fn vertical_wind_moves_the_altitude_equilibrium_only() {
    let p = kinematic(4);
    let env = Environment { wind: super::aircraft::Wind { down: 1.0, ..Default::default() }, ..Environment::default() };
    let mut calm = start(p.clone());
    let mut sinking = Simulation::new(p.clone(), env, 0.0).expect("simulation");
    let b_h = 0.5;
    for t in [10.0, 900.0] {
        advance(&mut calm, t, Environment::default());
        advance(&mut sinking, t, env);
        let expected = p.altitude_cmd - 1.0 / b_h + 2.0 * (-b_h * t).exp();
        for (u, v) in calm.outputs().uavs.iter().zip(&sinking.outputs().uavs) {
            assert!(
                (v.aircraft.motion.altitude - expected).abs() < 1e-10,
                "t {t}: h {} vs {expected}",
                v.aircraft.motion.altitude
            );
            let (m, n) = (&u.aircraft.motion, &v.aircraft.motion);
            assert_eq!((m.north, m.east, m.airspeed, u.phase), (n.north, n.east, n.airspeed, v.phase));
        }
    }
}
