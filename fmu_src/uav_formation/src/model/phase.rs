//! The phase layer: what the paper controls (model.md section 1).

use super::angles::{wrap, wrap2pi};
use super::lanes::{F64x4, LANES, Real};
use super::params::FormationParams;
use super::vector_math;
use serde::{Deserialize, Serialize};
use std::f64::consts::FRAC_2_PI;

/// Agent i's own copies of the desired shifts of its two links (it has only local information).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, bytemuck::Pod, bytemuck::Zeroable)]
#[repr(C)]
pub struct DesiredCopies {
    /// dn_i: desired shift to its successor.
    pub next: f64,
    /// dp_i: desired shift from its predecessor.
    pub prev: f64,
}

/// Orbit angle phi_i = atan2(e_i - c_e, n_i - c_n) and distance d_i to the target (the
/// arctangent of `vector_math`, as the stages take it for the whole formation at once).
pub fn orbit_angle(north: f64, east: f64, target: (f64, f64)) -> (f64, f64) {
    let (dn, de) = (north - target.0, east - target.1);
    (vector_math::atan2(de, dn), (dn * dn + de * de).sqrt())
}

/// Where an aircraft is on its orbit around the target (one, or one per lane).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct OrbitPosition<T = f64> {
    /// Orbit angle phi (rad), as `orbit_angle`.
    pub phi: T,
    /// Distance d to the target (m), as `orbit_angle`.
    pub distance: T,
    /// The unit vector from the target to the aircraft, (cos phi, sin phi) from the components
    /// ((n - c_n, e - c_e) / d; (1, 0) at the target, where phi = atan2(0, 0) = 0).
    pub radial: (T, T),
}

impl OrbitPosition<F64x4> {
    /// Lane `k`: the position of one UAV of a block.
    #[inline(always)]
    pub fn lane(&self, k: usize) -> OrbitPosition {
        OrbitPosition {
            phi: self.phi.lane(k),
            distance: self.distance.lane(k),
            radial: (self.radial.0.lane(k), self.radial.1.lane(k)),
        }
    }
}

/// The orbit positions of a whole formation, block by block: UAV i is lane `i % LANES` of block
/// `i / LANES` (the stage writes and reads whole blocks; neighbours and the outputs read lanes).
#[derive(Clone, Copy, Debug)]
pub struct OrbitBlocks<'a>(pub &'a [OrbitPosition<F64x4>]);

impl OrbitBlocks<'_> {
    /// UAV i's orbit angle.
    #[inline(always)]
    pub fn phi(self, i: usize) -> f64 {
        self.0[i / LANES].phi.lane(i % LANES)
    }

    /// The orbit angles of UAVs `LANES b + 1 ..= LANES b + LANES`, the last block followed by
    /// the first (`NeighbourLanes::succ_is_next`).
    #[inline(always)]
    pub fn phi_after(self, b: usize) -> F64x4 {
        let next = if b + 1 == self.0.len() { 0 } else { b + 1 };
        let (this, next) = (self.0[b].phi.0, self.0[next].phi.0);
        F64x4([this[1], this[2], this[3], next[0]])
    }

    /// The orbit angles of UAVs `LANES b - 1 .. LANES b + LANES - 1`, the first block preceded by
    /// the last (`NeighbourLanes::pred_is_previous`).
    #[inline(always)]
    pub fn phi_before(self, b: usize) -> F64x4 {
        let previous = if b == 0 { self.0.len() - 1 } else { b - 1 };
        let (previous, this) = (self.0[previous].phi.0, self.0[b].phi.0);
        F64x4([previous[3], this[0], this[1], this[2]])
    }

    /// UAV i's orbit position.
    #[inline(always)]
    pub fn get(self, i: usize) -> OrbitPosition {
        self.0[i / LANES].lane(i % LANES)
    }
}

/// [`orbit_angle`] with the radial unit vector.
pub fn orbit_position(north: f64, east: f64, target: (f64, f64)) -> OrbitPosition {
    orbit_position_of((north - target.0, east - target.1))
}

/// The position of the offset `(dn, de)` from the target.
#[inline(always)]
pub fn orbit_position_of<T: Real>((dn, de): (T, T)) -> OrbitPosition<T> {
    let distance = (dn * dn + de * de).sqrt();
    // One reciprocal for both components (a division is the stage's slowest instruction). It is
    // finite: a distance above 0 is at least sqrt(5e-324) = 2.2e-162 (the squares underflow to
    // 0 below that, and the distance with them), whose reciprocal is far from overflowing.
    let away = distance.gt(T::splat(0.0));
    let inv = T::splat(1.0) / distance;
    let radial = (T::select(away, dn * inv, T::splat(1.0)), T::select(away, de * inv, T::splat(0.0)));
    OrbitPosition { phi: vector_math::atan2(de, dn), distance, radial }
}

/// Phase shift on the link i -> j: p = wrap2pi(lambda (phi_j - phi_i)).
#[inline(always)]
pub fn shift<T: Real>(lambda: T, phi_tail: T, phi_head: T) -> T {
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

/// A neighbour's orbit angle, where `present` (its value elsewhere is not read).
#[derive(Clone, Copy, Debug)]
pub struct Neighbour<T: Real> {
    pub phi: T,
    pub present: T::Mask,
}

/// [`Coordination`] in lanes: the error of a missing neighbour is 0.
#[derive(Clone, Copy, Debug)]
pub struct CoordinationLanes<T> {
    pub shift_next: T,
    pub error_next: T,
    pub error_prev: T,
    pub interaction: T,
    pub speed_cmd: T,
}

/// Agent i's errors, interaction and speed command from the orbit angles of itself and its
/// neighbours and its copies `next` (dn_i) and `prev` (dp_i) of the desired shifts.
#[inline(always)]
pub fn coordinate_lanes<T: Real>(
    p: &FormationParams,
    phi: T,
    succ: Neighbour<T>,
    pred: Neighbour<T>,
    (next, prev): (T, T),
) -> CoordinationLanes<T> {
    let (lambda, zero) = (T::splat(p.lambda()), T::splat(0.0));
    let shift_next = shift(lambda, phi, succ.phi);
    let error_next = T::select(succ.present, wrap(shift_next - next), zero);
    let error_prev = T::select(pred.present, wrap(shift(lambda, pred.phi, phi) - prev), zero);
    let interaction = error_next - error_prev;
    CoordinationLanes { shift_next, error_next, error_prev, interaction, speed_cmd: speed_command(p, interaction) }
}

/// Agent i's errors, interaction and speed command from the orbit angles of itself and its
/// neighbours (`None` when it has no such neighbour): [`coordinate_lanes`] in one lane.
pub fn coordinate(
    p: &FormationParams,
    phi: f64,
    phi_succ: Option<f64>,
    phi_pred: Option<f64>,
    copies: &DesiredCopies,
) -> Coordination {
    let neighbour = |o: Option<f64>| Neighbour { phi: o.unwrap_or(phi), present: o.is_some() };
    let c = coordinate_lanes(p, phi, neighbour(phi_succ), neighbour(phi_pred), (copies.next, copies.prev));
    Coordination {
        shift_next: phi_succ.map(|_| c.shift_next),
        error_next: phi_succ.map(|_| c.error_next),
        error_prev: phi_pred.map(|_| c.error_prev),
        interaction: c.interaction,
        speed_cmd: c.speed_cmd,
    }
}

/// V_c,i = clamp(V0 + v_f (2/pi) atan(k_theta xt_i), V_min, V_max) (model.md section 1).
#[inline(always)]
pub fn speed_command<T: Real>(p: &FormationParams, interaction: T) -> T {
    let s = T::splat;
    (s(p.v0) + s(p.v_f) * s(FRAC_2_PI) * vector_math::atan(s(p.k_theta) * interaction)).clamp(s(p.v_min), s(p.v_max))
}

/// Adaptation law, paper eq. 4: dd/dt = a_s f_sigm(tau_p e) for a desired copy with error e.
#[inline(always)]
pub fn adaptation_rate<T: Real>(p: &FormationParams, error: T) -> T {
    T::splat(p.a_s) * p.sigmoid.apply(T::splat(p.tau_p) * error)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{PI, TAU};

    /// The radial vector (by one reciprocal of the distance) is a unit vector along the offset
    /// from 1e-150 m to 1e150 m in every quadrant; finite where the squares are subnormal
    /// (1e-160 m: the distance has lost bits there, not the reciprocal); the default (1, 0) at
    /// the target and where the squares underflow to 0; never an infinity or NaN.
    #[test]
    fn the_radial_vector_is_a_finite_unit_vector() {
        let (rn, re) = orbit_position_of((-1e-160, 3e-161)).radial;
        assert!(rn.is_finite() && re.is_finite() && rn < 0.0 && re > 0.0, "({rn}, {re}) at 1e-160 m");
        for scale in [1e-150, 1e-10, 1.0, 1e4, 1e150] {
            for angle in (0..16).map(|k| f64::from(k) * TAU / 16.0 + 0.1) {
                let (dn, de) = (scale * angle.cos(), scale * angle.sin());
                let p = orbit_position_of((dn, de));
                let (rn, re) = p.radial;
                assert!((rn.hypot(re) - 1.0).abs() <= 4.0 * f64::EPSILON, "|radial| at {scale} m, {angle} rad");
                assert!((rn - dn / p.distance).abs() <= 2.0 * f64::EPSILON, "along the offset at {scale} m");
                assert!((re - de / p.distance).abs() <= 2.0 * f64::EPSILON, "along the offset at {scale} m");
            }
        }
        for offset in [(0.0, 0.0), (1e-170, 0.0), (0.0, -5e-324)] {
            assert_eq!(orbit_position_of(offset).radial, (1.0, 0.0), "{offset:?}");
        }
    }

    #[test]
    fn shift_is_wrapped_and_directional() {
        assert!((shift(1.0, 0.1, -0.1) - (2.0 * PI - 0.2)).abs() < 1e-12);
        assert!((shift(-1.0, 0.1, -0.1) - 0.2).abs() < 1e-12);
    }

    /// Rounding of a few additions of numbers below 2 pi: each is within ulp(2 pi) = 8.9e-16,
    /// and no quantity below takes more than five of them.
    const ROUNDING: f64 = 5e-15;

    fn close(name: &str, value: f64, expected: f64) {
        assert!((value - expected).abs() < ROUNDING, "{name} = {value}, expected {expected}");
    }

    /// Agent 2 of the paper's chain uses atan(k (-p12 + p23 + D1 - D2)): en_2 = p23 - dn_2 with
    /// dn_2 = D2 and ep_2 = p12 - dp_2 with dp_2 = D1. The numbers make en and ep of opposite
    /// signs and the interaction non-zero, so a sign flip in either error, in the interaction or
    /// in a shift changes the result.
    #[test]
    fn interaction_matches_the_paper_for_a_middle_agent() {
        let p = FormationParams::defaults(4);
        let (phi_pred, phi, phi_succ) = (0.3, 1.0, 1.9); // p12 = 0.7, p23 = 0.9
        let copies = DesiredCopies { next: 0.6, prev: 0.75 }; // dn_2 = D2, dp_2 = D1
        let c = coordinate(&p, phi, Some(phi_succ), Some(phi_pred), &copies);
        let (p12, p23) = (phi - phi_pred, phi_succ - phi);
        close("shift_next", c.shift_next.expect("successor"), p23);
        close("error_next", c.error_next.expect("successor"), p23 - 0.6); // +0.3
        close("error_prev", c.error_prev.expect("predecessor"), p12 - 0.75); // -0.05
        let expected = -p12 + p23 + 0.75 - 0.6; // +0.35
        close("interaction", c.interaction, expected);
        assert!(expected > 0.3, "a non-trivial interaction: {expected}");
        close("speed_cmd", c.speed_cmd, 12.0 + 2.0 * FRAC_2_PI * (5.0 * expected).atan());
    }

    /// The ends of the chain: a missing neighbour contributes nothing (model.md section 1).
    #[test]
    fn an_end_agent_has_one_error() {
        let p = FormationParams::defaults(4);
        let copies = DesiredCopies { next: 0.6, prev: 0.75 };
        let first = coordinate(&p, 1.0, Some(1.9), None, &copies);
        assert_eq!(first.error_prev, None);
        close("first interaction", first.interaction, 0.9 - 0.6);
        let last = coordinate(&p, 1.0, None, Some(0.3), &copies);
        assert_eq!((last.shift_next, last.error_next), (None, None));
        close("last interaction", last.interaction, -(0.7 - 0.75));
    }

    /// Counter-clockwise (lambda = -1): the shift is measured the other way round,
    /// p = wrap2pi(-(phi_j - phi_i)), so a successor at a smaller angle is ahead.
    #[test]
    fn counter_clockwise_shifts_are_mirrored() {
        let p = FormationParams { orbit_direction: -1, ..FormationParams::defaults(4) };
        let copies = DesiredCopies { next: 0.6, prev: 0.75 };
        let c = coordinate(&p, 1.0, Some(0.1), Some(1.7), &copies); // p23 = 0.9, p12 = 0.7
        close("shift_next", c.shift_next.expect("successor"), 0.9);
        close("error_next", c.error_next.expect("successor"), 0.3);
        close("error_prev", c.error_prev.expect("predecessor"), -0.05);
        // The same positions with lambda = +1 give the complementary shift 2 pi - 0.9.
        let cw = coordinate(&FormationParams::defaults(4), 1.0, Some(0.1), Some(1.7), &copies);
        close("clockwise shift_next", cw.shift_next.expect("successor"), TAU - 0.9);
    }

    /// Errors wrap into (-pi, pi]: a shift just past 2 pi from its copy is a small error.
    #[test]
    fn errors_are_wrapped() {
        let p = FormationParams::defaults(4);
        let copies = DesiredCopies { next: 0.1, prev: 6.2 };
        let c = coordinate(&p, 0.0, Some(6.25), Some(-0.05), &copies); // p = 6.25 and 0.05
        close("error_next", c.error_next.expect("successor"), 6.25 - 0.1 - TAU); // -0.133
        close("error_prev", c.error_prev.expect("predecessor"), 0.05 - 6.2 + TAU); // +0.133
    }

    /// phi = atan2(e - c_e, n - c_n) and d = |(n, e) - c| about a target away from the origin
    /// (a 3-4-5 triangle: exact distance; the angle to rounding).
    #[test]
    fn orbit_angle_is_measured_about_the_target() {
        let (phi, d) = orbit_angle(130.0, 180.0, (100.0, 140.0));
        assert_eq!(d, 50.0);
        close("phi", phi, (4.0_f64 / 3.0).atan());
        let (phi, d) = orbit_angle(70.0, 100.0, (100.0, 140.0)); // south-west of it
        assert_eq!(d, 50.0);
        close("phi", phi, (4.0_f64 / 3.0).atan() - PI);
    }

    /// V_c = clamp(V0 + v_f (2/pi) atan(k_theta xt), V_min, V_max): the law and both limits.
    #[test]
    fn speed_command_follows_the_law_and_its_limits() {
        let p = FormationParams { v_min: 11.0, v_max: 13.0, ..FormationParams::defaults(4) };
        for xt in [-0.2, -0.01, 0.0, 0.03, 0.1] {
            close("V_c", speed_command(&p, xt), 12.0 + 2.0 * FRAC_2_PI * (5.0 * xt).atan());
        }
        assert_eq!(speed_command(&p, 2.0), 13.0, "12 + 1.27 atan(10) = 13.87 is clamped to V_max");
        assert_eq!(speed_command(&p, -2.0), 11.0, "clamped to V_min");
        let other = FormationParams { v0: 11.5, v_f: 1.0, k_theta: 3.0, ..p };
        close("V_c", speed_command(&other, 0.2), 11.5 + FRAC_2_PI * (0.6_f64).atan());
    }

    /// Paper eq. 4: dd/dt = a_s f_sigm(tau_p e), atan (a_s = 2/pi) or tanh (a_s = 1); odd in e.
    #[test]
    fn adaptation_rate_is_eq_4() {
        use crate::model::params::Sigmoid;
        let atan = FormationParams { tau_p: 0.2, ..FormationParams::defaults(4) };
        let tanh = FormationParams { sigmoid: Sigmoid::Tanh, a_s: 1.0, ..atan.clone() };
        for e in [-2.5, -0.3, 0.0, 0.4, 3.0] {
            close("atan", adaptation_rate(&atan, e), FRAC_2_PI * (0.2 * e).atan());
            close("tanh", adaptation_rate(&tanh, e), (0.2 * e).tanh());
        }
        // The two laws differ: at tau_p e = 0.6, tanh 0.537 vs (2/pi) atan 0.344.
        assert!(adaptation_rate(&tanh, 3.0) - adaptation_rate(&atan, 3.0) > 0.19);
    }
}
