//! The orbit guidance around a moving target and in steady wind (model.md section 4;
//! docs/guidance.md): a 4-UAV formation without loss, driven by a master loop with a 0.1 s
//! communication step that sets the target position to v_t t at every step start and the target
//! velocity inputs to v_t. The settled deviation of a UAV is max |d - rho| over t in [600, 900] s,
//! with d its distance to the target at v_t t, computed here from the positions (not from the
//! model's own `radius` output, which is checked against it).
//!
//! Tolerances. Kinematic aircraft: on the relative circle d = rho the commanded heading, its rate
//! feed-forward along the orbit and its airspeed term (`Commands::heading_per_airspeed` times the
//! model's own V') are the exact derivative of the heading the circle needs, so the circle is an
//! invariant set of the closed loop and what is left at 600 s is the exponentially decaying
//! convergence from the start line: 1.1e-10 m in still air, 1.2e-10 to 5.1e-10 m in the cases
//! below. 1e-8 m is a margin of 20 over the worst case and still "zero" for any user. 6-DOF
//! aircraft: its course and roll loops follow the course-rate demand, which varies around the
//! orbit (the relative speed s does), with a lag; measured 0.145 m with the airspeeds held constant
//! (k_theta = 0) and 0.15 to 0.23 m in the cases below. 0.5 m is about twice the worst case: a
//! regression bound, and 4 and 2 times inside the requirements (2 m for a 3 m/s target, 1 m in
//! 3 m/s of wind).

use super::aircraft::Wind;
use super::environment::Environment;
use super::params::{FormationParams, UavModelKind};
use super::simulation::Simulation;
use std::f64::consts::FRAC_1_SQRT_2;

/// The master's communication step (s).
const STEP: f64 = 0.1;
const T_END: f64 = 900.0;
/// Start of the window over which the settled deviation is taken.
const SETTLED: f64 = 600.0;
const KINEMATIC_BOUND: f64 = 1e-8;
const SIX_DOF_BOUND: f64 = 0.5;
/// Today's law (no velocity inputs) misses a 3 m/s target by 7.0 to 7.5 m (kinematic) and 6.4 to
/// 7.1 m (six_dof): more than 5 m for some UAV shows that the inputs are what brings the radius in.
const WITHOUT_INPUTS: f64 = 5.0;

const NORTH: (f64, f64) = (3.0, 0.0);
const EAST: (f64, f64) = (0.0, 3.0);
const SOUTH_WEST: (f64, f64) = (-3.0 * FRAC_1_SQRT_2, -3.0 * FRAC_1_SQRT_2);

fn wind(w: (f64, f64)) -> Wind {
    Wind { north: w.0, east: w.1, down: 0.0 }
}

/// What the master feeds the formation.
#[derive(Clone, Copy)]
struct Scenario {
    target_velocity: (f64, f64),
    wind: (f64, f64),
    /// The master sets the target velocity inputs (false: only the position, today's inputs).
    velocity_inputs: bool,
    step: f64,
}

impl Scenario {
    fn moving(v: (f64, f64)) -> Self {
        Scenario { target_velocity: v, wind: (0.0, 0.0), velocity_inputs: true, step: STEP }
    }
    fn in_wind(w: (f64, f64)) -> Self {
        Scenario { wind: w, ..Self::moving((0.0, 0.0)) }
    }
    fn target(&self, t: f64) -> (f64, f64) {
        (self.target_velocity.0 * t, self.target_velocity.1 * t)
    }
    /// The inputs of the step starting at `t`.
    fn environment(&self, t: f64) -> Environment {
        let (target_north, target_east) = self.target(t);
        let v = if self.velocity_inputs { self.target_velocity } else { (0.0, 0.0) };
        Environment {
            target_north,
            target_east,
            target_velocity_north: v.0,
            target_velocity_east: v.1,
            wind: wind(self.wind),
        }
    }
}

fn params(model: UavModelKind) -> FormationParams {
    FormationParams { lost_uav: 0, uav_model: model, ..FormationParams::defaults(4) }
}

/// Runs the master loop to `t_end`, calling `each` at every communication point.
fn fly(model: UavModelKind, sc: Scenario, t_end: f64, mut each: impl FnMut(&Simulation)) -> Simulation {
    let mut sim = Simulation::new(params(model), sc.environment(0.0), 0.0).expect("simulation");
    let steps = (t_end / sc.step).round() as i32;
    for k in 0..steps {
        sim.advance(f64::from(k + 1) * sc.step, sc.environment(f64::from(k) * sc.step));
        each(&sim);
    }
    sim
}

/// Every UAV's distance to the target at the current communication point.
fn distances(sim: &Simulation, target: (f64, f64)) -> Vec<f64> {
    let m = sim.outputs().uavs.iter().map(|u| u.aircraft.motion);
    m.map(|m| (m.north - target.0).hypot(m.east - target.1)).collect()
}

/// Every UAV's settled deviation, and the simulation at T_END. With the velocity inputs the
/// model's `radius` output, measured around the target extrapolated to the communication point,
/// equals the distance to v_t t within 1e-9 m (the two differ by the rounding of
/// v_t t0 + v_t (t - t0) against v_t t, measured <= 1e-12 m).
fn settled(model: UavModelKind, sc: Scenario) -> (Vec<f64>, Simulation) {
    let rho = params(model).rho;
    let mut dev = vec![0.0_f64; 4];
    let sim = fly(model, sc, T_END, |sim| {
        let t = sim.time();
        if t >= SETTLED {
            let d = distances(sim, sc.target(t));
            for (i, u) in sim.outputs().uavs.iter().enumerate() {
                dev[i] = dev[i].max((d[i] - rho).abs());
                if sc.velocity_inputs {
                    assert!((u.radius - d[i]).abs() < 1e-9, "radius output {} vs {}", u.radius, d[i]);
                }
            }
        }
    });
    (dev, sim)
}

fn settled_deviation(model: UavModelKind, sc: Scenario) -> Vec<f64> {
    settled(model, sc).0
}

/// The deviations in scientific notation.
fn sci(dev: &[f64]) -> String {
    let parts: Vec<String> = dev.iter().map(|d| format!("{d:.2e}")).collect();
    parts.join(", ")
}

fn worst(dev: &[f64]) -> f64 {
    dev.iter().copied().fold(0.0, f64::max)
}

/// Checks every case against `bound`, printing the deviations.
fn check(model: UavModelKind, cases: &[(&str, Scenario)], bound: f64) {
    for (name, sc) in cases {
        let dev = settled_deviation(model, *sc);
        eprintln!("{model:?}, {name}: settled max |d - rho| per UAV {} m (bound {bound:e})", sci(&dev));
        assert!(worst(&dev) < bound, "{model:?}, {name}: {dev:?}");
    }
}

/// Today's inputs (the position only) against the new ones, for a 3 m/s target moving north.
fn check_improvement(model: UavModelKind, bound: f64) {
    let without = settled_deviation(model, Scenario { velocity_inputs: false, ..Scenario::moving(NORTH) });
    let with = settled_deviation(model, Scenario::moving(NORTH));
    eprintln!("{model:?}, 3 m/s target: without velocity inputs {:.3} m, with {:.3e} m", worst(&without), worst(&with));
    assert!(worst(&without) > WITHOUT_INPUTS, "{without:?}");
    assert!(worst(&with) < bound, "{with:?}");
}

#[test]
fn kinematic_orbits_a_moving_target_exactly() {
    check(
        UavModelKind::Kinematic,
        &[("3 m/s east", Scenario::moving(EAST)), ("3 m/s south-west", Scenario::moving(SOUTH_WEST))],
        KINEMATIC_BOUND,
    );
    check_improvement(UavModelKind::Kinematic, KINEMATIC_BOUND);
}

#[test]
fn six_dof_orbits_a_moving_target_within_half_a_metre() {
    check(UavModelKind::SixDof, &[("3 m/s east", Scenario::moving(EAST))], SIX_DOF_BOUND);
    check_improvement(UavModelKind::SixDof, SIX_DOF_BOUND);
}

#[test]
fn kinematic_orbits_a_standing_target_in_wind_exactly() {
    check(
        UavModelKind::Kinematic,
        &[
            ("wind 3 m/s north", Scenario::in_wind(NORTH)),
            ("wind 3 m/s east", Scenario::in_wind(EAST)),
            ("wind 3 m/s south-west", Scenario::in_wind(SOUTH_WEST)),
        ],
        KINEMATIC_BOUND,
    );
}

#[test]
fn six_dof_orbits_a_standing_target_in_wind_within_half_a_metre() {
    check(
        UavModelKind::SixDof,
        &[("wind 3 m/s north", Scenario::in_wind(NORTH)), ("wind 3 m/s east", Scenario::in_wind(EAST))],
        SIX_DOF_BOUND,
    );
}

/// Target and wind together: a = v_t - wind has |a| = 4.2 m/s.
#[test]
fn moving_target_in_wind() {
    let sc = Scenario { wind: EAST, ..Scenario::moving(NORTH) };
    check(UavModelKind::Kinematic, &[("3 m/s north, wind 3 m/s east", sc)], KINEMATIC_BOUND);
    check(UavModelKind::SixDof, &[("3 m/s north, wind 3 m/s east", sc)], SIX_DOF_BOUND);
}

/// With the position extrapolated within a step, a constant-velocity target is the same function
/// of time whatever the communication step, so runs with steps 0.1, 0.3, 0.5 and 1 s (all
/// multiples of the 0.01 s RK4 step) differ only by rounding: measured 1.4e-10 m at 300 s; bound
/// 1e-8 m. (Holding the position instead would move the target in jumps of v_t times the step.)
#[test]
fn the_communication_step_does_not_matter() {
    let positions = |step: f64| {
        let sim = fly(UavModelKind::Kinematic, Scenario { step, ..Scenario::moving(NORTH) }, 300.0, |_| {});
        assert_eq!(sim.time(), 300.0);
        sim.outputs().uavs.iter().map(|u| (u.aircraft.motion.north, u.aircraft.motion.east)).collect::<Vec<_>>()
    };
    let reference = positions(STEP);
    for step in [0.3, 0.5, 1.0] {
        let p = positions(step);
        let diff = p.iter().zip(&reference).map(|(a, b)| (a.0 - b.0).hypot(a.1 - b.1)).fold(0.0, f64::max);
        eprintln!("communication step {step} s: positions at 300 s within {diff:.2e} m of the 0.1 s run");
        assert!(diff < 1e-8, "step {step}: {diff}");
    }
}

/// A target faster than any UAV can fly (16 m/s; V_max = 14 m/s) cannot be orbited: every UAV is
/// flagged at the first communication point (t = 0, the flag is part of the initial update) and
/// the flag keeps that time (it is raised once per run). Meanwhile the UAVs chase it: without
/// wind the saturated ground velocity is v_eff + s u with v_eff along v_t and s > 0, so the course
/// lies between the target's direction of motion and the field's direction u, which is within 5
/// degrees of the line of sight at these distances (> 400 m: 90 - atan(4 * 3) = 4.8 degrees); the
/// test allows 10 degrees around that cone (the 6-DOF lags its command a little). Measured at
/// 60 s: courses 0.0 to 0.3 degrees from north with lines of sight from -21 to +14 degrees, i.e.
/// the UAVs trail the target along its motion (s is small there, v_eff takes 99 % of V). When the
/// target
/// stops at 60 s they return to the orbit and settle as in still air (kinematic 1.1e-10 m,
/// six_dof 2.3e-9 m; bounds 1e-8 and 1e-6 m).
#[test]
fn an_unorbitable_target_is_flagged_once_and_chased() {
    use super::angles::wrap;
    const CONE_MARGIN: f64 = 10.0;
    for (model, bound) in [(UavModelKind::Kinematic, 1e-8), (UavModelKind::SixDof, 1e-6)] {
        let stop = 60.0;
        let v = 16.0;
        let env = |t0: f64| {
            let moving = t0 < stop - 1e-9;
            Environment {
                target_north: v * t0.min(stop),
                target_velocity_north: if moving { v } else { 0.0 },
                ..Environment::default()
            }
        };
        let mut sim = Simulation::new(params(model), env(0.0), 0.0).expect("simulation");
        assert_eq!(sim.unorbitable(), &[Some(0.0); 4], "{model:?}: flagged at the start");
        let mut dev = [0.0_f64; 4];
        for k in 0..9000 {
            let t0 = f64::from(k) * STEP;
            sim.advance(f64::from(k + 1) * STEP, env(t0));
            let t = sim.time();
            if (t - stop).abs() < 1e-9 {
                for u in &sim.outputs().uavs {
                    let m = u.aircraft.motion;
                    // Directions from north (the target's motion), degrees.
                    let sight = (-m.east).atan2(v * stop - m.north).to_degrees();
                    let course = wrap(m.course).to_degrees();
                    eprintln!(
                        "{model:?}: at {stop} s, distance {:.1} m, line of sight {sight:.1} deg, course {course:.1} deg",
                        u.radius
                    );
                    let (lo, hi) = (sight.min(0.0) - CONE_MARGIN, sight.max(0.0) + CONE_MARGIN);
                    assert!((lo..=hi).contains(&course), "{model:?}: course {course} outside [{lo}, {hi}]");
                }
            }
            if t >= SETTLED {
                for (i, u) in sim.outputs().uavs.iter().enumerate() {
                    dev[i] = dev[i].max((u.radius - 100.0).abs());
                }
            }
        }
        assert_eq!(sim.unorbitable(), &[Some(0.0); 4], "{model:?}: the first time is kept");
        eprintln!("{model:?}: back on the orbit after the chase, settled deviation {} m", sci(&dev));
        assert!(worst(&dev) < bound, "{model:?}: {dev:?}");
    }
}

/// Fast but orbitable: a 9 m/s target (|a| < 0.99 V_min = 9.9 m/s) raises no flag, and the
/// kinematic orbit is still exact (measured 5.1e-10 m; bound as above).
#[test]
fn a_fast_orbitable_target_is_not_flagged() {
    let (dev, sim) = settled(UavModelKind::Kinematic, Scenario::moving((9.0, 0.0)));
    assert!(sim.unorbitable().iter().all(Option::is_none), "{:?}", sim.unorbitable());
    eprintln!("Kinematic, 9 m/s target: settled deviation {} m", sci(&dev));
    assert!(worst(&dev) < KINEMATIC_BOUND, "{dev:?}");
}
