//! The 12-state rigid body (Beard & McLain ch. 3, eqs. 3.14-3.17): NED position, body-frame
//! velocity (u, v, w) over the ground, Euler angles (phi, theta, psi) and body rates (p, q, r).

use super::airframe::{Airframe, InertiaGammas};
use crate::model::integrator::StateVector;
use crate::model::lanes::F64x4;
use crate::model::vector_math;
use nalgebra::{Matrix3, Rotation3, Vector3};
use serde::{Deserialize, Serialize};

/// Roll, pitch and yaw (rad), the 3-2-1 Euler angles of section 2.2.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct EulerAngles {
    pub phi: f64,
    pub theta: f64,
    pub psi: f64,
}

/// The rigid-body state of eq. 3.14-3.17.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RigidBodyState {
    /// (p_n, p_e, p_d) in the inertial NED frame (m).
    pub position: Vector3<f64>,
    /// (u, v, w): inertial velocity expressed in the body frame (m/s).
    pub velocity: Vector3<f64>,
    pub attitude: EulerAngles,
    /// (p, q, r): body angular rates (rad/s).
    pub rates: Vector3<f64>,
}

impl StateVector for RigidBodyState {
    #[inline]
    fn add_scaled(&self, h: f64, r: &Self) -> Self {
        RigidBodyState {
            position: self.position + h * r.position,
            velocity: self.velocity + h * r.velocity,
            attitude: EulerAngles {
                phi: self.attitude.phi + h * r.attitude.phi,
                theta: self.attitude.theta + h * r.attitude.theta,
                psi: self.attitude.psi + h * r.attitude.psi,
            },
            rates: self.rates + h * r.rates,
        }
    }
}

/// Total force (body frame, N) and moment (l, m, n about the body axes, N m) on the body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForcesMoments {
    pub force: Vector3<f64>,
    pub moment: Vector3<f64>,
}

/// Mass properties the equations of motion need.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MassProperties {
    pub mass: f64,
    pub jy: f64,
    pub gammas: InertiaGammas,
    /// The inertia matrix J (eq. 3.12 form) as (J_x, J_y, J_z, J_xz), for the invariants.
    pub jx: f64,
    pub jz: f64,
    pub jxz: f64,
}

impl MassProperties {
    pub fn of(a: &Airframe) -> Self {
        MassProperties { mass: a.mass, jy: a.jy, gammas: a.gammas(), jx: a.jx, jz: a.jz, jxz: a.jxz }
    }

    /// J = [[J_x, 0, -J_xz], [0, J_y, 0], [-J_xz, 0, J_z]] (the book's symmetric-airframe J).
    pub fn inertia(&self) -> Matrix3<f64> {
        Matrix3::new(
            self.jx, 0.0, -self.jxz, //
            0.0, self.jy, 0.0, //
            -self.jxz, 0.0, self.jz,
        )
    }
}

/// The attitude's sines and cosines, the body-to-NED rotation, the NED velocity and the course
/// and groundspeed of one state, computed once for everything an evaluation derives from them
/// (air data, gravity, the kinematic equations, the guidance and the course loop): three
/// sine/cosine pairs and one arctangent per evaluation instead of some per use. The same
/// numbers, bit for bit, as computing them at each use.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    pub sin_phi: f64,
    pub cos_phi: f64,
    pub sin_theta: f64,
    pub cos_theta: f64,
    /// R_b^v: body to vehicle (NED), R = R_z(psi) R_y(theta) R_x(phi) (eq. 2.4 transposed).
    pub rotation: Rotation3<f64>,
    /// (p_n', p_e', p_d') = R_b^v (u, v, w) (eq. 3.14).
    pub ned_velocity: Vector3<f64>,
    /// Course over ground chi = atan2(p_e', p_n') (rad).
    pub course: f64,
    /// Horizontal groundspeed V_g = |(p_n', p_e')| (m/s).
    pub groundspeed: f64,
}

impl Default for Frame {
    /// Level attitude (phi = theta = psi = 0) and no velocity: a placeholder for a buffer.
    fn default() -> Self {
        Frame {
            sin_phi: 0.0,
            cos_phi: 1.0,
            sin_theta: 0.0,
            cos_theta: 1.0,
            rotation: Rotation3::identity(),
            ned_velocity: Vector3::zeros(),
            course: 0.0,
            groundspeed: 0.0,
        }
    }
}

impl Frame {
    /// Course over ground chi = atan2(p_e', p_n') and horizontal groundspeed.
    pub fn course_and_groundspeed(&self) -> (f64, f64) {
        (self.course, self.groundspeed)
    }
}

impl RigidBodyState {
    /// The state's [`Frame`]; the rotation matrix is nalgebra's `Rotation3::from_euler_angles`
    /// (the same products in the same order).
    #[inline(always)] // into the stage's AVX2 half (formation/isa.rs), where its lanes are one register
    pub fn frame(&self) -> Frame {
        // The three angles' sines and cosines in one call, one lane each (the same bits as three).
        let a = &self.attitude;
        let (s, c) = vector_math::seen::sin_cos(F64x4([a.phi, a.theta, a.psi, 0.0]));
        let [(sr, cr), (sp, cp), (sy, cy)] = [0, 1, 2].map(|k| (s.lane(k), c.lane(k)));
        let rotation = Rotation3::from_matrix_unchecked(Matrix3::new(
            cy * cp,
            cy * sp * sr - sy * cr,
            cy * sp * cr + sy * sr,
            sy * cp,
            sy * sp * sr + cy * cr,
            sy * sp * cr - cy * sr,
            -sp,
            cp * sr,
            cp * cr,
        ));
        let v = rotation * self.velocity;
        Frame {
            sin_phi: sr,
            cos_phi: cr,
            sin_theta: sp,
            cos_theta: cp,
            rotation,
            ned_velocity: v,
            course: vector_math::seen::atan2(v.y, v.x),
            groundspeed: (v.x * v.x + v.y * v.y).sqrt(),
        }
    }

    /// R_b^v: body to vehicle (NED) rotation, R = R_z(psi) R_y(theta) R_x(phi) (eq. 2.4 transposed).
    pub fn body_to_ned(&self) -> Rotation3<f64> {
        self.frame().rotation
    }

    /// Inertial velocity in NED: (p_n', p_e', p_d') = R_b^v (u, v, w) (eq. 3.14).
    pub fn ned_velocity(&self) -> Vector3<f64> {
        self.frame().ned_velocity
    }

    /// Altitude h = -p_d.
    pub fn altitude(&self) -> f64 {
        -self.position.z
    }

    /// Course over ground chi = atan2(p_e', p_n') and horizontal groundspeed.
    pub fn course_and_groundspeed(&self) -> (f64, f64) {
        self.frame().course_and_groundspeed()
    }

    /// Time derivative of the 12 states under `fm` (eqs. 3.14-3.17).
    pub fn derivative(&self, mp: &MassProperties, fm: &ForcesMoments) -> RigidBodyState {
        self.derivative_in(&self.frame(), mp, fm)
    }

    /// [`Self::derivative`] with the state's own `frame`.
    #[inline(always)] // into the 6-DOF's derivative_in
    pub fn derivative_in(&self, frame: &Frame, mp: &MassProperties, fm: &ForcesMoments) -> RigidBodyState {
        let (u, v, w) = (self.velocity.x, self.velocity.y, self.velocity.z);
        let (p, q, r) = (self.rates.x, self.rates.y, self.rates.z);
        let (fx, fy, fz) = (fm.force.x, fm.force.y, fm.force.z);
        let (l, m, n) = (fm.moment.x, fm.moment.y, fm.moment.z);
        let g = &mp.gammas;
        let (sp, cp) = (frame.sin_phi, frame.cos_phi);
        let (st, ct) = (frame.sin_theta, frame.cos_theta);
        let tt = st / ct;
        RigidBodyState {
            position: frame.ned_velocity, // eq. 3.14
            velocity: Vector3::new(
                r * v - q * w + fx / mp.mass, // eq. 3.15: u' = r v - q w + f_x / m
                p * w - r * u + fy / mp.mass, //           v' = p w - r u + f_y / m
                q * u - p * v + fz / mp.mass, //           w' = q u - p v + f_z / m
            ),
            attitude: EulerAngles {
                phi: p + q * sp * tt + r * cp * tt, // eq. 3.16
                theta: q * cp - r * sp,
                psi: (q * sp + r * cp) / ct,
            },
            rates: Vector3::new(
                g.g1 * p * q - g.g2 * q * r + g.g3 * l + g.g4 * n, // eq. 3.17
                g.g5 * p * r - g.g6 * (p * p - r * r) + m / mp.jy,
                g.g7 * p * q - g.g1 * q * r + g.g4 * l + g.g8 * n,
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::aircraft::six_dof::forces::gravity_force;
    use crate::model::integrator::rk4_step;

    fn body() -> (MassProperties, RigidBodyState) {
        let mp = MassProperties::of(&Airframe::zagi());
        let x = RigidBodyState {
            position: Vector3::new(10.0, -5.0, -100.0),
            velocity: Vector3::new(12.0, 1.0, -0.5),
            attitude: EulerAngles { phi: 0.1, theta: 0.05, psi: 0.3 },
            // Mostly about z, the axis of largest inertia, so the spin is stable and theta stays
            // far from the Euler-angle singularity at +-pi/2.
            rates: Vector3::new(0.2, 0.1, 1.5),
        };
        (mp, x)
    }

    fn kinetic_energy(mp: &MassProperties, x: &RigidBodyState) -> f64 {
        0.5 * mp.mass * x.velocity.norm_squared() + 0.5 * x.rates.dot(&(mp.inertia() * x.rates))
    }

    /// Angular momentum in the inertial frame, R_b^v J omega.
    fn angular_momentum(mp: &MassProperties, x: &RigidBodyState) -> Vector3<f64> {
        x.body_to_ned() * (mp.inertia() * x.rates)
    }

    const EPS: f64 = f64::EPSILON;

    /// |a| x |b| bounds |a x b| componentwise: (|a_y| |b_z| + |a_z| |b_y|, ...), the magnitude
    /// of the terms of each component of a cross product.
    fn cross_magnitude(a: &Vector3<f64>, b: &Vector3<f64>) -> Vector3<f64> {
        let (a, b) = (a.abs(), b.abs());
        Vector3::new(a.y * b.z + a.z * b.y, a.z * b.x + a.x * b.z, a.x * b.y + a.y * b.x)
    }

    /// Eqs. 3.14-3.17 are the component forms of the vector equations of section 3.3, which the
    /// test checks the derivative against at general states (no zero angle, rate or moment, every
    /// product of inertia term in play):
    /// - translation: m (dv/dt_b + omega x v) = f (eq. 3.15),
    /// - rotation: J domega/dt_b + omega x (J omega) = (l, m, n), with J of eq. 3.12 (eq. 3.17 is
    ///   this solved for domega/dt_b with the Gammas of eq. 3.13),
    /// - attitude kinematics: the body rates are the Euler-angle rates mapped through the
    ///   intermediate frames, p = phi' - sin theta psi', q = cos phi theta' + sin phi cos theta
    ///   psi', r = -sin phi theta' + cos phi cos theta psi' (section 3.2; eq. 3.16 is its inverse),
    /// - position: p' = R_b^v v (eq. 3.14), i.e. R_v^b p' = v.
    ///
    /// Tolerances: each residual is a sum of a handful of products whose factors carry a few
    /// roundings each (the Gammas 4-5, tan theta 2, the derivative's sums 3-4, the check's own
    /// 3-4): at most ~16 eps of the sum of the magnitudes of its terms (`scale`), so 32 eps of it.
    #[test]
    fn the_derivative_solves_the_vector_equations_of_motion() {
        let (mp, _) = body();
        let j = mp.inertia();
        for (attitude, velocity, rates, force, moment) in [
            (
                EulerAngles { phi: 0.3, theta: -0.4, psi: 2.2 },
                Vector3::new(12.0, 1.5, -0.8),
                Vector3::new(0.7, -0.4, 0.9),
                Vector3::new(3.0, -2.0, 15.0),
                Vector3::new(0.21, -0.13, 0.08),
            ),
            (
                EulerAngles { phi: -2.0, theta: 1.1, psi: -0.6 },
                Vector3::new(-3.0, 8.0, 2.5),
                Vector3::new(-1.3, 0.6, -0.2),
                Vector3::new(-7.0, 4.0, -1.0),
                Vector3::new(-0.05, 0.4, -0.3),
            ),
        ] {
            let x = RigidBodyState { position: Vector3::new(1.0, 2.0, -3.0), velocity, attitude, rates };
            let d = x.derivative(&mp, &ForcesMoments { force, moment });
            let case = format!("{attitude:?}, v {velocity}, omega {rates}: {d:?}");
            let check = |what: &str, residual: Vector3<f64>, scale: Vector3<f64>| {
                for i in 0..3 {
                    assert!(
                        residual[i].abs() <= 32.0 * EPS * scale[i],
                        "{what} {i}: {} vs {}; {case}",
                        residual[i],
                        scale[i]
                    );
                }
            };
            let m = mp.mass;
            check(
                "m (v' + omega x v) = f",
                m * (d.velocity + rates.cross(&velocity)) - force,
                m * (d.velocity.abs() + cross_magnitude(&rates, &velocity)) + force.abs(),
            );
            let j_abs = j.abs();
            check(
                "J omega' + omega x J omega = M",
                j * d.rates + rates.cross(&(j * rates)) - moment,
                j_abs * d.rates.abs() + cross_magnitude(&rates, &(j_abs * rates.abs())) + moment.abs(),
            );
            let (sp, cp) = attitude.phi.sin_cos();
            let (st, ct) = attitude.theta.sin_cos();
            let e = &d.attitude;
            let euler_to_body = Matrix3::new(1.0, 0.0, -st, 0.0, cp, sp * ct, 0.0, -sp, cp * ct);
            check(
                "omega = E (phi', theta', psi')",
                euler_to_body * Vector3::new(e.phi, e.theta, e.psi) - rates,
                euler_to_body.abs() * Vector3::new(e.phi, e.theta, e.psi).abs() + rates.abs(),
            );
            let to_body = x.body_to_ned().inverse();
            check(
                "R_v^b p' = v",
                to_body * d.position - velocity,
                to_body.matrix().abs() * d.position.abs() + velocity.abs(),
            );
        }
    }

    /// Course and groundspeed (section 2.3: chi = atan2(p_e', p_n'), V_g horizontal) of bodies
    /// whose NED velocity is known in closed form: wings level (phi = 0), the body velocity
    /// (u, v, w) has the horizontal part (u cos theta + w sin theta, v) in the yawed frame, so
    /// chi = psi + atan2(v, u cos theta + w sin theta) and V_g = its norm; flying along the body
    /// x axis at any roll, chi = psi and V_g = u cos theta. Tolerance: a handful of roundings
    /// of quantities of at most 13 m/s before atan2 and hypot (4 eps relative: 1e-14 rad and
    /// 1e-14 m/s with the 1-ulp functions).
    #[test]
    fn course_and_groundspeed_of_known_velocities() {
        for (attitude, velocity, chi, vg) in [
            (
                EulerAngles { phi: 0.0, theta: 0.2, psi: 0.5 },
                Vector3::new(12.0, 1.0, 0.5),
                0.5 + 1.0f64.atan2(12.0 * 0.2f64.cos() + 0.5 * 0.2f64.sin()),
                1.0f64.hypot(12.0 * 0.2f64.cos() + 0.5 * 0.2f64.sin()),
            ),
            (
                EulerAngles { phi: 0.0, theta: -0.3, psi: -2.0 },
                Vector3::new(9.0, -2.0, 1.5),
                -2.0 + (-2.0f64).atan2(9.0 * 0.3f64.cos() - 1.5 * 0.3f64.sin()),
                2.0f64.hypot(9.0 * 0.3f64.cos() - 1.5 * 0.3f64.sin()),
            ),
            (EulerAngles { phi: 0.7, theta: 0.25, psi: 2.5 }, Vector3::new(11.0, 0.0, 0.0), 2.5, 11.0 * 0.25f64.cos()),
        ] {
            let x = RigidBodyState { position: Vector3::zeros(), velocity, attitude, rates: Vector3::zeros() };
            for (course, groundspeed) in [x.course_and_groundspeed(), x.frame().course_and_groundspeed()] {
                assert!((course - chi).abs() < 1e-14, "{attitude:?} {velocity}: chi {course} vs {chi}");
                assert!((groundspeed - vg).abs() < 1e-14, "{attitude:?} {velocity}: V_g {groundspeed} vs {vg}");
            }
        }
    }

    /// Predicted RK4 error bound. The local error of RK4 on a rotation at rate w is the first
    /// neglected Taylor term, (w h)^5 / 120 relative, so after T / h steps the relative global
    /// error of any rotating quantity is at most T w (w h)^4 / 120 (energy errors are smaller
    /// still, O(h^6) per step). The body's fastest rotation is its spin |omega| (the Euler-angle
    /// rates are of the same size since theta stays small). That is a leading-order estimate for
    /// a linear rotation; the Euler-angle parametrisation (rates up to |omega| / cos theta) and the
    /// nutation add terms of the same order, so the tolerance is twice the estimate. Measured
    /// (h = 0.01 s, 100 s): inertial velocity 1.0x the estimate, angular momentum 0.15x, energy 0.03x.
    fn rk4_bound(omega: f64, h: f64, t: f64) -> f64 {
        2.0 * t * omega * (omega * h).powi(4) / 120.0
    }

    /// Torque- and force-free body: kinetic energy, inertial angular momentum and inertial
    /// velocity are conserved to the predicted RK4 error (here 1.3e-7 relative for 100 s at
    /// h = 0.01 s, |omega| = 1.52 rad/s), and the error falls ~16x when h is halved.
    #[test]
    fn free_body_conserves_energy_and_momentum() {
        let (mp, x0) = body();
        let zero = ForcesMoments { force: Vector3::zeros(), moment: Vector3::zeros() };
        let run = |h: f64, t: f64| {
            let mut x = x0;
            for _ in 0..(t / h).round() as usize {
                x = rk4_step(&x, h, |s| s.derivative(&mp, &zero));
            }
            x
        };
        let (h, t) = (0.01, 100.0);
        let bound = rk4_bound(x0.rates.norm(), h, t);
        let errors = |x: &RigidBodyState| {
            let de = (kinetic_energy(&mp, x) / kinetic_energy(&mp, &x0) - 1.0).abs();
            let h0 = angular_momentum(&mp, &x0);
            let dh = (angular_momentum(&mp, x) - h0).norm() / h0.norm();
            let v0 = x0.ned_velocity();
            let dv = (x.ned_velocity() - v0).norm() / v0.norm();
            (de, dh, dv)
        };
        let x = run(h, t);
        let (de, dh, dv) = errors(&x);
        eprintln!("free body: bound {bound:.2e}, dE {de:.2e}, dH {dh:.2e}, dV {dv:.2e}");
        assert!(de < bound && dh < bound && dv < bound, "{de} {dh} {dv} {bound}");
        // The drift is the integrator's, not a modelling error: a halved step shrinks it.
        let (_, dh2, _) = errors(&run(h / 2.0, t));
        assert!(dh2 < dh / 8.0, "dH {dh} -> {dh2} when h is halved");
        // And the body really does move: it translates at constant inertial velocity.
        let expected = x0.position + t * x0.ned_velocity();
        assert!((x.position - expected).norm() < bound * expected.norm());
    }

    /// Gravity alone: a body released without rotation falls as p_d = p_d0 + w0 t + g t^2 / 2
    /// (a quadratic, which RK4 integrates exactly: only rounding remains, we allow 1e-9 m);
    /// a spinning, translating body conserves kinetic + potential energy to the RK4 bound.
    #[test]
    fn gravity_alone_falls_as_g_and_conserves_energy() {
        let (mp, spin) = body();
        let still = RigidBodyState {
            attitude: EulerAngles::default(),
            rates: Vector3::zeros(),
            velocity: Vector3::new(3.0, 0.0, -2.0),
            ..spin
        };
        let gravity =
            |x: &RigidBodyState| ForcesMoments { force: gravity_force(mp.mass, &x.attitude), moment: Vector3::zeros() };
        let (h, t): (f64, f64) = (0.01, 20.0);
        let steps = (t / h).round() as usize;
        let mut x = still;
        for _ in 0..steps {
            x = rk4_step(&x, h, |s| s.derivative(&mp, &gravity(s)));
        }
        let g = crate::model::aircraft::kinematic::GRAVITY;
        let pd = still.position.z + still.velocity.z * t + 0.5 * g * t * t;
        assert!((x.position.z - pd).abs() < 1e-9, "{} vs {pd}", x.position.z);
        assert!((x.position.x - (still.position.x + 3.0 * t)).abs() < 1e-9);

        let energy = |x: &RigidBodyState| kinetic_energy(&mp, x) - mp.mass * g * x.position.z;
        let mut x = spin;
        for _ in 0..steps {
            x = rk4_step(&x, h, |s| s.derivative(&mp, &gravity(s)));
        }
        let de = (energy(&x) / energy(&spin) - 1.0).abs();
        let bound = rk4_bound(spin.rates.norm(), h, t);
        eprintln!("gravity: bound {bound:.2e}, dE {de:.2e}");
        assert!(de < bound, "{de} vs {bound}");
    }
}
