//! Model Exchange's view of a kinematic formation (FMI 2.0 and 3.0 ME): the importer's
//! integrator owns time and the continuous state, the formation evaluates its right-hand side
//! (model.md sections 1-5, the same `derivative` its own RK4 uses) and acts on its time events
//! (the scheduled loss and the re-linking `detection_delay` after each loss).
//!
//! The continuous state of UAV i is, in this order, the kinematic aircraft's north, east,
//! altitude, airspeed V and air-relative heading chi (Beard & McLain eq. 9.19-9.20 form, model.md
//! 5.1) and the agent's two desired-shift copies (paper eq. 4). Within Model Exchange the target
//! is the input as set at each instant (no extrapolation over a step: there are no steps).

use super::{Formation, FormationEvent};
use crate::model::aircraft::kinematic::{KinematicAircraft, KinematicState};
use crate::model::environment::Environment;
use crate::model::phase::DesiredCopies;

/// Continuous states per UAV.
pub const STATES_PER_UAV: usize = 7;

fn flatten(x: &KinematicState, d: &DesiredCopies) -> [f64; STATES_PER_UAV] {
    [x.north, x.east, x.altitude, x.airspeed, x.chi, d.next, d.prev]
}

impl Formation<KinematicAircraft> {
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
    }

    /// The derivative of the whole continuous state at the evaluated point, UAV by UAV in the
    /// order of [`Formation::exchange_state`]; lost UAVs are frozen (zero rates).
    pub fn exchange_derivatives(&self, dx: &mut [f64]) {
        let rate = self.derivative(self.time, &self.state, &[]);
        for (i, chunk) in dx.chunks_mut(STATES_PER_UAV).enumerate() {
            if let (Some(x), Some(d)) = (rate.aircraft.get(i), rate.copies.get(i)) {
                chunk.copy_from_slice(&flatten(x, d)[..chunk.len()]);
            }
        }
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
        self.next_event_time()
    }
}
