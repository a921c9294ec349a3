//! Orbit-following vector field (Beard & McLain ch. 10, eq. 10.13; model.md section 4).

use super::aircraft::Commands;
use super::angles::unwrap_near;
use super::params::FormationParams;
use std::f64::consts::FRAC_PI_2;

/// chi_c = phi + lambda (pi/2 + atan(k_orbit (d - rho) / rho)), unwrapped to within pi of the
/// current course; with the airspeed command from the phase layer and the orbit's curvature
/// lambda / rho as turn-rate feed-forward.
pub fn orbit_commands(p: &FormationParams, phi: f64, distance: f64, course: f64, speed_cmd: f64) -> Commands {
    let lambda = p.lambda();
    let chi_c = phi + lambda * (FRAC_PI_2 + (p.k_orbit * (distance - p.rho) / p.rho).atan());
    Commands {
        airspeed: speed_cmd,
        course: unwrap_near(chi_c, course),
        altitude: p.altitude_cmd,
        curvature: lambda / p.rho,
    }
}
