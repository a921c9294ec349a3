//! The formation: N aircraft, their phase coordination, the loss events and the adaptation law,
//! advanced by fixed-step RK4 that lands exactly on every event (model.md sections 1-5).

use super::aircraft::{Aircraft, GustNoise};
use super::environment::Environment;
use super::error::FormationError;
use super::guidance::{Flight, orbit_commands_in};
use super::integrator::StateVector;
use super::lanes::LANES;
use super::outputs::{FormationOutputs, UavOutputs};
use super::params::{AdaptationMode, FormationParams, Topology};
use super::phase::{Coordination, DesiredCopies, OrbitBlocks, coordinate};
use super::topology::{Links, neighbours};
use crate::gather;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

mod exchange;
mod isa;
mod one_thread_step;
mod pool;
mod pooled_step;
mod small_step;
mod stage;
mod team;
mod workspace;
pub use exchange::STATES_PER_UAV;
use pool::Pool;
use workspace::{Geometry, Workspace};

impl StateVector for DesiredCopies {
    fn numbers(states: &[Self]) -> Option<&[f64]> {
        Some(bytemuck::cast_slice(states))
    }
    fn numbers_mut(states: &mut [Self]) -> Option<&mut [f64]> {
        Some(bytemuck::cast_slice_mut(states))
    }
    fn add_scaled(&self, h: f64, r: &Self) -> Self {
        DesiredCopies { next: self.next + h * r.next, prev: self.prev + h * r.prev }
    }
}

/// The formation's continuous state: every aircraft and every agent's desired copies.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(bound = "S: Serialize + serde::de::DeserializeOwned")]
pub struct FormationState<S> {
    pub aircraft: Vec<S>,
    pub copies: Vec<DesiredCopies>,
}

/// Discrete state of one UAV.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct UavStatus {
    pub alive: bool,
    /// When it was lost.
    pub lost_at: Option<f64>,
    /// Still a member of the communication graph (true until its loss is detected).
    pub linked: bool,
}

/// Relative tolerance for "this time is that event time" and for merging a sliver of a step.
const TIME_EPS: f64 = 1e-9;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(bound = "A: Aircraft")]
pub struct Formation<A: Aircraft> {
    params: FormationParams,
    aircraft: A,
    /// The importer's start time (FMI model time): event times are model times, the integration
    /// runs in `time`, the time elapsed since this start, so that a run does not depend on where
    /// its clock starts.
    start_time: f64,
    /// Time elapsed since `start_time` (s).
    time: f64,
    state: FormationState<A::State>,
    status: Vec<UavStatus>,
    neighbours: Links,
    /// The parameter-driven loss (`lost_uav` at `loss_time`) has happened.
    scheduled_loss_done: bool,
    /// A loss has been detected (re-linking happened): switches on `after_loss` adaptation.
    loss_detected: bool,
    environment: Environment,
    /// Start of the current (or last) communication step: the time at which the environment's
    /// target position holds; within the step it is extrapolated with the target velocity.
    step_start: f64,
    /// Per UAV, the first communication point at which its target could not be orbited
    /// (`guidance::ORBITABLE_FRACTION`): the FMU warns once when an entry becomes `Some`.
    unorbitable: Vec<Option<f64>>,
    outputs: FormationOutputs,
    /// White-noise generator of the gust filters, seeded from `gust_seed`; its state is part of
    /// the formation's (clone = FMU snapshot, serialisation), so a restored run draws the same
    /// samples as the original. Untouched when the aircraft takes no noise (gusts off).
    gust_rng: ChaCha8Rng,
    /// Model Exchange only (`None` in co-simulation): per UAV, the phase-shift errors (en, ep)
    /// at the last accepted point, the branch on which the errors stay continuous between
    /// events (`exchange.rs`).
    #[serde(default)]
    branches: Option<Vec<(f64, f64)>>,
    /// Scratch buffers of the RK4 stages (no state: `workspace.rs`).
    #[serde(skip)]
    workspace: Workspace<A::State, A::Frame>,
    /// The threads of the `threads` parameter (none for one thread; no state: `pool.rs`).
    #[serde(skip)]
    pool: Pool,
}

/// `Formation::pending_events`.
struct PendingEvents {
    /// The earliest pending event strictly after the current time, where a step must stop.
    next: Option<f64>,
    /// The earliest of all, due ones included.
    earliest: Option<f64>,
}

/// One range of UAVs of `Formation::update_outputs`: UAVs `lo..lo + slots.len()`, where their
/// outputs go and their unorbitable flags.
struct OutputsRange<'a> {
    lo: usize,
    slots: &'a mut [UavOutputs],
    flags: &'a mut [bool],
}

/// Something that happened in a step, for the FMU's `logEvents` category; times are model
/// times (start time + elapsed).
#[derive(Clone, Debug, PartialEq)]
pub enum FormationEvent {
    Lost { uav: usize, time: f64 },
    Relinked { uav: usize, time: f64 },
}

impl<A: Aircraft> Formation<A> {
    /// The formation at model time `start_time` (elapsed time 0), every aircraft at its initial
    /// condition.
    pub fn new(params: FormationParams, aircraft: A, environment: Environment, start_time: f64) -> Self {
        let n = params.uavs();
        let state = FormationState {
            aircraft: params
                .initial
                .iter()
                .map(|init| aircraft.initial_state(init, params.v0, &environment.wind))
                .collect(),
            copies: initial_copies(&params),
        };
        let status = vec![UavStatus { alive: true, lost_at: None, linked: true }; n];
        // gust_seed >= 0 is checked at the FMU boundary; unsigned_abs keeps any i32 a valid seed.
        let gust_rng = ChaCha8Rng::seed_from_u64(u64::from(params.gust_seed.unsigned_abs()));
        let mut f = Formation {
            neighbours: neighbours(params.topology, &vec![true; n]).into(),
            params,
            aircraft,
            start_time,
            time: 0.0,
            state,
            status,
            scheduled_loss_done: false,
            loss_detected: false,
            environment,
            step_start: 0.0,
            unorbitable: vec![None; n],
            outputs: FormationOutputs::default(),
            gust_rng,
            branches: None,
            workspace: Workspace::default(),
            pool: Pool::default(),
        };
        f.fire_due_events(&mut Vec::new());
        f.update_outputs();
        f
    }

    /// Time elapsed since the start (s).
    pub fn time(&self) -> f64 {
        self.time
    }
    /// The model time of the start.
    pub fn start_time(&self) -> f64 {
        self.start_time
    }
    /// The aircraft model flying every UAV (its constants and design).
    pub fn aircraft(&self) -> &A {
        &self.aircraft
    }
    pub fn params(&self) -> &FormationParams {
        &self.params
    }
    pub fn outputs(&self) -> &FormationOutputs {
        &self.outputs
    }
    pub fn status(&self) -> &[UavStatus] {
        &self.status
    }
    pub fn state(&self) -> &FormationState<A::State> {
        &self.state
    }
    /// Per UAV (0-based), the first communication point at which |v_t - wind| exceeded
    /// `guidance::ORBITABLE_FRACTION` of its horizontal airspeed, so that the guidance could not
    /// orbit the target and saturated (docs/guidance.md section 5); `None` while it never did.
    /// Part of the state (snapshots restore it), so a caller that warns when an entry turns from
    /// `None` to `Some` across `advance` warns once per run and UAV.
    pub fn unorbitable(&self) -> &[Option<f64>] {
        &self.unorbitable
    }

    /// The consistency of a restored formation with `params`: the same parameters, every
    /// vector N long, neighbour indices in range, times finite.
    pub fn check(&self, params: &FormationParams) -> Result<(), FormationError> {
        let inconsistent = |what: String| Err(FormationError::Inconsistent(what));
        if &self.params != params {
            return inconsistent("its parameters differ from the settings".into());
        }
        let n = params.uavs();
        let lengths = [
            ("aircraft states", self.state.aircraft.len()),
            ("desired copies", self.state.copies.len()),
            ("UAV status", self.status.len()),
            ("neighbours", self.neighbours.len()),
            ("outputs", self.outputs.uavs.len()),
            ("unorbitable flags", self.unorbitable.len()),
            ("exchange branches", self.branches.as_ref().map_or(n, Vec::len)),
        ];
        if let Some((what, len)) = lengths.into_iter().find(|(_, len)| *len != n) {
            return Err(FormationError::Shape { what, len, expected: n });
        }
        if self.neighbours.iter().flat_map(|nb| [nb.succ, nb.pred]).flatten().any(|j| j >= n) {
            return inconsistent("a neighbour index is out of range".into());
        }
        if !(self.time.is_finite() && self.time >= 0.0 && self.start_time.is_finite() && self.step_start <= self.time) {
            return inconsistent(format!("time {} (start {}) must be finite and >= 0", self.time, self.start_time));
        }
        Ok(())
    }

    /// Replaces parameters that can change mid-run (gains, limits, adaptation settings).
    /// The caller guarantees that the fixed ones (N, topology, initial state, ...) are unchanged.
    pub fn retune(&mut self, params: FormationParams) {
        self.params = params;
        self.update_outputs();
    }

    /// Loses UAV `uav` (0-based) now, e.g. from a latched `uav[i].failed` input; nothing happens
    /// for a UAV that is already lost.
    pub fn lose_now(&mut self, uav: usize, events: &mut Vec<FormationEvent>) {
        if !self.status.get(uav).is_some_and(|s| s.alive) {
            return;
        }
        self.lose(uav, self.time, events);
        self.fire_due_events(events);
        self.update_outputs();
    }

    fn lose(&mut self, uav: usize, time: f64, events: &mut Vec<FormationEvent>) {
        if self.status.get(uav).is_some_and(|s| s.alive) {
            // Its outputs freeze at their values at the moment of the loss.
            self.update_outputs();
        }
        if let Some(s) = self.status.get_mut(uav).filter(|s| s.alive) {
            s.alive = false;
            s.lost_at = Some(time);
            events.push(FormationEvent::Lost { uav, time: self.start_time + time });
        }
    }

    /// Integrates to elapsed time `t_end` under `environment`, landing exactly on every loss and
    /// re-linking time in between; returns what happened. The current time is the step's start:
    /// the target is `environment.target()` there and moves on with `environment.target_velocity()`.
    pub fn advance(&mut self, t_end: f64, environment: Environment) -> Vec<FormationEvent> {
        self.environment = environment;
        self.step_start = self.time;
        let mut events = Vec::new();
        self.pool.start(self.params.threads);
        let pool = self.pool.handle();
        let mut run = || {
            self.integrate_to(t_end, &mut events);
            self.update_outputs();
        };
        match pool {
            Some(pool) => pool.install(run),
            None => run(),
        }
        events
    }

    /// The RK4 steps of `advance`, landing on every event in between.
    fn integrate_to(&mut self, t_end: f64, events: &mut Vec<FormationEvent>) {
        // Taken out for the loop, so that the right-hand side can borrow the formation.
        let mut ws = std::mem::take(&mut self.workspace);
        // On the pool (inside it: `advance`), its threads a team for the whole loop (`team.rs`)
        // when the steps take windows; otherwise the steps run on this thread and the others
        // sleep (a team's members would wait through the whole advance awake).
        let n = self.state.aircraft.len();
        let windows = pooled_step::windows_pay(n, self.chunk(n), self.neighbours.reach());
        match self.pool.get() {
            Some(_) if windows => {
                let helpers = self.pool.members() - 1;
                team::with_team(helpers, |lead| self.integrate_steps(t_end, events, &mut ws, Some(lead)))
            }
            _ => self.integrate_steps(t_end, events, &mut ws, None),
        }
        self.workspace = ws;
    }

    /// [`Formation::integrate_to`]'s loop, in the workspace `ws`, by the pool's team `lead`.
    fn integrate_steps(
        &mut self,
        t_end: f64,
        events: &mut Vec<FormationEvent>,
        ws: &mut Workspace<A::State, A::Frame>,
        mut lead: Option<&mut team::Lead<'_>>,
    ) {
        let h = self.params.step_size;
        let mut pending = self.pending_events();
        while self.time < t_end {
            let stop = pending.next.map_or(t_end, |te| te.min(t_end));
            // A full step, or the rest up to `stop` when that is shorter, or longer only by a
            // sliver left by floating-point drift (merged into this step rather than taken alone).
            // dt > 0: stop > time (the loop's condition, and `pending_events` puts only
            // events after it), so stop - time is positive, and so is h.
            let dt = if stop - (self.time + h) <= TIME_EPS * h.max(stop.abs()) { stop - self.time } else { h };
            self.draw_gust_noise(dt, &mut ws.noise);
            // Exactly on `stop` when the step ends there: time + (stop - time) can miss it by an
            // ulp (when time < stop / 2 the difference is rounded).
            let t_next = if self.time + dt >= stop { stop } else { self.time + dt };
            let mut state = std::mem::take(&mut self.state);
            self.rk4_step(self.time, &mut state, dt, ws, lead.as_deref_mut());
            self.state = state;
            self.time = t_next;
            // Events change only when one fires, and `fire_due_events` has work only once the
            // earliest pending one is due (`is_due` holds for every earlier time too): no scan of
            // the UAVs after every step.
            if pending.earliest.is_some_and(|t| self.is_due(t)) {
                self.fire_due_events(events);
                pending = self.pending_events();
            }
        }
    }

    /// One standard normal sample per gust filter (u, v, w) per UAV, lost ones included (so each
    /// UAV's samples do not depend on who is alive), scaled by 1/sqrt(dt): band-limited white
    /// noise of unit intensity, held over the RK4 step of length `dt`. Empty, without touching
    /// the generator, when the aircraft takes no noise. Written into `noise`.
    fn draw_gust_noise(&mut self, dt: f64, noise: &mut Vec<GustNoise>) {
        noise.clear();
        if !self.aircraft.uses_gust_noise() {
            return;
        }
        let scale = 1.0 / dt.sqrt();
        let rng = &mut self.gust_rng;
        let mut draw = || scale * Distribution::<f64>::sample(&StandardNormal, rng);
        noise.extend((0..self.state.aircraft.len()).map(|_| GustNoise { u: draw(), v: draw(), w: draw() }));
    }

    /// The UAV (0-based) of the parameter-driven loss while it has yet to happen (`lost_uav` = 0:
    /// none).
    fn pending_loss(&self) -> Option<usize> {
        let uav = usize::try_from(self.params.lost_uav).ok()?.checked_sub(1)?;
        (!self.scheduled_loss_done).then_some(uav)
    }

    /// The scheduled loss in elapsed time (`loss_time` is model time).
    fn scheduled_loss_time(&self) -> f64 {
        self.params.loss_time - self.start_time
    }

    /// The times of the pending events (the scheduled loss, the detections of losses): the
    /// earliest strictly after the current time, and the earliest of all.
    fn pending_events(&self) -> PendingEvents {
        let scheduled = self.pending_loss().map(|_| self.scheduled_loss_time());
        let detections = self
            .status
            .iter()
            .filter(|s| s.linked && !s.alive)
            .filter_map(|s| s.lost_at.map(|t| t + self.params.detection_delay));
        let earliest = |e: Option<f64>, t: f64| Some(e.map_or(t, |e| e.min(t)));
        let mut pending = PendingEvents { next: None, earliest: None };
        for t in scheduled.into_iter().chain(detections) {
            pending.earliest = earliest(pending.earliest, t);
            if t > self.time {
                pending.next = earliest(pending.next, t);
            }
        }
        pending
    }

    fn is_due(&self, t: f64) -> bool {
        t <= self.time + TIME_EPS * self.time.abs().max(1.0)
    }

    fn fire_due_events(&mut self, events: &mut Vec<FormationEvent>) {
        if let Some(uav) = self.pending_loss().filter(|_| self.is_due(self.scheduled_loss_time())) {
            self.scheduled_loss_done = true;
            // A loss time before the start is a loss at the start.
            let time = self.scheduled_loss_time().max(0.0);
            self.lose(uav, time, events);
        }
        let mut relinked = false;
        for uav in 0..self.status.len() {
            let s = self.status[uav];
            if let (false, true, Some(t)) = (s.alive, s.linked, s.lost_at)
                && self.is_due(t + self.params.detection_delay)
            {
                self.status[uav].linked = false;
                relinked = true;
                // Stamped with its due time, not the (possibly rounded) current time, so that
                // the log never shows a detection before the loss it detects.
                let due = t + self.params.detection_delay;
                events.push(FormationEvent::Relinked { uav, time: self.start_time + due });
            }
        }
        if relinked {
            self.loss_detected = true;
            let linked: Vec<bool> = self.status.iter().map(|s| s.linked).collect();
            self.neighbours = neighbours(self.params.topology, &linked).into();
        }
    }

    fn adaptation_on(&self) -> bool {
        match self.params.adaptation {
            AdaptationMode::Off => false,
            AdaptationMode::AfterLoss => self.loss_detected,
            AdaptationMode::Always => true,
        }
    }

    fn coordination(&self, i: usize, angles: OrbitBlocks<'_>, copies: &DesiredCopies) -> Coordination {
        let nb = self.neighbours[i];
        let phi = |j: usize| angles.phi(j);
        let c = coordinate(&self.params, phi(i), nb.succ.map(phi), nb.pred.map(phi), copies);
        match self.branches.as_ref().and_then(|b| b.get(i)) {
            None => c,
            Some(&branch) => exchange::on_branch(&self.params, c, branch),
        }
    }

    /// One UAV's commands: the scalar reference of the lanes the stage and the outputs take.
    #[cfg(test)]
    fn commands(
        &self,
        kin: &super::aircraft::Kinematics,
        orbit: &super::phase::OrbitPosition,
        c: &Coordination,
    ) -> super::guidance::OrbitCommand {
        let env = &self.environment;
        let steering = A::STEERING;
        super::guidance::orbit_commands(
            &self.params,
            orbit,
            kin,
            c.speed_cmd,
            env.target_velocity(),
            &env.wind,
            steering,
        )
    }

    /// Right-hand side of the whole formation at time `t` under the step's gust noise (`noise[i]`
    /// for UAV i; empty = none); lost UAVs (gust filters included) and their copies are frozen.
    /// Allocates its result and buffers (Model Exchange's evaluations; RK4 uses `derivative_into`).
    fn derivative(&self, t: f64, x: &FormationState<A::State>, noise: &[GustNoise]) -> FormationState<A::State> {
        let mut rate = FormationState::default();
        self.derivative_into(t, x, noise, &mut Geometry::default(), &mut rate);
        rate
    }

    /// The outputs of the UAVs `lo..lo + slots.len()` (one range) and whether their target could
    /// be orbited, block by block of lanes: the coordination (with Model Exchange's error
    /// branches, UAV by UAV) and the commands in lanes, the stage's operations, and the
    /// aircraft's `kinematics_block` and `report_block`; the same bits as `coordination`,
    /// `commands`, `kinematics` and `report` one UAV at a time. Inlined into both versions of
    /// `formation/isa.rs`.
    #[inline(always)]
    fn outputs_in(&self, range: OutputsRange<'_>, angles: OrbitBlocks<'_>) {
        let OutputsRange { lo, slots, flags } = range;
        for (b, (slots, flags)) in slots.chunks_mut(LANES).zip(flags.chunks_mut(LANES)).enumerate() {
            let i0 = lo + b * LANES;
            let (n, wind) = (slots.len(), self.environment.wind);
            let (xs, copies) = (&self.state.aircraft[i0..i0 + n], &self.state.copies[i0..i0 + n]);
            let c = self.coordination_lanes(i0, n, angles, copies);
            let kin = self.aircraft.kinematics_block(xs, &wind);
            let flight = Flight {
                horizontal_airspeed: gather!(n, self.params.v0, |k| kin[k].horizontal_airspeed),
                course: gather!(n, 0.0, |k| kin[k].course),
            };
            let orbit = angles.0[i0 / LANES];
            let env = &self.environment;
            let (cmd, unorbitable) =
                orbit_commands_in(&self.params, &orbit, flight, c.speed_cmd, env.target_velocity(), &wind, A::STEERING);
            let has_succ = self.neighbours.block(i0 / LANES).has_succ;
            let reports = self.aircraft.report_block(xs, &kin, &cmd, &wind);
            for (k, (slot, flag)) in slots.iter_mut().zip(flags).enumerate() {
                if !self.status[i0 + k].alive {
                    slot.alive = false; // the outputs stay frozen at the loss
                    continue;
                }
                *flag = unorbitable.lane(k);
                let d = copies[k];
                *slot = UavOutputs {
                    aircraft: reports[k],
                    phase: orbit.phi.lane(k),
                    radius: orbit.distance.lane(k),
                    speed_cmd: c.speed_cmd.lane(k),
                    interaction: c.interaction.lane(k),
                    shift_next: if has_succ.lane(k) { c.shift_next.lane(k) } else { 0.0 },
                    error_next: c.error_next.lane(k),
                    error_prev: c.error_prev.lane(k),
                    desired_next: d.next,
                    desired_prev: d.prev,
                    alive: true,
                };
            }
        }
    }

    /// The outputs at the current time, and the unorbitable flags (checked at every
    /// communication point, loss instants and re-tunings included).
    fn update_outputs(&mut self) {
        let mut geometry = std::mem::take(&mut self.workspace.geometry);
        self.orbit_angles(self.time, &self.state, &mut geometry);
        let n = self.status.len();
        let mut uavs = std::mem::take(&mut self.outputs.uavs);
        uavs.resize(n, UavOutputs::default());
        // Each UAV's outputs and whether its target could be orbited (in the ranges of the
        // threads, when there are any); then, in index order, what sums or stamps over them.
        let mut unorbitable = std::mem::take(&mut geometry.unorbitable);
        unorbitable.clear();
        unorbitable.resize(n, false);
        let angles = OrbitBlocks(&geometry.angles);
        // Each range's outputs (one range on one thread; a multiple of the lane width otherwise).
        let chunk = self.chunk(n);
        let range = |j: usize, slots: &mut [UavOutputs], flags: &mut [bool]| {
            self.outputs_of(OutputsRange { lo: j * chunk, slots, flags }, angles)
        };
        match self.pool.get() {
            Some(pool) => pool.install(|| {
                let ranges = (uavs.par_chunks_mut(chunk), unorbitable.par_chunks_mut(chunk));
                ranges.into_par_iter().enumerate().for_each(|(j, (s, f))| range(j, s, f))
            }),
            None => range(0, &mut uavs, &mut unorbitable),
        }
        let mut objective = 0.0;
        for (i, u) in uavs.iter().enumerate().filter(|(i, _)| self.status[*i].alive) {
            if unorbitable[i] && self.unorbitable[i].is_none() {
                self.unorbitable[i] = Some(self.time);
            }
            objective += 0.25 * (u.error_next * u.error_next + u.error_prev * u.error_prev);
        }
        self.outputs.uavs = uavs;
        let alive = || self.outputs.uavs.iter().filter(|u| u.alive);
        let count = alive().count();
        let formation_speed =
            if count == 0 { 0.0 } else { alive().map(|u| u.aircraft.motion.airspeed).sum::<f64>() / count as f64 };
        self.outputs.alive_count = count as i32;
        self.outputs.formation_speed = formation_speed;
        self.outputs.objective = objective;
        geometry.unorbitable = unorbitable;
        self.workspace.geometry = geometry;
    }
}

/// Both copies of link k start at the pattern value D_k: agent i holds dn_i = D_i and
/// dp_i = D_(i-1); in the ring, agent 1's dp is D_N (model.md section 1).
fn initial_copies(p: &FormationParams) -> Vec<DesiredCopies> {
    let n = p.uavs();
    (0..n)
        .map(|i| DesiredCopies {
            next: p.pattern[i],
            prev: if i > 0 {
                p.pattern[i - 1]
            } else if p.topology == Topology::Ring {
                p.pattern[n - 1]
            } else {
                0.0
            },
        })
        .collect()
}

#[cfg(test)]
#[path = "formation_tests.rs"]
mod tests;
