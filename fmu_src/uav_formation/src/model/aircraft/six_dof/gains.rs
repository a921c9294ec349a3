//! Autopilot gains by successive loop closure (Beard & McLain ch. 6, section 6.3), computed from
//! the transfer-function coefficients at trim ([`TransferFunctions`]) and a handful of design
//! choices ([`AutopilotDesign`]): saturation-limited inner loops, outer loops a bandwidth factor
//! W slower than the loop they command, second-order damping ratios zeta.

use super::transfer_functions::TransferFunctions;
use crate::model::aircraft::kinematic::GRAVITY;
use serde::{Deserialize, Serialize};

/// The free parameters of the book's design rules (our choices, docs/six_dof.md).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct AutopilotDesign {
    /// delta_a^max: aileron authority (rad); also the aileron saturation.
    pub aileron_max: f64,
    /// e_phi^max: roll error that saturates the aileron (rad).
    pub roll_error_max: f64,
    pub zeta_roll: f64,
    /// W_chi: course bandwidth = roll bandwidth / W_chi.
    pub course_separation: f64,
    pub zeta_course: f64,
    /// Roll command limit phi^max (rad).
    pub roll_max: f64,
    /// delta_e^max: elevator authority about trim (rad); the elevator saturates at delta_e* +- it.
    pub elevator_max: f64,
    /// e_theta^max: pitch error that saturates the elevator (rad).
    pub pitch_error_max: f64,
    pub zeta_pitch: f64,
    /// W_h: altitude bandwidth = pitch bandwidth / W_h.
    pub altitude_separation: f64,
    pub zeta_altitude: f64,
    /// Pitch command limit about trim (rad): theta_c in theta* +- it.
    pub pitch_max: f64,
    /// omega_n of the airspeed-from-throttle loop (rad/s) and its damping.
    pub airspeed_bandwidth: f64,
    pub zeta_airspeed: f64,
}

impl Default for AutopilotDesign {
    fn default() -> Self {
        AutopilotDesign {
            aileron_max: 30f64.to_radians(),
            roll_error_max: 20f64.to_radians(),
            zeta_roll: 0.707,
            course_separation: 10.0,
            zeta_course: 1.0,
            roll_max: 20f64.to_radians(),
            elevator_max: 20f64.to_radians(),
            pitch_error_max: 10f64.to_radians(),
            zeta_pitch: 0.707,
            altitude_separation: 15.0,
            zeta_altitude: 1.0,
            pitch_max: 10f64.to_radians(),
            airspeed_bandwidth: 1.0,
            zeta_airspeed: 1.0,
        }
    }
}

/// The loop gains and the bandwidths they give.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Gains {
    pub kp_roll: f64,
    pub kd_roll: f64,
    pub omega_roll: f64,
    pub kp_course: f64,
    pub ki_course: f64,
    pub omega_course: f64,
    pub kp_pitch: f64,
    pub kd_pitch: f64,
    pub omega_pitch: f64,
    /// DC gain of the closed pitch loop K_theta_DC.
    pub pitch_dc_gain: f64,
    pub kp_altitude: f64,
    pub ki_altitude: f64,
    pub omega_altitude: f64,
    pub kp_airspeed: f64,
    pub ki_airspeed: f64,
    /// Directional augmentation (augmentation.rs, our addition): roll-command feedback of
    /// sideslip and yaw rate, phi_c += k_beta beta + k_r r. Zero from the book's rules.
    pub k_sideslip: f64,
    pub k_yaw_rate: f64,
}

impl Gains {
    /// Section 6.3. `groundspeed` V_g enters the course loop (chi = g / (V_g s) phi).
    pub fn design(tf: &TransferFunctions, d: &AutopilotDesign, groundspeed: f64) -> Self {
        // Roll from aileron (6.3.1): the aileron saturates at the largest roll error,
        // k_p = delta_a^max / e_phi^max sign(a_phi2); the closed loop s^2 + (a_phi1 + a_phi2 k_d) s
        // + a_phi2 k_p gives omega_n = sqrt(|a_phi2| k_p) and k_d = (2 zeta omega_n - a_phi1) / a_phi2.
        let kp_roll = d.aileron_max / d.roll_error_max * tf.a_phi2.signum();
        let omega_roll = (tf.a_phi2.abs() * d.aileron_max / d.roll_error_max).sqrt();
        let kd_roll = (2.0 * d.zeta_roll * omega_roll - tf.a_phi1) / tf.a_phi2;
        // Course from roll (6.3.2): omega_chi = omega_phi / W_chi; PI on chi = (g/V_g)/s phi gives
        // k_p = 2 zeta omega_chi V_g / g, k_i = omega_chi^2 V_g / g.
        let omega_course = omega_roll / d.course_separation;
        let kp_course = 2.0 * d.zeta_course * omega_course * groundspeed / GRAVITY;
        let ki_course = omega_course * omega_course * groundspeed / GRAVITY;
        // Pitch from elevator (6.3.4): k_p = delta_e^max / e_theta^max sign(a_theta3),
        // omega_theta = sqrt(a_theta2 + |a_theta3| delta_e^max / e_theta^max),
        // k_d = (2 zeta omega_theta - a_theta1) / a_theta3, K_theta_DC = k_p a_theta3 / (a_theta2 + k_p a_theta3).
        let kp_pitch = d.elevator_max / d.pitch_error_max * tf.a_theta3.signum();
        let omega_pitch = (tf.a_theta2 + tf.a_theta3.abs() * d.elevator_max / d.pitch_error_max).sqrt();
        let kd_pitch = (2.0 * d.zeta_pitch * omega_pitch - tf.a_theta1) / tf.a_theta3;
        let pitch_dc_gain = kp_pitch * tf.a_theta3 / (tf.a_theta2 + kp_pitch * tf.a_theta3);
        // Altitude from pitch (6.3.5): omega_h = omega_theta / W_h; PI on h = K_theta_DC V_a / s theta_c:
        // k_i = omega_h^2 / (K_theta_DC V_a), k_p = 2 zeta_h omega_h / (K_theta_DC V_a).
        let omega_altitude = omega_pitch / d.altitude_separation;
        let kv = pitch_dc_gain * tf.airspeed;
        let ki_altitude = omega_altitude * omega_altitude / kv;
        let kp_altitude = 2.0 * d.zeta_altitude * omega_altitude / kv;
        // Airspeed from throttle (6.3.7): PI on V_a = a_V2 / (s + a_V1) delta_t:
        // k_i = omega_v^2 / a_V2, k_p = (2 zeta omega_v - a_V1) / a_V2.
        let omega_v = d.airspeed_bandwidth;
        let ki_airspeed = omega_v * omega_v / tf.a_v2;
        let kp_airspeed = (2.0 * d.zeta_airspeed * omega_v - tf.a_v1) / tf.a_v2;
        Gains {
            k_sideslip: 0.0,
            k_yaw_rate: 0.0,
            kp_roll,
            kd_roll,
            omega_roll,
            kp_course,
            ki_course,
            omega_course,
            kp_pitch,
            kd_pitch,
            omega_pitch,
            pitch_dc_gain,
            kp_altitude,
            ki_altitude,
            omega_altitude,
            kp_airspeed,
            ki_airspeed,
        }
    }
}
