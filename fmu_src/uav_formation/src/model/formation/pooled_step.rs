//! One RK4 step on the formation's pool with one wait: each range of UAVs takes the whole step
//! by itself, its four stages over a window of blocks around it, and the advance's team of the
//! pool's threads (`team.rs`) waits once, for the end states of all ranges.
//!
//! A block's rates read its neighbours' orbit angles at the same stage, and the neighbours are at
//! most `reach` blocks away (`Links::reach`: 1 in the formation's order, lost UAVs skipped). So a
//! range whose window starts `4 reach` blocks beyond it on either side (its halo, around the ring
//! of blocks) can compute, on one thread:
//!
//! 1. the positions of x over the window;
//! 2. the rates k1 over the window less `reach` blocks a side (their neighbours' angles are in
//!    the window), stage A = x + h/2 k1 and its positions there;
//! 3. k2 over the window less `2 reach` a side, stage B = x + h/2 k2, its positions;
//! 4. k3 less `3 reach`, stage C = x + h k3, its positions;
//! 5. k4 less `4 reach`: the range itself; its end state x + h/6 k1 + h/3 k2 + h/3 k3 + h/6 k4
//!    into the workspace's next state, which trades places with x once every range is done.
//!
//! The halos are computed by both ranges that border them (a few blocks per side, against
//! hundreds in a range), instead of the pool waiting for all ranges four times per step. Each
//! team member keeps its own stage buffers, sized for the whole formation so that every UAV keeps
//! its index (`ThreadBuffers`), and a range's four stages run while its data are in that core's
//! cache. Every UAV's numbers are the operations of `integrator::rk4_step_in_place` over
//! `derivative_into` in their order, whichever window computes them, so the result is the same
//! bits as on one thread (`threads_give_the_same_bits`). When the halos would not be small
//! against the ranges (a formation with long gaps of lost UAVs), the step runs on one thread.

use super::team::{Lead, TeamJob};
use super::workspace::{ThreadBuffers, Workspace};
use super::{Formation, FormationState};
use crate::model::aircraft::{Aircraft, GustNoise};
use crate::model::formation::stage::{Positions, Range};
use crate::model::integrator::{Rk4Buffers, set_scaled_slice, set_sum4_slice};
use crate::model::lanes::LANES;
use crate::model::phase::{DesiredCopies, OrbitBlocks};
use std::ops::Range as Span;
use std::sync::{Mutex, PoisonError};

/// One range's RK4 step: blocks `first .. first + blocks` of the `count` blocks, neighbours at
/// most `reach` blocks apart (halos of 4 reach blocks a side); the state x at `t`, and where
/// the range's end state goes (`out`, its UAVs' slots).
pub(super) struct WindowStep<'a, S> {
    pub(super) t: f64,
    pub(super) h: f64,
    pub(super) x: &'a FormationState<S>,
    pub(super) first: usize,
    pub(super) blocks: usize,
    pub(super) count: usize,
    pub(super) reach: usize,
    pub(super) out: (&'a mut [S], &'a mut [DesiredCopies]),
}

/// Blocks `first - grow .. first + blocks + grow` around the ring of `count` blocks, as at most
/// two spans in index order (the second empty unless the window wraps round from the last block
/// to the first); every block when the window would cover the ring.
pub(super) fn window(first: usize, blocks: usize, grow: usize, count: usize) -> [Span<usize>; 2] {
    let len = blocks + 2 * grow;
    if len >= count {
        return [0..count, 0..0];
    }
    let lo = (first + count - grow) % count;
    match lo + len <= count {
        true => [lo..lo + len, 0..0],
        false => [lo..count, 0..lo + len - count],
    }
}

/// Whether `n` UAVs in ranges of `chunk`, neighbours at most `reach` blocks apart, take the
/// pooled step's windows: two ranges at least, and both halos (4 reach blocks each) together
/// at most a range, so that a window costs at most twice its range's work. Otherwise the step
/// runs on one thread (the same bits either way).
pub(super) fn windows_pay(n: usize, chunk: usize, reach: usize) -> bool {
    chunk < n && 2 * 4 * reach * LANES <= chunk
}

/// The end state's slots of the ranges of one step, each written by the member that claims
/// the range.
struct RangesOut<S> {
    aircraft: *mut S,
    copies: *mut DesiredCopies,
    n: usize,
}

// SAFETY: the pointers are a `FormationState`'s buffers of `n` UAVs, borrowed mutably for the
// step; each range's slots (disjoint) are written by the one member that claimed the range.
unsafe impl<S: Send> Sync for RangesOut<S> {}

/// One RK4 step's ranges as the team's job (`team.rs`).
struct WindowJob<'a, A: Aircraft> {
    formation: &'a Formation<A>,
    t: f64,
    h: f64,
    x: &'a FormationState<A::State>,
    out: RangesOut<A::State>,
    chunk: usize,
    count: usize,
    reach: usize,
    noise: &'a [GustNoise],
    per_thread: &'a [Mutex<ThreadBuffers<A::State, A::Frame>>],
}

impl<A: Aircraft> TeamJob for WindowJob<'_, A> {
    fn run(&self, range: usize, member: usize) {
        let (aircraft, copies, n) = (self.out.aircraft, self.out.copies, self.out.n);
        let lo = (range * self.chunk).min(n);
        let len = self.chunk.min(n - lo);
        // SAFETY: `lo + len <= n`, within both buffers; the team runs each range of a step once,
        // so no other member touches these slots during the step (`RangesOut`).
        let out = unsafe {
            (std::slice::from_raw_parts_mut(aircraft.add(lo), len), std::slice::from_raw_parts_mut(copies.add(lo), len))
        };
        // A member runs one range at a time, so its buffers are its own until it is done.
        let buffers = &self.per_thread[member % self.per_thread.len()];
        let mut buffers = buffers.lock().unwrap_or_else(PoisonError::into_inner);
        let (first, blocks) = (lo / LANES, len.div_ceil(LANES));
        let step =
            WindowStep { t: self.t, h: self.h, x: self.x, first, blocks, count: self.count, reach: self.reach, out };
        self.formation.window_step(step, &mut buffers, self.noise);
    }
}

impl<A: Aircraft> Formation<A> {
    /// One RK4 step of `h` from `x` at `t` by the `members` of the pool's team `lead` (the
    /// ranges' windows, the module's list), or on one thread when the halos would not be small
    /// against the ranges.
    pub(super) fn rk4_step_pooled(
        &self,
        lead: &mut Lead<'_>,
        members: usize,
        t: f64,
        x: &mut FormationState<A::State>,
        h: f64,
        ws: &mut Workspace<A::State, A::Frame>,
    ) {
        let n = x.aircraft.len();
        let (chunk, reach) = (self.chunk(n), self.neighbours.reach());
        if !windows_pay(n, chunk, reach) {
            return self.rk4_step_one_thread(t, x, h, ws);
        }
        let Workspace { next_state, per_thread, noise, .. } = ws;
        next_state.size_like(x);
        if per_thread.len() != members {
            // Every member's buffers sized now, at the first step, not at a member's first range
            // (which a member that starts late takes in a later advance).
            per_thread.resize_with(members, || Mutex::new(ThreadBuffers::default()));
            for buffers in per_thread.iter_mut() {
                buffers.get_mut().unwrap_or_else(PoisonError::into_inner).size_like(x);
            }
        }
        let out = RangesOut { aircraft: next_state.aircraft.as_mut_ptr(), copies: next_state.copies.as_mut_ptr(), n };
        let count = n.div_ceil(LANES);
        let job = WindowJob { formation: self, t, h, x: &*x, out, chunk, count, reach, noise, per_thread };
        lead.step(&job, n.div_ceil(chunk));
        std::mem::swap(x, next_state);
    }

    /// One RK4 step of `h` from `x` at `t` on this thread, range by range over the ranges'
    /// windows (ranges of `CACHED_CHUNK` UAVs, the module's list): a range's four stages while
    /// its data are in this core's cache, where the one-thread step runs each stage over the
    /// whole formation. The same bits (`the_cached_step_is_the_one_thread_step`).
    pub(super) fn rk4_step_cached(
        &self,
        t: f64,
        x: &mut FormationState<A::State>,
        h: f64,
        ws: &mut Workspace<A::State, A::Frame>,
    ) {
        let n = x.aircraft.len();
        let (chunk, reach, count) = (super::stage::CACHED_CHUNK, self.neighbours.reach(), n.div_ceil(LANES));
        let Workspace { next_state, per_thread, noise, .. } = ws;
        next_state.size_like(x);
        if per_thread.is_empty() {
            per_thread.push(Mutex::new(ThreadBuffers::default()));
        }
        let buffers = per_thread[0].get_mut().unwrap_or_else(PoisonError::into_inner);
        for lo in (0..n).step_by(chunk) {
            let len = chunk.min(n - lo);
            let out = (&mut next_state.aircraft[lo..lo + len], &mut next_state.copies[lo..lo + len]);
            let (first, blocks) = (lo / LANES, len.div_ceil(LANES));
            let step = WindowStep { t, h, x: &*x, first, blocks, count, reach, out };
            self.window_step(step, buffers, noise);
        }
        std::mem::swap(x, next_state);
    }

    /// One range's RK4 step over its window (the module's list).
    fn window_step(
        &self,
        step: WindowStep<'_, A::State>,
        buffers: &mut ThreadBuffers<A::State, A::Frame>,
        noise: &[GustNoise],
    ) {
        let WindowStep { t, h, x, first, blocks, count, reach, out: (out, out_copies) } = step;
        buffers.size_like(x);
        let ThreadBuffers { rk4: Rk4Buffers { rates: ks, stage }, geometry: geo } = buffers;
        let n = x.aircraft.len();
        let uavs = |b: &Span<usize>| LANES * b.start..(LANES * b.end).min(n);
        let target = |t: f64| self.environment.target_at(t - self.step_start);
        // The stages' times and the stage states' steps from x (rk4_step_in_place's).
        let times = [t, t + 0.5 * h, t + 0.5 * h, t + h];
        let steps = [0.5 * h, 0.5 * h, h];
        for b in window(first, blocks, 4 * reach, count) {
            let u = uavs(&b);
            let positions = Positions {
                xs: &x.aircraft[u.clone()],
                flights: &mut geo.flights[b.clone()],
                frames: &mut geo.frames[u],
                angles: &mut geo.angles[b],
            };
            self.positions_of(positions, target(times[0]));
        }
        for (s, k) in ks.iter_mut().enumerate() {
            let spans = window(first, blocks, (3 - s) * reach, count);
            let cur = if s == 0 { x } else { &*stage };
            for b in spans.clone() {
                let u = uavs(&b);
                let range = Range {
                    lo: u.start,
                    xs: &cur.aircraft[u.clone()],
                    copies: &cur.copies[u.clone()],
                    flights: &geo.flights[b],
                    frames: &geo.frames[u.clone()],
                    rates: &mut k.aircraft[u.clone()],
                    copy_rates: &mut k.copies[u],
                };
                self.rates_of(range, noise, OrbitBlocks(&geo.angles));
            }
            if let Some(&c) = steps.get(s) {
                for b in spans {
                    let u = uavs(&b);
                    set_scaled_slice(&mut stage.aircraft[u.clone()], &x.aircraft[u.clone()], c, &k.aircraft[u.clone()]);
                    set_scaled_slice(&mut stage.copies[u.clone()], &x.copies[u.clone()], c, &k.copies[u.clone()]);
                    let positions = Positions {
                        xs: &stage.aircraft[u.clone()],
                        flights: &mut geo.flights[b.clone()],
                        frames: &mut geo.frames[u],
                        angles: &mut geo.angles[b],
                    };
                    self.positions_of(positions, target(times[s + 1]));
                }
            }
        }
        // The range's end state: x, then the four terms in the in-place step's order.
        let own = uavs(&(first..first + blocks));
        let [k1, k2, k3, k4] = &*ks;
        let (h1, h2, h3, h4) = (h / 6.0, h / 3.0, h / 3.0, h / 6.0);
        let terms = [k1, k2, k3, k4].map(|k| &k.aircraft[own.clone()]);
        set_sum4_slice(out, &x.aircraft[own.clone()], [(h1, terms[0]), (h2, terms[1]), (h3, terms[2]), (h4, terms[3])]);
        let terms = [k1, k2, k3, k4].map(|k| &k.copies[own.clone()]);
        set_sum4_slice(out_copies, &x.copies[own], [(h1, terms[0]), (h2, terms[1]), (h3, terms[2]), (h4, terms[3])]);
    }
}

#[cfg(test)]
mod tests {
    use super::{window, windows_pay};

    /// Windows while there are two ranges and both halos fit in one range: ranges of 256 UAVs
    /// (64 blocks) take neighbours up to 8 blocks apart (halos of 32 blocks a side).
    #[test]
    fn windows_pay_while_both_halos_fit_in_a_range() {
        assert!(windows_pay(1030, 256, 1));
        assert!(windows_pay(1030, 256, 8));
        assert!(!windows_pay(1030, 256, 9), "halos of 36 blocks a side");
        assert!(windows_pay(1030, 256, 0), "no links: no halos");
        assert!(windows_pay(257, 256, 1), "two ranges");
        assert!(!windows_pay(256, 256, 1) && !windows_pay(100, 256, 0), "one range: one thread");
    }

    /// A window grows around its range, wraps round the ring of blocks, and covers the ring when
    /// it would be as long.
    #[test]
    fn a_window_is_its_range_and_halos_around_the_ring() {
        assert_eq!(window(10, 5, 3, 40), [7..18, 0..0]);
        assert_eq!(window(10, 5, 0, 40), [10..15, 0..0]);
        assert_eq!(window(0, 5, 3, 40), [37..40, 0..8], "wraps before the first block");
        assert_eq!(window(35, 5, 3, 40), [32..40, 0..3], "wraps after the last block");
        assert_eq!(window(10, 5, 17, 40), [33..40, 0..32], "all but one block");
        assert_eq!(window(10, 5, 18, 40), [0..40, 0..0], "longer than the ring");
        assert_eq!(window(10, 6, 17, 40), [0..40, 0..0], "as long as the ring");
    }
}
