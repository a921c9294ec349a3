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
    #[inline(always)] // into the 6-DOF's derivative_in
    pub fn in_frame(x: &RigidBodyState, frame: &Frame, wind_ned: &Vector3<f64>, gust_body: &Vector3<f64>) -> Self {
        let relative = Self::relative_velocity(x, frame, wind_ned, gust_body);
        let airspeed = relative.norm();
        // alpha and beta in one call, a lane each; atan2(0, 0) = 0 gives beta = 0 at zero
        // airspeed, as asin's guard did.
        let along = (relative.x * relative.x + relative.z * relative.z).sqrt();
        let angles =
            vector_math::seen::atan2(F64x4([relative.z, relative.y, 0.0, 0.0]), F64x4([relative.x, along, 1.0, 1.0]));
        AirData { relative, airspeed, alpha: angles.lane(0), beta: angles.lane(1) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::aircraft::six_dof::rigid_body::EulerAngles;

    /// The air-relative velocity in body axes from airspeed, angle of attack and sideslip,
    /// V_a^b = V_a (cos alpha cos beta, sin beta, sin alpha cos beta) (eq. 2.7).
    fn eq_2_7(va: f64, alpha: f64, beta: f64) -> Vector3<f64> {
        va * Vector3::new(alpha.cos() * beta.cos(), beta.sin(), alpha.sin() * beta.cos())
    }

    /// A body whose air-relative velocity is known by construction: section 4.4 solved for the
    /// ground velocity, V_g^b = V_a^b + (R_v^b w_s + w_g), with V_a^b from eq. 2.7. `AirData`
    /// must return that V_a^b and invert eq. 2.7: the airspeed, alpha and beta it was built from.
    /// The attitude is a general one (no zero angle), the steady wind has three components and
    /// the gust too, so a gust added to the wind with the wrong sign (or left out) or the wind
    /// not rotated into body axes changes the result by metres per second.
    ///
    /// Tolerances. The test computes s = R_v^b w_s + w_g with the same operations as
    /// `relative_velocity` (the same bits), so V_r^b = fl(fl(V_a^b + s) - s) differs from V_a^b
    /// only by the rounding of the sum: half an ulp of a component of at most 32 m/s,
    /// 3.6e-15 m/s. The airspeed adds the norm's rounding, a few eps relative (1e-15 m/s at
    /// 12 m/s), and V_a^b its own (cos, sin and two products: 4 eps relative): below 1e-14 m/s.
    /// The angles: a velocity error of 1e-14 m/s turns the vector by at most 1e-14 / V_a rad
    /// (< 2e-15 rad at V_a >= 8 m/s), atan2 and asin add an ulp (< 1.1e-16 rad), asin's slope
    /// 1 / cos beta <= 1.1 at |beta| <= 0.4: below 1e-14 rad.
    #[test]
    fn air_data_inverts_eq_2_7_in_wind_and_gust() {
        let wind = Vector3::new(3.0, -4.0, 1.0);
        let gust = Vector3::new(-0.7, 1.1, 0.4);
        for (va, alpha, beta) in [(12.0, 0.18, 0.0), (12.0, -0.1, 0.25), (8.0, 0.6, -0.4)] {
            for attitude in
                [EulerAngles { phi: 0.3, theta: -0.2, psi: 2.0 }, EulerAngles { phi: -1.1, theta: 0.7, psi: -2.9 }]
            {
                let mut x = RigidBodyState {
                    position: Vector3::new(10.0, -20.0, -100.0),
                    velocity: Vector3::zeros(),
                    attitude,
                    rates: Vector3::new(0.1, -0.2, 0.3),
                };
                let frame = x.frame();
                let wind_body = frame.rotation.inverse() * wind + gust;
                let va_b = eq_2_7(va, alpha, beta);
                x.velocity = va_b + wind_body;
                let air = AirData::new(&x, &wind, &gust);
                let case = format!("V_a {va}, alpha {alpha}, beta {beta}, {attitude:?}: {air:?}");
                assert!((air.relative - va_b).norm() < 1e-14, "{case}");
                assert!((air.airspeed - va).abs() < 1e-14, "{case}");
                assert!((air.alpha - alpha).abs() < 1e-14, "{case}");
                assert!((air.beta - beta).abs() < 1e-14, "{case}");
                // The gust enters exactly as a body-frame wind: the same air with the gust moved
                // into the steady wind (rotated to NED) and the gust set to zero. Tolerance: the
                // rotation there and back, two 3-term dot products of entries of at most 1 with
                // |w_g| = 1.4 m/s (a few eps each, 1e-15 m/s), added to components of at most
                // 32 m/s (half an ulp, 3.6e-15 m/s): 1e-14 m/s.
                let moved = AirData::new(&x, &(wind + frame.rotation * gust), &Vector3::zeros());
                assert!((moved.relative - air.relative).norm() < 1e-14, "{case}: {moved:?}");
            }
        }
    }

    /// No air-relative motion: a body at rest in still air, and one drifting with the wind
    /// (V_g^b = R_v^b w_s, computed with the code's operations so that V_r^b is exactly zero).
    /// V_a = 0, and the angles are defined: alpha = atan2(0, 0) = 0 and beta = 0 by convention
    /// (asin(v_r / V_a) would be 0 / 0). Exact: every operation here is on exact zeros.
    #[test]
    fn without_relative_motion_the_air_data_are_zero() {
        let attitude = EulerAngles { phi: 0.3, theta: -0.2, psi: 2.0 };
        let still = RigidBodyState {
            position: Vector3::zeros(),
            velocity: Vector3::zeros(),
            attitude,
            rates: Vector3::zeros(),
        };
        let wind = Vector3::new(3.0, -4.0, 1.0);
        let drifting = RigidBodyState { velocity: still.frame().rotation.inverse() * wind, ..still };
        for (x, w) in [(still, Vector3::zeros()), (drifting, wind)] {
            let air = AirData::new(&x, &w, &Vector3::zeros());
            assert_eq!(air, AirData { relative: Vector3::zeros(), airspeed: 0.0, alpha: 0.0, beta: 0.0 });
        }
    }
}
