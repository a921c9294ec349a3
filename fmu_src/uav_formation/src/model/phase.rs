//! The phase layer: what the paper controls (model.md section 1).

use super::angles::{wrap, wrap2pi};
use super::params::FormationParams;
use serde::{Deserialize, Serialize};
use std::f64::consts::FRAC_2_PI;

/// Agent i's own copies of the desired shifts of its two links (it has only local information).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct DesiredCopies {
    /// dn_i: desired shift to its successor.
    pub next: f64,
    /// dp_i: desired shift from its predecessor.
    pub prev: f64,
}

/// Orbit angle phi_i = atan2(e_i - c_e, n_i - c_n) and distance d_i to the target.
pub fn orbit_angle(north: f64, east: f64, target: (f64, f64)) -> (f64, f64) {
    let (dn, de) = (north - target.0, east - target.1);
    (de.atan2(dn), dn.hypot(de))
}

/// Phase shift on the link i -> j: p = wrap2pi(lambda (phi_j - phi_i)).
pub fn shift(lambda: f64, phi_tail: f64, phi_head: f64) -> f64 {
    wrap2pi(lambda * (phi_head - phi_tail))
}

/// Agent i's coordination quantities.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Coordination {
    /// p to the successor, if any.
    pub shift_next: Option<f64>,
    /// en_i = wrap(p_(i->succ) - dn_i).
    pub error_next: Option<f64>,
    /// ep_i = wrap(p_(pred->i) - dp_i).
    pub error_prev: Option<f64>,
    /// xt_i = en_i - ep_i (a missing neighbour contributes nothing).
    pub interaction: f64,
    /// V_c,i.
    pub speed_cmd: f64,
}

/// Agent i's errors, interaction and speed command from the orbit angles of itself and its
/// neighbours (`None` when it has no such neighbour).
pub fn coordinate(
    p: &FormationParams,
    phi: f64,
    phi_succ: Option<f64>,
    phi_pred: Option<f64>,
    copies: &DesiredCopies,
) -> Coordination {
    let lambda = p.lambda();
    let shift_next = phi_succ.map(|s| shift(lambda, phi, s));
    let error_next = shift_next.map(|s| wrap(s - copies.next));
    let error_prev = phi_pred.map(|q| wrap(shift(lambda, q, phi) - copies.prev));
    let interaction = error_next.unwrap_or(0.0) - error_prev.unwrap_or(0.0);
    Coordination { shift_next, error_next, error_prev, interaction, speed_cmd: speed_command(p, interaction) }
}

/// V_c,i = clamp(V0 + v_f (2/pi) atan(k_theta xt_i), V_min, V_max) (model.md section 1).
pub fn speed_command(p: &FormationParams, interaction: f64) -> f64 {
    (p.v0 + p.v_f * FRAC_2_PI * (p.k_theta * interaction).atan()).clamp(p.v_min, p.v_max)
}

/// Adaptation law, paper eq. 4: dd/dt = a_s f_sigm(tau_p e) for a desired copy with error e.
pub fn adaptation_rate(p: &FormationParams, error: f64) -> f64 {
    p.a_s * p.sigmoid.apply(p.tau_p * error)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn shift_is_wrapped_and_directional() {
        assert!((shift(1.0, 0.1, -0.1) - (2.0 * PI - 0.2)).abs() < 1e-12);
        assert!((shift(-1.0, 0.1, -0.1) - 0.2).abs() < 1e-12);
    }

    #[test]
    fn interaction_matches_the_paper_for_a_middle_agent() {
        // Paper: agent 2 uses atan(k (-p12 + p23 + D1 - D2)).
        let p = FormationParams::defaults(4);
        let copies = DesiredCopies { next: 0.7, prev: 0.5 };
        let c = coordinate(&p, 1.0, Some(1.9), Some(0.3), &copies);
        let expected = (0.9 - 0.7) - (0.7 - 0.5);
        assert!((c.interaction - expected).abs() < 1e-12);
    }
}
