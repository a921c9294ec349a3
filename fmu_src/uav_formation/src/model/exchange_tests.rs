//! Model Exchange's view of the formation (`formation/exchange.rs`) against the formation's own
//! integrator. An importer that integrates the exported derivatives with the same classical RK4
//! on the same grid does, element by element, the same floating-point operations as
//! `Formation::advance` (x + h/2 k1, ..., x + h/6 k1 + h/3 k2 + h/3 k3 + h/6 k4), so it must
//! reproduce the run bit for bit: the derivatives Model Exchange hands out are exactly the
//! right-hand side Co-Simulation integrates. The step is a power of two (2^-6 s) so that every
//! stage time t + h/2, t + h is exact and `advance` takes steps of exactly h.

use super::aircraft::Wind;
use super::aircraft::kinematic::KinematicAircraft;
use super::environment::Environment;
use super::formation::{Formation, STATES_PER_UAV};
use super::params::{AdaptationMode, FormationParams};

const H: f64 = 1.0 / 64.0;

fn formation() -> (Formation<KinematicAircraft>, Environment) {
    let p = FormationParams { adaptation: AdaptationMode::Always, step_size: H, ..FormationParams::defaults(4) };
    let env = Environment { wind: Wind { north: 1.5, east: -0.5, down: 0.0 }, ..Environment::default() };
    (Formation::new(p, KinematicAircraft::default(), env, 0.0), env)
}

/// The state vector in the variable table's order: component `k` of UAV `i` at `k * 4 + i`.
fn states(f: &Formation<KinematicAircraft>) -> Vec<f64> {
    (0..4 * STATES_PER_UAV).map(|j| f.exchange_state(j % 4, j / 4)).collect()
}

fn set_states(f: &mut Formation<KinematicAircraft>, x: &[f64]) {
    for (j, &v) in x.iter().enumerate() {
        f.set_exchange_state(j % 4, j / 4, v);
    }
}

/// The derivative at (t, x), as an importer obtains it: set time and states, evaluate, read.
fn rate(f: &mut Formation<KinematicAircraft>, env: Environment, t: f64, x: &[f64]) -> Vec<f64> {
    set_states(f, x);
    f.evaluate_at(t, env);
    let mut dx = vec![f64::NAN; x.len()];
    f.exchange_derivatives(&mut dx);
    dx
}

fn axpy(x: &[f64], h: f64, k: &[f64]) -> Vec<f64> {
    x.iter().zip(k).map(|(x, k)| x + h * k).collect()
}

#[test]
fn an_importer_integrating_the_exported_derivatives_reproduces_the_run_bit_for_bit() {
    let (mut cs, env) = formation();
    let (mut me, _) = formation();
    let mut x = states(&me);
    assert_eq!(x, states(&cs));
    // 5 s of the transient, with the importer's completed-step calls. (No phase error reaches
    // +-pi here; across a switch Model Exchange keeps the error on its branch until the importer
    // handles the state event: `a_phase_error_across_pi_is_a_state_event`.)
    for k in 0..320 {
        let t = f64::from(k) * H;
        let k1 = rate(&mut me, env, t, &x);
        let k2 = rate(&mut me, env, t + 0.5 * H, &axpy(&x, 0.5 * H, &k1));
        let k3 = rate(&mut me, env, t + 0.5 * H, &axpy(&x, 0.5 * H, &k2));
        let k4 = rate(&mut me, env, t + H, &axpy(&x, H, &k3));
        x = axpy(&axpy(&axpy(&axpy(&x, H / 6.0, &k1), H / 3.0, &k2), H / 3.0, &k3), H / 6.0, &k4);
        cs.advance(t + H, env);
        set_states(&mut me, &x);
        me.evaluate_at(t + H, env);
        me.exchange_accept(); // the importer's completed integrator step
    }
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&x), bits(&states(&cs)), "Model Exchange's derivatives are Co-Simulation's right-hand side");
    assert!(x.iter().all(|v| v.is_finite()));
}

#[test]
fn each_derivative_variable_is_its_element_of_the_derivative_vector() {
    let (mut f, env) = formation();
    for _ in 0..50 {
        let t = f.time() + H;
        f.advance(t, env);
    }
    f.evaluate_at(f.time(), env);
    let mut dx = vec![f64::NAN; 4 * STATES_PER_UAV];
    f.exchange_derivatives(&mut dx);
    for (j, &d) in dx.iter().enumerate() {
        assert_eq!(f.exchange_rate(j % 4, j / 4).to_bits(), d.to_bits(), "element {j}");
    }
    // North and east rates of UAV 1 (elements 0 and 4: the north row, then the east row) are
    // the ground velocity V (cos chi, sin chi) + wind (model.md 5.1), with the stages' sine and
    // cosine (`vector_math`), which are libm's to 2 ulps.
    let (v, chi) = (f.exchange_state(0, 3), f.exchange_state(0, 4));
    let (sin, cos) = crate::model::vector_math::sin_cos(chi);
    assert_eq!(dx[0], v * cos + 1.5);
    assert_eq!(dx[4], v * sin - 0.5);
    assert!((dx[0] - (v * chi.cos() + 1.5)).abs() <= 4.0 * f64::EPSILON * v);
}

#[test]
fn states_round_trip_and_out_of_range_reads_are_nan() {
    let (mut f, _) = formation();
    let x: Vec<f64> = (0..4 * STATES_PER_UAV).map(|j| 0.25 * j as f64 - 3.0).collect();
    set_states(&mut f, &x);
    assert_eq!(states(&f), x);
    assert!(f.exchange_state(4, 0).is_nan() && f.exchange_state(0, STATES_PER_UAV).is_nan());
    f.set_exchange_state(9, 0, 1.0); // ignored, not a panic
    assert_eq!(states(&f), x);
}

/// A phase-shift error pushed across +pi: between events it continues past pi on its branch and
/// its indicator pi - |e| turns negative (the importer's root finder sees the sign change); the
/// event moves it into (-pi, pi], where co-simulation's wrapped error is, and the indicator is
/// positive again.
#[test]
fn a_phase_error_across_pi_is_a_state_event() {
    use std::f64::consts::PI;
    let (mut f, env) = formation();
    f.evaluate_at(0.0, env);
    let s = f.outputs().uavs[0].shift_next;
    // Put UAV 1's error to its successor at pi - 0.05, then make that the principal branch.
    f.set_exchange_state(0, 5, s - (PI - 0.05));
    f.evaluate_at(0.0, env);
    f.exchange_event(&mut Vec::new());
    assert!((f.outputs().uavs[0].error_next - (PI - 0.05)).abs() < 1e-12);
    assert!((f.exchange_indicator(0, 0) - 0.05).abs() < 1e-12);
    f.exchange_accept();
    // The copy moves by 0.1: the true error is pi + 0.05, which co-simulation wraps to -pi + 0.05.
    f.set_exchange_state(0, 5, s - (PI - 0.05) - 0.1);
    f.evaluate_at(0.0, env);
    assert!((f.outputs().uavs[0].error_next - (PI + 0.05)).abs() < 1e-12, "continued past pi");
    assert!((f.exchange_indicator(0, 0) + 0.05).abs() < 1e-12, "the indicator changed sign");
    f.exchange_event(&mut Vec::new());
    assert!((f.outputs().uavs[0].error_next - (-PI + 0.05)).abs() < 1e-12, "the event wrapped it");
    assert!((f.exchange_indicator(0, 0) - 0.05).abs() < 1e-12);
    // The indicator of the error from the predecessor (UAV 1 has none in the chain) never fires.
    assert_eq!(f.exchange_indicator(0, 1), PI);
}

/// Between events the branch follows the importer's accepted points, for both errors of an agent
/// with two neighbours (UAV 2 of the chain), and the interaction and speed command follow the
/// continued errors. The copies are set so that the errors walk, an accepted point at a time, from
/// 0 through +-1.5 to 3.0 and -3.0 (principal: each point within pi of the last), then to
/// pi + 0.5 and -(pi + 0.5): within pi of the accepted +-3.0, so both continue past +-pi, where
/// the wrapped errors would be -(pi - 0.5) and pi - 0.5, and the interaction en - ep would change
/// sign. Had the point at +-3.0 not been accepted, the branch would still be that of +-1.5, and
/// the wrapped errors are the nearer ones to it. Last, from the same accepted point, only ep
/// goes past -pi.
///
/// Tolerance: each error is wrap(p - (p - E)), with p the sum of the first evaluation's error and
/// copy; every number on the way is below 2 pi + |E| < 11, so each of the four roundings (p's
/// sum, the copy's difference, the error's difference and the branch's whole turn) is at most half
/// an ulp of 16, 1.8e-15: 1e-14 holds five.
#[test]
fn both_errors_continue_on_the_accepted_branch_and_the_speed_command_follows() {
    use super::phase::speed_command;
    use std::f64::consts::PI;
    let (mut f, env) = formation();
    f.evaluate_at(0.0, env);
    let u = f.outputs().uavs[1];
    let (pn, pp) = (u.error_next + u.desired_next, u.error_prev + u.desired_prev);
    let set_errors = |f: &mut Formation<KinematicAircraft>, en: f64, ep: f64| {
        f.set_exchange_state(1, 5, pn - en);
        f.set_exchange_state(1, 6, pp - ep);
        f.evaluate_at(0.0, env);
        f.outputs().uavs[1]
    };
    for e in [0.0, 1.5, 3.0] {
        let u = set_errors(&mut f, e, -e);
        assert!((u.error_next - e).abs() < 1e-14 && (u.error_prev + e).abs() < 1e-14, "{e}: {u:?}");
        f.exchange_accept();
    }
    let e = PI + 0.5;
    let u = set_errors(&mut f, e, -e);
    assert!((u.error_next - e).abs() < 1e-14, "en continued past pi: {}", u.error_next);
    assert!((u.error_prev + e).abs() < 1e-14, "ep continued past -pi: {}", u.error_prev);
    assert_eq!(u.interaction, u.error_next - u.error_prev);
    assert_eq!(u.speed_cmd, speed_command(f.params(), u.interaction));
    let wrapped = speed_command(f.params(), (u.error_next - 2.0 * PI) - (u.error_prev + 2.0 * PI));
    assert!((u.speed_cmd - wrapped).abs() > 1.0, "the branches' speed commands differ: {} {wrapped}", u.speed_cmd);
    // Both indicators pi - |e| are negative: the importer's root finder sees both switches.
    assert!(f.exchange_indicator(1, 0) < 0.0 && f.exchange_indicator(1, 1) < 0.0);
    // From the same accepted point, only ep past -pi (en stays at 3.0, on the principal branch).
    let u = set_errors(&mut f, 3.0, -e);
    assert!((u.error_next - 3.0).abs() < 1e-14 && (u.error_prev + e).abs() < 1e-14, "{u:?}");
    assert_eq!(u.interaction, u.error_next - u.error_prev);
    assert_eq!(u.speed_cmd, speed_command(f.params(), u.interaction));
}
