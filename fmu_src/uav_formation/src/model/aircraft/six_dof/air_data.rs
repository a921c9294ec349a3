//! Air-relative velocity, airspeed, angle of attack and sideslip (Beard & McLain section 2.3 and
//! 4.4: the wind triangle, eqs. 2.8 and 4.20 form).

use super::rigid_body::{Frame, RigidBodyState};
use nalgebra::Vector3;

/// What the aerodynamics sees.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AirData {
    /// Air-relative velocity in the body frame (u_r, v_r, w_r).
    pub relative: Vector3<f64>,
    /// Airspeed V_a = |(u_r, v_r, w_r)|.
    pub airspeed: f64,
    /// alpha = atan2(w_r, u_r).
    pub alpha: f64,
    /// beta = asin(v_r / V_a).
    pub beta: f64,
}

impl AirData {
    /// From the body state, the steady wind in NED and a gust already in the body frame:
    /// V_r^b = V_g^b - (R_v^b w_s + w_g) (section 4.4).
    pub fn new(x: &RigidBodyState, wind_ned: &Vector3<f64>, gust_body: &Vector3<f64>) -> Self {
        Self::in_frame(x, &x.frame(), wind_ned, gust_body)
    }

    /// The air-relative velocity in the body frame, V_g^b - (R_v^b w_s + w_g).
    pub fn relative_velocity(
        x: &RigidBodyState,
        frame: &Frame,
        wind_ned: &Vector3<f64>,
        gust_body: &Vector3<f64>,
    ) -> Vector3<f64> {
        let wind_body = frame.rotation.inverse() * wind_ned + gust_body;
        x.velocity - wind_body
    }

    /// [`Self::new`] with the state's own `frame`.
    pub fn in_frame(x: &RigidBodyState, frame: &Frame, wind_ned: &Vector3<f64>, gust_body: &Vector3<f64>) -> Self {
        let relative = Self::relative_velocity(x, frame, wind_ned, gust_body);
        let airspeed = relative.norm();
        AirData {
            relative,
            airspeed,
            alpha: relative.z.atan2(relative.x),
            beta: if airspeed > 0.0 { (relative.y / airspeed).clamp(-1.0, 1.0).asin() } else { 0.0 },
        }
    }
}
