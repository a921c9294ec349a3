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
    let (sp, cp) = vector_math::seen::sin_cos(att.phi);
    let (st, ct) = vector_math::seen::sin_cos(att.theta);
    mass * GRAVITY * Vector3::new(-st, ct * sp, ct * cp)
}

/// What the aerodynamics derives from the airframe's constants, once per aircraft instead of at
/// every evaluation (`SixDofAircraft` keeps it next to its airframe).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct AeroConstants {
    /// exp(-M alpha0): eq. 4.10's two exponentials as exp(M alpha) times and over it (a normal
    /// number for M alpha0 < 708; the Zagi's M alpha0 is 23.6).
    pub blend_scale: f64,
    /// pi e AR, eq. 4.11's induced-drag divisor.
    pub pi_e_ar: f64,
}

impl AeroConstants {
    pub fn of(a: &Airframe) -> Self {
        AeroConstants { blend_scale: (-a.m_blend * a.alpha0).exp(), pi_e_ar: PI * a.e * a.aspect_ratio() }
    }
}

/// Blending function sigma(alpha) of eq. 4.10 (1 beyond +-alpha0, 0 near zero).
pub fn blending(a: &Airframe, alpha: f64) -> f64 {
    blending_with(a, &AeroConstants::of(a), alpha)
}

/// Eq. 4.10 with one exponential: its e1 = exp(-M (alpha - alpha0)) and e2 = exp(M (alpha +
/// alpha0)) have the constant product e1 e2 = exp(2 M alpha0), and since (1 + e1)(1 + e2) - e1 e2
/// = 1 + e1 + e2, sigma = 1 - 1 / ((1 + 1/e1)(1 + 1/e2)), where 1/e1 = E k and 1/e2 = k / E with
/// E = exp(M alpha) and k = exp(-M alpha0). The exponent is clamped so that E and 1/E stay
/// finite; where E k or k / E overflows anyway, 1 / inf = 0 gives sigma = 1, its limit.
fn blending_with(a: &Airframe, k: &AeroConstants, alpha: f64) -> f64 {
    let e = (a.m_blend * alpha).clamp(-700.0, 700.0).exp();
    let scale = k.blend_scale;
    1.0 - 1.0 / ((1.0 + e * scale) * (1.0 + scale / e))
}

/// C_L(alpha) = (1 - sigma) (C_L0 + C_L_alpha alpha) + sigma 2 sign(alpha) sin^2 alpha cos alpha (eq. 4.9).
pub fn lift_coefficient(a: &Airframe, alpha: f64) -> f64 {
    lift_coefficient_with(a, &AeroConstants::of(a), alpha, vector_math::seen::sin_cos(alpha))
}

/// [`lift_coefficient`] given the constants and (sin alpha, cos alpha).
fn lift_coefficient_with(a: &Airframe, k: &AeroConstants, alpha: f64, (sin, cos): (f64, f64)) -> f64 {
    let sigma = blending_with(a, k, alpha);
    let linear = a.c_l_0 + a.c_l_alpha * alpha;
    // 2 sign(alpha): copysign is exact, as 2 signum(alpha) is (both +-2; NaN alpha makes sin NaN).
    let flat_plate = 2.0_f64.copysign(alpha) * (sin * sin) * cos;
    (1.0 - sigma) * linear + sigma * flat_plate
}

/// C_D(alpha) = C_D_p + (C_L0 + C_L_alpha alpha)^2 / (pi e AR) (eq. 4.11).
pub fn drag_coefficient(a: &Airframe, alpha: f64) -> f64 {
    drag_coefficient_with(a, &AeroConstants::of(a), alpha)
}

fn drag_coefficient_with(a: &Airframe, k: &AeroConstants, alpha: f64) -> f64 {
    let linear = a.c_l_0 + a.c_l_alpha * alpha;
    a.c_d_p + linear * linear / k.pi_e_ar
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
    forces_moments_in(a, &AeroConstants::of(a), on, x, &x.frame(), air, d)
}

/// [`forces_moments`] with the airframe's `AeroConstants` and the state's own `frame` (gravity
/// from its sines and cosines: the same numbers as `gravity_force`).
#[allow(clippy::too_many_arguments)] // the airframe and its constants, switches, state, frame, air, deflections
#[inline(always)] // into the 6-DOF's derivative_in
pub fn forces_moments_in(
    a: &Airframe,
    k: &AeroConstants,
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
        let (sa, ca) = vector_math::seen::sin_cos(alpha);
        let lift =
            qbar_s * (lift_coefficient_with(a, k, alpha, (sa, ca)) + a.c_l_q * ct * q + a.c_l_delta_e * d.elevator);
        let drag = qbar_s * (drag_coefficient_with(a, k, alpha) + a.c_d_q * ct * q + elevator_drag(a, d.elevator));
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
    use crate::model::aircraft::six_dof::rigid_body::EulerAngles;

    const EPS: f64 = f64::EPSILON;

    /// The Zagi with every coefficient the Zagi has at zero (C_D_q, C_Y_0, C_ell_0, C_n_0,
    /// C_Y_p, C_Y_r, C_Y_delta_a, the propeller torque k_T_p, k_Omega) made non-zero and
    /// C_prop != 1, so that each term of eqs. 4.18-4.19 is seen on its own. The values are made
    /// up (of the book's magnitudes), not an aircraft.
    fn generic() -> Airframe {
        Airframe {
            c_d_q: 0.11,
            c_y_0: 0.013,
            c_ell_0: -0.0071,
            c_n_0: 0.0053,
            c_y_p: 0.057,
            c_y_r: -0.083,
            c_y_delta_a: 0.031,
            k_t_p: 0.0011,
            k_omega: 37.0,
            c_prop: 0.8,
            elevator_drag: ElevatorDrag::Signed,
            ..Airframe::zagi()
        }
    }

    /// Air data of airspeed `va`, angle of attack `alpha` and sideslip `beta` (eq. 2.7's V_a^b).
    fn air(va: f64, alpha: f64, beta: f64) -> AirData {
        let relative = va * Vector3::new(alpha.cos() * beta.cos(), beta.sin(), alpha.sin() * beta.cos());
        AirData { relative, airspeed: va, alpha, beta }
    }

    fn body(attitude: EulerAngles, rates: Vector3<f64>) -> RigidBodyState {
        RigidBodyState { position: Vector3::new(5.0, -7.0, -100.0), velocity: Vector3::zeros(), attitude, rates }
    }

    const ONLY_GRAVITY: ForceSwitches = ForceSwitches { gravity: true, aerodynamics: false, propulsion: false };
    const ONLY_AERODYNAMICS: ForceSwitches = ForceSwitches { gravity: false, aerodynamics: true, propulsion: false };
    const ONLY_PROPULSION: ForceSwitches = ForceSwitches { gravity: false, aerodynamics: false, propulsion: true };

    /// Gravity (section 4.1) is m g straight down: rotated back to NED, R_b^v f_g = (0, 0, m g).
    /// `forces_moments` with gravity alone gives `gravity_force`'s numbers, bit for bit (its
    /// documented promise), and no moment. Tolerance of the rotation: each NED component is a
    /// 3-term dot product of rotation entries (products of up to three sines and cosines, 3 eps
    /// relative) with the gravity components (2 eps), plus the sum (2 eps), and the computed sines
    /// and cosines satisfy s^2 + c^2 = 1 only to 2 eps: at most ~10 eps m g = 1.7e-14 N; 1e-13 N.
    #[test]
    fn gravity_points_down_with_magnitude_m_g() {
        let a = generic();
        let mg = a.mass * GRAVITY;
        for attitude in [
            EulerAngles { phi: 0.0, theta: 0.0, psi: 0.0 },
            EulerAngles { phi: 0.4, theta: -0.3, psi: 1.2 },
            EulerAngles { phi: -2.5, theta: 1.1, psi: -0.7 },
        ] {
            let x = body(attitude, Vector3::new(0.3, -0.2, 0.1));
            let f = gravity_force(a.mass, &attitude);
            let down = x.body_to_ned() * f;
            assert!((down - Vector3::new(0.0, 0.0, mg)).norm() < 1e-13, "{attitude:?}: {down}");
            let fm = forces_moments(&a, ONLY_GRAVITY, &x, &air(12.0, 0.2, 0.1), &Deflections::default());
            assert_eq!(fm, ForcesMoments { force: f, moment: Vector3::zeros() }, "{attitude:?}");
        }
    }

    /// The propeller alone (section 4.3): thrust along the body x axis,
    /// T = 1/2 rho S_prop C_prop ((k_motor delta_t)^2 - V_a^2), and the propeller torque
    /// -k_T_p (k_Omega delta_t)^2 about it; nothing else. T vanishes where the propeller's exit
    /// speed k_motor delta_t equals the airspeed. The expected values are evaluated in another
    /// order (a difference of squares factored, k_Omega^2 delta_t^2): each side has about 6
    /// roundings, so they agree to 16 eps of the magnitude
    /// 1/2 rho S_prop C_prop ((k_motor delta_t)^2 + V_a^2) (the cancellation in the difference
    /// makes that the scale, not |T|), and the torque to 8 eps of itself.
    #[test]
    fn propulsion_is_thrust_along_x_and_the_propeller_torque() {
        for a in [generic(), Airframe::zagi()] {
            let x = body(EulerAngles { phi: 0.2, theta: 0.1, psi: 0.5 }, Vector3::new(0.3, -0.2, 0.1));
            for (va, throttle) in [(12.0, 0.9285), (0.0, 1.0), (15.0, 0.25), (10.0, 0.5)] {
                let fm = forces_moments(
                    &a,
                    ONLY_PROPULSION,
                    &x,
                    &air(va, 0.2, 0.1),
                    &Deflections { throttle, ..Default::default() },
                );
                let k = 0.5 * a.rho * a.s_prop * a.c_prop;
                let exit = a.k_motor * throttle;
                let thrust = k * (exit - va) * (exit + va);
                let scale = k * (exit * exit + va * va);
                let torque = -a.k_t_p * a.k_omega * a.k_omega * throttle * throttle;
                let case = format!("{:?}, V_a {va}, delta_t {throttle}: {fm:?}", a.elevator_drag);
                assert!((fm.force.x - thrust).abs() <= 16.0 * EPS * scale, "{case}, T {thrust}");
                assert!((fm.moment.x - torque).abs() <= 8.0 * EPS * torque.abs(), "{case}, torque {torque}");
                assert_eq!((fm.force.y, fm.force.z, fm.moment.y, fm.moment.z), (0.0, 0.0, 0.0, 0.0), "{case}");
            }
            // k_motor delta_t = V_a (10 m/s = 20 m/s x 0.5): no thrust, exactly (x^2 - x^2).
            let fm = forces_moments(
                &a,
                ONLY_PROPULSION,
                &x,
                &air(10.0, 0.2, 0.1),
                &Deflections { throttle: 0.5, ..Default::default() },
            );
            assert_eq!(fm.force.x, 0.0);
        }
    }

    /// The three groups add up (eqs. 4.18-4.19 are a sum), and a group switched off contributes
    /// nothing, whatever the airspeed: with the aerodynamics off the forces are gravity plus
    /// propulsion, exactly (the same additions in the same order); with it on, the total is the
    /// sum of the three groups alone to the rounding of two additions per component (4 eps of the
    /// sum of the magnitudes).
    #[test]
    fn the_force_groups_add_up_and_switch_off() {
        let a = generic();
        let x = body(EulerAngles { phi: 0.2, theta: 0.1, psi: 0.5 }, Vector3::new(0.3, -0.2, 0.1));
        let ad = air(12.0, 0.15, 0.05);
        let d = Deflections { elevator: -0.3, aileron: 0.05, throttle: 0.9 };
        let only = |on| forces_moments(&a, on, &x, &ad, &d);
        let (g, aero, prop) = (only(ONLY_GRAVITY), only(ONLY_AERODYNAMICS), only(ONLY_PROPULSION));
        assert!(aero.force.norm() > 1.0 && aero.moment.norm() > 0.01, "{aero:?}");
        let no_aero = only(ForceSwitches { aerodynamics: false, ..ForceSwitches::default() });
        assert_eq!(no_aero, ForcesMoments { force: g.force + prop.force, moment: g.moment + prop.moment });
        let all = only(ForceSwitches::default());
        let sum = |v: fn(&ForcesMoments) -> Vector3<f64>| (v(&g), v(&aero), v(&prop));
        for (name, (vg, va, vp), total) in
            [("force", sum(|f| f.force), all.force), ("moment", sum(|f| f.moment), all.moment)]
        {
            for i in 0..3 {
                let scale = vg[i].abs() + va[i].abs() + vp[i].abs();
                assert!((total[i] - (vg[i] + va[i] + vp[i])).abs() <= 4.0 * EPS * scale, "{name} {i}: {all:?}");
            }
        }
        // Below the 1e-6 m/s cut-off (here at rest in the air) there are no aerodynamic forces,
        // and no 0 / 0 from the rates' b / (2 V_a): exact zeros.
        let still = forces_moments(&a, ONLY_AERODYNAMICS, &x, &air(0.0, 0.0, 0.0), &d);
        assert_eq!(still, ForcesMoments { force: Vector3::zeros(), moment: Vector3::zeros() });
    }

    /// The aerodynamic forces and moments of section 4.2 are affine in beta, p, r, delta_a
    /// (lateral) and in q, delta_e and, for the pitching moment, alpha (longitudinal), with the
    /// book's dimensional stability derivatives (the aerodynamic parts of the coefficients of
    /// section 5.5's state-space models, before the division by m or J): dY/dbeta =
    /// qbar S C_Y_beta, dY/dp = rho V_a S b C_Y_p / 4
    /// (= qbar S C_Y_p b / (2 V_a)), ..., dm/dq = rho V_a S c^2 C_m_q / 4, and the intercepts
    /// qbar S C_Y_0, qbar S b C_ell_0, qbar S b C_n_0. Lift and drag are recovered from the body
    /// forces by rotating back to the stability frame (section 4.2: f_x = -D cos alpha +
    /// L sin alpha, f_z = -D sin alpha - L cos alpha), so dL/dq = rho V_a S c C_L_q / 4 and so on.
    ///
    /// Central differences of an affine function are its slope exactly, so only rounding is left.
    /// Each output is a sum of at most six products of at most six factors: its rounding error is
    /// at most ~12 eps of M = the sum of the magnitudes of its terms (the size of the output
    /// without cancellation, `magnitude` below; the stability-frame rotation adds 3 eps of
    /// |f_x| + |f_z|, inside the same bound). A slope from values at x +- h is then off by at most
    /// 2 x 12 eps M / (2 h), and the expected derivative by 6 eps of itself. The same for the
    /// intercepts with h -> 1/2 (a single evaluation).
    #[test]
    fn the_aerodynamics_has_the_books_stability_derivatives() {
        let a = generic();
        let (va, alpha0) = (13.0, 0.12);
        let qbar_s = 0.5 * a.rho * va * va * a.s;
        let (b, c) = (a.b, a.c);
        // The rate derivatives of table 5.1: rho V_a S L C / 4 with L = b or c.
        let rate = |l: f64| a.rho * va * a.s * l / 4.0;
        #[derive(Clone, Copy)]
        struct Point {
            alpha: f64,
            beta: f64,
            p: f64,
            q: f64,
            r: f64,
            de: f64,
            da: f64,
        }
        let p0 = Point { alpha: alpha0, beta: 0.07, p: 0.3, q: -0.2, r: 0.15, de: -0.25, da: 0.04 };
        // (Y, ell, n, L, D, m) at a point: lift and drag rotated back from the body axes.
        let eval = |pt: Point| {
            let x = body(EulerAngles { phi: 0.2, theta: 0.1, psi: 0.5 }, Vector3::new(pt.p, pt.q, pt.r));
            let d = Deflections { elevator: pt.de, aileron: pt.da, throttle: 0.9 };
            let fm = forces_moments(&a, ONLY_AERODYNAMICS, &x, &air(va, pt.alpha, pt.beta), &d);
            let (sa, ca) = pt.alpha.sin_cos();
            let (fx, fz) = (fm.force.x, fm.force.z);
            [
                fm.force.y,
                fm.moment.x,
                fm.moment.y,
                fm.moment.z,
                fx * sa - fz * ca,
                -fx * ca - fz * sa,
                fx.abs() + fz.abs(),
            ]
        };
        let (bt, ct) = (b / (2.0 * va), c / (2.0 * va));
        // The magnitude M of each output at a point: qbar S L times the sum of |coefficient x
        // variable| (C_L and C_D at alpha as a whole: the blend and the quadratic are 2-3 terms).
        let magnitude = |pt: Point| {
            let lat = |c0: f64, cb: f64, cp: f64, cr: f64, cda: f64| {
                c0.abs() + (cb * pt.beta).abs() + (cp * bt * pt.p).abs() + (cr * bt * pt.r).abs() + (cda * pt.da).abs()
            };
            let lift =
                lift_coefficient(&a, pt.alpha).abs() + (a.c_l_q * ct * pt.q).abs() + (a.c_l_delta_e * pt.de).abs();
            let drag =
                drag_coefficient(&a, pt.alpha).abs() + (a.c_d_q * ct * pt.q).abs() + (a.c_d_delta_e * pt.de).abs();
            let pitch = a.c_m_0.abs()
                + (a.c_m_alpha * pt.alpha).abs()
                + (a.c_m_q * ct * pt.q).abs()
                + (a.c_m_delta_e * pt.de).abs();
            [
                qbar_s * lat(a.c_y_0, a.c_y_beta, a.c_y_p, a.c_y_r, a.c_y_delta_a),
                qbar_s * b * lat(a.c_ell_0, a.c_ell_beta, a.c_ell_p, a.c_ell_r, a.c_ell_delta_a),
                qbar_s * c * pitch,
                qbar_s * b * lat(a.c_n_0, a.c_n_beta, a.c_n_p, a.c_n_r, a.c_n_delta_a),
                qbar_s * (lift + drag),
                qbar_s * (lift + drag),
            ]
        };
        // L and D carry the rotation's rounding too: 3 eps of |f_x| + |f_z| (eval's last entry).
        let rotated = |i: usize, fxz: f64| if i >= 4 { fxz } else { 0.0 };
        const NAMES: [&str; 6] = ["Y", "ell", "m", "n", "L", "D"];
        let check = |what: &str, i: usize, got: f64, want: f64, m: f64, h: f64| {
            let tol = 24.0 * EPS * m / (2.0 * h) + 6.0 * EPS * want.abs();
            assert!((got - want).abs() <= tol, "{} {what}: {got} vs {want} (tolerance {tol:.1e})", NAMES[i]);
            assert!(want != 0.0, "{} {what}: a zero derivative tests nothing", NAMES[i]);
        };
        // One variable at a time: the outputs it enters, with their slopes.
        // (variable, how to step it, the step h, the outputs it enters with their slopes)
        type Slope = (&'static str, fn(&mut Point, f64), f64, Vec<(usize, f64)>);
        let slopes: [Slope; 7] = [
            (
                "beta",
                |pt, v| pt.beta += v,
                0.05,
                vec![(0, qbar_s * a.c_y_beta), (1, qbar_s * b * a.c_ell_beta), (3, qbar_s * b * a.c_n_beta)],
            ),
            (
                "p",
                |pt, v| pt.p += v,
                0.2,
                vec![(0, rate(b) * a.c_y_p), (1, rate(b) * b * a.c_ell_p), (3, rate(b) * b * a.c_n_p)],
            ),
            (
                "r",
                |pt, v| pt.r += v,
                0.2,
                vec![(0, rate(b) * a.c_y_r), (1, rate(b) * b * a.c_ell_r), (3, rate(b) * b * a.c_n_r)],
            ),
            (
                "delta_a",
                |pt, v| pt.da += v,
                0.02,
                vec![(0, qbar_s * a.c_y_delta_a), (1, qbar_s * b * a.c_ell_delta_a), (3, qbar_s * b * a.c_n_delta_a)],
            ),
            (
                "q",
                |pt, v| pt.q += v,
                0.1,
                vec![(4, rate(c) * a.c_l_q), (5, rate(c) * a.c_d_q), (2, rate(c) * c * a.c_m_q)],
            ),
            (
                "delta_e",
                |pt, v| pt.de += v,
                0.05,
                vec![(4, qbar_s * a.c_l_delta_e), (5, qbar_s * a.c_d_delta_e), (2, qbar_s * c * a.c_m_delta_e)],
            ),
            ("alpha", |pt, v| pt.alpha += v, 0.01, vec![(2, qbar_s * c * a.c_m_alpha)]),
        ];
        for (var, set, h, outputs) in slopes {
            let (mut lo, mut hi) = (p0, p0);
            set(&mut lo, -h);
            set(&mut hi, h);
            let (f_lo, f_hi) = (eval(lo), eval(hi));
            let (m_lo, m_hi) = (magnitude(lo), magnitude(hi));
            for (i, want) in outputs {
                let m = m_lo[i].max(m_hi[i]) + rotated(i, f_lo[6].max(f_hi[6]));
                check(&format!("d/d{var}"), i, (f_hi[i] - f_lo[i]) / (2.0 * h), want, m, h);
            }
        }
        // The intercepts: with beta = p = r = delta_a = 0 the lateral outputs are the C_*_0 terms,
        // with q = delta_e = 0 lift, drag and pitching moment are C_L(alpha), C_D(alpha) and
        // C_m_0 + C_m_alpha alpha (eqs. 4.9-4.11).
        let zero = Point { beta: 0.0, p: 0.0, q: 0.0, r: 0.0, de: 0.0, da: 0.0, ..p0 };
        let (f0, m0) = (eval(zero), magnitude(zero));
        for (i, want) in [
            (0, qbar_s * a.c_y_0),
            (1, qbar_s * b * a.c_ell_0),
            (3, qbar_s * b * a.c_n_0),
            (4, qbar_s * lift_coefficient(&a, alpha0)),
            (5, qbar_s * drag_coefficient(&a, alpha0)),
            (2, qbar_s * c * (a.c_m_0 + a.c_m_alpha * alpha0)),
        ] {
            check("at zero", i, f0[i], want, m0[i] + rotated(i, f0[6]), 0.5);
        }
    }

    /// Eq. 4.10 is a product of two logistic steps: since (1 + e1)(1 + e2) - e1 e2 = 1 + e1 + e2,
    /// sigma = 1 - s_1 s_2 with s_1 = e1 / (1 + e1) = 1 / (1 + exp(M (alpha - alpha0))) (1 below
    /// +alpha0, 0 above) and s_2 = e2 / (1 + e2) = 1 / (1 + exp(-M (alpha + alpha0))) (0 below
    /// -alpha0, 1 above): the stall blend is 0 between the two stall angles and 1 outside. Checked
    /// for the Zagi's steep blend and for gentle ones (M alpha0 of order 1, where the 1 in the
    /// numerator is not negligible against e1 e2). Tolerance (u = eps / 2): `blending` forms
    /// exp(M (alpha - alpha0)) as exp(M alpha) exp(-M alpha0), whose exponents are rounded to
    /// u |M alpha| and u M alpha0, plus two exps and a product: a relative error of
    /// u (|M alpha| + M alpha0 + 3). The logistic s moves by s (1 - s) times a relative change of
    /// its exponential, s (1 - s) <= 1/4 and s (1 - s) |x| <= 0.23 at x = M (alpha - alpha0), and
    /// |M alpha| <= M alpha0 + |x|: at most u ((2 M alpha0 + 3) / 4 + 0.23), 6.5 eps for the Zagi's
    /// M alpha0 = 23.6. Only one step is in transition at a time (their centres are 2 M alpha0
    /// apart; for the gentle blends the bound is below 2 eps anyway). The test's form rounds only
    /// M (alpha - alpha0) (s (1 - s) |x| u: 0.23 eps), and each form adds four roundings of
    /// numbers of at most 2 (4 eps): below 11 eps, so 16 eps.
    #[test]
    fn blending_is_one_minus_two_logistic_steps() {
        for (m_blend, alpha0) in [(50.0, 0.4712), (2.0, 0.3), (8.0, 0.25)] {
            let a = Airframe { m_blend, alpha0, ..Airframe::zagi() };
            for k in -30..=30 {
                let alpha = k as f64 * 0.05;
                let s1 = 1.0 / (1.0 + (m_blend * (alpha - alpha0)).exp());
                let s2 = 1.0 / (1.0 + (-m_blend * (alpha + alpha0)).exp());
                let sigma = blending(&a, alpha);
                assert!(
                    (sigma - (1.0 - s1 * s2)).abs() <= 16.0 * EPS,
                    "M {m_blend}, alpha0 {alpha0}, alpha {alpha}: {sigma}"
                );
            }
        }
    }

    /// Far beyond stall, at the largest angle of attack atan2 gives and at ones the exponent's
    /// clamp cuts (a state gone wild), the one-exponential form stays finite and is 1 (sigma's
    /// limit) to the rounding of 1 - 1 / (1 + E k)(1 + k / E), whose product is at least
    /// exp(M pi - M alpha0) = 1e58 here: sigma is 1 to within an ulp of 1; NaN stays NaN.
    #[test]
    fn blending_is_one_far_beyond_stall_and_finite_at_any_angle() {
        let a = Airframe::zagi();
        for alpha in [PI, 1e3, 1e300, f64::INFINITY] {
            for alpha in [alpha, -alpha] {
                let sigma = blending(&a, alpha);
                assert!((sigma - 1.0).abs() <= EPS, "alpha {alpha}: sigma {sigma}");
            }
        }
        assert!(blending(&a, f64::NAN).is_nan());
    }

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
