//! Whole-formation tests against the analytic results of docs/derivation.md.
//!
//! Tolerances. Near an equilibrium the phase errors of the formation obey linear dynamics whose
//! rates are multiples of sigma = v_f (2/pi) k_theta / rho = 0.0637 1/s (the link Laplacian of the
//! graph times sigma; docs/derivation.md section 3): sigma and 3 sigma for the 3-agent chain left
//! after a loss, >= sigma with adaptation, 0.586 sigma for the 4-agent chain. With the aircraft's
//! lags the measured rate after the loss is 0.059 1/s, after a saturated transient of about 100 s
//! (0.19 m/s off at 400 s), which leaves ~1e-13 m/s at 900 s: 1e-9 m/s is a margin of 1e4. From the
//! initial positions (errors up to pi, partly saturated atan) 900 s give at least
//! exp(-0.586 sigma 500 s) ~ 1e-8 of the initial error: 1e-6 rad.

use super::environment::Environment;
use super::formation::FormationEvent;
use super::params::{AdaptationMode, FormationParams, Sigmoid, Topology, UavModelKind};
use super::simulation::Simulation;
use std::f64::consts::FRAC_2_PI;

fn run(params: FormationParams, t_end: f64) -> Simulation {
    let mut sim = Simulation::new(params, Environment::default(), 0.0).expect("simulation");
    let mut k = 0;
    while sim.time() < t_end {
        k += 1;
        sim.advance((f64::from(k) * 0.5).min(t_end), Environment::default());
    }
    sim
}

/// docs/derivation.md: every alive agent settles at the same interaction
/// x* = (sum over links of (dp_head - dn_tail)) / N_alive, so V* = V0 + v_f (2/pi) atan(k_theta x*).
fn analytic_speed(p: &FormationParams, mismatch_sum: f64, alive: usize) -> f64 {
    let x = mismatch_sum / alive as f64;
    p.v0 + p.v_f * FRAC_2_PI * (p.k_theta * x).atan()
}

fn alive_speeds(sim: &Simulation) -> Vec<f64> {
    sim.outputs().uavs.iter().filter(|u| u.alive).map(|u| u.aircraft.motion.airspeed).collect()
}

fn max_error(sim: &Simulation) -> f64 {
    sim.outputs().max_error()
}

/// The kinematic model: these tolerances are its (six_dof_tests.rs has the 6-DOF ones).
fn params(adaptation: AdaptationMode, lost_uav: i32) -> FormationParams {
    FormationParams { adaptation, lost_uav, uav_model: UavModelKind::Kinematic, ..FormationParams::defaults(4) }
}

#[test]
fn no_loss_errors_vanish_and_speeds_return_to_v0() {
    let sim = run(params(AdaptationMode::Off, 0), 900.0);
    assert!(max_error(&sim) < 1e-6, "max |error| {}", max_error(&sim));
    for v in alive_speeds(&sim) {
        assert!((v - 12.0).abs() < 1e-6, "speed {v}");
    }
    assert_eq!(sim.outputs().alive_count, 4);
}

#[test]
fn losing_uav_3_leaves_the_survivors_at_the_analytic_speed() {
    let p = params(AdaptationMode::Off, 3);
    // Links 1->2 (D1, D1) and 2->4 (dn_2 = D2, dp_4 = D3): mismatch D3 - D2 over 3 agents.
    let expected = analytic_speed(&p, p.pattern[2] - p.pattern[1], 3);
    assert!(expected < p.v0, "the loss slows the formation down: {expected}");
    let sim = run(p, 900.0);
    let speeds = alive_speeds(&sim);
    assert_eq!(speeds.len(), 3);
    for v in speeds {
        assert!((v - expected).abs() < 1e-9, "speed {v}, analytic {expected}");
    }
    // The errors stay non-zero: the pattern is unattainable (paper Fig. 4a).
    assert!(max_error(&sim) > 0.05);
}

#[test]
fn adaptation_after_the_loss_restores_v0() {
    let sim = run(params(AdaptationMode::AfterLoss, 3), 900.0);
    for v in alive_speeds(&sim) {
        assert!((v - 12.0).abs() < 1e-9, "speed {v}");
    }
    assert!(max_error(&sim) < 1e-9);
    // The adapted copies of each link agree, and differ from the original pattern (Fig. 5b).
    let u = &sim.outputs().uavs;
    assert!((u[0].desired_next - u[1].desired_prev).abs() < 1e-9);
    assert!((u[1].desired_next - u[3].desired_prev).abs() < 1e-9);
    assert!((u[1].desired_next - FormationParams::defaults(4).pattern[1]).abs() > 1e-3);
}

/// tanh (a_s = 1) instead of atan (a_s = 2/pi) in eq. 4: both restore V0, along different paths.
/// For 0 < x = tau_p e <= 0.1 pi (errors within pi) atan(x) > tanh(x) > (2/pi) atan(x): the
/// first two agree to x^5 / 15 (atan = x - x^3/3 + x^5/5 - ..., tanh = x - x^3/3 + 2 x^5/15 - ...),
/// the last is 36 % slower. So 20 s after the loss UAV 2's copy dn_2 has moved from D2 by less
/// with tanh than with atan at a_s = 1, and by more than with the default atan at a_s = 2/pi.
/// Each gap must exceed the runs' integration error by far: estimated by halving the step (RK4:
/// err(h) = |x_h - x_(h/2)| 16/15), measured 2.9e-14 rad; the gaps are 8.0e-6 and 0.23 rad
/// (dn_2 moved by 1.344677, 1.344669 and 1.119034 rad). Asserted: each gap above 1e6 times the
/// integration error, so a tanh that were atan, or an a_s that were ignored, fails.
#[test]
fn tanh_sigmoid_restores_v0_along_another_path() {
    let atan = params(AdaptationMode::AfterLoss, 3);
    let tanh = FormationParams { sigmoid: Sigmoid::Tanh, a_s: 1.0, ..atan.clone() };
    let atan_1 = FormationParams { a_s: 1.0, ..atan.clone() };
    let d2 = atan.pattern[1];
    let mut error: f64 = f64::EPSILON;
    let mut moved = |p: &FormationParams| {
        let at = |h: f64| run(FormationParams { step_size: h, ..p.clone() }, 320.0).outputs().uavs[1].desired_next;
        let (x_h, x_half) = (at(p.step_size), at(0.5 * p.step_size));
        error = error.max((x_h - x_half).abs() * 16.0 / 15.0);
        x_h - d2
    };
    let (m_atan_1, m_tanh, m_atan) = (moved(&atan_1), moved(&tanh), moved(&atan));
    eprintln!(
        "dn_2 - D2 at 320 s: atan (a_s 1) {m_atan_1:+.6}, tanh (a_s 1) {m_tanh:+.6}, atan (a_s 2/pi) {m_atan:+.6}; \
         integration error {error:.2e}"
    );
    assert!(m_atan_1 - m_tanh > 1e6 * error, "tanh is not atan: {m_atan_1} vs {m_tanh}");
    assert!(m_tanh - m_atan > 1e6 * error, "a_s = 1 tanh outpaces a_s = 2/pi atan: {m_tanh} vs {m_atan}");
    for v in alive_speeds(&run(tanh, 900.0)) {
        assert!((v - 12.0).abs() < 1e-9, "speed {v}");
    }
}

#[test]
fn losing_an_end_of_the_chain_leaves_the_survivors_at_v0() {
    for lost in [1, 4] {
        let sim = run(params(AdaptationMode::Off, lost), 900.0);
        for v in alive_speeds(&sim) {
            assert!((v - 12.0).abs() < 1e-9, "lost {lost}: speed {v}");
        }
        assert!(max_error(&sim) < 1e-9, "lost {lost}: consistent pattern, errors vanish");
    }
}

/// In a ring the sum of the wrapped shifts is 2 pi times the winding of the UAVs' order around the
/// target, and it cannot change without an overtaking. These UAVs start on the orbit in index
/// order, 60 degrees apart (winding 1, like the pattern: sum D = 2 pi).
fn ring(lost_uav: i32) -> FormationParams {
    let mut p = FormationParams { topology: Topology::Ring, ..params(AdaptationMode::Off, lost_uav) };
    for (i, init) in p.initial.iter_mut().enumerate() {
        let phi = (i as f64) * std::f64::consts::FRAC_PI_3;
        (init.north, init.east, init.course) =
            (100.0 * phi.cos(), 100.0 * phi.sin(), phi + std::f64::consts::FRAC_PI_2);
    }
    p
}

#[test]
fn ring_converges_and_after_a_loss_settles_at_the_analytic_speed() {
    let sim = run(ring(0), 900.0);
    assert!(max_error(&sim) < 1e-6, "ring without loss: {}", max_error(&sim));
    let p = ring(3);
    let expected = analytic_speed(&p, p.pattern[2] - p.pattern[1], 3);
    for v in alive_speeds(&run(p, 900.0)) {
        assert!((v - expected).abs() < 1e-9, "ring speed {v}, analytic {expected}");
    }
}

/// The paper's "X - X_d = 0 is necessary but insufficient": in a ring, L^T has the all-ones
/// vector in its kernel, so every error equal to the same e is a balance of the interactions; the
/// shifts close the ring (sum of p_k = sum of D_k = 2 pi, mod 2 pi) when 4 e = 0 (mod 2 pi), so
/// e = pi/2 is such an equilibrium, and from the default start line the ring settles in it:
/// interactions vanish, speeds are V0, yet no error is zero. (Starting in index order on the orbit,
/// the test above reaches the pattern itself.)
#[test]
fn ring_from_the_default_start_balances_at_equal_errors() {
    let p = FormationParams { topology: Topology::Ring, ..params(AdaptationMode::Off, 0) };
    let sim = run(p, 900.0);
    for u in &sim.outputs().uavs {
        assert!(u.interaction.abs() < 1e-6);
        assert!((u.error_next.abs() - std::f64::consts::FRAC_PI_2).abs() < 1e-6, "{}", u.error_next);
        assert!((u.aircraft.motion.airspeed - 12.0).abs() < 1e-6);
    }
}

#[test]
fn detection_delay_postpones_relinking_but_not_the_equilibrium() {
    let p = FormationParams { detection_delay: 20.0, ..params(AdaptationMode::Off, 3) };
    let expected = analytic_speed(&p, p.pattern[2] - p.pattern[1], 3);
    let mut sim = Simulation::new(p, Environment::default(), 0.0).expect("simulation");
    let mut events = Vec::new();
    for k in 1..=1800 {
        events.extend(sim.advance(f64::from(k) * 0.5, Environment::default()));
    }
    assert_eq!(
        events,
        vec![FormationEvent::Lost { uav: 2, time: 300.0 }, FormationEvent::Relinked { uav: 2, time: 320.0 }]
    );
    for v in alive_speeds(&sim) {
        assert!((v - expected).abs() < 1e-9);
    }
}

#[test]
fn a_loss_between_internal_steps_is_hit_exactly() {
    // 300.005 is not on the 0.01 s grid: the integrator must shorten a step to land on it.
    let p = FormationParams { loss_time: 300.005, ..params(AdaptationMode::Off, 3) };
    let mut sim = Simulation::new(p, Environment::default(), 0.0).expect("simulation");
    let mut events = Vec::new();
    for k in 1..=3001 {
        events.extend(sim.advance(f64::from(k) * 0.1, Environment::default()));
    }
    assert_eq!(events[0], FormationEvent::Lost { uav: 2, time: 300.005 });
    assert_eq!(sim.status()[2].lost_at, Some(300.005));
}

/// RK4 is fourth order for the whole formation too: from a converged state (no saturation, so the
/// right-hand side is smooth), halving the internal step divides the difference between successive
/// solutions by 2^4 = 16 (within 20 %: the leading error term dominates at these steps).
#[test]
fn formation_integration_is_fourth_order() {
    let mut base = run(params(AdaptationMode::Off, 0), 200.0);
    base.retune(FormationParams { lost_uav: 0, adaptation: AdaptationMode::Off, ..base.params().clone() });
    let at = |h: f64| {
        let mut s = base.clone();
        s.retune(FormationParams { step_size: h, ..s.params().clone() });
        s.advance(250.0, Environment::default());
        s.outputs().uavs.iter().map(|u| (u.aircraft.motion.north, u.aircraft.motion.east)).collect::<Vec<_>>()
    };
    let (a, b, c) = (at(0.4), at(0.2), at(0.1));
    let diff = |x: &[(f64, f64)], y: &[(f64, f64)]| {
        x.iter().zip(y).map(|(p, q)| (p.0 - q.0).hypot(p.1 - q.1)).fold(0.0, f64::max)
    };
    let ratio = diff(&a, &b) / diff(&b, &c);
    assert!((ratio / 16.0 - 1.0).abs() < 0.2, "ratio {ratio}");
}

/// 6 UAVs, default pattern 2 pi / 6. The 6-agent chain's slowest Laplacian eigenvalue is
/// 2 - 2 cos(pi / 6) = 0.268, so once linear the errors decay at 0.268 sigma = 0.0171 1/s
/// (measured 0.0174 from 600 s to 900 s): from 600 s they must fall by exp(-0.8 0.0171 300) at
/// least (the 0.8 allows twice the largest slowdown the aircraft lags cause, six_dof_tests.rs).
#[test]
fn other_formation_sizes_converge_to_the_even_pattern() {
    let p = FormationParams {
        lost_uav: 0,
        adaptation: AdaptationMode::Off,
        uav_model: UavModelKind::Kinematic,
        ..FormationParams::defaults(6)
    };
    assert!(p.pattern.iter().all(|&d| (d - std::f64::consts::TAU / 6.0).abs() < 1e-15));
    let rate = (2.0 - 2.0 * (std::f64::consts::PI / 6.0).cos()) * p.v_f * FRAC_2_PI * p.k_theta / p.rho;
    let mut sim = run(p, 600.0);
    let e600 = max_error(&sim);
    for k in 1201..=1800 {
        sim.advance(f64::from(k) * 0.5, Environment::default());
    }
    let bound = e600 * (-0.8 * rate * 300.0).exp();
    eprintln!("6 UAVs: max |error| {e600:.2e} at 600 s, {:.2e} at 900 s (bound {bound:.2e})", max_error(&sim));
    assert!(e600 < 1e-2, "linear by 600 s: {e600}");
    assert!(max_error(&sim) < bound, "6 UAVs: {}", max_error(&sim));
}

/// A lost UAV's outputs freeze at its state at the moment of the loss (which its neighbours keep
/// using until re-linking), not at the previous communication point.
#[test]
fn a_lost_uav_reports_its_state_at_the_loss() {
    use super::aircraft::kinematic::KinematicAircraft;
    use super::formation::Formation;
    let p = FormationParams { detection_delay: 5.0, ..params(AdaptationMode::Off, 3) };
    let mut f = Formation::new(p, KinematicAircraft::default(), Environment::default(), 0.0);
    for k in 1..=3100 {
        f.advance(f64::from(k) * 0.1, Environment::default());
    }
    let (out, frozen) = (&f.outputs().uavs[2], &f.state().aircraft[2]);
    assert!(!out.alive);
    assert_eq!((out.aircraft.motion.north, out.aircraft.motion.east), (frozen.north, frozen.east));
    // The phase of that state (the target at the origin), by the model's own arctangent.
    assert_eq!(out.phase, super::vector_math::atan2(frozen.east, frozen.north));
}
