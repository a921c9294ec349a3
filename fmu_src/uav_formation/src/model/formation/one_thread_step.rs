//! One RK4 step of the formation on one thread, in one call: the four stages in a loop inside
//! a function compiled for the CPU's widest instruction set (`isa.rs`), so that a small
//! formation pays the stages' set-up (the parameters' four-lane copies, the buffers' slices)
//! once per step instead of sixteen calls' worth (two halves and a combination per stage), and
//! the combinations run inline. One stage state and one geometry suffice: on one thread a
//! stage's rates are complete before its next stage state and positions overwrite them.
//!
//! Element by element these are the operations of `integrator::rk4_step_in_place` over
//! `derivative_into`, in their order, so the result is the same bits
//! (`one_thread_step_is_the_textbook_step`).

use super::workspace::Workspace;
use super::{Formation, FormationState};
use crate::model::aircraft::Aircraft;
use crate::model::formation::stage::{Positions, Range};
use crate::model::integrator::{Rk4Buffers, add_scaled4_slice_in, set_scaled_slice_in};
use crate::model::phase::OrbitBlocks;

impl<A: Aircraft> Formation<A> {
    /// One RK4 step of `h` from `x` at `t`, in place. Inlined into both versions of `isa.rs`.
    #[inline(always)]
    pub(super) fn rk4_step_in(
        &self,
        t: f64,
        x: &mut FormationState<A::State>,
        h: f64,
        ws: &mut Workspace<A::State, A::Frame>,
    ) {
        let Workspace { rk4, geometry: geo, noise, .. } = ws;
        let Rk4Buffers { rates: ks, stage } = rk4;
        for buffer in ks.iter_mut().chain([&mut *stage]) {
            buffer.size_like(x);
        }
        geo.size(x.aircraft.len());
        let target = |t: f64| self.environment.target_at(t - self.step_start);
        // The stages' times and the stage states' steps from x (rk4_step_in_place's).
        let times = [t, t + 0.5 * h, t + 0.5 * h, t + h];
        let steps = [0.5 * h, 0.5 * h, h];
        let positions =
            Positions { xs: &x.aircraft, flights: &mut geo.flights, frames: &mut geo.frames, angles: &mut geo.angles };
        self.positions_in(positions, target(times[0]));
        for (s, k) in ks.iter_mut().enumerate() {
            let cur = if s == 0 { &*x } else { &*stage };
            let range = Range {
                lo: 0,
                xs: &cur.aircraft,
                copies: &cur.copies,
                flights: &geo.flights,
                frames: &geo.frames,
                rates: &mut k.aircraft,
                copy_rates: &mut k.copies,
            };
            self.rates_in(range, noise, OrbitBlocks(&geo.angles));
            if let Some(&c) = steps.get(s) {
                set_scaled_slice_in(&mut stage.aircraft, &x.aircraft, c, &k.aircraft);
                set_scaled_slice_in(&mut stage.copies, &x.copies, c, &k.copies);
                let positions = Positions {
                    xs: &stage.aircraft,
                    flights: &mut geo.flights,
                    frames: &mut geo.frames,
                    angles: &mut geo.angles,
                };
                self.positions_in(positions, target(times[s + 1]));
            }
        }
        let [k1, k2, k3, k4] = &*ks;
        let (h1, h2, h3, h4) = (h / 6.0, h / 3.0, h / 3.0, h / 6.0);
        let aircraft = [(h1, &k1.aircraft[..]), (h2, &k2.aircraft[..]), (h3, &k3.aircraft[..]), (h4, &k4.aircraft[..])];
        add_scaled4_slice_in(&mut x.aircraft, aircraft);
        let copies = [(h1, &k1.copies[..]), (h2, &k2.copies[..]), (h3, &k3.copies[..]), (h4, &k4.copies[..])];
        add_scaled4_slice_in(&mut x.copies, copies);
    }
}
