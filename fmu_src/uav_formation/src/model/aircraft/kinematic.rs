//! Kinematic guidance model (Beard & McLain, Small Unmanned Aircraft, ch. 9; model.md 5.1).
//!
//! States: north, east, altitude, airspeed V and heading chi (the direction of the air-relative
//! velocity). The airspeed and altitude follow their commands as first-order systems (eq.
//! 9.19-9.20 form); the heading follows the commanded air-relative heading psi_c as a first-order
//! law plus the guidance's heading-rate feed-forward, limited by the bank angle (coordinated turn,
//! chi_dot = g tan(phi) / V, eq. 9.14). Tracking the heading, not the ground course, is what the
//! state can do exactly in wind: chi is air-relative (docs/guidance.md).

use super::{Aircraft, AircraftReport, Commands, GustNoise, Kinematics, Wind};
use crate::model::angles::wrap;
use crate::model::formation::{Formation, FormationState};
use crate::model::guidance::{Flight, Steering};
use crate::model::integrator::StateVector;
use crate::model::lanes::{F64x4, LANES, M64x4, Real};
use crate::model::params::InitialCondition;
use crate::model::vector_math;
use crate::{each_lane, gather};
use serde::{Deserialize, Serialize};

/// Standard gravity (m/s^2).
pub const GRAVITY: f64 = 9.80665;

/// Response constants of the kinematic model (our choices; model.md leaves them open).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct KinematicAircraft {
    /// Airspeed response b_Va (1/s): V' = b_Va (V_c - V).
    pub b_airspeed: f64,
    /// Heading response b_chi (1/s): chi' = b_chi wrap(psi_c - chi) + feed-forward.
    pub b_heading: f64,
    /// Altitude response b_h (1/s): h' = b_h (h_c - h), limited to +-`max_climb_rate`.
    pub b_altitude: f64,
    pub max_climb_rate: f64,
    /// Bank-angle limit (rad) that bounds the turn rate.
    pub max_roll: f64,
    /// tan(max_roll), computed once with it (the turn-rate limit g tan(max_roll) / V of every
    /// stage would otherwise take a tangent of a constant).
    pub tan_max_roll: f64,
}

impl Default for KinematicAircraft {
    fn default() -> Self {
        let max_roll = 45f64.to_radians();
        KinematicAircraft {
            b_airspeed: 1.0,
            b_heading: 1.0,
            b_altitude: 0.5,
            max_climb_rate: 2.5,
            max_roll,
            tan_max_roll: max_roll.tan(),
        }
    }
}

/// The kinematic model's state (of one aircraft, or one per lane in the RK4 stages; `Default`: zeros).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[repr(C)]
pub struct KinematicState<T = f64> {
    pub north: T,
    pub east: T,
    pub altitude: T,
    /// Airspeed V (m/s).
    pub airspeed: T,
    /// Heading chi (rad): the direction of the air-relative velocity; the course when there is
    /// no wind.
    pub chi: T,
}

// SAFETY: `#[repr(C)]` with five `f64` fields: no padding (checked below), and every bit pattern
// is a valid value.
unsafe impl bytemuck::Zeroable for KinematicState {}
unsafe impl bytemuck::Pod for KinematicState {}
const _: () = assert!(size_of::<KinematicState>() == 5 * size_of::<f64>());

impl StateVector for KinematicState {
    fn numbers(states: &[Self]) -> Option<&[f64]> {
        Some(bytemuck::cast_slice(states))
    }
    fn numbers_mut(states: &mut [Self]) -> Option<&mut [f64]> {
        Some(bytemuck::cast_slice_mut(states))
    }
    fn add_scaled(&self, h: f64, r: &Self) -> Self {
        KinematicState {
            north: self.north + h * r.north,
            east: self.east + h * r.east,
            altitude: self.altitude + h * r.altitude,
            airspeed: self.airspeed + h * r.airspeed,
            chi: self.chi + h * r.chi,
        }
    }
}

impl KinematicAircraft {
    /// The states of a block (up to `LANES`) side by side; lanes past its end hold the padding
    /// position 0, airspeed 1 (a divisor) and heading 0.
    #[inline(always)]
    fn lanes_of(xs: &[KinematicState]) -> KinematicState<F64x4> {
        let n = xs.len();
        KinematicState {
            north: gather!(n, 0.0, |k| xs[k].north),
            east: gather!(n, 0.0, |k| xs[k].east),
            altitude: gather!(n, 0.0, |k| xs[k].altitude),
            airspeed: gather!(n, 1.0, |k| xs[k].airspeed),
            chi: gather!(n, 0.0, |k| xs[k].chi),
        }
    }

    /// Course over ground and groundspeed of the ground velocity V (cos chi, sin chi) + wind.
    #[inline(always)]
    fn course_and_groundspeed<T: Real>(x: &KinematicState<T>, wind: &Wind) -> (T, T) {
        let (sin, cos) = vector_math::sin_cos(x.chi);
        let (vn, ve) = (x.airspeed * cos + T::splat(wind.north), x.airspeed * sin + T::splat(wind.east));
        (vector_math::atan2(ve, vn), (vn * vn + ve * ve).sqrt())
    }

    /// The reported attitude from the heading rate `chi_dot` and the climb rate `climb`.
    fn attitude(x: &KinematicState, motion: Kinematics, chi_dot: f64, climb: f64) -> AircraftReport {
        AircraftReport {
            motion,
            roll: (x.airspeed * chi_dot / GRAVITY).atan(),
            pitch: (climb / x.airspeed.max(1.0)).clamp(-1.0, 1.0).asin(),
            heading: wrap(x.chi),
            throttle: 0.0,
            elevator: 0.0,
            aileron: 0.0,
        }
    }

    /// The state's rate (model.md 5.1), written once for one aircraft or a lane of them:
    /// n' = V cos chi + w_n, e' = V sin chi + w_e, h' = climb - w_d, V' = b_Va (V_c - V), and
    /// chi' the bank-limited heading law of `turn_rate`. The heading error wrap(psi_c - chi) is
    /// the angle from the heading's unit vector (cos chi, sin chi) to the commanded air velocity,
    /// atan2 of their cross and dot products (no angle to unwrap).
    #[inline(always)]
    fn rate<T: Real>(&self, x: &KinematicState<T>, cmd: &Commands<T>, wind: &Wind) -> KinematicState<T> {
        let c = T::splat;
        let (sin, cos) = vector_math::sin_cos(x.chi);
        let (an, ae) = cmd.air_velocity;
        let error = vector_math::atan2(cos * ae - sin * an, cos * an + sin * ae);
        let airspeed_rate = self.airspeed_rate(x, cmd);
        KinematicState {
            north: x.airspeed * cos + c(wind.north),
            east: x.airspeed * sin + c(wind.east),
            altitude: self.climb_rate(x, cmd) - c(wind.down),
            airspeed: airspeed_rate,
            chi: self.turn_rate(x, cmd, error, airspeed_rate),
        }
    }

    /// `stage_block` of a block whose states are in lanes (`formation/small_step.rs`): the
    /// position relative to `target` and what the guidance reads, the same values lane by lane.
    #[inline(always)]
    pub(crate) fn stage_lanes(x: &KinematicState<F64x4>, target: (f64, f64)) -> ((F64x4, F64x4), Flight<F64x4>) {
        let relative = (x.north - F64x4::splat(target.0), x.east - F64x4::splat(target.1));
        (relative, Flight { horizontal_airspeed: x.airspeed.abs(), course: F64x4::splat(f64::NAN) })
    }

    /// `derivatives_block` of a block whose states are in lanes: `rate`, and in the lanes not
    /// `alive` x - x (x + (-1) x, `derivatives_block`'s frozen rate).
    #[inline(always)]
    pub(crate) fn rates_lanes(
        &self,
        x: &KinematicState<F64x4>,
        cmd: &Commands<F64x4>,
        wind: &Wind,
        alive: M64x4,
    ) -> KinematicState<F64x4> {
        let r = self.rate(x, cmd, wind);
        let frozen = |r: F64x4, x: F64x4| F64x4::select(alive, r, x + F64x4::splat(-1.0) * x);
        KinematicState {
            north: frozen(r.north, x.north),
            east: frozen(r.east, x.east),
            altitude: frozen(r.altitude, x.altitude),
            airspeed: frozen(r.airspeed, x.airspeed),
            chi: frozen(r.chi, x.chi),
        }
    }

    /// Heading rate for the heading error `error`: first-order tracking of the commanded
    /// air-relative heading plus its rate feed-forward (along the orbit, and from this model's
    /// own airspeed rate), bank-angle limited.
    #[inline(always)]
    fn turn_rate<T: Real>(&self, x: &KinematicState<T>, cmd: &Commands<T>, error: T, airspeed_rate: T) -> T {
        let c = T::splat;
        let limit = c(GRAVITY * self.tan_max_roll) / x.airspeed.max(c(1.0)); // chi_dot = g tan(phi)/V
        let feed_forward = cmd.heading_per_airspeed * airspeed_rate;
        (c(self.b_heading) * error + cmd.heading_rate + feed_forward).clamp(-limit, limit)
    }

    /// V' = b_Va (V_c - V).
    #[inline(always)]
    fn airspeed_rate<T: Real>(&self, x: &KinematicState<T>, cmd: &Commands<T>) -> T {
        T::splat(self.b_airspeed) * (cmd.airspeed - x.airspeed)
    }

    /// h' = b_h (h_c - h), limited to +-max_climb_rate.
    #[inline(always)]
    fn climb_rate<T: Real>(&self, x: &KinematicState<T>, cmd: &Commands<T>) -> T {
        let c = T::splat;
        (c(self.b_altitude) * (cmd.altitude - x.altitude)).clamp(c(-self.max_climb_rate), c(self.max_climb_rate))
    }
}

impl Aircraft for KinematicAircraft {
    type State = KinematicState;
    type Frame = ();
    const STEERING: Steering = Steering::AirHeading;

    fn initial_state(&self, init: &InitialCondition, airspeed: f64, _wind: &Wind) -> KinematicState {
        KinematicState { north: init.north, east: init.east, altitude: init.altitude, airspeed, chi: init.course }
    }

    fn derivative(&self, x: &KinematicState, cmd: &Commands, wind: &Wind, _noise: &GustNoise) -> KinematicState {
        self.rate(x, cmd, wind)
    }

    /// `rate` in lanes: the same operations as `derivative`'s, so the same bits. Inlined into
    /// the stage (and into its AVX2 version: `formation/isa.rs`).
    #[inline(always)]
    fn derivatives_block(
        &self,
        xs: &[KinematicState],
        _frames: &[()],
        cmd: &Commands<F64x4>,
        wind: &Wind,
        _noise: &[GustNoise],
        alive: &[bool],
        out: &mut [KinematicState],
    ) {
        // `lanes_of`, written out: through the helper this hot loop costs 24 more instructions
        // per UAV-step (callgrind, N = 64), the vectorizer keeping less of it in registers.
        let n = xs.len();
        let x = KinematicState {
            north: gather!(n, 0.0, |k| xs[k].north),
            east: gather!(n, 0.0, |k| xs[k].east),
            altitude: gather!(n, 0.0, |k| xs[k].altitude),
            airspeed: gather!(n, 1.0, |k| xs[k].airspeed),
            chi: gather!(n, 0.0, |k| xs[k].chi),
        };
        let r = self.rate(&x, cmd, wind);
        let lane = |k: usize| KinematicState {
            north: r.north.lane(k),
            east: r.east.lane(k),
            altitude: r.altitude.lane(k),
            airspeed: r.airspeed.lane(k),
            chi: r.chi.lane(k),
        };
        // A full block of living UAVs (the common case) stores its four lanes without a test per
        // lane; selecting x - x into the lanes instead cost the stage its four-wide sine and
        // cosine (LLVM's vectorizer then kept them scalar: 1,564 instructions per UAV-step).
        if let ([a, b, c, d], [o0, o1, o2, o3]) = (alive, &mut *out)
            && *a
            && *b
            && *c
            && *d
        {
            (*o0, *o1, *o2, *o3) = (lane(0), lane(1), lane(2), lane(3));
            return;
        }
        for (k, (x, out)) in xs.iter().zip(out).enumerate() {
            *out = if alive[k] { lane(k) } else { x.add_scaled(-1.0, x) };
        }
    }

    fn rk4_step_in_lanes(f: &Formation<Self>, t: f64, x: &mut FormationState<KinematicState>, h: f64) -> bool {
        f.rk4_step_small(t, x, h)
    }

    fn kinematics(&self, x: &KinematicState, wind: &Wind) -> Kinematics {
        let (course, groundspeed) = Self::course_and_groundspeed(x, wind);
        Kinematics { course, groundspeed, ..self.stage_kinematics(x, wind).0 }
    }

    /// `kinematics` in lanes: the same operations, so the same values. Inlined into the
    /// formation's outputs (and their AVX2 version: `formation/isa.rs`).
    #[inline(always)]
    fn kinematics_block(&self, xs: &[KinematicState], wind: &Wind) -> [Kinematics; LANES] {
        let n = xs.len();
        let x = Self::lanes_of(xs);
        let (course, groundspeed) = Self::course_and_groundspeed(&x, wind);
        each_lane!(|k| match k < n {
            true => Kinematics {
                course: course.lane(k),
                groundspeed: groundspeed.lane(k),
                ..self.stage_kinematics(&xs[k], wind).0
            },
            false => Kinematics::default(),
        })
    }

    /// The horizontal air-relative velocity is V (cos chi, sin chi), of magnitude |V|.
    /// `stage_kinematics`' fields read from the states directly.
    #[inline(always)]
    fn stage_block(
        &self,
        xs: &[KinematicState],
        _wind: &Wind,
        _frames: &mut [()],
        target: (f64, f64),
        pad_airspeed: f64,
    ) -> ((F64x4, F64x4), Flight<F64x4>) {
        let n = xs.len();
        let relative = (gather!(n, 1.0, |k| xs[k].north - target.0), gather!(n, 0.0, |k| xs[k].east - target.1));
        let flight = Flight {
            horizontal_airspeed: gather!(n, pad_airspeed, |k| xs[k].airspeed.abs()),
            course: gather!(n, 0.0, |_k| f64::NAN),
        };
        (relative, flight)
    }

    fn stage_kinematics(&self, x: &KinematicState, _wind: &Wind) -> (Kinematics, ()) {
        let k = Kinematics {
            north: x.north,
            east: x.east,
            altitude: x.altitude,
            course: f64::NAN,
            airspeed: x.airspeed,
            groundspeed: f64::NAN,
            horizontal_airspeed: x.airspeed.abs(),
        };
        (k, ())
    }

    /// Roll is the coordinated-turn bank angle atan(V chi'/g); pitch the flight-path angle;
    /// heading is chi; the kinematic model has no actuators, so throttle, elevator and aileron are 0.
    fn report(&self, x: &KinematicState, k: Kinematics, cmd: &Commands, wind: &Wind) -> AircraftReport {
        Self::attitude(x, k, self.rate(x, cmd, wind).chi, self.climb_rate(x, cmd))
    }

    /// `report` with the heading and climb rates in lanes (the same operations, so the same
    /// values); the angles of each lane through libm as in `report`. Inlined like
    /// `kinematics_block`.
    #[inline(always)]
    fn report_block(
        &self,
        xs: &[KinematicState],
        motion: &[Kinematics; LANES],
        cmd: &Commands<F64x4>,
        wind: &Wind,
    ) -> [AircraftReport; LANES] {
        let n = xs.len();
        let x = Self::lanes_of(xs);
        let (chi_dot, climb) = (self.rate(&x, cmd, wind).chi, self.climb_rate(&x, cmd));
        each_lane!(|k| match k < n {
            true => Self::attitude(&xs[k], motion[k], chi_dot.lane(k), climb.lane(k)),
            false => AircraftReport::default(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::integrator::rk4_step;
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

    fn state(airspeed: f64, chi: f64) -> KinematicState {
        KinematicState { north: 10.0, east: -20.0, altitude: 100.0, airspeed, chi }
    }

    /// Commands at 12 m/s in still air: heading = course, both rate feed-forwards `rate`.
    fn command(heading: f64, altitude: f64, rate: f64) -> Commands {
        Commands { heading_rate: rate, course_rate: rate, ..Commands::level(12.0, heading, altitude) }
    }

    /// Relative rounding of a product or quotient of a few factors (a few ulps).
    fn close(name: &str, value: f64, expected: f64) {
        assert!(
            (value - expected).abs() <= 4.0 * f64::EPSILON * expected.abs().max(1.0),
            "{name} {value} vs {expected}"
        );
    }

    /// The heading rate is b_psi wrap(psi_c - chi) + the guidance's rate feed-forward, clamped at the
    /// coordinated-turn rate of a 45 degree bank, g tan(45 deg) / V = g / V (eq. 9.14); the limit
    /// scales with 1/V.
    #[test]
    fn course_rate_is_limited_by_the_45_degree_bank() {
        let ac = KinematicAircraft::default();
        let calm = Wind::default();
        let rate = |x: &KinematicState, cmd: &Commands| ac.derivative(x, cmd, &calm, &GustNoise::ZERO).chi;
        for v in [12.0, 8.0, 14.0] {
            let x = state(v, 0.3);
            // A 90 degree course error asks b_chi pi/2 = 1.57 rad/s, more than g / V <= 1.23 rad/s.
            close("left limit", rate(&x, &command(0.3 + FRAC_PI_2, 100.0, 0.0)), GRAVITY / v);
            close("right limit", rate(&x, &command(0.3 - FRAC_PI_2, 100.0, 0.0)), -GRAVITY / v);
        }
        // Below the limit: 0.1 rad of heading error plus the orbit's feed-forward 0.12 rad/s.
        close("unsaturated", rate(&state(12.0, 0.3), &command(0.4, 100.0, 0.12)), 0.1 + 0.12);
        // The error is wrapped: a command 2 pi away is no error at all.
        close("wrapped", rate(&state(12.0, 0.3), &command(0.3 + 2.0 * PI, 100.0, 0.0)), 0.0);
        // Another bank limit, 30 degrees: g tan(30 deg) / V (at 45 degrees tan = 1, where
        // g tan and g / tan agree).
        let max_roll = 30f64.to_radians();
        let ac = KinematicAircraft { max_roll, tan_max_roll: max_roll.tan(), ..KinematicAircraft::default() };
        let x = state(12.0, 0.3);
        let turn = ac.derivative(&x, &command(0.3 + FRAC_PI_2, 100.0, 0.0), &calm, &GustNoise::ZERO).chi;
        close("30 degree limit", turn, GRAVITY * max_roll.tan() / 12.0);
    }

    /// The climb rate is b_h (h_c - h), clamped to +-2.5 m/s; a downward wind w_d subtracts from
    /// it (h' = -p_d'), and leaves the horizontal motion alone.
    #[test]
    fn climb_is_limited_and_wind_down_adds_to_the_altitude_rate() {
        let ac = KinematicAircraft::default();
        let calm = Wind::default();
        let h_rate =
            |cmd: &Commands, wind: &Wind| ac.derivative(&state(12.0, 0.3), cmd, wind, &GustNoise::ZERO).altitude;
        assert_eq!(h_rate(&command(0.3, 150.0, 0.0), &calm), 2.5, "0.5 x 50 m = 25 m/s clamped");
        assert_eq!(h_rate(&command(0.3, 50.0, 0.0), &calm), -2.5);
        assert_eq!(h_rate(&command(0.3, 102.0, 0.0), &calm), 1.0, "0.5 x 2 m");
        let down = Wind { north: 0.0, east: 0.0, down: 0.7 };
        close("sinking air", h_rate(&command(0.3, 100.0, 0.0), &down), -0.7);
        close("climb limit and sinking air", h_rate(&command(0.3, 150.0, 0.0), &down), 2.5 - 0.7);
        let (a, b) = (
            ac.derivative(&state(12.0, 0.3), &command(0.5, 100.0, 0.01), &calm, &GustNoise::ZERO),
            ac.derivative(&state(12.0, 0.3), &command(0.5, 100.0, 0.01), &down, &GustNoise::ZERO),
        );
        assert_eq!((a.north, a.east, a.airspeed, a.chi), (b.north, b.east, b.airspeed, b.chi));
    }

    /// Ground velocity = air velocity + wind (model.md 5.1): position rates, ground speed and
    /// course; the heading loop takes the guidance's rate feed-forward as it is.
    #[test]
    fn ground_velocity_is_air_velocity_plus_wind() {
        let ac = KinematicAircraft::default();
        let wind = Wind { north: 0.0, east: 5.0, down: 0.0 };
        let x = state(12.0, 0.0); // air velocity (12, 0), ground velocity (12, 5): 13 m/s
        let d = ac.derivative(&x, &command(0.0, 100.0, 0.13), &wind, &GustNoise::ZERO);
        assert_eq!((d.north, d.east), (12.0, 5.0));
        let k = ac.kinematics(&x, &wind);
        assert_eq!(k.groundspeed, 13.0);
        assert_eq!(k.airspeed, 12.0);
        close("course", k.course, (5.0_f64 / 12.0).atan());
        close("the rate feed-forward, no heading error", d.chi, 0.13);
        let slanted = state(10.0, 2.0);
        let wind = Wind { north: -3.0, east: 1.5, down: 0.0 };
        let d = ac.derivative(&slanted, &command(2.0, 100.0, 0.0), &wind, &GustNoise::ZERO);
        close("north rate", d.north, 10.0 * 2.0_f64.cos() - 3.0);
        close("east rate", d.east, 10.0 * 2.0_f64.sin() + 1.5);
        close("ground speed", ac.kinematics(&slanted, &wind).groundspeed, d.north.hypot(d.east));
    }

    /// The reported attitude: roll = atan(V chi' / g) (the coordinated-turn bank), pitch =
    /// asin(climb / V) (the flight-path angle), heading = wrap(chi); no actuators.
    #[test]
    fn reported_attitude_is_the_coordinated_turn_and_the_flight_path_angle() {
        let ac = KinematicAircraft::default();
        let calm = Wind::default();
        // At the bank limit and the climb limit: roll = atan(tan 45 deg) = 45 deg, pitch = asin(2.5/12).
        let x = state(12.0, 7.0);
        let r = ac.report(&x, ac.kinematics(&x, &calm), &command(7.0 + FRAC_PI_2, 150.0, 0.0), &calm);
        close("roll at the bank limit", r.roll, FRAC_PI_4);
        close("pitch at the climb limit", r.pitch, (2.5_f64 / 12.0).asin());
        close("heading", r.heading, 7.0 - 2.0 * PI);
        assert_eq!((r.throttle, r.elevator, r.aileron), (0.0, 0.0, 0.0));
        // Below the limits: chi' = 0.1 + 0.12 rad/s, climb 0.5 x (-3 m) = -1.5 m/s.
        let x = state(12.0, 0.3);
        let r = ac.report(&x, ac.kinematics(&x, &calm), &command(0.4, 97.0, 0.12), &calm);
        close("roll", r.roll, (12.0 * 0.22 / GRAVITY).atan());
        close("pitch", r.pitch, (-1.5_f64 / 12.0).asin());
    }

    /// The outputs' lanes (`kinematics_block`, `report_block`) are `kinematics` and `report`
    /// UAV by UAV, bit for bit: four aircraft in different turns, climbs and airspeeds (one
    /// below the 1 m/s floor of the pitch's divisor, one at the bank limit) in wind, a full block
    /// and a short one; lanes past a short block's end are the defaults.
    #[test]
    fn the_outputs_in_lanes_are_the_outputs_one_by_one() {
        let ac = KinematicAircraft::default();
        let wind = Wind { north: -2.5, east: 1.25, down: 0.3 };
        let xs = [
            KinematicState { north: 10.0, east: -20.0, altitude: 100.0, airspeed: 12.0, chi: 0.3 },
            KinematicState { north: -75.0, east: 40.0, altitude: 96.5, airspeed: 0.5, chi: -2.9 },
            KinematicState { north: 0.0, east: 0.0, altitude: 140.0, airspeed: 14.5, chi: 7.0 },
            KinematicState { north: 300.0, east: -1.0, altitude: 60.0, airspeed: 9.0, chi: -0.01 },
        ];
        let cmds = [
            Commands { heading_rate: 0.12, heading_per_airspeed: 0.01, ..Commands::level(12.5, 0.5, 101.0) },
            Commands { heading_rate: -0.2, ..Commands::level(11.0, 2.0, 90.0) },
            command(7.0 + FRAC_PI_2, 150.0, 0.0), // at the bank and climb limits
            Commands { heading_per_airspeed: -0.03, ..Commands::level(9.5, -0.4, 60.0) },
        ];
        let lanes = |f: fn(&Commands) -> f64| F64x4(cmds.each_ref().map(f));
        let cmd = Commands {
            airspeed: lanes(|c| c.airspeed),
            course: lanes(|c| c.course),
            air_velocity: (lanes(|c| c.air_velocity.0), lanes(|c| c.air_velocity.1)),
            altitude: lanes(|c| c.altitude),
            course_rate: lanes(|c| c.course_rate),
            heading_rate: lanes(|c| c.heading_rate),
            heading_per_airspeed: lanes(|c| c.heading_per_airspeed),
        };
        let bits = |v: &dyn std::fmt::Debug| format!("{v:?}");
        for n in [4, 3] {
            let kin = ac.kinematics_block(&xs[..n], &wind);
            let reports = ac.report_block(&xs[..n], &kin, &cmd, &wind);
            for k in 0..LANES {
                let (want_kin, want_report) = match k < n {
                    true => {
                        let kin = ac.kinematics(&xs[k], &wind);
                        (kin, ac.report(&xs[k], kin, &cmds[k], &wind))
                    }
                    false => (Kinematics::default(), AircraftReport::default()),
                };
                assert_eq!(bits(&kin[k]), bits(&want_kin), "kinematics of lane {k} of {n}");
                assert_eq!(bits(&reports[k]), bits(&want_report), "report of lane {k} of {n}");
            }
        }
    }

    /// Steady orbit of one aircraft under the vector field: with the turn-rate feed-forward the
    /// equilibrium radius is exactly rho (V/d - V/rho = b_chi atan(k (d - rho)/rho) has d = rho).
    #[test]
    fn steady_orbit_radius_is_rho() {
        let ac = KinematicAircraft::default();
        let (rho, k_orbit, v) = (100.0, 4.0, 12.0);
        let mut x = ac.initial_state(
            &InitialCondition { north: -250.0, east: 0.0, altitude: 100.0, course: 0.0 },
            v,
            &Wind::default(),
        );
        let wind = Wind::default();
        let mut max_dev: f64 = 0.0;
        // The commands are evaluated inside every RK4 stage, as the formation does: holding them
        // over a step would add a lag of V h / (2 rho) to the course error and move the radius.
        let commands = |s: &KinematicState| {
            let (d, phi) = (s.north.hypot(s.east), s.east.atan2(s.north));
            let chi_c = crate::model::angles::unwrap_near(
                phi + std::f64::consts::FRAC_PI_2 + (k_orbit * (d - rho) / rho).atan(),
                s.chi,
            );
            // Still air: heading = course, both rates lambda V / rho.
            let rate = s.airspeed / rho;
            Commands { heading_rate: rate, course_rate: rate, ..Commands::level(v, chi_c, 100.0) }
        };
        for step in 0..60_000 {
            x = rk4_step(&x, 0.01, |s| ac.derivative(s, &commands(s), &wind, &GustNoise::ZERO));
            if step > 30_000 {
                max_dev = max_dev.max((x.north.hypot(x.east) - rho).abs() / rho);
            }
        }
        assert!(max_dev < 1e-6, "relative radius deviation {max_dev}");
    }
}
