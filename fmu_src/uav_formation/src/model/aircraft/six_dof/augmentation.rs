//! Directional augmentation for a rudderless airframe (our addition to ch. 6).
//!
//! The book's course loop assumes coordinated flight, which its sideslip-hold loop (6.3.3) keeps
//! with the rudder. The Zagi has none, and once the roll loop holds the wings level the aileron
//! that cancels the dihedral rolling moment adds its adverse yaw: with the roll held,
//! r' = n_beta beta + n_r r with n_beta = Gamma_8 qbar S b (C_n_beta - C_n_delta_a C_ell_beta /
//! C_ell_delta_a) (transfer_functions.rs). For n_beta > 0 that mode is an oscillation damped only
//! by the weak n_r, and the course loop drives it unstable. Feeding sideslip and yaw rate into the
//! roll command, phi_c += k_beta beta + k_r r, damps it. The two gains are not typed in: they are
//! chosen at initialisation to maximise the decay rate of the slowest mode of the closed loop
//! linearised at trim (linearization.rs), by a grid search refined by a compass search.

use super::SixDofAircraft;
use super::linearization::stability_margin;

fn margin_with(ac: &SixDofAircraft, k_beta: f64, k_r: f64) -> f64 {
    let mut trial = ac.clone();
    trial.autopilot.gains.k_sideslip = k_beta;
    trial.autopilot.gains.k_yaw_rate = k_r;
    stability_margin(&trial)
}

/// A move of the compass search must raise the margin by more than this (1/s). The margin comes
/// from eigenvalues of a central-difference Jacobian (step 1e-7 on states of order 10: rounding
/// of 1e-15 x 10 / 1e-7 = 1e-7 per entry), and near the optimum the slowest mode is a
/// longitudinal one that the two lateral gains do not move: there the margin is flat but for that
/// noise, and without a threshold the search wandered on it, so that a change of the arithmetic
/// by an ulp moved the gains (k_beta 0.625 -> 0.639). 1e-6 is ten times the noise and 4e5 times
/// below the margin itself.
const NOISE: f64 = 1e-6;

/// Largest |k_beta| (rad/rad) and |k_r| (rad/(rad/s)) considered.
const LIMIT: f64 = 4.0;

/// Returns (k_beta, k_r, margin); the margin is negative when no gains in the box stabilise
/// the closed loop (the published C_n_beta, see airframe.rs).
pub fn design(ac: &SixDofAircraft) -> (f64, f64, f64) {
    // Grid over +-4 rad/rad and +-4 rad/(rad/s) in steps of 0.5.
    let mut best = (0.0, 0.0, margin_with(ac, 0.0, 0.0));
    for i in -8..=8 {
        for j in -8..=8 {
            let (kb, kr) = (0.5 * f64::from(i), 0.5 * f64::from(j));
            let m = margin_with(ac, kb, kr);
            if m > best.2 {
                best = (kb, kr, m);
            }
        }
    }
    // Compass search inside the same box: halve the step whenever no neighbour improves.
    let mut step = 0.25;
    let inside = |k: f64| k.abs() <= LIMIT;
    for _ in 0..200 {
        if step < 1e-3 {
            break;
        }
        let (kb, kr, m0) = best;
        let improved = [(step, 0.0), (-step, 0.0), (0.0, step), (0.0, -step)]
            .iter()
            .map(|(db, dr)| (kb + db, kr + dr))
            .filter(|(b, r)| inside(*b) && inside(*r))
            .map(|(b, r)| (b, r, margin_with(ac, b, r)))
            .filter(|c| c.2 > m0 + NOISE)
            .reduce(|a, b| if b.2 > a.2 { b } else { a });
        match improved {
            Some(c) => best = c,
            None => step /= 2.0,
        }
    }
    best
}
