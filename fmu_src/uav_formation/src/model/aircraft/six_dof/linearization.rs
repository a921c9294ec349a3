//! Numerical linearisation of the closed loop (airframe + autopilot) about trimmed level flight
//! (Beard & McLain section 5.5 does this for the open loop; we need the closed loop's modes).

use super::{SixDofAircraft, SixDofState};
use crate::model::aircraft::{Aircraft, Commands, GustNoise, Wind};
use crate::model::params::InitialCondition;
use nalgebra::{Complex, SMatrix, SVector, Vector3};

/// The 13 states that matter at trim: (u v w phi theta psi p q r p_d) and the three integrators
/// (north and east positions do not feed back in level flight on a fixed course).
pub type Perturbation = SVector<f64, 13>;

fn pack(x: &SixDofState) -> Perturbation {
    let b = &x.body;
    Perturbation::from_column_slice(&[
        b.velocity.x,
        b.velocity.y,
        b.velocity.z,
        b.attitude.phi,
        b.attitude.theta,
        b.attitude.psi,
        b.rates.x,
        b.rates.y,
        b.rates.z,
        b.position.z,
        x.autopilot.course,
        x.autopilot.altitude,
        x.autopilot.airspeed,
    ])
}

fn unpack(x0: &SixDofState, v: &Perturbation) -> SixDofState {
    let mut x = *x0;
    x.body.velocity = Vector3::new(v[0], v[1], v[2]);
    x.body.attitude.phi = v[3];
    x.body.attitude.theta = v[4];
    x.body.attitude.psi = v[5];
    x.body.rates = Vector3::new(v[6], v[7], v[8]);
    x.body.position.z = v[9];
    x.autopilot.course = v[10];
    x.autopilot.altitude = v[11];
    x.autopilot.airspeed = v[12];
    x
}

/// Central-difference Jacobian of the closed loop at the design trim (course 0, 100 m, no wind).
pub fn closed_loop_jacobian(ac: &SixDofAircraft) -> SMatrix<f64, 13, 13> {
    let wind = Wind::default();
    let va = ac.autopilot.trim.airspeed;
    let init = InitialCondition { north: 0.0, east: 0.0, altitude: 100.0, course: 0.0 };
    let x0 = ac.initial_state(&init, va, &wind);
    let cmd = Commands::level(va, 0.0, 100.0);
    let f = |v: &Perturbation| pack(&ac.derivative(&unpack(&x0, v), &cmd, &wind, &GustNoise::ZERO));
    let z0 = pack(&x0);
    let mut jac = SMatrix::<f64, 13, 13>::zeros();
    for k in 0..13 {
        let mut dz = Perturbation::zeros();
        dz[k] = 1e-7;
        jac.set_column(k, &((f(&(z0 + dz)) - f(&(z0 - dz))) / 2e-7));
    }
    jac
}

/// Eigenvalues of the closed loop at trim.
pub fn closed_loop_modes(ac: &SixDofAircraft) -> Vec<Complex<f64>> {
    closed_loop_jacobian(ac).complex_eigenvalues().iter().copied().collect()
}

/// Decay rate of the slowest closed-loop mode, -max Re(lambda) (1/s): positive when stable.
pub fn stability_margin(ac: &SixDofAircraft) -> f64 {
    -closed_loop_modes(ac).iter().map(|l| l.re).fold(f64::MIN, f64::max)
}
