//! Model Exchange's view of a kinematic formation (FMI 2.0 and 3.0 ME): the importer's
//! integrator owns time and the continuous state, the formation evaluates its right-hand side
//! (model.md sections 1-5, the same `derivative` its own RK4 uses) and acts on its time events
//! (the scheduled loss and the re-linking `detection_delay` after each loss).
//!
//! The coordination law's phase-shift errors are wrapped into (-pi, pi] (paper eq. 1-3), so the
//! right-hand side switches where an error crosses +-pi. Co-simulation's fixed RK4 grid steps
//! through that; a variable-step integrator needs the switch as a state event: between events
//! each error stays on the branch of the last accepted point (`branches`, continuous past +-pi),
//! the event indicators pi - |error| change sign at the switch, and the event moves the error
//! back into (-pi, pi]. On the principal branch the errors are the wrapped ones, bit for bit.
//!
//! The continuous state of UAV i is, in this order, the kinematic aircraft's north, east,
//! altitude, airspeed V and air-relative heading chi (Beard & McLain eq. 9.19-9.20 form, model.md
//! 5.1) and the agent's two desired-shift copies (paper eq. 4). Within Model Exchange the target
//! is the input as set at each instant (no extrapolation over a step: there are no steps).

use super::{Formation, FormationEvent};
use crate::model::aircraft::kinematic::{KinematicAircraft, KinematicState};
use crate::model::angles::wrap;
use crate::model::environment::Environment;
use crate::model::params::FormationParams;
use crate::model::phase::DesiredCopies;
use crate::model::phase::{Coordination, speed_command};
use std::f64::consts::{PI, TAU};

/// Continuous states per UAV.
pub const STATES_PER_UAV: usize = 7;

fn flatten(x: &KinematicState, d: &DesiredCopies) -> [f64; STATES_PER_UAV] {
    [x.north, x.east, x.altitude, x.airspeed, x.chi, d.next, d.prev]
}

/// `e` moved by whole turns to within pi of `reference`; `e` itself, the same bits, when it is
/// already there (so that on the principal branch Model Exchange computes what co-simulation does).
fn branch_near(e: f64, reference: f64) -> f64 {
    let turns = ((reference - e) / TAU).round();
    if turns == 0.0 { e } else { e + turns * TAU }
}

/// Agent i's coordination with its errors on the branch `(next, prev)` of the last accepted
/// point: the interaction and the speed command follow the continued errors.
pub(super) fn on_branch(p: &FormationParams, c: Coordination, (next, prev): (f64, f64)) -> Coordination {
    let error_next = c.error_next.map(|e| branch_near(e, next));
    let error_prev = c.error_prev.map(|e| branch_near(e, prev));
    if error_next == c.error_next && error_prev == c.error_prev {
        return c;
    }
    let interaction = error_next.unwrap_or(0.0) - error_prev.unwrap_or(0.0);
    Coordination { error_next, error_prev, interaction, speed_cmd: speed_command(p, interaction), ..c }
}

impl Formation<KinematicAircraft> {
    /// The phase-shift errors (en, ep) of every UAV as the outputs hold them, through `map`,
    /// as the branches (in their buffer: no allocation once it has the formation's size).
    fn set_branches(&mut self, map: impl Fn(f64) -> f64) {
        let mut branches = self.branches.take().unwrap_or_default();
        branches.clear();
        branches.extend(self.outputs.uavs.iter().map(|u| (map(u.error_next), map(u.error_prev))));
        self.branches = Some(branches);
    }

    /// Event indicator `k` of UAV `i` (0: en, 1: ep): pi - |error|, which changes sign where the
    /// error leaves (-pi, pi]; pi (no event) for a lost UAV or a missing neighbour.
    pub fn exchange_indicator(&self, i: usize, k: usize) -> f64 {
        match self.outputs.uavs.get(i).filter(|u| u.alive) {
            Some(u) => PI - [u.error_next, u.error_prev].get(k).copied().unwrap_or(0.0).abs(),
            None => PI,
        }
    }

    /// The importer accepted the evaluated point: the errors continue from here.
    pub fn exchange_accept(&mut self) {
        self.set_branches(|e| e);
    }

    /// Component `k` of UAV `i`'s continuous state (NaN out of range).
    pub fn exchange_state(&self, i: usize, k: usize) -> f64 {
        match (self.state.aircraft.get(i), self.state.copies.get(i)) {
            (Some(x), Some(d)) => flatten(x, d).get(k).copied().unwrap_or(f64::NAN),
            _ => f64::NAN,
        }
    }

    /// Sets component `k` of UAV `i`'s continuous state (the importer's integrator).
    pub fn set_exchange_state(&mut self, i: usize, k: usize, value: f64) {
        let (Some(x), Some(d)) = (self.state.aircraft.get_mut(i), self.state.copies.get_mut(i)) else { return };
        let slot = match k {
            0 => &mut x.north,
            1 => &mut x.east,
            2 => &mut x.altitude,
            3 => &mut x.airspeed,
            4 => &mut x.chi,
            5 => &mut d.next,
            6 => &mut d.prev,
            _ => return,
        };
        *slot = value;
    }

    /// The formation at elapsed time `t` under `environment` with its current state: the target
    /// is where the inputs put it now; outputs follow.
    pub fn evaluate_at(&mut self, t: f64, environment: Environment) {
        self.time = t;
        self.step_start = t;
        self.environment = environment;
        self.update_outputs();
        if self.branches.is_none() {
            self.exchange_accept(); // the principal branch, at the first evaluation
        }
    }

    /// The derivative of the whole continuous state at the evaluated point, in the order of the
    /// variable table's state rows: component by component (`k` of [`STATES_PER_UAV`]), each over
    /// the UAVs, i.e. `dx[k * n + i]` for component `k` of UAV `i`; lost UAVs are frozen (zero
    /// rates). Evaluated into the workspace's buffers: no allocation once they have the
    /// formation's size.
    pub fn exchange_derivatives(&mut self, dx: &mut [f64]) {
        let mut ws = std::mem::take(&mut self.workspace);
        let [rate, ..] = &mut ws.rk4.rates;
        self.derivative_into(self.time, &self.state, &[], &mut ws.geometry, rate);
        let n = rate.aircraft.len();
        for (i, (x, d)) in rate.aircraft.iter().zip(&rate.copies).enumerate() {
            for (k, value) in flatten(x, d).into_iter().enumerate() {
                if let Some(slot) = dx.get_mut(k * n + i) {
                    *slot = value;
                }
            }
        }
        self.workspace = ws;
    }

    /// Component `k` of the derivative of UAV `i`'s state (evaluates the whole formation: for
    /// reading single derivative variables, not for an integrator, which reads them all at once).
    pub fn exchange_rate(&self, i: usize, k: usize) -> f64 {
        let rate = self.derivative(self.time, &self.state, &[]);
        match (rate.aircraft.get(i), rate.copies.get(i)) {
            (Some(x), Some(d)) => flatten(x, d).get(k).copied().unwrap_or(f64::NAN),
            _ => f64::NAN,
        }
    }

    /// An event instant at the evaluated time: fires the losses and re-linkings that are due
    /// and returns the next time event (elapsed time), if any.
    pub fn exchange_event(&mut self, events: &mut Vec<FormationEvent>) -> Option<f64> {
        self.fire_due_events(events);
        self.update_outputs();
        // A state event: every error back into (-pi, pi] (the switch happens here).
        self.set_branches(wrap);
        self.update_outputs();
        self.pending_events().next
    }
}
