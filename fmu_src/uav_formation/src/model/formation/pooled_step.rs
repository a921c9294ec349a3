//! One RK4 step on the formation's pool in four or five parallel regions instead of sixteen. A
//! stage's rates need every UAV's orbit angle (the neighbours'), so the pool must wait for all of
//! them once per stage; everything else a UAV needs is its own: the next stage state x + c k,
//! that state's kinematics and orbit position, and at the end the accumulation of the four rates.
//! So each range of UAVs, once it has its rates, goes on to its next stage state and that state's
//! positions in the same task, and the pool waits once per stage:
//!
//! 1. positions of x (the step's start) into geometry A, unless the last step left them there;
//! 2. rates k1 of x (geometry A); stage A = x + h/2 k1; its positions into geometry B;
//! 3. rates k2 of stage A (geometry B); stage B = x + h/2 k2; positions into geometry A;
//! 4. rates k3 of stage B (geometry A); stage A = x + h k3; positions into geometry B;
//! 5. rates k4 of stage A (geometry B); x += h/6 k1 + h/3 k2 + h/3 k3 + h/6 k4; the new x's
//!    positions at the next step's start time into geometry A (`Workspace::positions_at`): the
//!    next step's region 1, or the outputs' after the last step.
//!
//! Two stage states and two geometries take turns, because a range writes the next ones while
//! the other ranges still read the current geometry's angles. Element by element these are the
//! operations of `integrator::rk4_step_in_place` in the same order (as the one-thread step's,
//! `one_thread_step.rs`), so the result is the same bits (`threads_give_the_same_bits`). Fewer
//! regions matter on a virtual machine, where waking an idle thread for each of them costs tens
//! of microseconds, and each range's data is still in its core's cache when its next stage reads
//! it.

use super::workspace::{Geometry, Workspace};
use super::{Formation, FormationState};
use crate::model::aircraft::Aircraft;
use crate::model::formation::stage::{Positions, Range};
use crate::model::integrator::{Rk4Buffers, add_scaled4_slice, set_scaled_slice};
use crate::model::lanes::LANES;
use crate::model::phase::OrbitBlocks;
use rayon::ThreadPool;
use rayon::prelude::*;

/// One of regions 2-4: the rates `k` of the stage state `cur` (whose geometry is `geo`), then
/// range by range the next stage state `out = x + c k` and its positions around `target` into
/// `next`.
struct Advance<'a, S, F> {
    x: &'a FormationState<S>,
    cur: &'a FormationState<S>,
    geo: &'a Geometry<F>,
    k: &'a mut FormationState<S>,
    c: f64,
    out: &'a mut FormationState<S>,
    next: &'a mut Geometry<F>,
    target: (f64, f64),
}

impl<A: Aircraft> Formation<A> {
    /// One RK4 step of `h` from `x` at `t` on `pool`, in the five regions of the module's list.
    pub(super) fn rk4_step_pooled(
        &self,
        pool: &ThreadPool,
        (t, t_next): (f64, f64),
        x: &mut FormationState<A::State>,
        h: f64,
        ws: &mut Workspace<A::State, A::Frame>,
    ) {
        let Workspace { rk4, geometry, spare_stage, spare_geometry, noise, positions_at } = ws;
        let Rk4Buffers { rates: [k1, k2, k3, k4], stage } = rk4;
        for buffer in [&mut *k1, &mut *k2, &mut *k3, &mut *k4, &mut *stage, &mut *spare_stage] {
            buffer.size_like(x);
        }
        let n = x.aircraft.len();
        spare_geometry.size(n);
        let chunk = self.chunk(n);
        let target = |t: f64| self.environment.target_at(t - self.step_start);
        let (noise, geo_a, geo_b) = (&noise[..], geometry, spare_geometry);
        let advance = |a: Advance<'_, A::State, A::Frame>| {
            let Advance { x, cur, geo, k, c, out, next, target } = a;
            let ranges = (
                (cur.aircraft.par_chunks(chunk), cur.copies.par_chunks(chunk)),
                (geo.flights.par_chunks(chunk / LANES), geo.frames.par_chunks(chunk)),
                (k.aircraft.par_chunks_mut(chunk), k.copies.par_chunks_mut(chunk)),
                (x.aircraft.par_chunks(chunk), x.copies.par_chunks(chunk)),
                (out.aircraft.par_chunks_mut(chunk), out.copies.par_chunks_mut(chunk)),
                (
                    next.flights.par_chunks_mut(chunk / LANES),
                    next.frames.par_chunks_mut(chunk),
                    next.angles.par_chunks_mut(chunk / LANES),
                ),
            );
            pool.install(|| {
                ranges.into_par_iter().enumerate().for_each(|(j, r)| {
                    let (
                        (xs, copies),
                        (flights, frames),
                        (rates, copy_rates),
                        (x_a, x_c),
                        (out_a, out_c),
                        (nk, nf, na),
                    ) = r;
                    let range = Range {
                        lo: j * chunk,
                        xs,
                        copies,
                        flights,
                        frames,
                        rates: &mut *rates,
                        copy_rates: &mut *copy_rates,
                    };
                    self.rates_of(range, noise, OrbitBlocks(&geo.angles));
                    set_scaled_slice(out_a, x_a, c, rates);
                    set_scaled_slice(out_c, x_c, c, copy_rates);
                    self.positions_of(Positions { xs: out_a, flights: nk, frames: nf, angles: na }, target);
                })
            })
        };
        // 1. positions of x, unless the last step's region 5 left them in geometry A.
        if positions_at.take() != Some(t.to_bits()) {
            self.orbit_angles(t, x, geo_a);
        }
        // 2-4.
        let (half, t_half) = (0.5 * h, t + 0.5 * h);
        advance(Advance { x, cur: x, geo: geo_a, k: k1, c: half, out: stage, next: geo_b, target: target(t_half) });
        advance(Advance {
            x,
            cur: stage,
            geo: geo_b,
            k: k2,
            c: half,
            out: spare_stage,
            next: geo_a,
            target: target(t_half),
        });
        advance(Advance {
            x,
            cur: spare_stage,
            geo: geo_a,
            k: k3,
            c: h,
            out: stage,
            next: geo_b,
            target: target(t + h),
        });
        // 5. rates k4 of stage A, the step's end, and its positions at `t_next` into geometry A
        //    (last read by region 4): the next step's region 1, or the outputs'.
        let (h1, h2, h3, h4) = (h / 6.0, h / 3.0, h / 3.0, h / 6.0);
        let (cur, geo, end_target) = (&*stage, &*geo_b, target(t_next));
        let ranges = (
            (cur.aircraft.par_chunks(chunk), cur.copies.par_chunks(chunk)),
            (geo.flights.par_chunks(chunk / LANES), geo.frames.par_chunks(chunk)),
            (k4.aircraft.par_chunks_mut(chunk), k4.copies.par_chunks_mut(chunk)),
            (x.aircraft.par_chunks_mut(chunk), x.copies.par_chunks_mut(chunk)),
            (k1.aircraft.par_chunks(chunk), k2.aircraft.par_chunks(chunk), k3.aircraft.par_chunks(chunk)),
            (k1.copies.par_chunks(chunk), k2.copies.par_chunks(chunk), k3.copies.par_chunks(chunk)),
            (
                geo_a.flights.par_chunks_mut(chunk / LANES),
                geo_a.frames.par_chunks_mut(chunk),
                geo_a.angles.par_chunks_mut(chunk / LANES),
            ),
        );
        pool.install(|| {
            ranges.into_par_iter().enumerate().for_each(|(j, r)| {
                let ((xs, copies), (flights, frames), (rates, copy_rates), (x_a, x_c), (a1, a2, a3), (c1, c2, c3), end) =
                    r;
                let range = Range {
                    lo: j * chunk,
                    xs,
                    copies,
                    flights,
                    frames,
                    rates: &mut *rates,
                    copy_rates: &mut *copy_rates,
                };
                self.rates_of(range, noise, OrbitBlocks(&geo.angles));
                add_scaled4_slice(x_a, [(h1, a1), (h2, a2), (h3, a3), (h4, rates)]);
                add_scaled4_slice(x_c, [(h1, c1), (h2, c2), (h3, c3), (h4, copy_rates)]);
                let (flights, frames, angles) = end;
                self.positions_of(Positions { xs: x_a, flights, frames, angles }, end_target);
            })
        });
        *positions_at = Some(t_next.to_bits());
    }
}
