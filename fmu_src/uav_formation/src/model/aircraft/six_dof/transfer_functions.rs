//! Coefficients of the linear transfer-function models at trim (Beard & McLain section 5.4):
//! roll from aileron phi = a_phi2 / (s (s + a_phi1)) delta_a, pitch from elevator
//! theta = a_theta3 / (s^2 + a_theta1 s + a_theta2) delta_e, airspeed from throttle
//! V_a = a_V2 / (s + a_V1) delta_t (and -a_V3 / (s + a_V1) theta).

use super::airframe::Airframe;
use super::forces::{drag_coefficient, elevator_drag};
use super::trim::Trim;
use crate::model::aircraft::kinematic::GRAVITY;
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TransferFunctions {
    /// Trim airspeed V_a* the coefficients belong to.
    pub airspeed: f64,
    pub a_phi1: f64,
    pub a_phi2: f64,
    pub a_theta1: f64,
    pub a_theta2: f64,
    pub a_theta3: f64,
    pub a_v1: f64,
    pub a_v2: f64,
    pub a_v3: f64,
    /// Directional stiffness with the wings held level by the aileron (1/s^2):
    /// r' = n_beta beta + n_r r, where the aileron that cancels the rolling moment of beta and r
    /// adds its adverse yaw (see `at_trim`). Negative: the heading diverges unless augmented.
    pub n_beta: f64,
    /// Directional damping with the wings held level (1/s).
    pub n_r: f64,
}

impl TransferFunctions {
    pub fn at_trim(a: &Airframe, t: &Trim) -> Self {
        let va = t.airspeed;
        let (rho, s, b, c, m) = (a.rho, a.s, a.b, a.c, a.mass);
        let qbar = 0.5 * rho * va * va; // dynamic pressure at trim
        // The trim drag coefficient of *this* model (eq. 4.11 plus the elevator term); the book
        // writes it with the linear C_D0 + C_D_alpha alpha* + C_D_delta_e delta_e*, which the
        // nonlinear drag law replaces.
        let c_d_trim = drag_coefficient(a, t.alpha) + elevator_drag(a, t.deflections.elevator);
        TransferFunctions {
            airspeed: va,
            a_phi1: -qbar * s * b * a.c_p_p() * b / (2.0 * va), // -1/2 rho Va^2 S b C_p_p b/(2 Va)
            a_phi2: qbar * s * b * a.c_p_delta_a(),             // 1/2 rho Va^2 S b C_p_delta_a
            a_theta1: -qbar * c * s / a.jy * a.c_m_q * c / (2.0 * va), // -rho Va^2 c S/(2 Jy) C_m_q c/(2 Va)
            a_theta2: -qbar * c * s / a.jy * a.c_m_alpha,       // -rho Va^2 c S/(2 Jy) C_m_alpha
            a_theta3: qbar * c * s / a.jy * a.c_m_delta_e,      // rho Va^2 c S/(2 Jy) C_m_delta_e
            // rho Va* S / m C_D* + rho S_prop C_prop Va* / m
            a_v1: rho * va * s / m * c_d_trim + rho * a.s_prop * a.c_prop * va / m,
            // rho S_prop C_prop k_motor^2 delta_t* / m
            a_v2: rho * a.s_prop * a.c_prop * a.k_motor.powi(2) * t.deflections.throttle / m,
            a_v3: GRAVITY * (t.theta - t.alpha).cos(), // g cos(theta* - chi*) with gamma* = theta* - alpha*
            // Our addition for a rudderless airframe (no book counterpart to a_beta2): with the roll
            // loop holding ell = 0, delta_a = -(C_ell_beta beta + C_ell_r b r/(2 Va)) / C_ell_delta_a,
            // so r' = Gamma_8 n (eq. 3.17) has the effective derivatives
            // C_n_beta - C_n_delta_a C_ell_beta / C_ell_delta_a and C_n_r - C_n_delta_a C_ell_r / C_ell_delta_a.
            n_beta: a.gammas().g8 * qbar * s * b * (a.c_n_beta - a.c_n_delta_a * a.c_ell_beta / a.c_ell_delta_a),
            n_r: a.gammas().g8 * qbar * s * b * b / (2.0 * va)
                * (a.c_n_r - a.c_n_delta_a * a.c_ell_r / a.c_ell_delta_a),
        }
    }
}
