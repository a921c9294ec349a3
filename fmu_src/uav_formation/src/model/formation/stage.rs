//! One RK4 stage of the formation, range of UAVs by range of UAVs: first every aircraft's
//! kinematics and orbit position (the orbit angles in lanes), then, once every angle is known,
//! each UAV's coordination with its neighbours, its commands and the aircraft's rates (their
//! transcendental functions in lanes too: `Aircraft::derivatives`). On the pool of the `threads`
//! parameter each range takes the whole RK4 step over a window around it (`pooled_step.rs`, the
//! pool's threads a team for the advance: `team.rs`), and
//! the outputs' positions run range by range; every UAV's numbers are computed by the same
//! operations whatever the split (lanes are independent), so the results are the same bits with
//! any number of threads.

use super::pooled_step::windows_pay;
use super::team::{Lead, with_team};
use super::workspace::{Geometry, Workspace};
use super::{Formation, FormationState};
use crate::model::aircraft::{Aircraft, GustNoise};
use crate::model::guidance::{Flight, orbit_commands_in};
use crate::model::lanes::{F64x4, LANES, Real};
use crate::model::phase::{
    Coordination, CoordinationLanes, DesiredCopies, Neighbour, OrbitBlocks, OrbitPosition, adaptation_rate,
    coordinate_lanes, orbit_position_of,
};
use crate::{each_lane, gather, mask};
use rayon::prelude::*;

/// Smallest range of UAVs worth a task of its own (a few microseconds of work).
const MIN_CHUNK: usize = 256;

/// On one thread, formations of at least `CACHED_FROM` UAVs (whose stage buffers no longer fit
/// in a core's cache) take the pooled step's windows range by range, ranges of `CACHED_CHUNK`
/// UAVs: each range's four stages run on data in cache (`Formation::rk4_step_cached`).
pub(super) const CACHED_FROM: usize = 4096;
pub(super) const CACHED_CHUNK: usize = 2048;

/// One range of UAVs of a stage's first half: their states, and where their kinematics, frames
/// and orbit positions go.
pub(super) struct Positions<'a, S, F> {
    pub(super) xs: &'a [S],
    /// The range's blocks of what the guidance reads (`Flight`).
    pub(super) flights: &'a mut [Flight<F64x4>],
    pub(super) frames: &'a mut [F],
    /// The range's blocks of orbit positions (`OrbitBlocks`).
    pub(super) angles: &'a mut [OrbitPosition<F64x4>],
}

/// One range of UAVs of a stage's second half: UAVs `lo..lo + xs.len()`, their states, copies,
/// kinematics and frames, and where their rates go.
pub(super) struct Range<'a, S, F> {
    pub(super) lo: usize,
    pub(super) xs: &'a [S],
    pub(super) copies: &'a [DesiredCopies],
    pub(super) flights: &'a [Flight<F64x4>],
    pub(super) frames: &'a [F],
    pub(super) rates: &'a mut [S],
    pub(super) copy_rates: &'a mut [DesiredCopies],
}

impl<A: Aircraft> Formation<A> {
    /// UAVs per range: all of them on one thread; otherwise eight ranges per thread of at least
    /// `MIN_CHUNK` UAVs (so one range for up to `MIN_CHUNK`), a multiple of the lane width. Eight,
    /// so that the ranges of a thread that loses its core for a while (a shared virtual machine's
    /// steal time) are taken over by the others.
    pub(super) fn chunk(&self, n: usize) -> usize {
        match &self.pool.get() {
            Some(pool) => n.div_ceil(8 * pool.current_num_threads()).max(MIN_CHUNK).next_multiple_of(LANES),
            None => n.max(1),
        }
    }

    /// Kinematics and orbit positions of the aircraft `xs` (one range) around `target`, four
    /// at a time (`orbit_position_of` in lanes). Inlined into both versions of `isa.rs`.
    #[inline(always)]
    pub(super) fn positions_in(&self, range: Positions<'_, A::State, A::Frame>, target: (f64, f64)) {
        let wind = &self.environment.wind;
        let Positions { xs, flights, frames, angles } = range;
        let blocks = xs.chunks(LANES).zip(flights.iter_mut()).zip(frames.chunks_mut(LANES)).zip(angles.iter_mut());
        for (((xs, flight), frames), block) in blocks {
            let relative;
            (relative, *flight) = self.aircraft.stage_block(xs, wind, frames, target, self.params.v0);
            *block = orbit_position_of(relative);
        }
    }

    /// Orbit angle and distance of every aircraft (lost ones frozen where they were lost) at time
    /// `t`, around the target extrapolated from the step's start to `t`, written into `geometry`.
    #[inline]
    pub(super) fn orbit_angles(&self, t: f64, x: &FormationState<A::State>, geometry: &mut Geometry<A::Frame>) {
        let n = x.aircraft.len();
        let chunk = self.chunk(n);
        geometry.size(n);
        let target = self.environment.target_at(t - self.step_start);
        let Geometry { flights, frames, angles, .. } = geometry;
        match self.pool.get() {
            Some(pool) => pool.install(|| {
                let ranges = (
                    x.aircraft.par_chunks(chunk),
                    flights.par_chunks_mut(chunk.div_ceil(LANES)),
                    frames.par_chunks_mut(chunk),
                    angles.par_chunks_mut(chunk.div_ceil(LANES)),
                );
                ranges.into_par_iter().for_each(|(xs, flights, frames, angles)| {
                    self.positions_of(Positions { xs, flights, frames, angles }, target)
                })
            }),
            None => self.positions_of(Positions { xs: &x.aircraft, flights, frames, angles }, target),
        }
    }

    /// The coordination of the UAVs `lo..lo + n` (n <= LANES) in lanes; with Model Exchange's
    /// error branches (`exchange.rs`), UAV by UAV (the same operations: the same bits).
    #[inline(always)]
    pub(super) fn coordination_lanes(
        &self,
        lo: usize,
        n: usize,
        angles: OrbitBlocks<'_>,
        copies: &[DesiredCopies],
    ) -> CoordinationLanes<F64x4> {
        if self.branches.is_some() {
            let c: [Coordination; LANES] = each_lane!(|k| match k < n {
                true => self.coordination(lo + k, angles, &copies[k]),
                false => Coordination::default(),
            });
            return CoordinationLanes {
                shift_next: gather!(n, 0.0, |k| c[k].shift_next.unwrap_or(0.0)),
                error_next: gather!(n, 0.0, |k| c[k].error_next.unwrap_or(0.0)),
                error_prev: gather!(n, 0.0, |k| c[k].error_prev.unwrap_or(0.0)),
                interaction: gather!(n, 0.0, |k| c[k].interaction),
                speed_cmd: gather!(n, self.params.v0, |k| c[k].speed_cmd),
            };
        }
        let (b, copies) = (lo / LANES, &copies[..n]);
        let nb = self.neighbours.block(b);
        let succ_phi = match nb.succ_is_next {
            true => angles.phi_after(b),
            false => F64x4(each_lane!(|k| angles.phi(nb.succ[k]))),
        };
        let pred_phi = match nb.pred_is_previous {
            true => angles.phi_before(b),
            false => F64x4(each_lane!(|k| angles.phi(nb.pred[k]))),
        };
        let succ = Neighbour { phi: succ_phi, present: nb.has_succ };
        let pred = Neighbour { phi: pred_phi, present: nb.has_pred };
        let phi = angles.0[lo / LANES].phi;
        let copies_lanes = (gather!(n, 0.0, |k| copies[k].next), gather!(n, 0.0, |k| copies[k].prev));
        coordinate_lanes(&self.params, phi, succ, pred, copies_lanes)
    }

    /// The rates of the UAVs of `range`, given every UAV's orbit position, four at a time:
    /// coordination, guidance and the aircraft's rates in lanes (`Aircraft::derivatives_block`);
    /// lost UAVs and their copies frozen. Inlined into both versions of `isa.rs`.
    #[inline(always)]
    pub(super) fn rates_in(&self, range: Range<'_, A::State, A::Frame>, noise: &[GustNoise], angles: OrbitBlocks<'_>) {
        let Range { lo, xs, copies, flights, frames, rates, copy_rates } = range;
        let adapt = self.adaptation_on();
        let env = &self.environment;
        let count = xs.len();
        let (copies, rates, copy_rates) = (&copies[..count], &mut rates[..count], &mut copy_rates[..count]);
        for b in 0..count.div_ceil(LANES) {
            // One index for the four arrays' blocks (zipped chunk iterators cost each call some
            // 40 instructions of set-up: per UAV-step at N = 4).
            let (start, n) = (b * LANES, (count - b * LANES).min(LANES));
            let block = start..start + n;
            let (xs, copies) = (&xs[block.clone()], &copies[block.clone()]);
            let (rates, copy_rates) = (&mut rates[block.clone()], &mut copy_rates[block]);
            let i0 = lo + start;
            let c = self.coordination_lanes(i0, n, angles, copies);
            // The block's slices (of length n), so that the lanes k < n are read without bounds checks.
            let (orbit, flight) = (angles.0[i0 / LANES], flights[b]);
            let target_velocity = env.target_velocity();
            let (cmd, _) =
                orbit_commands_in(&self.params, &orbit, flight, c.speed_cmd, target_velocity, &env.wind, A::STEERING);
            let status = &self.status[i0..i0 + n];
            let alive: [bool; LANES] = match n == LANES {
                true => each_lane!(|k| status[k].alive),
                false => each_lane!(|k| k < n && status[k].alive),
            };
            let alive_lanes = mask!(|k| alive[k]);
            let nb = self.neighbours.block(i0 / LANES);
            // The copies' rates in lanes: zero where the UAV is lost or has no such neighbour.
            let zero = F64x4::splat(0.0);
            let (next, prev) = match adapt {
                true => (
                    F64x4::select(alive_lanes & nb.has_succ, adaptation_rate(&self.params, c.error_next), zero),
                    F64x4::select(alive_lanes & nb.has_pred, adaptation_rate(&self.params, c.error_prev), zero),
                ),
                false => (zero, zero),
            };
            for (k, r) in copy_rates.iter_mut().enumerate() {
                *r = DesiredCopies { next: next.lane(k), prev: prev.lane(k) };
            }
            let noise = if noise.is_empty() { noise } else { &noise[i0..i0 + n] };
            let frames = &frames[b * LANES..b * LANES + n];
            self.aircraft.derivatives_block(xs, frames, &cmd, &env.wind, noise, &alive[..n], rates);
        }
    }

    /// Right-hand side of the whole formation at time `t` under the step's gust noise (`noise[i]`
    /// for UAV i; empty = none), written into `rate`, with the stage's geometry in `geometry`:
    /// lost UAVs (gust filters included) and their copies are frozen. No allocation once both
    /// have the formation's size. The rates in one range: Model Exchange (which never starts the
    /// pool) takes it, and it is the textbook stage the RK4 steps are tested against; the steps
    /// have their own loops (`one_thread_step.rs`, `pooled_step.rs`).
    #[inline]
    pub(super) fn derivative_into(
        &self,
        t: f64,
        x: &FormationState<A::State>,
        noise: &[GustNoise],
        geometry: &mut Geometry<A::Frame>,
        rate: &mut FormationState<A::State>,
    ) {
        self.orbit_angles(t, x, geometry);
        let n = x.aircraft.len();
        if rate.aircraft.len() != n {
            rate.aircraft.clone_from(&x.aircraft); // sized once; every element is overwritten
        }
        if rate.copies.len() != n {
            rate.copies.resize(n, DesiredCopies { next: 0.0, prev: 0.0 });
        }
        let Geometry { flights, frames, angles, .. } = geometry;
        let range = Range {
            lo: 0,
            xs: &x.aircraft,
            copies: &x.copies,
            flights,
            frames,
            rates: &mut rate.aircraft,
            copy_rates: &mut rate.copies,
        };
        self.rates_of(range, noise, OrbitBlocks(angles));
    }
}

impl<A: Aircraft> Formation<A> {
    /// One RK4 step of `h` from `x` at `t`, in place: on one thread in one call
    /// (`one_thread_step.rs`; up to four kinematic UAVs in lanes throughout, `small_step.rs`),
    /// or for a large formation range by range over the ranges' windows; on the formation's
    /// pool, each range in one call over a window around it (`pooled_step.rs`). All perform the
    /// operations of `integrator::rk4_step_in_place` over `derivative_into`, in their order, so
    /// the result is the same bits (`one_thread_step_is_the_textbook_step`,
    /// `the_small_step_is_the_general_step`, `threads_give_the_same_bits`).
    /// `lead`: the pool's team of the advance (`team.rs`); without one, a step on the pool that
    /// takes windows forms its own.
    pub(super) fn rk4_step(
        &self,
        t: f64,
        x: &mut FormationState<A::State>,
        h: f64,
        ws: &mut Workspace<A::State, A::Frame>,
        lead: Option<&mut Lead<'_>>,
    ) {
        let n = x.aircraft.len();
        match (self.pool.get(), lead) {
            (Some(_), Some(lead)) => self.rk4_step_pooled(lead, self.pool.members(), t, x, h, ws),
            (Some(pool), None) if windows_pay(n, self.chunk(n), self.neighbours.reach()) => {
                let members = self.pool.members();
                pool.install(|| with_team(members - 1, |lead| self.rk4_step_pooled(lead, members, t, x, h, ws)))
            }
            (None, _) if n >= CACHED_FROM && windows_pay(n, CACHED_CHUNK, self.neighbours.reach()) => {
                self.rk4_step_cached(t, x, h, ws)
            }
            _ => self.rk4_step_one_thread(t, x, h, ws),
        }
    }

    /// One RK4 step on one thread: in lanes where the aircraft takes it (a small kinematic
    /// formation: `Aircraft::rk4_step_in_lanes`, `small_step.rs`), otherwise the general step
    /// (`one_thread_step.rs`). The same bits either way.
    pub(super) fn rk4_step_one_thread(
        &self,
        t: f64,
        x: &mut FormationState<A::State>,
        h: f64,
        ws: &mut Workspace<A::State, A::Frame>,
    ) {
        if !A::rk4_step_in_lanes(self, t, x, h) {
            self.rk4_step_of(t, x, h, ws)
        }
    }
}
