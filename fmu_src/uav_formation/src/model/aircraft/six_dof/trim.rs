//! Wings-level, constant-altitude trim (Beard & McLain ch. 5, section 5.3): the angle of attack,
//! sideslip, elevator, aileron and throttle for which the body accelerations vanish at airspeed
//! V_a* (flight-path angle gamma* = 0, turn radius infinite), solved numerically by Gauss-Newton.

use super::air_data::AirData;
use super::airframe::Airframe;
use super::forces::{Deflections, ForceSwitches, forces_moments};
use super::rigid_body::{EulerAngles, MassProperties, RigidBodyState};
use nalgebra::{SMatrix, SVector, Vector3};
use serde::{Deserialize, Serialize};

/// A trimmed flight condition.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Trim {
    pub airspeed: f64,
    /// alpha* and beta* (rad).
    pub alpha: f64,
    pub beta: f64,
    /// theta* = alpha* (level, wings level, gamma* = 0).
    pub theta: f64,
    pub deflections: Deflections,
    /// Norm of the body accelerations (u', v', w', p', q', r') left at the solution.
    pub residual: f64,
}

/// Unknowns z = (alpha, beta, delta_e, delta_a, delta_t).
type Unknowns = SVector<f64, 5>;
/// Residuals (u', v', w', p', q', r').
type Residuals = SVector<f64, 6>;

/// The body state of wings-level level flight at airspeed `va` with attitude from `z`, heading
/// `psi` and position `position`, in the steady wind `wind_ned` (NED).
pub fn level_state(
    va: f64,
    alpha: f64,
    beta: f64,
    psi: f64,
    position: Vector3<f64>,
    wind_ned: &Vector3<f64>,
) -> RigidBodyState {
    let mut x = RigidBodyState {
        position,
        velocity: Vector3::zeros(),
        // phi* = 0; theta* = alpha* makes the air-relative climb rate
        // V_a cos beta sin(theta - alpha) zero (section 5.3, gamma* = 0).
        attitude: EulerAngles { phi: 0.0, theta: alpha, psi },
        rates: Vector3::zeros(),
    };
    // Air-relative velocity (eq. 2.7 inverted): V_a (cos a cos b, sin b, sin a cos b).
    let relative = va * Vector3::new(alpha.cos() * beta.cos(), beta.sin(), alpha.sin() * beta.cos());
    x.velocity = relative + x.body_to_ned().inverse() * wind_ned;
    x
}

fn unpack(z: &Unknowns) -> Deflections {
    Deflections { elevator: z[2], aileron: z[3], throttle: z[4] }
}

fn residuals(a: &Airframe, mp: &MassProperties, va: f64, z: &Unknowns) -> Residuals {
    let wind = Vector3::zeros(); // trim is air-relative: a steady wind does not change it
    let x = level_state(va, z[0], z[1], 0.0, Vector3::zeros(), &wind);
    let air = AirData::new(&x, &wind, &Vector3::zeros());
    let fm = forces_moments(a, ForceSwitches::default(), &x, &air, &unpack(z));
    let dx = x.derivative(mp, &fm);
    Residuals::new(dx.velocity.x, dx.velocity.y, dx.velocity.z, dx.rates.x, dx.rates.y, dx.rates.z)
}

/// Why an airframe cannot be trimmed at an airspeed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TrimError {
    #[error("trim at V_a = {va} m/s: {reason}")]
    Singular { va: f64, reason: String },
    #[error(
        "no wings-level trim at V_a = {va} m/s below stall with throttle in [0, 1] (best: alpha = {alpha:.3} rad, throttle = {throttle:.3}, residual {residual:.1e})"
    )]
    NoTrim { va: f64, alpha: f64, throttle: f64, residual: f64 },
}

/// Solves the trim at airspeed `va`. Gauss-Newton on the 6 accelerations in the 5 unknowns (the
/// system is consistent: the airframe is symmetric, so beta* = delta_a* = 0 and the longitudinal
/// equations fix alpha*, delta_e*, delta_t*). Central-difference Jacobian; stops when the
/// residual is below 1e-13 m/s^2 or stalls. Fails if no trim exists (e.g. thrust too weak).
/// Stops with `NoTrim` on a non-finite residual or Jacobian (an airspeed whose forces overflow).
pub fn trim(a: &Airframe, va: f64) -> Result<Trim, TrimError> {
    let mp = MassProperties::of(a);
    let mut z = Unknowns::new(0.1, 0.0, -0.2, 0.0, 0.7);
    let mut r = residuals(a, &mp, va, &z);
    for _ in 0..100 {
        if r.norm() < 1e-13 {
            break;
        }
        let mut jac = SMatrix::<f64, 6, 5>::zeros();
        for k in 0..5 {
            let mut dz = Unknowns::zeros();
            dz[k] = 1e-6;
            let col = (residuals(a, &mp, va, &(z + dz)) - residuals(a, &mp, va, &(z - dz))) / 2e-6;
            jac.set_column(k, &col);
        }
        if !jac.iter().chain(r.iter()).all(|v| v.is_finite()) {
            // nalgebra's SVD has no iteration limit and never converges on a NaN: an airspeed
            // whose equations overflow (V_a = 1e200) would hang initialization. Stop here; the
            // residual is not below 1e-8, so the check below refuses it (NoTrim).
            break;
        }
        let step =
            jac.svd(true, true).solve(&(-r), 1e-14).map_err(|e| TrimError::Singular { va, reason: e.to_string() })?;
        let next = z + step;
        let r_next = residuals(a, &mp, va, &next);
        if r_next.norm() >= r.norm() {
            break; // converged to rounding
        }
        z = next;
        r = r_next;
    }
    let t = Trim { airspeed: va, alpha: z[0], beta: z[1], theta: z[0], deflections: unpack(&z), residual: r.norm() };
    if t.residual < 1e-8 && (0.0..=1.0).contains(&t.deflections.throttle) && t.alpha < a.alpha0 {
        Ok(t)
    } else {
        Err(TrimError::NoTrim { va, alpha: t.alpha, throttle: t.deflections.throttle, residual: t.residual })
    }
}

/// Heading psi that flies the course `chi` at airspeed `va` in the horizontal wind (w_n, w_e)
/// with sideslip `beta` (wind triangle, section 2.3): the air velocity points along psi + beta and
/// its cross-course component must cancel the wind's.
pub fn heading_for_course(chi: f64, va_horizontal: f64, beta: f64, wind_ned: &Vector3<f64>) -> f64 {
    let cross = wind_ned.x * chi.sin() - wind_ned.y * chi.cos();
    chi - beta + (cross / va_horizontal).clamp(-1.0, 1.0).asin()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The trim the autopilot is designed around, and its residual (issue: below 1e-8).
    #[test]
    fn zagi_trims_at_12_mps() {
        let a = Airframe::zagi();
        let t = trim(&a, 12.0).expect("trim at 12 m/s");
        eprintln!("trim: {t:?}");
        assert!(t.residual < 1e-8, "{}", t.residual);
        assert!(t.beta.abs() < 1e-10 && t.deflections.aileron.abs() < 1e-10);
        assert!(t.alpha > 0.0 && t.alpha < a.alpha0, "below stall");
    }

    /// Eigenvalues of the open-loop (controls frozen at trim) Jacobian of the 9 states
    /// (u v w phi theta psi p q r) at the 12 m/s trim, by central differences.
    fn open_loop_modes(a: &Airframe) -> Vec<nalgebra::Complex<f64>> {
        let mp = MassProperties::of(a);
        let t = trim(a, 12.0).expect("trim at 12 m/s");
        let wind = Vector3::zeros();
        let x0 = level_state(12.0, t.alpha, t.beta, 0.0, Vector3::zeros(), &wind);
        let pack = |x: &RigidBodyState| {
            SVector::<f64, 9>::from_column_slice(&[
                x.velocity.x,
                x.velocity.y,
                x.velocity.z,
                x.attitude.phi,
                x.attitude.theta,
                x.attitude.psi,
                x.rates.x,
                x.rates.y,
                x.rates.z,
            ])
        };
        let f = |v: &SVector<f64, 9>| {
            let x = RigidBodyState {
                position: Vector3::zeros(),
                velocity: Vector3::new(v[0], v[1], v[2]),
                attitude: EulerAngles { phi: v[3], theta: v[4], psi: v[5] },
                rates: Vector3::new(v[6], v[7], v[8]),
            };
            let air = AirData::new(&x, &wind, &Vector3::zeros());
            let fm = forces_moments(a, ForceSwitches::default(), &x, &air, &t.deflections);
            pack(&x.derivative(&mp, &fm))
        };
        let z0 = pack(&x0);
        let mut jac = SMatrix::<f64, 9, 9>::zeros();
        for k in 0..9 {
            let mut dz = SVector::<f64, 9>::zeros();
            dz[k] = 1e-6;
            jac.set_column(k, &((f(&(z0 + dz)) - f(&(z0 - dz))) / 2e-6));
        }
        jac.complex_eigenvalues().iter().copied().collect()
    }

    /// The C_n_beta sign choice (airframe.rs): with either sign every open-loop mode is stable
    /// except the neutral heading mode (eigenvalue 0: the dynamics do not depend on psi; its
    /// finite-difference value is ~1e-15, we allow 1e-9). The printed modes are in docs/six_dof.md.
    #[test]
    fn lateral_modes_with_both_signs() {
        let mut worst = Vec::new();
        for sign in [-1.0, 1.0] {
            let a = Airframe { c_n_beta: sign * 0.00040, ..Airframe::zagi() };
            let modes = open_loop_modes(&a);
            eprintln!("C_n_beta = {:+.5}: {modes:.4?}", a.c_n_beta);
            worst.push(modes.iter().map(|l| l.re).fold(f64::MIN, f64::max));
        }
        eprintln!("largest real parts: {worst:?}");
        assert!(worst.iter().all(|&re| re < 1e-9), "{worst:?}");
    }
}
