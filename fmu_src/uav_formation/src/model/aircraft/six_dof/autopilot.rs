//! The successive-loop-closure autopilot (Beard & McLain ch. 6, figs. 6.5-6.14 structure) in
//! continuous time: roll from aileron (PD with rate feedback), course from roll (PI plus the
//! roll feed-forward of the commanded course rate), pitch from elevator (PD with rate feedback),
//! altitude from pitch (PI), airspeed from throttle (PI). The loops act on deviations from the
//! trim they were designed at (the linear models of section 5.4 are in deviation variables), so
//! the trimmed aircraft is an exact equilibrium. Every integrator is a state (anti-windup: it
//! stops integrating while its loop output is saturated and the error would drive it further, the
//! continuous-time form of section 6.4's integrator anti-windup).

use super::air_data::AirData;
use super::forces::Deflections;
use super::gains::{AutopilotDesign, Gains};
use super::rigid_body::RigidBodyState;
use super::trim::Trim;
use crate::model::aircraft::Commands;
use crate::model::aircraft::kinematic::GRAVITY;
use crate::model::angles::wrap;
use crate::model::vector_math;
use serde::{Deserialize, Serialize};

/// The autopilot's integrator states.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct AutopilotState {
    /// Integral of the course error (rad s).
    pub course: f64,
    /// Integral of the altitude error (m s).
    pub altitude: f64,
    /// Integral of the airspeed error (m).
    pub airspeed: f64,
}

impl AutopilotState {
    #[inline]
    pub fn add_scaled(&self, h: f64, r: &Self) -> Self {
        AutopilotState {
            course: self.course + h * r.course,
            altitude: self.altitude + h * r.altitude,
            airspeed: self.airspeed + h * r.airspeed,
        }
    }
}

/// Gains, limits and the design trim.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Autopilot {
    pub design: AutopilotDesign,
    pub gains: Gains,
    pub trim: Trim,
}

/// What the autopilot computes from one state: the actuator settings, its integrators' rates
/// and the intermediate commands (for reports and tests).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AutopilotOutput {
    pub deflections: Deflections,
    pub integrator_rates: AutopilotState,
    pub roll_cmd: f64,
    pub pitch_cmd: f64,
}

/// A PI law u = offset + k_p e + k_i I saturated to [lo, hi], with conditional integration:
/// returns (u, I') where I' = e unless u is pinned at a limit and e pushes it further out.
#[inline(always)]
fn pi_clamped(kp: f64, ki: f64, e: f64, integral: f64, offset: f64, lo: f64, hi: f64) -> (f64, f64) {
    let u = offset + kp * e + ki * integral;
    let pushing_out = (u >= hi && ki * e > 0.0) || (u <= lo && ki * e < 0.0);
    (u.clamp(lo, hi), if pushing_out { 0.0 } else { e })
}

impl Autopilot {
    /// The control laws at state `x` with integrators `i`, for commands `cmd`.
    /// `course` and `groundspeed` are chi and V_g of the state (horizontal ground velocity).
    #[inline(always)] // into the 6-DOF's derivative_in
    pub fn control(
        &self,
        x: &RigidBodyState,
        air: &AirData,
        cmd: &Commands,
        course: f64,
        groundspeed: f64,
        i: &AutopilotState,
    ) -> AutopilotOutput {
        let (g, d, t) = (&self.gains, &self.design, &self.trim);
        let (p, q) = (x.rates.x, x.rates.y);

        // Course from roll (6.3.2) plus the coordinated-turn roll of the guidance's course-rate
        // feed-forward: phi_ff = atan(V_g chi_dot_ff / g) (eq. 9.14 inverted with its crab factor
        // cos(chi - psi) taken as 1: >= 0.97 in a 3 m/s wind at 12 m/s, and including it did not
        // reduce the measured radius error, docs/guidance.md; the course integrator takes the rest).
        let chi_dot_ff = cmd.course_rate;
        let roll_ff = vector_math::seen::atan(groundspeed * chi_dot_ff / GRAVITY);
        // Directional augmentation (augmentation.rs): sideslip and yaw-rate feedback to the roll command.
        let roll_augmentation = g.k_sideslip * air.beta + g.k_yaw_rate * x.rates.z;
        let e_chi = wrap(cmd.course - course);
        let (roll_cmd, course_rate) =
            pi_clamped(g.kp_course, g.ki_course, e_chi, i.course, roll_ff + roll_augmentation, -d.roll_max, d.roll_max);
        // Roll from aileron (6.3.1): delta_a = k_p (phi_c - phi) - k_d p, saturated.
        let aileron = (g.kp_roll * (roll_cmd - x.attitude.phi) - g.kd_roll * p).clamp(-d.aileron_max, d.aileron_max);

        // Altitude from pitch (6.3.5): theta_c = theta* + PI(h_c - h), limited about trim.
        let e_h = cmd.altitude - x.altitude();
        let (pitch_cmd, altitude_rate) = pi_clamped(
            g.kp_altitude,
            g.ki_altitude,
            e_h,
            i.altitude,
            t.theta,
            t.theta - d.pitch_max,
            t.theta + d.pitch_max,
        );
        // Pitch from elevator (6.3.4): delta_e = delta_e* + k_p (theta_c - theta) - k_d q.
        let de_trim = t.deflections.elevator;
        let elevator = (de_trim + g.kp_pitch * (pitch_cmd - x.attitude.theta) - g.kd_pitch * q)
            .clamp(de_trim - d.elevator_max, de_trim + d.elevator_max);

        // Airspeed from throttle (6.3.7): delta_t = delta_t* + PI(V_c - V_a), in [0, 1].
        let (throttle, airspeed_rate) = pi_clamped(
            g.kp_airspeed,
            g.ki_airspeed,
            cmd.airspeed - air.airspeed,
            i.airspeed,
            t.deflections.throttle,
            0.0,
            1.0,
        );

        AutopilotOutput {
            deflections: Deflections { elevator, aileron, throttle },
            integrator_rates: AutopilotState { course: course_rate, altitude: altitude_rate, airspeed: airspeed_rate },
            roll_cmd,
            pitch_cmd,
        }
    }

    /// Integrator values that make the closed loop an equilibrium at another trim `other`
    /// (commands equal to that flight condition): the throttle integral supplies
    /// delta_t(other) - delta_t*, the altitude integral the pitch command whose elevator output is
    /// delta_e(other).
    pub fn integrators_for(&self, other: &Trim) -> AutopilotState {
        let (g, t) = (&self.gains, &self.trim);
        let pitch_cmd = other.theta + (other.deflections.elevator - t.deflections.elevator) / g.kp_pitch;
        AutopilotState {
            course: 0.0,
            altitude: (pitch_cmd - t.theta) / g.ki_altitude,
            airspeed: (other.deflections.throttle - t.deflections.throttle) / g.ki_airspeed,
        }
    }
}
