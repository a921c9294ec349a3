//! One RK4 step of a kinematic formation of at most four UAVs (one block: the paper's
//! formation) with every stage in lanes: the block's state, its four rates and its stage states
//! stay four-wide (`BlockState`: the aircraft's five numbers and the two copies of the desired
//! shifts, one UAV per lane) from the step's start to its end, and only the end state goes back
//! into the formation's per-UAV buffers.
//!
//! The general one-thread step (`one_thread_step.rs`) takes each stage through those buffers:
//! the stage state gathered into lanes, the rates stored UAV by UAV and two combinations over
//! the buffers, whose set-up is the same for four UAVs as for a thousand. For one block that
//! was a third of the step's instructions (callgrind: 1,254 per UAV-step at N = 4 against 870
//! at N = 64), and each stage waited for the previous one's rates to go through memory. Here a
//! stage state is seven vector operations away from its rates (docs/performance.md, step 30).
//!
//! The lanes' `[f64; 4]` operations become vector instructions only where LLVM's SLP
//! vectorizer finds them, and in one long stretch of code without stores it did not always
//! (the same source with one statement moved ran 1,340 instead of 880 instructions per
//! UAV-step). So nothing branches inside the stages: adaptation and the neighbours' lanes are
//! constants of the step's four instances (`rk4_step_small_with`), and a formation whose
//! neighbours are not the next and the previous lane reads them by a selection over the
//! block's rotations (`LaneChoice`), not lane by lane.
//!
//! Element by element these are the operations of the general step (the same functions of the
//! stage: `orbit_position_of`, `coordinate_lanes`, `orbit_commands_in`, the aircraft's `rate`),
//! in its order, and selections are exact, so the result is the same bits
//! (`the_small_step_is_the_general_step`).

use super::{Formation, FormationState};
use crate::model::aircraft::Aircraft;
use crate::model::aircraft::kinematic::{KinematicAircraft, KinematicState};
use crate::model::guidance::orbit_commands_in;
use crate::model::lanes::{F64x4, LANES, M64x4, Real};
use crate::model::phase::{DesiredCopies, Neighbour, adaptation_rate, coordinate_lanes, orbit_position_of};
use crate::{each_lane, mask};

/// One block's state in lanes: four UAVs' aircraft states and copies of the desired shifts.
#[derive(Clone, Copy, Default)]
struct BlockState {
    aircraft: KinematicState<F64x4>,
    next: F64x4,
    prev: F64x4,
}

impl BlockState {
    /// The state of UAVs `xs` (one to four) and their copies; lanes past the block's end take
    /// lane 0's values (finite numbers of a real UAV; their results are not stored).
    #[inline(always)]
    fn load(xs: &[KinematicState], copies: &[DesiredCopies]) -> Self {
        let (mut a, mut c) = ([KinematicState::default(); LANES], [DesiredCopies { next: 0.0, prev: 0.0 }; LANES]);
        if let (Some(&x), Some(&d)) = (xs.first(), copies.first()) {
            (a, c) = ([x; LANES], [d; LANES]);
        }
        let n = xs.len().min(copies.len()).min(LANES);
        a[..n].copy_from_slice(&xs[..n]);
        c[..n].copy_from_slice(&copies[..n]);
        BlockState {
            aircraft: KinematicState {
                north: F64x4(each_lane!(|k| a[k].north)),
                east: F64x4(each_lane!(|k| a[k].east)),
                altitude: F64x4(each_lane!(|k| a[k].altitude)),
                airspeed: F64x4(each_lane!(|k| a[k].airspeed)),
                chi: F64x4(each_lane!(|k| a[k].chi)),
            },
            next: F64x4(each_lane!(|k| c[k].next)),
            prev: F64x4(each_lane!(|k| c[k].prev)),
        }
    }

    /// Lanes `k < xs.len()` into `xs` and `copies`.
    #[inline(always)]
    fn store(&self, xs: &mut [KinematicState], copies: &mut [DesiredCopies]) {
        let a = &self.aircraft;
        for (k, (x, c)) in xs.iter_mut().zip(copies.iter_mut()).enumerate() {
            *x = KinematicState {
                north: a.north.lane(k),
                east: a.east.lane(k),
                altitude: a.altitude.lane(k),
                airspeed: a.airspeed.lane(k),
                chi: a.chi.lane(k),
            };
            *c = DesiredCopies { next: self.next.lane(k), prev: self.prev.lane(k) };
        }
    }

    /// x + h r, number by number (`StateVector::add_scaled`'s operations).
    #[inline(always)]
    fn add_scaled(&self, h: f64, r: &Self) -> Self {
        let h = F64x4::splat(h);
        let (x, v) = (&self.aircraft, &r.aircraft);
        BlockState {
            aircraft: KinematicState {
                north: x.north + h * v.north,
                east: x.east + h * v.east,
                altitude: x.altitude + h * v.altitude,
                airspeed: x.airspeed + h * v.airspeed,
                chi: x.chi + h * v.chi,
            },
            next: self.next + h * r.next,
            prev: self.prev + h * r.prev,
        }
    }
}

/// Which lane of the block each lane reads (its successor or predecessor; in a formation of
/// one block, every neighbour is in it), as masks over the block's four rotations: lane k
/// reads lane (k + r) mod 4 where `rotations[r]` has lane k. A selection, so exact: the values
/// of `OrbitBlocks::phi_after` and of the lane-by-lane reads, with no branch between them.
#[derive(Clone, Copy)]
struct LaneChoice {
    rotations: [M64x4; LANES],
}

impl LaneChoice {
    /// The choice of lanes `of[k]` (agents of block 0; a lane without such a neighbour reads
    /// whatever its index gives, which its mask discards).
    #[inline(always)]
    fn of(of: [usize; LANES]) -> Self {
        LaneChoice { rotations: each_lane!(|r| mask!(|k| of[k] % LANES == (k + r) % LANES)) }
    }

    /// `v`'s lanes as chosen.
    #[inline(always)]
    fn of_lanes(&self, v: F64x4) -> F64x4 {
        let [_, one, two, three] = self.rotations;
        let chosen = F64x4::select(one, rotated(v, 1), v);
        let chosen = F64x4::select(two, rotated(v, 2), chosen);
        F64x4::select(three, rotated(v, 3), chosen)
    }
}

/// `v` rotated by `r` lanes: lane k holds lane (k + r) mod 4 (by 1, one block's
/// `OrbitBlocks::phi_after`; by 3, its `phi_before`).
#[inline(always)]
fn rotated(v: F64x4, r: usize) -> F64x4 {
    F64x4(each_lane!(|k| v.0[(k + r) % LANES]))
}

impl Formation<KinematicAircraft> {
    /// One RK4 step of `h` from `x` at `t` in lanes, if the formation has one to four UAVs
    /// and is not under Model Exchange's error branches: `false` otherwise, and nothing is done.
    pub(crate) fn rk4_step_small(&self, t: f64, x: &mut FormationState<KinematicState>, h: f64) -> bool {
        let n = x.aircraft.len();
        let small = (1..=LANES).contains(&n) && x.copies.len() == n && self.status.len() == n;
        if !small || self.branches.is_some() {
            return false;
        }
        self.rk4_step_small_of(t, x, h);
        true
    }

    /// The step of `rk4_step_small`. Inlined into both versions of `isa.rs`.
    #[inline(always)]
    pub(super) fn rk4_step_small_in(&self, t: f64, x: &mut FormationState<KinematicState>, h: f64) {
        let nb = self.neighbours.block(0);
        match (self.adaptation_on(), nb.succ_is_next && nb.pred_is_previous) {
            (true, true) => self.rk4_step_small_with::<true, true>(t, x, h),
            (true, false) => self.rk4_step_small_with::<true, false>(t, x, h),
            (false, true) => self.rk4_step_small_with::<false, true>(t, x, h),
            (false, false) => self.rk4_step_small_with::<false, false>(t, x, h),
        }
    }

    /// The step with adaptation on or off (`ADAPT`), each UAV's neighbours the next and the
    /// previous lane (`SHIFTED`, the block's `succ_is_next` and `pred_is_previous`: its orbit
    /// angles rotated by one lane) or any lanes (`LaneChoice`): constants, so that no branch
    /// splits the stages' arithmetic.
    #[inline(always)]
    fn rk4_step_small_with<const ADAPT: bool, const SHIFTED: bool>(
        &self,
        t: f64,
        x: &mut FormationState<KinematicState>,
        h: f64,
    ) {
        let n = x.aircraft.len().min(LANES);
        let x0 = BlockState::load(&x.aircraft[..n], &x.copies[..n]);
        let status = &self.status[..n];
        let alive = mask!(|k| k < n && status[k].alive);
        let nb = self.neighbours.block(0);
        let (succ_lanes, pred_lanes) = (LaneChoice::of(nb.succ), LaneChoice::of(nb.pred));
        let (p, env) = (&self.params, &self.environment);
        // The stages' times and the stage states' steps from x (rk4_step_in_place's).
        let times = [t, t + 0.5 * h, t + 0.5 * h, t + h];
        let steps = [0.5 * h, 0.5 * h, h];
        let zero = F64x4::splat(0.0);
        let mut ks = [x0; 4];
        let mut stage = x0;
        for s in 0..4 {
            let target = env.target_at(times[s] - self.step_start);
            let (relative, flight) = KinematicAircraft::stage_lanes(&stage.aircraft, target);
            let orbit = orbit_position_of(relative);
            let (succ_phi, pred_phi) = match SHIFTED {
                true => (rotated(orbit.phi, 1), rotated(orbit.phi, LANES - 1)),
                false => (succ_lanes.of_lanes(orbit.phi), pred_lanes.of_lanes(orbit.phi)),
            };
            let succ = Neighbour { phi: succ_phi, present: nb.has_succ };
            let pred = Neighbour { phi: pred_phi, present: nb.has_pred };
            let c = coordinate_lanes(p, orbit.phi, succ, pred, (stage.next, stage.prev));
            let (cmd, _) = orbit_commands_in(
                p,
                &orbit,
                flight,
                c.speed_cmd,
                env.target_velocity(),
                &env.wind,
                KinematicAircraft::STEERING,
            );
            // The copies' rates (paper eq. 4; `rates_in`'s): zero where adaptation is off, the
            // UAV is lost or it has no such neighbour.
            let (next, prev) = match ADAPT {
                true => (
                    F64x4::select(alive & nb.has_succ, adaptation_rate(p, c.error_next), zero),
                    F64x4::select(alive & nb.has_pred, adaptation_rate(p, c.error_prev), zero),
                ),
                false => (zero, zero),
            };
            let aircraft = self.aircraft.rates_lanes(&stage.aircraft, &cmd, &env.wind, alive);
            ks[s] = BlockState { aircraft, next, prev };
            if let Some(&c) = steps.get(s) {
                stage = x0.add_scaled(c, &ks[s]);
            }
        }
        let (h1, h2, h3, h4) = (h / 6.0, h / 3.0, h / 3.0, h / 6.0);
        let end = x0.add_scaled(h1, &ks[0]).add_scaled(h2, &ks[1]).add_scaled(h3, &ks[2]).add_scaled(h4, &ks[3]);
        end.store(&mut x.aircraft[..n], &mut x.copies[..n]);
    }
}
