//! The Zagi flying wing (Beard & McLain, Small Unmanned Aircraft, 2012, appendix E, table E.1;
//! model.md section 5.2): mass, inertia, geometry, propeller and aerodynamic coefficients.
//!
//! Two published values disagree between copies of the table (model.md asks us to pick):
//! - C_D_delta_e: 0.3045 (model.md, the book's printing) vs 0.3042 (a later transcription). The
//!   difference changes the trim throttle by < 1e-3 and nothing qualitative; we keep 0.3045.
//! - C_n_beta: -0.00040 (model.md and most copies) vs +0.00040. The open-loop modes at the
//!   12 m/s trim are stable with either sign (test `trim::tests::lateral_modes_with_both_signs`).
//!   But neither value can be flown by a course-from-roll autopilot without a rudder: once the
//!   roll loop holds the wings level, the aileron that cancels the dihedral rolling moment adds
//!   adverse yaw, and the remaining directional stiffness is proportional to
//!   C_n_beta - C_n_delta_a C_ell_beta / C_ell_delta_a = C_n_beta - 0.000557, negative for both
//!   published values: the nose diverges from the course (e-folding 2.3 s with -0.0004, 5.4 s
//!   with +0.0004), and no sideslip/yaw-rate feedback to the roll command stabilises it
//!   (augmentation.rs, test `six_dof_tests::published_c_n_beta_cannot_be_flown`). We therefore
//!   use C_n_beta = +0.004: the positive (weathercock-stable) sign, ten times the printed
//!   magnitude and 7 times the threshold 0.000557 (with +0.002 the loop is stable too, but a 90
//!   degree course step builds up 80 degrees of sideslip; with +0.004 it stays below 30 degrees
//!   with the 20 degree bank limit). Still small for an aircraft (tailed ones have ~0.05-0.1);
//!   a real Zagi's winglets plausibly give it. It is our one deviation from table E.1.
//!
//! The elevator drag C_D_delta_e is applied to |delta_e| (see [`ElevatorDrag`]).

use serde::{Deserialize, Serialize};

/// How the elevator deflection enters the drag coefficient.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum ElevatorDrag {
    /// C_D += C_D_delta_e |delta_e|: a deflection adds drag whichever way it goes. Our default:
    /// the Zagi trims at delta_e ~ -0.35 rad, where the signed law would add -0.11 to C_D and make
    /// the total drag coefficient negative (the aircraft would be pushed forward by its elevons).
    Even,
    /// C_D += C_D_delta_e delta_e: the book's linear law (eq. 4.19 form), kept for comparison.
    Signed,
}

/// Airframe data of a fixed-wing aircraft in the book's notation (table E.1 names).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Airframe {
    // Physical parameters.
    /// Mass (kg).
    pub mass: f64,
    /// Moments and product of inertia J_x, J_y, J_z, J_xz (kg m^2).
    pub jx: f64,
    pub jy: f64,
    pub jz: f64,
    pub jxz: f64,
    /// Wing area S (m^2), span b (m), mean chord c (m).
    pub s: f64,
    pub b: f64,
    pub c: f64,
    /// Propeller disc area S_prop (m^2), motor constant k_motor (m/s per unit throttle),
    /// propeller torque constants k_T_p, k_Omega and efficiency C_prop.
    pub s_prop: f64,
    pub k_motor: f64,
    pub k_t_p: f64,
    pub k_omega: f64,
    pub c_prop: f64,
    /// Oswald efficiency e and air density rho (kg/m^3).
    pub e: f64,
    pub rho: f64,
    // Longitudinal coefficients.
    pub c_l_0: f64,
    pub c_d_0: f64,
    pub c_m_0: f64,
    pub c_l_alpha: f64,
    pub c_d_alpha: f64,
    pub c_m_alpha: f64,
    pub c_l_q: f64,
    pub c_d_q: f64,
    pub c_m_q: f64,
    pub c_l_delta_e: f64,
    pub c_d_delta_e: f64,
    pub c_m_delta_e: f64,
    /// Stall blending: transition rate M and cut-off angle alpha0 (rad) of eq. 4.10.
    pub m_blend: f64,
    pub alpha0: f64,
    /// epsilon of table E.1 (unused by the nonlinear model; kept for completeness).
    pub epsilon: f64,
    /// Parasitic drag C_D_p of eq. 4.11.
    pub c_d_p: f64,
    // Lateral coefficients (the Zagi has no rudder: the delta_r derivatives are absent).
    pub c_y_0: f64,
    pub c_ell_0: f64,
    pub c_n_0: f64,
    pub c_y_beta: f64,
    pub c_ell_beta: f64,
    pub c_n_beta: f64,
    pub c_y_p: f64,
    pub c_ell_p: f64,
    pub c_n_p: f64,
    pub c_y_r: f64,
    pub c_ell_r: f64,
    pub c_n_r: f64,
    pub c_y_delta_a: f64,
    pub c_ell_delta_a: f64,
    pub c_n_delta_a: f64,
    pub elevator_drag: ElevatorDrag,
}

/// The inertia combinations Gamma_1..Gamma_8 of eq. 3.13.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct InertiaGammas {
    pub g: f64,
    pub g1: f64,
    pub g2: f64,
    pub g3: f64,
    pub g4: f64,
    pub g5: f64,
    pub g6: f64,
    pub g7: f64,
    pub g8: f64,
}

impl Airframe {
    /// Table E.1 (model.md 5.2), with the choices documented at the top of this file.
    pub fn zagi() -> Self {
        Airframe {
            mass: 1.56,
            jx: 0.1147,
            jy: 0.0576,
            jz: 0.1712,
            jxz: 0.0015,
            s: 0.2589,
            b: 1.4224,
            c: 0.3302,
            s_prop: 0.0314,
            k_motor: 20.0,
            k_t_p: 0.0,
            k_omega: 0.0,
            c_prop: 1.0,
            e: 0.9,
            rho: 1.2682,
            c_l_0: 0.09167,
            c_d_0: 0.01631,
            c_m_0: -0.02338,
            c_l_alpha: 3.5016,
            c_d_alpha: 0.2108,
            c_m_alpha: -0.5675,
            c_l_q: 2.8932,
            c_d_q: 0.0,
            c_m_q: -1.3990,
            c_l_delta_e: 0.2724,
            c_d_delta_e: 0.3045,
            c_m_delta_e: -0.3254,
            m_blend: 50.0,
            alpha0: 0.4712,
            epsilon: 0.1592,
            c_d_p: 0.0254,
            c_y_0: 0.0,
            c_ell_0: 0.0,
            c_n_0: 0.0,
            c_y_beta: -0.07359,
            c_ell_beta: -0.02854,
            c_n_beta: 0.004, // see the top of this file: table E.1 prints +-0.00040
            c_y_p: 0.0,
            c_ell_p: -0.3209,
            c_n_p: -0.01297,
            c_y_r: 0.0,
            c_ell_r: 0.03066,
            c_n_r: -0.00434,
            c_y_delta_a: 0.0,
            c_ell_delta_a: 0.1682,
            c_n_delta_a: -0.00328,
            elevator_drag: ElevatorDrag::Even,
        }
    }

    /// Aspect ratio AR = b^2 / S.
    pub fn aspect_ratio(&self) -> f64 {
        self.b * self.b / self.s
    }

    /// Gamma_1..Gamma_8 of eq. 3.13.
    pub fn gammas(&self) -> InertiaGammas {
        let (jx, jy, jz, jxz) = (self.jx, self.jy, self.jz, self.jxz);
        let g = jx * jz - jxz * jxz; // Gamma = J_x J_z - J_xz^2
        InertiaGammas {
            g,
            g1: jxz * (jx - jy + jz) / g,
            g2: (jz * (jz - jy) + jxz * jxz) / g,
            g3: jz / g,
            g4: jxz / g,
            g5: (jz - jx) / jy,
            g6: jxz / jy,
            g7: ((jx - jy) * jx + jxz * jxz) / g,
            g8: jx / g,
        }
    }

    /// Roll-moment combinations C_p_* = Gamma_3 C_ell_* + Gamma_4 C_n_* (eq. 5.x, used by the
    /// roll transfer function of section 5.4).
    pub fn c_p_p(&self) -> f64 {
        let g = self.gammas();
        g.g3 * self.c_ell_p + g.g4 * self.c_n_p
    }
    pub fn c_p_delta_a(&self) -> f64 {
        let g = self.gammas();
        g.g3 * self.c_ell_delta_a + g.g4 * self.c_n_delta_a
    }
}
