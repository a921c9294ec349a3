//! The formation's event and step machinery (formation.rs): where the integrator lands, how many
//! RK4 steps it takes, when losses and re-linkings happen, model time versus elapsed time, and
//! the checks of a restored formation. A child module of `formation`, so that `check` can be
//! shown corrupted formations.
//!
//! Tolerances. Most assertions here are exact: two runs that perform the same floating-point
//! operations in the same order give the same bits, so where the code promises that an event
//! between communication points is integrated as if it were one, or that a run does not depend on
//! where its clock starts, the runs must agree bit for bit, and a count of RK4 steps is an
//! integer.

use super::*;
use crate::model::aircraft::kinematic::{KinematicAircraft, KinematicState};
use crate::model::aircraft::{AircraftReport, Commands, Kinematics, Wind};
use crate::model::guidance::Steering;
use crate::model::lanes::{F64x4, LANES};
use crate::model::params::{InitialCondition, UavModelKind};
use crate::model::phase::OrbitPosition;
use crate::model::topology::Neighbours;
use std::cell::Cell;

fn kinematic(n: usize) -> FormationParams {
    FormationParams {
        adaptation: AdaptationMode::Off,
        lost_uav: 0,
        uav_model: UavModelKind::Kinematic,
        ..FormationParams::defaults(n)
    }
}

/// Wind and a moving target, so that the wind triangle and the stages' times matter (the target
/// is extrapolated to each).
fn windy_moving_target() -> Environment {
    Environment {
        wind: Wind { north: 1.0, east: -0.5, down: 0.0 },
        target_velocity_north: 0.8,
        target_velocity_east: -0.4,
        ..Environment::default()
    }
}

/// Gust noise for `n` UAVs, different for each, where the aircraft takes any (none otherwise).
fn some_noise<A: Aircraft>(f: &Formation<A>, n: usize) -> Vec<GustNoise> {
    match f.aircraft.uses_gust_noise() {
        true => (0..n).map(|i| GustNoise { u: (i as f64).sin(), v: -0.3 * (i % 7) as f64, w: 1.5 }).collect(),
        false => Vec::new(),
    }
}

fn start(p: FormationParams) -> Formation<KinematicAircraft> {
    Formation::new(p, KinematicAircraft::default(), Environment::default(), 0.0)
}

/// Advances from the current time to `t_end` through the communication points k `step`
/// (k = 1, 2, ...; the last one `t_end`), collecting the events; the `extra` communication
/// points are inserted where they fall.
fn advance_to<A: Aircraft>(f: &mut Formation<A>, t_end: f64, step: f64, extra: &[f64]) -> Vec<FormationEvent> {
    let mut events = Vec::new();
    let mut k = 1.0;
    while f.time() < t_end {
        let grid = (k * step).min(t_end);
        if grid <= f.time() {
            k += 1.0;
            continue;
        }
        let t = extra.iter().copied().find(|&x| x > f.time() && x < grid).unwrap_or(grid);
        events.extend(f.advance(t, Environment::default()));
    }
    events
}

// ---------------------------------------------------------------------------------------------
// Events between communication points

/// A loss at 300.005 s and its detection at 320.008 s lie between the 0.5 s communication points
/// and off the 0.01 s RK4 grid. The integrator must stop exactly on each (`pending_events`) and
/// go on from there, which is what it does when the master puts a communication point there:
/// both runs then perform the same operations (the target is still, so the step start that
/// differs between them does not enter), and they agree bit for bit, states and outputs, at
/// 330 s. A run that stepped over an event and fired it at the end of the step would differ: the
/// steps around the event would be other steps.
#[test]
fn an_event_between_communication_points_is_integrated_as_a_communication_point() {
    let p = FormationParams { lost_uav: 3, loss_time: 300.005, detection_delay: 20.003, ..kinematic(4) };
    let (mut a, mut b) = (start(p.clone()), start(p.clone()));
    let events = advance_to(&mut a, 330.0, 0.5, &[]);
    let detection = p.loss_time + p.detection_delay;
    let events_b = advance_to(&mut b, 330.0, 0.5, &[p.loss_time, detection]);
    assert_eq!(
        events,
        vec![FormationEvent::Lost { uav: 2, time: 300.005 }, FormationEvent::Relinked { uav: 2, time: detection }]
    );
    assert_eq!(events, events_b);
    assert_eq!(a.state(), b.state(), "the events are not landed on exactly");
    assert_eq!(a.outputs(), b.outputs());
}

/// The lost UAV freezes at its state at the loss time itself: bit for bit the state a run without
/// the loss has at a communication point at 300.005 s (up to the loss both runs perform the same
/// operations: the pending loss only cuts the step at 300.005 s, as the communication point
/// does). A loss fired at the end of the RK4 step after its time would freeze the UAV 0.01 s
/// later, 0.12 m further along the orbit.
#[test]
fn a_lost_uav_freezes_at_its_state_at_the_loss_time() {
    let p = FormationParams { lost_uav: 3, loss_time: 300.005, ..kinematic(4) };
    let mut lossy = start(p.clone());
    advance_to(&mut lossy, 300.5, 0.5, &[]);
    let mut reference = start(FormationParams { lost_uav: 0, ..p });
    advance_to(&mut reference, 300.005, 0.5, &[]);
    assert_eq!(reference.time(), 300.005);
    assert_eq!(lossy.status()[2], UavStatus { alive: false, lost_at: Some(300.005), linked: false });
    assert_eq!(lossy.state().aircraft[2], reference.state().aircraft[2]);
    assert_eq!(lossy.outputs().uavs[2].phase, reference.outputs().uavs[2].phase);
}

/// A lost agent's copies of the desired shifts freeze with its aircraft (`derivative_into`), even
/// with the adaptation law on and before the re-linking (detection after 10 s, so the lost agent
/// still has its neighbours and errors that are not zero): in the ring with adaptation always on,
/// UAV 3 lost at 0.3 s keeps the copies it had then, bit for bit, while a living agent's copies
/// move (the law is acting).
/// Nobody reads a lost agent's copies in co-simulation, but they are continuous states: Model
/// Exchange and a saved FMU state show them.
#[test]
fn a_lost_agents_copies_freeze_with_adaptation_on() {
    let p = FormationParams {
        adaptation: AdaptationMode::Always,
        topology: crate::model::params::Topology::Ring,
        lost_uav: 3,
        loss_time: 0.3,
        detection_delay: 10.0,
        ..kinematic(4)
    };
    let mut f = start(p);
    advance_to(&mut f, 0.3, 0.1, &[]);
    let (lost_at_loss, living_at_loss) = (f.state().copies[2], f.state().copies[0]);
    advance_to(&mut f, 2.0, 0.1, &[]);
    assert!(!f.status()[2].alive && f.status()[2].linked, "lost, not yet re-linked");
    assert_eq!(f.state().copies[2], lost_at_loss, "the lost agent's copies");
    assert_ne!(f.state().copies[0], living_at_loss, "a living agent's copies adapt");
}

/// The re-linking happens at loss + detection_delay, not before: until then the lost UAV stays a
/// member of the graph (its neighbours keep using its last state), and the Relinked event comes
/// out of the communication step that contains the due time. Loss at 300 s, delay 20.003 s.
#[test]
fn relinking_waits_for_the_detection_delay() {
    let p = FormationParams { lost_uav: 3, loss_time: 300.0, detection_delay: 20.003, ..kinematic(4) };
    let mut f = start(p);
    let before = advance_to(&mut f, 320.0, 0.5, &[]);
    assert_eq!(before, vec![FormationEvent::Lost { uav: 2, time: 300.0 }]);
    assert_eq!(f.status()[2], UavStatus { alive: false, lost_at: Some(300.0), linked: true });
    assert_eq!(f.neighbours[..], neighbours(Topology::Chain, &[true; 4]), "still linked through UAV 3");
    let then = f.advance(320.5, Environment::default());
    assert_eq!(then, vec![FormationEvent::Relinked { uav: 2, time: 300.0 + 20.003 }]);
    assert!(!f.status()[2].linked);
    assert_eq!(f.neighbours[..], neighbours(Topology::Chain, &[true, true, false, true]));
}

/// Event times within `TIME_EPS` (relative) of the current time are that time: a detection delay
/// of 1e-10 s, far below TIME_EPS times the loss time (3e-7 s at 300 s), re-links at the loss
/// itself, as a delay of 0 does, and the integrator takes no 1e-10 s step to reach it: the run is
/// bit for bit the run with no delay; only the Relinked event carries its due time.
#[test]
fn a_detection_within_the_time_tolerance_is_at_the_loss() {
    let p = FormationParams { lost_uav: 3, loss_time: 300.0, ..kinematic(4) };
    let mut tiny = start(FormationParams { detection_delay: 1e-10, ..p.clone() });
    let mut zero = start(FormationParams { detection_delay: 0.0, ..p });
    let events = advance_to(&mut tiny, 310.0, 0.5, &[]);
    advance_to(&mut zero, 310.0, 0.5, &[]);
    assert_eq!(
        events,
        vec![FormationEvent::Lost { uav: 2, time: 300.0 }, FormationEvent::Relinked { uav: 2, time: 300.0 + 1e-10 }]
    );
    assert_eq!(tiny.state(), zero.state());
}

/// lost_uav = 0 means no loss: loss_time then has no effect at all, not even on the integration
/// grid. A loss time of 0.005 s (off the 0.01 s grid, inside the first step) gives bit for bit the
/// run of a loss time that is never reached; had the integrator stopped there, the first step
/// would be two steps of 0.005 s, whose RK4 truncation error is another.
#[test]
fn without_a_lost_uav_the_loss_time_changes_nothing() {
    let mut a = start(FormationParams { loss_time: 0.005, ..kinematic(4) });
    let mut b = start(FormationParams { loss_time: 1e9, ..kinematic(4) });
    assert!(advance_to(&mut a, 20.0, 0.5, &[]).is_empty());
    advance_to(&mut b, 20.0, 0.5, &[]);
    assert_eq!(a.state(), b.state());
    assert!(a.status().iter().all(|s| s.alive && s.linked));
}

/// `pending_events().next` is the earliest pending event *strictly after* the current time: the
/// integrator's next stop must lie ahead of it. In a run every event due at the current time has
/// already fired (at construction, in `lose_now` and at each step's end), so the integrator never
/// shows it one at the current time; here the formation is set up with one on purpose, a loss and
/// then a detection exactly at the current time, which must not be returned, while a later one
/// must. (A `>=` in the filter returns the current time, a step of zero length.) Such an event is
/// the earliest of all (`earliest`: what tells the integrator that `fire_due_events` has work).
#[test]
fn the_next_event_lies_strictly_after_the_current_time() {
    let mut f = start(FormationParams { lost_uav: 2, loss_time: 100.0, detection_delay: 5.0, ..kinematic(4) });
    advance_to(&mut f, 50.0, 0.5, &[]);
    assert_eq!(f.pending_events().next, Some(100.0));
    f.params.loss_time = f.time;
    assert_eq!(f.pending_events().next, None, "a pending loss at the current time is not ahead");
    assert_eq!(f.pending_events().earliest, Some(f.time), "but it is pending");
    f.params.loss_time = 100.0;
    f.scheduled_loss_done = true;
    f.status[1] = UavStatus { alive: false, lost_at: Some(f.time - 5.0), linked: true };
    assert_eq!(f.pending_events().next, None, "a pending detection at the current time is not ahead");
    assert_eq!(f.pending_events().earliest, Some(f.time), "but it is pending");
    f.status[1].lost_at = Some(f.time - 2.0);
    assert_eq!(f.pending_events().next, Some(53.0));
    assert_eq!(f.pending_events().earliest, Some(53.0));
}

// ---------------------------------------------------------------------------------------------
// Model time and elapsed time

/// Started at model time 1000 s with the loss at model time 1300 s: the loss happens 300 s after
/// the start, and the run is bit for bit the run started at 0 with the loss at 300 s (the
/// integration runs in elapsed time, `start_time`); only the events' times are model times.
#[test]
fn events_are_in_model_time_and_the_run_in_elapsed_time() {
    let p = FormationParams { lost_uav: 3, loss_time: 300.0, detection_delay: 5.0, ..kinematic(4) };
    let mut at_zero = start(p.clone());
    let mut at_epoch = Formation::new(
        FormationParams { loss_time: 1300.0, ..p },
        KinematicAircraft::default(),
        Environment::default(),
        1000.0,
    );
    assert_eq!((at_epoch.start_time(), at_epoch.time()), (1000.0, 0.0));
    let events = advance_to(&mut at_zero, 310.0, 0.5, &[]);
    let epoch_events = advance_to(&mut at_epoch, 310.0, 0.5, &[]);
    assert_eq!(
        events,
        vec![FormationEvent::Lost { uav: 2, time: 300.0 }, FormationEvent::Relinked { uav: 2, time: 305.0 }]
    );
    assert_eq!(
        epoch_events,
        vec![FormationEvent::Lost { uav: 2, time: 1300.0 }, FormationEvent::Relinked { uav: 2, time: 1305.0 }]
    );
    assert_eq!(at_epoch.status()[2].lost_at, Some(300.0), "lost_at is elapsed time");
    assert_eq!(at_zero.state(), at_epoch.state());
}

// ---------------------------------------------------------------------------------------------
// The RK4 grid: exactly one step of step_size per step_size of time

thread_local! {
    /// Calls of `Counting::derivative` on this test's thread.
    static DERIVATIVES: Cell<u64> = const { Cell::new(0) };
}

/// The kinematic aircraft, counting its right-hand-side evaluations: RK4 evaluates it 4 times per
/// step for every alive UAV.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
struct Counting(KinematicAircraft);

impl Aircraft for Counting {
    type State = KinematicState;
    type Frame = ();
    const STEERING: Steering = KinematicAircraft::STEERING;
    fn initial_state(&self, init: &InitialCondition, airspeed: f64, wind: &Wind) -> KinematicState {
        self.0.initial_state(init, airspeed, wind)
    }
    fn derivative(&self, x: &KinematicState, cmd: &Commands, wind: &Wind, noise: &GustNoise) -> KinematicState {
        DERIVATIVES.with(|c| c.set(c.get() + 1));
        self.0.derivative(x, cmd, wind, noise)
    }
    fn kinematics(&self, x: &KinematicState, wind: &Wind) -> Kinematics {
        self.0.kinematics(x, wind)
    }
    fn stage_kinematics(&self, x: &KinematicState, wind: &Wind) -> (Kinematics, ()) {
        self.0.stage_kinematics(x, wind)
    }
    fn report(&self, x: &KinematicState, motion: Kinematics, cmd: &Commands, wind: &Wind) -> AircraftReport {
        self.0.report(x, motion, cmd, wind)
    }
}

/// RK4 steps taken by `f` while advancing to `t_end` in communication steps of `step`.
fn steps_to(f: &mut Formation<Counting>, t_end: f64, step: f64) -> u64 {
    let before = DERIVATIVES.with(Cell::get);
    advance_to(f, t_end, step, &[]);
    let calls = DERIVATIVES.with(Cell::get) - before;
    let per_step = 4 * f.status().iter().filter(|s| s.alive).count() as u64;
    assert_eq!(calls % per_step, 0);
    calls / per_step
}

/// A communication step of 0.3 s is 30 RK4 steps of 0.01 s: 100 s are 10000 steps, whatever the
/// communication steps (0.3 s, then a last one of 0.1 s). The sum of thirty 0.01 s steps misses
/// the communication point by a few ulp of the time (0.01 is not a binary fraction); when it
/// falls short the remainder is such a sliver (< 1e-12 s here), which the step before must absorb
/// (`TIME_EPS`, relative to the time) instead of becoming a 31st step. The same at elapsed times
/// around 20000 s (5.6 hours), where an ulp of the time is 3.6e-12 s and a sliver up to ~1e-10 s,
/// still far below TIME_EPS times the time (2e-5 s): a tolerance that did not grow with the time
/// would take those slivers as extra steps. (The way there is flown at step_size 0.5 s, which
/// the kinematic formation integrates stably: its fastest rate is the 1 1/s lags, h lambda = 0.5
/// within RK4's stability interval 2.78.)
#[test]
fn one_rk4_step_per_step_size_whatever_the_communication_steps() {
    let p = kinematic(4);
    let mut f = Formation::new(p.clone(), Counting::default(), Environment::default(), 0.0);
    assert_eq!(steps_to(&mut f, 100.0, 0.3), 10_000);
    assert_eq!(steps_to(&mut f, 200.0, 0.5), 10_000);
    f.retune(FormationParams { step_size: 0.5, ..p.clone() });
    assert_eq!(steps_to(&mut f, 20_000.0, 100.0), 39_600);
    f.retune(p);
    assert_eq!(steps_to(&mut f, 20_100.0, 0.3), 10_000);
}

/// An advance ends exactly on its communication point, bit for bit, also when the last step is
/// shorter than step_size and starts before half of that point, where stop - time is rounded and
/// time + (stop - time) can miss stop by an ulp: 400 fresh formations advanced to a then b with
/// b > 2 a and b - a < step_size (a from 1e-5 s to 4e-3 s, b = 2.37 a + 1.3e-6 s). Exact, as the
/// time is set, not summed.
#[test]
fn an_advance_ends_exactly_on_its_communication_point() {
    let mut missed = 0;
    for j in 1..=400 {
        let a = f64::from(j) * 1e-5;
        let b = 2.37 * a + 1.3e-6;
        let mut f = start(kinematic(4));
        f.advance(a, Environment::default());
        f.advance(b, Environment::default());
        assert_eq!(f.time().to_bits(), b.to_bits(), "advanced to {a} then {b}: at {}", f.time());
        missed += usize::from(a + (b - a) != b);
    }
    // The case the exact landing is for occurs among them (else the test would show nothing).
    assert!(missed > 0, "no case where time + (stop - time) misses stop");
}

// ---------------------------------------------------------------------------------------------
// The checks of a restored formation

/// `check` accepts the formation as built and refuses each inconsistency a corrupted or foreign
/// snapshot can carry: other parameters, a vector of the wrong length, a neighbour index out of
/// range, a time that is not finite or negative, a non-finite start time, a step start after the
/// current time.
#[test]
fn check_refuses_each_inconsistency() {
    let p = FormationParams { lost_uav: 3, ..kinematic(4) };
    let mut f = start(p.clone());
    advance_to(&mut f, 10.0, 0.5, &[]);
    assert_eq!(f.check(&p), Ok(()));
    let inconsistent = |g: &Formation<KinematicAircraft>| matches!(g.check(&p), Err(FormationError::Inconsistent(_)));

    assert!(matches!(f.check(&FormationParams { v0: 13.0, ..p.clone() }), Err(FormationError::Inconsistent(_))));

    let shape = |what: &'static str, g: Formation<KinematicAircraft>| {
        assert_eq!(g.check(&p), Err(FormationError::Shape { what, len: 3, expected: 4 }), "{what}");
    };
    let mut g = f.clone();
    g.state.aircraft.pop();
    shape("aircraft states", g);
    let mut g = f.clone();
    g.state.copies.pop();
    shape("desired copies", g);
    let mut g = f.clone();
    g.status.pop();
    shape("UAV status", g);
    let mut g = f.clone();
    let mut agents = g.neighbours.to_vec();
    agents.pop();
    g.neighbours = agents.into();
    shape("neighbours", g);
    let mut g = f.clone();
    g.outputs.uavs.pop();
    shape("outputs", g);
    let mut g = f.clone();
    g.unorbitable.pop();
    shape("unorbitable flags", g);

    for (succ, pred) in [(Some(4), None), (None, Some(7))] {
        let mut g = f.clone();
        let mut agents = g.neighbours.to_vec();
        agents[1] = Neighbours { succ, pred };
        g.neighbours = agents.into();
        assert!(inconsistent(&g), "neighbours {succ:?} {pred:?}");
    }
    let mut g = f.clone();
    let mut agents = g.neighbours.to_vec();
    agents[1] = Neighbours { succ: Some(3), pred: Some(0) };
    g.neighbours = agents.into();
    assert_eq!(g.check(&p), Ok(()), "indices in range are fine");

    for time in [f64::NAN, f64::INFINITY, -1.0] {
        let mut g = f.clone();
        (g.time, g.step_start) = (time, time.min(0.0));
        assert!(inconsistent(&g), "time {time}");
    }
    for start_time in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut g = f.clone();
        g.start_time = start_time;
        assert!(inconsistent(&g), "start time {start_time}");
    }
    let mut g = f.clone();
    g.step_start = g.time + 0.5;
    assert!(inconsistent(&g), "step start after the time");
    let mut g = f.clone();
    (g.time, g.step_start, g.start_time) = (0.0, 0.0, -50.0);
    assert_eq!(g.check(&p), Ok(()), "time 0 and a negative start time are fine");
}

/// The bits of a formation's whole state and outputs.
fn fingerprint<A: Aircraft>(f: &Formation<A>) -> Vec<u64> {
    let state = postcard::to_allocvec(f.state()).expect("a state serializes");
    let outputs = f.outputs().uavs.iter().flat_map(|u| {
        [
            u.aircraft.motion.north,
            u.aircraft.motion.east,
            u.aircraft.motion.airspeed,
            u.aircraft.roll,
            u.phase,
            u.speed_cmd,
        ]
    });
    state.into_iter().map(u64::from).chain(outputs.map(f64::to_bits)).collect()
}

/// Any number of threads gives the same bits (stage.rs): the formation is split into ranges of
/// UAVs whose numbers do not depend on the split. 1030 UAVs (ranges of 256 and a short last one,
/// not a multiple of the lane width), with a loss and re-linking mid-run, on 2, 3 and all cores
/// against one; the 6-DOF with moderate gusts too (its default, one by one `derivatives`).
#[test]
fn threads_give_the_same_bits() {
    let run = |threads: i32, model: UavModelKind, n: usize, t_end: f64| -> Vec<u64> {
        let p = FormationParams {
            threads,
            uav_model: model,
            lost_uav: 7,
            loss_time: 0.35,
            gusts: crate::model::params::GustIntensity::Moderate,
            ..FormationParams::defaults(n)
        };
        let env = windy_moving_target();
        let mut sim = crate::model::simulation::Simulation::new(p, env, 0.0).expect("builds");
        let mut t = 0.0;
        while t < t_end {
            t += 0.1;
            sim.advance(t, env);
        }
        match &sim {
            crate::model::simulation::Simulation::Kinematic(f) => fingerprint(f),
            crate::model::simulation::Simulation::SixDof(f) => fingerprint(f),
        }
    };
    let one = run(1, UavModelKind::Kinematic, 1030, 1.0);
    for threads in [2, 3, 0] {
        assert!(run(threads, UavModelKind::Kinematic, 1030, 1.0) == one, "kinematic, {threads} threads");
    }
    let one = run(1, UavModelKind::SixDof, 600, 0.5);
    assert!(run(2, UavModelKind::SixDof, 600, 0.5) == one, "six_dof, 2 threads");
}

/// The pooled step's windows (pooled_step.rs) reach as far as the links do, in ranges of 256
/// UAVs (64 blocks) on 2 threads: every UAV linked (neighbours one block apart); around the
/// border between the first two ranges only every twelfth UAV linked (200..320: links three
/// blocks long, halos of twelve blocks); a gap of 40 unlinked UAVs (eleven blocks: halos
/// longer than the ranges allow, so the step runs on one thread). In a chain and in a ring
/// (whose closing link joins the last block to the first), the adaptation on, wind and a moving
/// target, 2 threads give the bits of one. Windows that do not wrap round, or halos that do not
/// grow with the reach (4 blocks whatever the links), fail it (by hand). The halo of 4 reach
/// blocks is the bound for any aircraft (four stages, each reading neighbours `reach` blocks
/// away); the kinematic aircraft needs less, since a neighbour's speed command moves its orbit
/// angle only two stages later (command -> airspeed -> position): halos of 4 + reach blocks
/// pass here too (checked by hand, with the angles outside the window NaN).
#[test]
fn pooled_windows_reach_as_far_as_the_links() {
    use crate::model::params::Topology;
    use crate::model::topology::neighbours;
    let env = windy_moving_target();
    let n = 1030;
    // (label, which UAVs are linked, the links' reach)
    type Case = (&'static str, fn(usize) -> bool, usize);
    let cases: [Case; 3] = [
        ("all", |_| true, 1),
        ("sparse", |i| !(200..320).contains(&i) || i.is_multiple_of(12), 3),
        ("gap", |i| !(500..540).contains(&i), 11),
    ];
    for topology in [Topology::Chain, Topology::Ring] {
        for &(label, linked, reach) in &cases {
            let run = |threads: i32| {
                let p = FormationParams { threads, topology, adaptation: AdaptationMode::Always, ..kinematic(n) };
                let mut f = start(p);
                let linked: Vec<bool> = (0..n).map(linked).collect();
                f.neighbours = neighbours(topology, &linked).into();
                assert_eq!(f.neighbours.reach(), reach, "{topology:?}, {label}");
                for k in 1..=5 {
                    f.advance(0.1 * k as f64, env);
                }
                fingerprint(&f)
            };
            assert!(run(2) == run(1), "{topology:?}, {label}");
        }
    }
}

/// On one thread an RK4 step is one call, its four stages in a loop over one stage state and
/// one geometry (`one_thread_step.rs`). It performs the operations of the textbook in-place step,
/// `integrator::rk4_step_in_place` over `derivative_into` (Model Exchange's right-hand side), in
/// their order, so each step must give the same bits: 9 UAVs (a short last block) with one lost
/// and its neighbours re-linked, adaptation on, wind and a moving target; the 6-DOF with gust
/// noise; in the version `rk4_step` runs (AVX2 where the CPU has it) and in the build's baseline.
/// A stage that read the wrong stage state, geometry or time, or combined the wrong rates, would
/// differ.
#[test]
fn one_thread_step_is_the_textbook_step() {
    use crate::model::integrator::{Rk4Buffers, rk4_step_in_place};
    use crate::model::simulation::Simulation;
    fn check<A: Aircraft>(f: &Formation<A>, label: &str) {
        assert!(f.pool.get().is_none(), "{label}: one thread");
        assert!(f.status.iter().any(|s| !s.alive), "{label}: a UAV is lost");
        let n = f.state.aircraft.len();
        let noise = some_noise(f, n);
        let (t, h) = (f.time, 0.01);
        let mut ws = Workspace { noise: noise.clone(), ..Workspace::default() };
        let mut fused = f.state.clone();
        f.rk4_step(t, &mut fused, h, &mut ws, None);
        let (mut textbook, mut buffers, mut geometry) = (f.state.clone(), Rk4Buffers::default(), Geometry::default());
        rk4_step_in_place(t, &mut textbook, h, &mut buffers, |t, x, rate| {
            f.derivative_into(t, x, &noise, &mut geometry, rate)
        });
        let bytes = |x: &FormationState<A::State>| postcard::to_allocvec(x).expect("a state serializes");
        assert!(fused != f.state, "{label}: the step moves the state");
        assert_eq!(bytes(&fused), bytes(&textbook), "{label}: at t = {t}");
        // The build's baseline version (`isa.rs`; `rk4_step` runs the AVX2 one where the CPU has it).
        let (mut baseline, mut ws) = (f.state.clone(), Workspace { noise, ..Workspace::default() });
        f.rk4_step_in(t, &mut baseline, h, &mut ws);
        assert_eq!(bytes(&baseline), bytes(&textbook), "{label}: the baseline version at t = {t}");
    }
    let env = windy_moving_target();
    for model in [UavModelKind::Kinematic, UavModelKind::SixDof] {
        let p = FormationParams {
            uav_model: model,
            adaptation: AdaptationMode::Always,
            lost_uav: 6,
            loss_time: 0.2,
            gusts: crate::model::params::GustIntensity::Moderate,
            ..FormationParams::defaults(9)
        };
        let mut sim = Simulation::new(p, env, 0.0).expect("builds");
        for t in [0.3, 0.5, 0.7] {
            sim.advance(t, env);
            match &sim {
                Simulation::Kinematic(f) => check(f, "kinematic"),
                Simulation::SixDof(f) => check(f, "six_dof"),
            }
        }
    }
}

/// A kinematic formation of at most four UAVs takes its one-thread RK4 step in lanes
/// (`small_step.rs`): the same bits as the general step (`rk4_step_of`) for one to four UAVs
/// (fewer than four: a short block), chain and ring, adaptation on and off, every UAV linked to
/// the next and the previous lane or (UAV 2 lost at 0.05 s and its neighbours re-linked around
/// it) to other lanes, in wind around a moving target; through `rk4_step`, in the version it
/// runs (AVX2 where the CPU has it), and in the build's baseline. All four instances of the
/// step are met. Five UAVs, and Model Exchange's error branches, take the general step.
#[test]
fn the_small_step_is_the_general_step() {
    use crate::model::params::Topology;
    let env = windy_moving_target();
    let bytes = |x: &FormationState<KinematicState>| postcard::to_allocvec(x).expect("a state serializes");
    let mut instances = std::collections::BTreeSet::new();
    for n in 1..=LANES {
        for topology in [Topology::Chain, Topology::Ring] {
            for adaptation in [AdaptationMode::Off, AdaptationMode::Always] {
                for lost_uav in [0, 2] {
                    let p = FormationParams { topology, adaptation, lost_uav, loss_time: 0.05, ..kinematic(n) };
                    let mut f = Formation::new(p, KinematicAircraft::default(), env, 0.0);
                    f.advance(0.2, env);
                    let label = format!("{n} UAVs, {topology:?}, {adaptation:?}, UAV {lost_uav} lost");
                    assert_eq!(f.status.iter().all(|s| s.alive), lost_uav == 0 || n < 2, "{label}");
                    let nb = f.neighbours.block(0);
                    instances.insert((f.adaptation_on(), nb.succ_is_next && nb.pred_is_previous));
                    let (t, h) = (f.time, 0.01);
                    let mut general = f.state.clone();
                    f.rk4_step_of(t, &mut general, h, &mut Workspace::default());
                    let (mut small, mut ws) = (f.state.clone(), Workspace::default());
                    f.rk4_step(t, &mut small, h, &mut ws, None);
                    assert!(small != f.state, "{label}: the step moves the state");
                    // The general step sizes the workspace's rates; the small one needs none.
                    assert!(ws.rk4.rates.iter().all(|k| k.aircraft.is_empty()), "{label}: the small step ran");
                    assert_eq!(bytes(&small), bytes(&general), "{label}");
                    let mut baseline = f.state.clone();
                    f.rk4_step_small_in(t, &mut baseline, h);
                    assert_eq!(bytes(&baseline), bytes(&general), "{label}: the baseline version");
                }
            }
        }
    }
    let all: std::collections::BTreeSet<_> = [(false, false), (false, true), (true, false), (true, true)].into();
    assert_eq!(instances, all, "adaptation on and off, with shifted and chosen neighbours");
    // Not taken (and nothing done): five UAVs; four under Model Exchange's branches.
    let mut f = start(kinematic(5));
    let x = f.state.clone();
    let mut y = x.clone();
    assert!(!f.rk4_step_small(0.0, &mut y, 0.01) && y == x, "five UAVs");
    let mut ws = Workspace::default();
    f.rk4_step(0.0, &mut y, 0.01, &mut ws, None);
    assert!(ws.rk4.rates.iter().all(|k| k.aircraft.len() == 5), "five UAVs: the general step ran");
    f = start(kinematic(4));
    f.exchange_accept();
    let mut y = f.state.clone();
    assert!(!f.rk4_step_small(0.0, &mut y, 0.01) && y == f.state, "Model Exchange's branches");
}

/// A large formation on one thread takes its RK4 step range by range over the pooled step's
/// windows (`rk4_step_cached`): the same bits as the one-thread step over the whole formation,
/// kinematic and 6-DOF (gusts, a moving target in wind), a UAV lost just past a range's end,
/// chain and ring (whose windows wrap round); below `CACHED_FROM` the step is the one-thread one.
#[test]
fn the_cached_step_is_the_one_thread_step() {
    use super::stage::{CACHED_CHUNK, CACHED_FROM};
    use crate::model::params::Topology;
    use crate::model::simulation::Simulation;
    fn check<A: Aircraft>(f: &Formation<A>, label: &str) {
        let n = f.state.aircraft.len();
        assert!(f.pool.get().is_none() && !f.status[CACHED_CHUNK].alive, "{label}: one thread, a loss");
        let noise = some_noise(f, n);
        let (t, h) = (f.time, 0.01);
        let mut ws = Workspace { noise: noise.clone(), ..Workspace::default() };
        let mut cached = f.state.clone();
        f.rk4_step(t, &mut cached, h, &mut ws, None);
        assert_eq!(ws.per_thread.len(), 1, "{label}: the windows' buffers (the cached step ran)");
        let (mut whole, mut ws) = (f.state.clone(), Workspace { noise, ..Workspace::default() });
        f.rk4_step_of(t, &mut whole, h, &mut ws);
        let bytes = |x: &FormationState<A::State>| postcard::to_allocvec(x).expect("a state serializes");
        assert!(cached != f.state, "{label}: the step moves the state");
        assert_eq!(bytes(&cached), bytes(&whole), "{label}: at t = {t}");
    }
    let env = windy_moving_target();
    let n = CACHED_FROM + 6;
    for (model, topology) in [
        (UavModelKind::Kinematic, Topology::Chain),
        (UavModelKind::Kinematic, Topology::Ring),
        (UavModelKind::SixDof, Topology::Ring),
    ] {
        let p = FormationParams {
            uav_model: model,
            topology,
            adaptation: AdaptationMode::Always,
            lost_uav: i32::try_from(CACHED_CHUNK + 1).expect("small"),
            loss_time: 0.05,
            gusts: crate::model::params::GustIntensity::Moderate,
            ..FormationParams::defaults(n)
        };
        let mut sim = Simulation::new(p, env, 0.0).expect("builds");
        sim.advance(0.1, env);
        let label = format!("{model:?} {topology:?}");
        match &sim {
            Simulation::Kinematic(f) => check(f, &label),
            Simulation::SixDof(f) => check(f, &label),
        }
    }
    let mut below = start(kinematic(CACHED_FROM - 4));
    below.advance(0.1, Environment::default());
    assert!(below.workspace.per_thread.is_empty(), "below CACHED_FROM: the one-thread step");
}

/// `threads` starts one pool of that many threads on the first step and keeps it (the results do
/// not show whether the threads run: they are the same bits, `threads_give_the_same_bits`); one
/// thread has no pool; 0 is one per core; the pool the steps run in is the one the stages use.
#[test]
fn threads_start_one_pool_of_that_many_threads_and_keep_it() {
    let env = Environment::default();
    let mut f = start(FormationParams { threads: 2, ..kinematic(300) });
    assert!(f.pool.get().is_none(), "started by the first step, not before");
    f.advance(0.1, env);
    let pool = f.pool.handle().expect("a pool for 2 threads");
    assert_eq!(pool.current_num_threads(), 2);
    assert!(f.pool.get().is_some_and(|p| std::ptr::eq(p, &*pool)), "the steps' pool is the stages' pool");
    f.advance(0.2, env);
    assert!(f.pool.handle().is_some_and(|p| std::sync::Arc::ptr_eq(&p, &pool)), "kept across steps");
    let mut one = start(FormationParams { threads: 1, ..kinematic(300) });
    one.advance(0.1, env);
    assert!(one.pool.get().is_none() && one.pool.handle().is_none(), "one thread: no pool");
    let mut all = start(FormationParams { threads: 0, ..kinematic(300) });
    all.advance(0.1, env);
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    assert_eq!(all.pool.get().map_or(1, |p| p.current_num_threads()), cores, "0 = one per core");
}

/// More threads than cores: the pool has them all, but an advance's team (whose members wait
/// for each other awake) takes at most one per core, and only those keep stage buffers.
#[test]
fn a_team_takes_at_most_one_thread_per_core() {
    let env = Environment::default();
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    let threads = cores + 2;
    let mut f = start(FormationParams { threads: i32::try_from(threads).expect("a few"), ..kinematic(1030) });
    f.advance(0.1, env);
    assert_eq!(f.pool.get().map(|p| p.current_num_threads()), Some(threads), "the pool has the threads asked for");
    assert_eq!(f.pool.members(), cores);
    assert_eq!(f.workspace.per_thread.len(), cores, "stage buffers for the team's members only");
    let mut two = start(FormationParams { threads: 2, ..kinematic(1030) });
    two.advance(0.1, env);
    assert_eq!(two.pool.members(), cores.min(2));
    let one = start(FormationParams { threads: 1, ..kinematic(1030) });
    assert_eq!(one.pool.members(), 1, "no pool: the advance's own thread");
}

/// The ranges of a stage (stage.rs): all UAVs in one range on one thread or up to 256 UAVs;
/// otherwise eight ranges per thread, at least 256 UAVs each and a multiple of the lane width.
/// (The results are the same with any split; this pins the split that pays.)
#[test]
fn a_stage_splits_into_eight_ranges_per_thread_of_at_least_256_uavs() {
    let env = Environment::default();
    let mut one = start(FormationParams { threads: 1, ..kinematic(300) });
    one.advance(0.1, env);
    assert_eq!((one.chunk(300), one.chunk(10_000)), (300, 10_000), "one thread: one range");
    let mut two = start(FormationParams { threads: 2, ..kinematic(300) });
    two.advance(0.1, env);
    for n in [1_usize, 100, 255, 256] {
        assert_eq!(n.div_ceil(two.chunk(n)), 1, "256 UAVs or fewer: one range ({n})");
    }
    assert_eq!(two.chunk(257), 256, "at least 256 UAVs per range");
    assert_eq!(two.chunk(300), 256);
    assert_eq!(two.chunk(10_000), 628, "10,000 / (8 x 2) = 625, rounded up to a multiple of 4");
    assert_eq!(two.chunk(40_001), 2504);
}

/// The stage evaluates four UAVs at a time in lanes (stage.rs; `lanes::Real`); the outputs and
/// this test take the same equations one UAV at a time (`coordination`, `commands`,
/// `Aircraft::derivative`, `phase::orbit_position`). They perform the same operations, so the
/// rates must be the same bits, lane by lane: 15 UAVs (three blocks of four and a short one of
/// three) and 8 in a ring, one of them lost, adaptation on with either sigmoid, wind and a moving
/// target, chain and ring, both orbit directions; the 6-DOF (steering by course) too. A lane that read another UAV's
/// quantity, or a pad that reached a result, would differ.
#[test]
fn the_stage_in_lanes_is_the_scalar_derivative_bit_for_bit() {
    use crate::model::params::{Sigmoid, Topology};
    use crate::model::phase::{adaptation_rate, orbit_position};
    use crate::model::simulation::Simulation;
    fn check<A: Aircraft>(f: &Formation<A>, label: &str, shifted: &[(bool, bool)]) {
        assert!(f.status.iter().any(|s| !s.linked), "{label}: the lost UAV's neighbours are re-linked around it");
        // Which blocks the stage reads as shifted blocks (successors, predecessors) and which lane
        // by lane: both kinds occur, and the shifts that cross from the last block to the first.
        let links = &f.neighbours;
        let kinds: Vec<(bool, bool)> =
            (0..shifted.len()).map(|b| (links.block(b).succ_is_next, links.block(b).pred_is_previous)).collect();
        assert_eq!(kinds, shifted, "{label}: blocks read shifted (successors, predecessors)");
        let x = f.state();
        let mut geometry = Geometry::default();
        let mut rate = FormationState::default();
        f.derivative_into(f.time, x, &[], &mut geometry, &mut rate);
        let env = &f.environment;
        let target = env.target_at(f.time - f.step_start);
        let angles: Vec<OrbitPosition> = x
            .aircraft
            .iter()
            .map(|s| {
                let (k, _) = f.aircraft.stage_kinematics(s, &env.wind);
                orbit_position(k.north, k.east, target)
            })
            .collect();
        // The same positions in the stage's blocks (for the neighbours' angles).
        let blocks: Vec<OrbitPosition<F64x4>> = angles
            .chunks(LANES)
            .map(|b| {
                let lanes = |f: fn(&OrbitPosition) -> f64| F64x4::load(&b.iter().map(f).collect::<Vec<_>>(), 0.0);
                OrbitPosition {
                    phi: lanes(|o| o.phi),
                    distance: lanes(|o| o.distance),
                    radial: (lanes(|o| o.radial.0), lanes(|o| o.radial.1)),
                }
            })
            .collect();
        for (i, s) in x.aircraft.iter().enumerate() {
            let (want, want_copies) = if f.status[i].alive {
                let c = f.coordination(i, OrbitBlocks(&blocks), &x.copies[i]);
                let cmd = f.commands(&f.aircraft.stage_kinematics(s, &env.wind).0, &angles[i], &c).commands;
                let adapt = |e: Option<f64>| match f.adaptation_on() {
                    true => e.map_or(0.0, |e| adaptation_rate(&f.params, e)),
                    false => 0.0,
                };
                let copies = DesiredCopies { next: adapt(c.error_next), prev: adapt(c.error_prev) };
                (f.aircraft.derivative(s, &cmd, &env.wind, &GustNoise::ZERO), copies)
            } else {
                (s.add_scaled(-1.0, s), DesiredCopies { next: 0.0, prev: 0.0 })
            };
            let bits = |v: &dyn std::fmt::Debug| format!("{v:?}");
            assert_eq!(bits(&rate.aircraft[i]), bits(&want), "{label}: UAV {i}'s aircraft rate");
            assert_eq!(rate.copies[i].next.to_bits(), want_copies.next.to_bits(), "{label}: UAV {i}'s dn rate");
            assert_eq!(rate.copies[i].prev.to_bits(), want_copies.prev.to_bits(), "{label}: UAV {i}'s dp rate");
        }
    }
    let env = Environment {
        target_north: 40.0,
        target_east: -25.0,
        target_velocity_north: 1.5,
        target_velocity_east: -0.75,
        wind: Wind { north: -2.0, east: 1.25, down: 0.1 },
    };
    // 15 UAVs, UAV 6 lost: blocks 1-4 and 9-12 shifted both ways, 5-8 (around the loss) lane by
    // lane, the short block 13-15 shifted (its pad has no neighbours); in the ring UAV 1's
    // predecessor is 15 and 15's successor 1, where the shifts give the pad 16: lane by lane. 8 UAVs in a ring, UAV 4 lost: the shifts from the last block to the first
    // (8 -> 1, 1 <- 8) carry present neighbours. 8 UAVs in a chain, UAV 5 lost: a full block
    // whose first lane is lost (with UAVs 4, 6, 3 above, a loss in each of the four lanes).
    let chain15 = [(true, true), (false, false), (true, true), (true, true)];
    let ring15 = [(true, false), (false, false), (true, true), (false, true)];
    for (model, topology, sigmoid, direction, uavs, lost_uav, shifted) in [
        (UavModelKind::Kinematic, Topology::Chain, Sigmoid::Atan, 1, 15, 6, &chain15[..]),
        (UavModelKind::Kinematic, Topology::Ring, Sigmoid::Tanh, -1, 15, 6, &ring15[..]),
        (UavModelKind::Kinematic, Topology::Ring, Sigmoid::Atan, 1, 8, 4, &[(false, true), (true, false)][..]),
        (UavModelKind::Kinematic, Topology::Chain, Sigmoid::Tanh, 1, 8, 5, &[(false, true), (true, false)][..]),
        (UavModelKind::SixDof, Topology::Chain, Sigmoid::Atan, -1, 15, 6, &chain15[..]),
    ] {
        let p = FormationParams {
            uav_model: model,
            topology,
            sigmoid,
            a_s: if sigmoid == Sigmoid::Tanh { 1.0 } else { std::f64::consts::FRAC_2_PI },
            orbit_direction: direction,
            adaptation: AdaptationMode::Always,
            lost_uav,
            loss_time: 0.25,
            ..FormationParams::defaults(uavs)
        };
        let mut sim = Simulation::new(p, env, 0.0).expect("builds");
        for t in [0.5, 0.55] {
            sim.advance(t, env); // past the loss and into a step, off the communication grid
        }
        let label = format!("{model:?} {topology:?} {sigmoid:?} direction {direction}, {uavs} UAVs");
        match &sim {
            Simulation::Kinematic(f) => check(f, &label, shifted),
            Simulation::SixDof(f) => check(f, &label, shifted),
        }
    }
}

/// The stage's AVX2 version (isa.rs, what `derivative_into` runs on a CPU that has AVX2, as
/// this test machine does) gives the bits of the baseline version (`positions_in`, `rates_in`
/// and the outputs' `outputs_in` compiled for the build's baseline, called directly here): the same IEEE operations, four or
/// two lanes per instruction. 9 UAVs (two blocks and one lane), a loss, adaptation on, wind and a
/// moving target; the kinematic model (whose rates are in lanes) and the 6-DOF.
#[test]
fn the_avx2_stage_gives_the_baseline_bits() {
    use crate::model::simulation::Simulation;
    use stage::Range;
    fn check<A: Aircraft>(f: &Formation<A>) {
        let x = f.state();
        let (mut geometry, mut rate) = (Geometry::default(), FormationState::default());
        f.derivative_into(f.time, x, &[], &mut geometry, &mut rate);
        let n = x.aircraft.len();
        let target = f.environment.target_at(f.time - f.step_start);
        let (mut flights, mut angles) =
            (vec![Default::default(); n.div_ceil(LANES)], vec![OrbitPosition::default(); n.div_ceil(LANES)]);
        let mut frames = vec![A::Frame::default(); n];
        let positions =
            stage::Positions { xs: &x.aircraft, flights: &mut flights, frames: &mut frames, angles: &mut angles };
        f.positions_in(positions, target);
        assert!(angles == geometry.angles, "the orbit positions");
        // (By their printed bits: the kinematic aircraft's course is NaN, which no comparison equals.)
        assert_eq!(format!("{flights:?}"), format!("{:?}", geometry.flights), "the airspeeds and courses");
        assert!(frames == geometry.frames, "the frames");
        let (mut rates, mut copy_rates) = (x.aircraft.clone(), x.copies.clone());
        let range = Range {
            lo: 0,
            xs: &x.aircraft,
            copies: &x.copies,
            flights: &flights,
            frames: &frames,
            rates: &mut rates,
            copy_rates: &mut copy_rates,
        };
        f.rates_in(range, &[], OrbitBlocks(&angles));
        assert_eq!(format!("{:?}", rates), format!("{:?}", rate.aircraft), "the aircraft rates");
        assert_eq!(format!("{:?}", copy_rates), format!("{:?}", rate.copies), "the copies' rates");
        // The outputs (`update_outputs`' ranges), in the version it runs and in the baseline's.
        let (mut fast, mut fast_flags) = (vec![UavOutputs::default(); n], vec![false; n]);
        let (mut base, mut base_flags) = (fast.clone(), fast_flags.clone());
        f.outputs_of(OutputsRange { lo: 0, slots: &mut fast, flags: &mut fast_flags }, OrbitBlocks(&angles));
        f.outputs_in(OutputsRange { lo: 0, slots: &mut base, flags: &mut base_flags }, OrbitBlocks(&angles));
        assert!(fast.iter().filter(|u| u.alive).count() == n - 1, "the outputs of every UAV but the lost one");
        assert_eq!(format!("{fast:?} {fast_flags:?}"), format!("{base:?} {base_flags:?}"), "the outputs");
    }
    let env = Environment {
        target_velocity_north: -1.0,
        target_velocity_east: 0.5,
        wind: Wind { north: 1.5, east: 2.0, down: 0.0 },
        ..Environment::default()
    };
    for model in [UavModelKind::Kinematic, UavModelKind::SixDof] {
        let p = FormationParams {
            uav_model: model,
            adaptation: AdaptationMode::Always,
            lost_uav: 2,
            loss_time: 0.2,
            ..FormationParams::defaults(9)
        };
        let mut sim = crate::model::simulation::Simulation::new(p, env, 0.0).expect("builds");
        sim.advance(0.5, env);
        match &sim {
            Simulation::Kinematic(f) => check(f),
            Simulation::SixDof(f) => check(f),
        }
    }
}

/// RK4's combinations over the numbers of the states (`StateVector::numbers`: the kinematic
/// state, the desired copies) are their `add_scaled` state by state, bit for bit: a state whose
/// `add_scaled` were not `x + h r` field by field, or a cast that mixed up fields or states,
/// would differ.
#[test]
fn combinations_over_numbers_are_add_scaled() {
    use crate::model::integrator::{StateVector, add_scaled4_slice, set_scaled_slice};
    fn check<T: StateVector + std::fmt::Debug>(make: impl Fn(f64) -> T) {
        let states = |seed: f64| -> Vec<T> { (0..7).map(|i| make(seed + 0.37 * f64::from(i))).collect() };
        let (x, k1, k2, k3, k4) = (states(0.1), states(-2.3), states(5.9), states(-0.7), states(11.3));
        assert!(T::numbers(&x).is_some(), "{:?} takes the numbers' path", x[0]);
        let mut out = x.clone();
        set_scaled_slice(&mut out, &x, 0.005, &k1);
        let want: Vec<T> = x.iter().zip(&k1).map(|(x, k)| x.add_scaled(0.005, k)).collect();
        assert_eq!(format!("{out:?}"), format!("{want:?}"), "x + h k");
        let mut acc = x.clone();
        add_scaled4_slice(&mut acc, [(0.01 / 6.0, &k1), (0.01 / 3.0, &k2), (0.01 / 3.0, &k3), (0.01 / 6.0, &k4)]);
        let want: Vec<T> = (0..x.len())
            .map(|i| {
                x[i].add_scaled(0.01 / 6.0, &k1[i])
                    .add_scaled(0.01 / 3.0, &k2[i])
                    .add_scaled(0.01 / 3.0, &k3[i])
                    .add_scaled(0.01 / 6.0, &k4[i])
            })
            .collect();
        assert_eq!(format!("{acc:?}"), format!("{want:?}"), "the step's end");
    }
    // Fields of different scales, so that a field read from another's place changes the bits.
    check(|s: f64| KinematicState {
        north: 1e3 * s.sin(),
        east: -7.5 * s,
        altitude: 100.0 + s.cos(),
        airspeed: 12.0 + 0.1 * s,
        chi: (3.0 * s).sin(),
    });
    check(|s: f64| DesiredCopies { next: s.sin(), prev: 1e-3 * s.cos() });
}
