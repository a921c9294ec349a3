//! The aircraft: a swappable part. Every model takes the same guidance commands and wind and
//! reports the same outputs (model.md section 5), so the formation never knows which one flies.

pub mod kinematic;
pub mod six_dof;

use super::formation::{Formation, FormationState};
use super::guidance::{Flight, Steering};
use super::integrator::StateVector;
use super::lanes::{F64x4, LANES};
use super::params::InitialCondition;
use crate::gather;
use serde::{Serialize, de::DeserializeOwned};
use std::fmt::Debug;

/// What the guidance asks of one aircraft (guidance.rs; docs/guidance.md). Each model tracks the
/// direction it can fly: the kinematic model the air-relative heading, the 6-DOF autopilot the
/// ground course; both come with the rate feed-forward that makes the orbit an exact steady state.
/// One aircraft's commands, or one per lane (`Commands<F64x4>`: the RK4 stages).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Commands<T = f64> {
    /// Commanded airspeed V_c (m/s), from the phase layer.
    pub airspeed: T,
    /// Commanded course over ground chi_c (rad), unwrapped to within pi of the current course.
    pub course: T,
    /// Commanded horizontal air-relative velocity (north, east; m/s, of magnitude V): its
    /// direction is the commanded air-relative heading psi_c. A vector, so that an aircraft takes
    /// its heading error as one angle between two vectors (the kinematic model), without
    /// unwrapping angles.
    pub air_velocity: (T, T),
    /// Commanded altitude h_c (m).
    pub altitude: T,
    /// Feed-forward of the commanded course's rate, d chi_c / dt along the desired orbit (rad/s).
    pub course_rate: T,
    /// Feed-forward of the commanded heading's rate, d psi_c / dt along the desired orbit (rad/s),
    /// at constant airspeed.
    pub heading_rate: T,
    /// d psi_c / dV (rad per m/s): how the commanded heading moves with the aircraft's airspeed in
    /// a wind triangle (0 without target velocity and wind). A model that knows its airspeed rate
    /// V' adds `heading_per_airspeed * V'` to `heading_rate` (the kinematic model does).
    pub heading_per_airspeed: T,
}

impl Commands {
    /// Straight and level: course and heading `direction` (the same in still air), no turn.
    pub fn level(airspeed: f64, direction: f64, altitude: f64) -> Self {
        Commands {
            airspeed,
            course: direction,
            air_velocity: (airspeed * direction.cos(), airspeed * direction.sin()),
            altitude,
            course_rate: 0.0,
            heading_rate: 0.0,
            heading_per_airspeed: 0.0,
        }
    }
}

impl Commands<F64x4> {
    /// The commands in lane `k`.
    pub fn lane(&self, k: usize) -> Commands {
        Commands {
            airspeed: self.airspeed.lane(k),
            course: self.course.lane(k),
            air_velocity: (self.air_velocity.0.lane(k), self.air_velocity.1.lane(k)),
            altitude: self.altitude.lane(k),
            course_rate: self.course_rate.lane(k),
            heading_rate: self.heading_rate.lane(k),
            heading_per_airspeed: self.heading_per_airspeed.lane(k),
        }
    }
}

/// Steady wind in NED (m/s): the FMU inputs `wind_north`, `wind_east`, `wind_down`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct Wind {
    pub north: f64,
    pub east: f64,
    pub down: f64,
}

/// White-noise inputs of one aircraft's gust filters for one internal RK4 step (1/sqrt(s)):
/// unit-intensity band-limited white noise, i.e. a standard normal sample divided by sqrt(dt),
/// held constant across the four stages of the step. Drawn by `Formation::advance` only for a
/// model whose `uses_gust_noise` is true (the 6-DOF aircraft with gusts on).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GustNoise {
    pub u: f64,
    pub v: f64,
    pub w: f64,
}

impl GustNoise {
    pub const ZERO: GustNoise = GustNoise { u: 0.0, v: 0.0, w: 0.0 };
}

/// Position and velocity the formation needs from any aircraft state.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct Kinematics {
    pub north: f64,
    pub east: f64,
    pub altitude: f64,
    /// Current course over ground (rad). NaN from `stage_kinematics` of an aircraft that steers
    /// by heading (the RK4 stages do not read it).
    pub course: f64,
    pub airspeed: f64,
    /// Groundspeed (m/s); NaN from `stage_kinematics` like `course`.
    pub groundspeed: f64,
    /// Magnitude of that horizontal air-relative velocity (m/s): the speed V of the guidance's
    /// wind triangle (docs/guidance.md). The kinematic model's `airspeed` (up to rounding); for the
    /// 6-DOF it is V_a cos(gamma_a) without the gust (equal to V_a in level flight without gusts).
    pub horizontal_airspeed: f64,
}

/// Everything an aircraft reports (the per-UAV FMU outputs that come from the airframe).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct AircraftReport {
    /// Position and speeds, as the guidance sees them.
    pub motion: Kinematics,
    pub roll: f64,
    pub pitch: f64,
    pub heading: f64,
    pub throttle: f64,
    pub elevator: f64,
    pub aileron: f64,
}

/// An aircraft model with its own named continuous state (including autopilot integrators).
pub trait Aircraft: Clone + Debug + Serialize + DeserializeOwned + PartialEq + Send + Sync {
    type State: StateVector + Debug + PartialEq + Serialize + DeserializeOwned + Send + Sync;

    /// What an RK4 stage computes from a state once and reads twice, for its kinematics and then
    /// for its rates (the 6-DOF's attitude frame; nothing for the kinematic model).
    type Frame: Copy + Default + Debug + PartialEq + Send + Sync;

    /// The commanded direction this aircraft flies: the guidance computes only that one in the
    /// RK4 stages.
    const STEERING: Steering;

    /// The state at the start of a run (6-DOF: trimmed wings-level flight at `airspeed`).
    fn initial_state(&self, init: &InitialCondition, airspeed: f64, wind: &Wind) -> Self::State;

    /// Whether `derivative` reads its `noise` argument. Only the 6-DOF aircraft with Dryden gusts
    /// on does (gusts apply to six_dof only); otherwise the formation draws no noise at all, so a
    /// run without gusts consumes nothing from the generator.
    fn uses_gust_noise(&self) -> bool {
        false
    }

    /// Time derivative of the state under constant commands, wind and gust-filter noise (the
    /// kinematic model ignores `noise`).
    fn derivative(&self, x: &Self::State, cmd: &Commands, wind: &Wind, noise: &GustNoise) -> Self::State;

    /// `derivative` of up to `LANES` UAVs at once: `xs[k]`, whose `stage_kinematics` gave
    /// `frames[k]`, under the commands in lane k and the gust noise `noise[k]` (`noise` empty:
    /// none), into `out[k]`; a UAV that is not `alive[k]` is
    /// frozen (an exact zero rate, x - x). The same values as `derivative` one by one, which the
    /// default does; a model may evaluate its equations in the lanes (`lanes::Real`). Inlined
    /// into the stage, so that a model's `derivative_in`, if inlined too, is compiled into the
    /// stage's AVX2 half (formation/isa.rs).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)] // the block's states, frames, commands, wind, noise, alive, out
    fn derivatives_block(
        &self,
        xs: &[Self::State],
        frames: &[Self::Frame],
        cmd: &Commands<F64x4>,
        wind: &Wind,
        noise: &[GustNoise],
        alive: &[bool],
        out: &mut [Self::State],
    ) {
        for (k, (x, out)) in xs.iter().zip(out).enumerate() {
            *out = if alive[k] {
                self.derivative_in(x, &frames[k], &cmd.lane(k), wind, noise.get(k).unwrap_or(&GustNoise::ZERO))
            } else {
                x.add_scaled(-1.0, x)
            };
        }
    }

    /// One RK4 step of `h` from `x` at `t` of the formation `f` of these aircraft on one thread
    /// with every stage in lanes, where the model's state and rates have a form in lanes and the
    /// formation is one block (the kinematic model, up to four UAVs: `formation/small_step.rs`);
    /// `false` when not taken (the default, and the 6-DOF's, whose lanes are one aircraft's
    /// quantities), and the formation takes its general step. The same bits either way.
    fn rk4_step_in_lanes(f: &Formation<Self>, t: f64, x: &mut FormationState<Self::State>, h: f64) -> bool {
        let _ = (f, t, x, h);
        false
    }

    /// What the guidance and phase layers read from the state.
    fn kinematics(&self, x: &Self::State, wind: &Wind) -> Kinematics;

    /// What an RK4 stage reads: `kinematics`, except that an aircraft may leave out as NaN what
    /// the stage does not read (the airspeed and groundspeed; the course of one steering by
    /// heading), and the frame its rates will take (`derivative_in`).
    fn stage_kinematics(&self, x: &Self::State, wind: &Wind) -> (Kinematics, Self::Frame) {
        (self.kinematics(x, wind), Self::Frame::default())
    }

    /// `stage_kinematics` of the up to `LANES` states `xs` of a block, in lanes: the position
    /// relative to `target` (north, east; lanes past the block's end 1 and 0) and what the
    /// guidance reads (past the end `pad_airspeed` and 0), the frames into `frames`. The default
    /// takes `stage_kinematics` state by state; an aircraft may read its states' fields directly
    /// (the same values). Inlined into the stage's halves (formation/isa.rs).
    #[inline(always)]
    fn stage_block(
        &self,
        xs: &[Self::State],
        wind: &Wind,
        frames: &mut [Self::Frame],
        target: (f64, f64),
        pad_airspeed: f64,
    ) -> ((F64x4, F64x4), Flight<F64x4>) {
        let mut kin = [Kinematics::default(); LANES];
        for ((x, k), f) in xs.iter().zip(kin.iter_mut()).zip(frames.iter_mut()) {
            (*k, *f) = self.stage_kinematics(x, wind);
        }
        let n = xs.len();
        let relative = (gather!(n, 1.0, |k| kin[k].north - target.0), gather!(n, 0.0, |k| kin[k].east - target.1));
        let flight = Flight {
            horizontal_airspeed: gather!(n, pad_airspeed, |k| kin[k].horizontal_airspeed),
            course: gather!(n, 0.0, |k| kin[k].course),
        };
        (relative, flight)
    }

    /// `derivative` given the frame `stage_kinematics` computed for `x` (the same value).
    fn derivative_in(
        &self,
        x: &Self::State,
        frame: &Self::Frame,
        cmd: &Commands,
        wind: &Wind,
        noise: &GustNoise,
    ) -> Self::State {
        let _ = frame;
        self.derivative(x, cmd, wind, noise)
    }

    /// Every reported output, given the commands in force and `motion`, which is
    /// `kinematics(x, wind)` (the caller has it already: computing it again would double the
    /// outputs' cost).
    fn report(&self, x: &Self::State, motion: Kinematics, cmd: &Commands, wind: &Wind) -> AircraftReport;

    /// `kinematics` of the up to `LANES` states `xs` of a block (lanes past its end: the
    /// default `Kinematics`). The default takes them state by state; an aircraft may compute
    /// them in lanes (the same values).
    fn kinematics_block(&self, xs: &[Self::State], wind: &Wind) -> [Kinematics; LANES] {
        let mut kin = [Kinematics::default(); LANES];
        for (x, k) in xs.iter().zip(kin.iter_mut()) {
            *k = self.kinematics(x, wind);
        }
        kin
    }

    /// `report` of the states `xs` of a block, whose `kinematics_block` is `motion`, under the
    /// commands in lane k (lanes past the block's end: the default report). The default reports
    /// state by state; an aircraft may compute in lanes (the same values).
    fn report_block(
        &self,
        xs: &[Self::State],
        motion: &[Kinematics; LANES],
        cmd: &Commands<F64x4>,
        wind: &Wind,
    ) -> [AircraftReport; LANES] {
        let mut out = [AircraftReport::default(); LANES];
        for (k, (x, r)) in xs.iter().zip(out.iter_mut()).enumerate() {
            *r = self.report(x, motion[k], &cmd.lane(k), wind);
        }
        out
    }
}
