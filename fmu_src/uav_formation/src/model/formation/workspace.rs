//! The formation's scratch buffers: allocated on the first step and reused by every RK4 stage,
//! so that a step allocates nothing. They carry no state between steps: a clone (an FMU state)
//! starts with empty buffers, two formations compare equal whatever their buffers hold, and
//! they are never serialized.

use super::FormationState;
use crate::model::aircraft::GustNoise;
use crate::model::guidance::Flight;
use crate::model::integrator::{Rk4Buffers, StateBuffer};
use crate::model::lanes::{F64x4, LANES};
use crate::model::phase::OrbitPosition;
use std::sync::Mutex;

impl<S> Default for FormationState<S> {
    fn default() -> Self {
        FormationState { aircraft: Vec::new(), copies: Vec::new() }
    }
}

impl<S: Clone> FormationState<S> {
    /// Sized for as many UAVs as `x` (no allocation when it already is; every element is
    /// overwritten before it is read).
    #[inline]
    pub(super) fn size_like(&mut self, x: &Self) {
        if self.aircraft.len() != x.aircraft.len() {
            self.aircraft.clone_from(&x.aircraft);
        }
        if self.copies.len() != x.copies.len() {
            self.copies.resize(x.copies.len(), crate::model::phase::DesiredCopies { next: 0.0, prev: 0.0 });
        }
    }
}

impl<S: crate::model::integrator::StateVector> StateBuffer for FormationState<S> {
    fn set_scaled(&mut self, x: &Self, h: f64, rate: &Self) {
        self.aircraft.set_scaled(&x.aircraft, h, &rate.aircraft);
        self.copies.set_scaled(&x.copies, h, &rate.copies);
    }
    fn add_scaled4_assign(&mut self, t: [(f64, &Self); 4]) {
        self.aircraft.add_scaled4_assign(t.map(|(h, k)| (h, &k.aircraft)));
        self.copies.add_scaled4_assign(t.map(|(h, k)| (h, &k.copies)));
    }
}

/// Per-stage quantities of every UAV, written by `Formation::orbit_angles` and
/// `Formation::derivative_into` (`stage.rs`).
#[derive(Debug)]
pub(super) struct Geometry<F> {
    /// What the guidance reads from each aircraft's state, in blocks of `LANES` UAVs like
    /// `angles` (the unused lanes of the last block hold the padding V0 and 0).
    pub(super) flights: Vec<Flight<F64x4>>,
    /// The frame each aircraft's rates take (`Aircraft::Frame`).
    pub(super) frames: Vec<F>,
    /// Where each aircraft is on its orbit around the target, in blocks of `LANES` UAVs
    /// (`OrbitBlocks`; the last block's unused lanes hold what the padding gave).
    pub(super) angles: Vec<OrbitPosition<F64x4>>,
    /// Whether each UAV's target could not be orbited (`Formation::update_outputs`).
    pub(super) unorbitable: Vec<bool>,
}

impl<F> Default for Geometry<F> {
    fn default() -> Self {
        Geometry { flights: Vec::new(), frames: Vec::new(), angles: Vec::new(), unorbitable: Vec::new() }
    }
}

impl<F: Copy + Default> Geometry<F> {
    /// Sized for `n` UAVs (no allocation when it already is; three comparisons, as every stage
    /// asks).
    #[inline]
    pub(super) fn size(&mut self, n: usize) {
        let blocks = n.div_ceil(LANES);
        if (self.frames.len(), self.flights.len(), self.angles.len()) != (n, blocks, blocks) {
            self.resize(n, blocks);
        }
    }

    /// The first stage's sizing (out of line: every other stage only compares the lengths).
    #[cold]
    #[inline(never)]
    fn resize(&mut self, n: usize, blocks: usize) {
        self.flights.resize(blocks, Flight::default());
        self.frames.resize(n, F::default());
        self.angles.resize(blocks, OrbitPosition::default());
    }
}

/// Everything a step of the formation writes besides its state.
#[derive(Debug)]
pub(super) struct Workspace<S, F> {
    pub(super) rk4: Rk4Buffers<FormationState<S>>,
    pub(super) geometry: Geometry<F>,
    /// The pooled step's end state, range by range (`pooled_step.rs`); it then trades places
    /// with the state.
    pub(super) next_state: FormationState<S>,
    /// Each pool thread's stage buffers for the pooled step's windows, by its number in the
    /// advance's team (`team.rs`; locked by the one member that runs a range at a time: never
    /// contended), all sized at the first pooled step.
    pub(super) per_thread: Vec<Mutex<ThreadBuffers<S, F>>>,
    /// The step's gust noise, one entry per UAV (empty without gusts).
    pub(super) noise: Vec<GustNoise>,
}

/// One thread's buffers for the pooled step: its rates, stage state and geometry, sized for the
/// whole formation so that they take every UAV's index (a range writes those of its window).
#[derive(Debug)]
pub(super) struct ThreadBuffers<S, F> {
    pub(super) rk4: Rk4Buffers<FormationState<S>>,
    pub(super) geometry: Geometry<F>,
}

impl<S: Clone, F: Copy + Default> ThreadBuffers<S, F> {
    /// Sized for the formation of `x` (no allocation when they are).
    pub(super) fn size_like(&mut self, x: &FormationState<S>) {
        let Rk4Buffers { rates, stage } = &mut self.rk4;
        for buffer in rates.iter_mut().chain([stage]) {
            buffer.size_like(x);
        }
        self.geometry.size(x.aircraft.len());
    }
}

impl<S, F> Default for ThreadBuffers<S, F> {
    fn default() -> Self {
        ThreadBuffers {
            rk4: Rk4Buffers { rates: Default::default(), stage: Default::default() },
            geometry: Geometry::default(),
        }
    }
}

impl<S, F> Default for Workspace<S, F> {
    fn default() -> Self {
        Workspace {
            rk4: Rk4Buffers { rates: Default::default(), stage: Default::default() },
            geometry: Geometry::default(),
            next_state: FormationState::default(),
            per_thread: Vec::new(),
            noise: Vec::new(),
        }
    }
}

impl<S, F> Clone for Workspace<S, F> {
    /// Empty: the buffers hold nothing a copy needs.
    fn clone(&self) -> Self {
        Workspace::default()
    }
}

impl<S, F> PartialEq for Workspace<S, F> {
    /// Always equal: scratch is not part of a formation's value.
    fn eq(&self, _: &Self) -> bool {
        true
    }
}
