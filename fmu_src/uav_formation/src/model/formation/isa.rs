//! The stage's two halves compiled twice: for the build's baseline (x86-64: SSE2, two lanes of
//! `F64x4` per instruction; any other target: its own) and, on an x86-64 CPU that has it, for
//! AVX2 (four lanes per instruction, twice the registers' width), chosen when the stage runs.
//! The portable binary thus runs four-wide where it can, and nowhere needs more than the
//! baseline.
//!
//! Both versions perform the same IEEE operations (`lanes.rs` uses no fused multiply-add, which
//! AVX2 CPUs have and would change the bits), so a run gives the same bits on every CPU; the
//! test `the_avx2_stage_gives_the_baseline_bits` checks it where AVX2 is there.
//!
//! `std::arch::is_x86_feature_detected!` caches what the CPU has after its first use (one load
//! and a test per call).

use super::stage::{Positions, Range};
use super::workspace::Workspace;
use super::{Formation, FormationState, OutputsRange};
use crate::model::aircraft::kinematic::{KinematicAircraft, KinematicState};
use crate::model::aircraft::{Aircraft, GustNoise};
use crate::model::phase::OrbitBlocks;

impl<A: Aircraft> Formation<A> {
    /// `positions_in` in the widest version this CPU runs.
    #[inline]
    pub(super) fn positions_of(&self, range: Positions<'_, A::State, A::Frame>, target: (f64, f64)) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: `positions_avx2` needs AVX2, which the CPU has (checked just above).
            return unsafe { positions_avx2(self, range, target) };
        }
        self.positions_in(range, target)
    }

    /// `rates_in` in the widest version this CPU runs.
    #[inline]
    pub(super) fn rates_of(&self, range: Range<'_, A::State, A::Frame>, noise: &[GustNoise], angles: OrbitBlocks<'_>) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: `rates_avx2` needs AVX2, which the CPU has (checked just above).
            return unsafe { rates_avx2(self, range, noise, angles) };
        }
        self.rates_in(range, noise, angles)
    }

    /// `outputs_in` (one range of `update_outputs`) in the widest version this CPU runs.
    pub(super) fn outputs_of(&self, range: OutputsRange<'_>, angles: OrbitBlocks<'_>) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: `outputs_avx2` needs AVX2, which the CPU has (checked just above).
            return unsafe { outputs_avx2(self, range, angles) };
        }
        self.outputs_in(range, angles)
    }

    /// `rk4_step_in` (one RK4 step on one thread) in the widest version this CPU runs.
    pub(super) fn rk4_step_of(
        &self,
        t: f64,
        x: &mut FormationState<A::State>,
        h: f64,
        ws: &mut Workspace<A::State, A::Frame>,
    ) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: `rk4_step_avx2` needs AVX2, which the CPU has (checked just above).
            return unsafe { rk4_step_avx2(self, t, x, h, ws) };
        }
        self.rk4_step_in(t, x, h, ws)
    }
}

impl Formation<KinematicAircraft> {
    /// `rk4_step_small_in` (a small kinematic formation's RK4 step in lanes) in the widest
    /// version this CPU runs.
    pub(super) fn rk4_step_small_of(&self, t: f64, x: &mut FormationState<KinematicState>, h: f64) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: `rk4_step_small_avx2` needs AVX2, which the CPU has (checked just above).
            return unsafe { rk4_step_small_avx2(self, t, x, h) };
        }
        self.rk4_step_small_in(t, x, h)
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn rk4_step_small_avx2(f: &Formation<KinematicAircraft>, t: f64, x: &mut FormationState<KinematicState>, h: f64) {
    f.rk4_step_small_in(t, x, h)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn positions_avx2<A: Aircraft>(f: &Formation<A>, range: Positions<'_, A::State, A::Frame>, target: (f64, f64)) {
    f.positions_in(range, target)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn rates_avx2<A: Aircraft>(
    f: &Formation<A>,
    range: Range<'_, A::State, A::Frame>,
    noise: &[GustNoise],
    angles: OrbitBlocks<'_>,
) {
    f.rates_in(range, noise, angles)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn rk4_step_avx2<A: Aircraft>(
    f: &Formation<A>,
    t: f64,
    x: &mut FormationState<A::State>,
    h: f64,
    ws: &mut Workspace<A::State, A::Frame>,
) {
    f.rk4_step_in(t, x, h, ws)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn outputs_avx2<A: Aircraft>(f: &Formation<A>, range: OutputsRange<'_>, angles: OrbitBlocks<'_>) {
    f.outputs_in(range, angles)
}
