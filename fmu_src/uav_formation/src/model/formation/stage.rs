//! One RK4 stage of the formation, range of UAVs by range of UAVs: first every aircraft's
//! kinematics and orbit position (the orbit angles in lanes), then, once every angle is known,
//! each UAV's coordination with its neighbours, its commands and the aircraft's rates (their
//! transcendental functions in lanes too: `Aircraft::derivatives`). The ranges are independent
//! within each half, so the `threads` parameter runs them on a pool of threads; every UAV's
//! numbers are computed by the same operations whatever the split (lanes are independent), so the
//! results are the same bits with any number of threads.

use super::workspace::Geometry;
use super::{Formation, FormationState};
use crate::model::aircraft::{Aircraft, Commands, GustNoise, Kinematics, Lanes, Stage};
use crate::model::phase::{DesiredCopies, OrbitPosition, adaptation_rate, orbit_position_of};
use crate::model::vector_math::atan2_into;
use rayon::prelude::*;

/// Smallest range of UAVs worth a task of its own (a few microseconds of work).
const MIN_CHUNK: usize = 256;

impl<A: Aircraft> Formation<A> {
    /// UAVs per range: all of them on one thread; otherwise a few ranges per thread, a multiple
    /// of the lane width.
    pub(super) fn chunk(&self, n: usize) -> usize {
        match &self.pool.get() {
            Some(pool) if n > MIN_CHUNK => {
                n.div_ceil(4 * pool.current_num_threads()).max(MIN_CHUNK).next_multiple_of(4)
            }
            _ => n.max(1),
        }
    }

    /// Kinematics and orbit positions of the aircraft `xs` (one range) around `target`.
    fn positions_of(
        &self,
        xs: &[A::State],
        target: (f64, f64),
        kin: &mut [Kinematics],
        angles: &mut [OrbitPosition],
        lanes: &mut Lanes,
    ) {
        let wind = &self.environment.wind;
        let Lanes { a: north, b: east, c: phi, .. } = lanes;
        north.clear();
        east.clear();
        for (s, k) in xs.iter().zip(kin.iter_mut()) {
            *k = self.aircraft.stage_kinematics(s, wind);
            north.push(k.north - target.0);
            east.push(k.east - target.1);
        }
        atan2_into(east, north, phi);
        for (i, a) in angles.iter_mut().enumerate() {
            *a = orbit_position_of((north[i], east[i]), phi[i]);
        }
    }

    /// Orbit angle and distance of every aircraft (lost ones frozen where they were lost) at time
    /// `t`, around the target extrapolated from the step's start to `t`, written into `geometry`.
    pub(super) fn orbit_angles(&self, t: f64, x: &FormationState<A::State>, geometry: &mut Geometry) {
        let n = x.aircraft.len();
        let chunk = self.chunk(n);
        geometry.size(n, chunk);
        let target = self.environment.target_at(t - self.step_start);
        let Geometry { kinematics, angles, lanes, .. } = geometry;
        let ranges = (x.aircraft.par_chunks(chunk), kinematics.par_chunks_mut(chunk), angles.par_chunks_mut(chunk));
        match self.pool.get() {
            Some(pool) => pool.install(|| {
                (ranges.0, ranges.1, ranges.2, lanes.par_iter_mut())
                    .into_par_iter()
                    .for_each(|(xs, kin, angles, lanes)| self.positions_of(xs, target, kin, angles, lanes))
            }),
            None => {
                for (((xs, kin), angles), lanes) in x
                    .aircraft
                    .chunks(chunk)
                    .zip(kinematics.chunks_mut(chunk))
                    .zip(angles.chunks_mut(chunk))
                    .zip(lanes.iter_mut())
                {
                    self.positions_of(xs, target, kin, angles, lanes);
                }
            }
        }
    }

    /// The rates of the UAVs `lo..lo + xs.len()` (one range), given every UAV's orbit position.
    #[allow(clippy::too_many_arguments)] // one slice per per-UAV quantity of the range
    fn rates_of(
        &self,
        lo: usize,
        xs: &[A::State],
        copies: &[DesiredCopies],
        noise: &[GustNoise],
        all_angles: &[OrbitPosition],
        kin: &[Kinematics],
        commands: &mut [Commands],
        alive: &mut [bool],
        lanes: &mut Lanes,
        rates: &mut [A::State],
        copy_rates: &mut [DesiredCopies],
    ) {
        let adapt = self.adaptation_on();
        let frozen = DesiredCopies { next: 0.0, prev: 0.0 };
        for (k, d) in copies.iter().enumerate() {
            let i = lo + k;
            alive[k] = self.status[i].alive;
            if !alive[k] {
                commands[k] = Commands::level(0.0, 0.0, 0.0); // not read: the UAV is frozen
                copy_rates[k] = frozen;
                continue;
            }
            let c = self.coordination(i, all_angles, d);
            commands[k] = self.commands(&kin[k], &all_angles[i], &c).commands;
            copy_rates[k] = if adapt {
                DesiredCopies {
                    next: c.error_next.map_or(0.0, |e| adaptation_rate(&self.params, e)),
                    prev: c.error_prev.map_or(0.0, |e| adaptation_rate(&self.params, e)),
                }
            } else {
                frozen
            };
        }
        let noise = if noise.is_empty() { noise } else { &noise[lo..lo + xs.len()] };
        let stage = Stage { states: xs, commands, wind: &self.environment.wind, noise, alive };
        self.aircraft.derivatives(&stage, lanes, rates);
    }

    /// Right-hand side of the whole formation at time `t` under the step's gust noise (`noise[i]`
    /// for UAV i; empty = none), written into `rate`, with the stage's geometry in `geometry`:
    /// lost UAVs (gust filters included) and their copies are frozen. No allocation once both
    /// have the formation's size.
    pub(super) fn derivative_into(
        &self,
        t: f64,
        x: &FormationState<A::State>,
        noise: &[GustNoise],
        geometry: &mut Geometry,
        rate: &mut FormationState<A::State>,
    ) {
        self.orbit_angles(t, x, geometry);
        let n = x.aircraft.len();
        let chunk = self.chunk(n);
        if rate.aircraft.len() != n {
            rate.aircraft.clone_from(&x.aircraft); // sized once; every element is overwritten
        }
        rate.copies.resize(n, DesiredCopies { next: 0.0, prev: 0.0 });
        let Geometry { kinematics, angles, lanes, commands, alive } = geometry;
        let angles: &[OrbitPosition] = angles;
        let body = |k: usize, xs: &[A::State], copies, kin, commands, alive, lanes, rates, copy_rates| {
            self.rates_of(k * chunk, xs, copies, noise, angles, kin, commands, alive, lanes, rates, copy_rates)
        };
        match self.pool.get() {
            Some(pool) => pool.install(|| {
                (
                    x.aircraft.par_chunks(chunk),
                    x.copies.par_chunks(chunk),
                    kinematics.par_chunks(chunk),
                    commands.par_chunks_mut(chunk),
                    alive.par_chunks_mut(chunk),
                    lanes.par_iter_mut(),
                    rate.aircraft.par_chunks_mut(chunk),
                    rate.copies.par_chunks_mut(chunk),
                )
                    .into_par_iter()
                    .enumerate()
                    .for_each(|(k, (xs, copies, kin, commands, alive, lanes, rates, copy_rates))| {
                        body(k, xs, copies, kin, commands, alive, lanes, rates, copy_rates)
                    })
            }),
            None => {
                let ranges = x
                    .aircraft
                    .chunks(chunk)
                    .zip(x.copies.chunks(chunk))
                    .zip(kinematics.chunks(chunk))
                    .zip(commands.chunks_mut(chunk))
                    .zip(alive.chunks_mut(chunk))
                    .zip(lanes.iter_mut())
                    .zip(rate.aircraft.chunks_mut(chunk))
                    .zip(rate.copies.chunks_mut(chunk));
                for (k, (((((((xs, copies), kin), commands), alive), lanes), rates), copy_rates)) in ranges.enumerate()
                {
                    body(k, xs, copies, kin, commands, alive, lanes, rates, copy_rates);
                }
            }
        }
    }
}
