//! Forces and moments on the airframe (Beard & McLain ch. 4): gravity (section 4.1), the
//! longitudinal and lateral aerodynamics with stall-blended lift and nonlinear drag (section 4.2,
//! eqs. 4.9-4.11) and the propeller (section 4.3), summed in the body frame (eqs. 4.18-4.19).

use super::air_data::AirData;
use super::airframe::{Airframe, ElevatorDrag};
use super::rigid_body::{EulerAngles, ForcesMoments, Frame, RigidBodyState};
use crate::model::aircraft::kinematic::GRAVITY;
use crate::model::vector_math;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Control-surface and throttle settings. The Zagi has elevons (mixed into elevator and aileron)
/// and no rudder.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Deflections {
    /// delta_e (rad), positive trailing edge down (nose-down moment).
    pub elevator: f64,
    /// delta_a (rad).
    pub aileron: f64,
    /// delta_t in [0, 1].
    pub throttle: f64,
}

/// Gravity in the body frame: m g (-sin theta, cos theta sin phi, cos theta cos phi) (section 4.1).
pub fn gravity_force(mass: f64, att: &EulerAngles) -> Vector3<f64> {
    let (sp, cp) = att.phi.sin_cos();
    let (st, ct) = att.theta.sin_cos();
    mass * GRAVITY * Vector3::new(-st, ct * sp, ct * cp)
}

/// Blending function sigma(alpha) of eq. 4.10 (1 beyond +-alpha0, 0 near zero).
pub fn blending(a: &Airframe, alpha: f64) -> f64 {
    let m = a.m_blend;
    // Exponents clamped so that extreme angles stay finite (sigma is 1 there to machine precision).
    let e1 = (-m * (alpha - a.alpha0)).clamp(-700.0, 700.0).exp();
    let e2 = (m * (alpha + a.alpha0)).clamp(-700.0, 700.0).exp();
    (1.0 + e1 + e2) / ((1.0 + e1) * (1.0 + e2))
}

/// C_L(alpha) = (1 - sigma) (C_L0 + C_L_alpha alpha) + sigma 2 sign(alpha) sin^2 alpha cos alpha (eq. 4.9).
pub fn lift_coefficient(a: &Airframe, alpha: f64) -> f64 {
    lift_coefficient_with(a, alpha, vector_math::sin_cos(alpha))
}

/// [`lift_coefficient`] given (sin alpha, cos alpha).
fn lift_coefficient_with(a: &Airframe, alpha: f64, (sin, cos): (f64, f64)) -> f64 {
    let sigma = blending(a, alpha);
    let linear = a.c_l_0 + a.c_l_alpha * alpha;
    let flat_plate = 2.0 * alpha.signum() * (sin * sin) * cos;
    (1.0 - sigma) * linear + sigma * flat_plate
}

/// C_D(alpha) = C_D_p + (C_L0 + C_L_alpha alpha)^2 / (pi e AR) (eq. 4.11).
pub fn drag_coefficient(a: &Airframe, alpha: f64) -> f64 {
    let linear = a.c_l_0 + a.c_l_alpha * alpha;
    a.c_d_p + linear * linear / (PI * a.e * a.aspect_ratio())
}

/// The elevator's drag increment (see [`ElevatorDrag`]).
pub fn elevator_drag(a: &Airframe, delta_e: f64) -> f64 {
    match a.elevator_drag {
        ElevatorDrag::Even => a.c_d_delta_e * delta_e.abs(),
        ElevatorDrag::Signed => a.c_d_delta_e * delta_e,
    }
}

/// Propeller thrust 1/2 rho S_prop C_prop ((k_motor delta_t)^2 - V_a^2) (section 4.3).
pub fn thrust(a: &Airframe, airspeed: f64, throttle: f64) -> f64 {
    0.5 * a.rho * a.s_prop * a.c_prop * ((a.k_motor * throttle).powi(2) - airspeed * airspeed)
}

/// Which force groups act (the physics-invariant tests switch them off).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ForceSwitches {
    pub gravity: bool,
    pub aerodynamics: bool,
    pub propulsion: bool,
}

impl Default for ForceSwitches {
    fn default() -> Self {
        ForceSwitches { gravity: true, aerodynamics: true, propulsion: true }
    }
}

/// Total body-frame forces and moments (eqs. 4.18-4.19).
pub fn forces_moments(
    a: &Airframe,
    on: ForceSwitches,
    x: &RigidBodyState,
    air: &AirData,
    d: &Deflections,
) -> ForcesMoments {
    forces_moments_in(a, on, x, &x.frame(), air, d)
}

/// [`forces_moments`] with the state's own `frame` (gravity from its sines and cosines: the
/// same numbers as `gravity_force`).
pub fn forces_moments_in(
    a: &Airframe,
    on: ForceSwitches,
    x: &RigidBodyState,
    frame: &Frame,
    air: &AirData,
    d: &Deflections,
) -> ForcesMoments {
    let mut force = Vector3::zeros();
    let mut moment = Vector3::zeros();
    if on.gravity {
        let (sp, cp, st, ct) = (frame.sin_phi, frame.cos_phi, frame.sin_theta, frame.cos_theta);
        force += a.mass * GRAVITY * Vector3::new(-st, ct * sp, ct * cp);
    }
    let va = air.airspeed;
    if on.aerodynamics && va > 1e-6 {
        let (alpha, beta) = (air.alpha, air.beta);
        let (p, q, r) = (x.rates.x, x.rates.y, x.rates.z);
        let qbar_s = 0.5 * a.rho * va * va * a.s; // dynamic pressure times wing area
        let (bt, ct) = (a.b / (2.0 * va), a.c / (2.0 * va)); // non-dimensionalising rates
        let (sa, ca) = vector_math::sin_cos(alpha);
        let lift = qbar_s * (lift_coefficient_with(a, alpha, (sa, ca)) + a.c_l_q * ct * q + a.c_l_delta_e * d.elevator);
        let drag = qbar_s * (drag_coefficient(a, alpha) + a.c_d_q * ct * q + elevator_drag(a, d.elevator));
        force.x += -drag * ca + lift * sa; // lift and drag rotated from stability to body axes
        force.z += -drag * sa - lift * ca;
        force.y +=
            qbar_s * (a.c_y_0 + a.c_y_beta * beta + a.c_y_p * bt * p + a.c_y_r * bt * r + a.c_y_delta_a * d.aileron);
        moment.x += qbar_s
            * a.b
            * (a.c_ell_0 + a.c_ell_beta * beta + a.c_ell_p * bt * p + a.c_ell_r * bt * r + a.c_ell_delta_a * d.aileron);
        moment.y += qbar_s * a.c * (a.c_m_0 + a.c_m_alpha * alpha + a.c_m_q * ct * q + a.c_m_delta_e * d.elevator);
        moment.z += qbar_s
            * a.b
            * (a.c_n_0 + a.c_n_beta * beta + a.c_n_p * bt * p + a.c_n_r * bt * r + a.c_n_delta_a * d.aileron);
    }
    if on.propulsion {
        force.x += thrust(a, va, d.throttle);
        moment.x += -a.k_t_p * (a.k_omega * d.throttle).powi(2); // propeller torque
    }
    ForcesMoments { force, moment }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The blend is linear lift below stall and flat-plate lift beyond it (eq. 4.9 limits).
    #[test]
    fn lift_blends_from_linear_to_flat_plate() {
        let a = Airframe::zagi();
        let lin = |al: f64| a.c_l_0 + a.c_l_alpha * al;
        assert!((lift_coefficient(&a, 0.1) - lin(0.1)).abs() < 1e-6);
        let fp = |al: f64| 2.0 * al.sin().powi(2) * al.cos();
        assert!((lift_coefficient(&a, 0.8) - fp(0.8)).abs() < 1e-6);
        assert!((blending(&a, 0.4712) - 0.5).abs() < 1e-9);
    }
}
