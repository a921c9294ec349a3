//! Air-relative velocity, airspeed, angle of attack and sideslip (Beard & McLain section 2.3 and
//! 4.4: the wind triangle, eqs. 2.8 and 4.20 form).

use super::rigid_body::{Frame, RigidBodyState};
use crate::model::lanes::F64x4;
use crate::model::vector_math;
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
    /// beta = asin(v_r / V_a), computed as atan2(v_r, sqrt(u_r^2 + w_r^2)) (the same angle: the
    /// triangle's hypotenuse is V_a; `vector_math`'s arctangent costs a third of libm's asin).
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
        // alpha and beta in one call, a lane each; atan2(0, 0) = 0 gives beta = 0 at zero
        // airspeed, as asin's guard did.
        let along = (relative.x * relative.x + relative.z * relative.z).sqrt();
        let angles =
            vector_math::atan2(F64x4([relative.z, relative.y, 0.0, 0.0]), F64x4([relative.x, along, 1.0, 1.0]));
        AirData { relative, airspeed, alpha: angles.lane(0), beta: angles.lane(1) }
    }
}
