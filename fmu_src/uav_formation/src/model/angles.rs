//! Angle helpers of model.md ("Frames and units").

use super::lanes::Real;
use std::f64::consts::{PI, TAU};

/// `a.rem_euclid(2 pi)`, the same bits, without the division of `fmod` for the angles the model
/// wraps (within one turn of [0, 2 pi)): on [0, 2 pi) it is `a`; on [2 pi, 4 pi) `fmod` is
/// `a - 2 pi`, which is exact there (Sterbenz: 2 pi / 2 <= a <= 2 (2 pi)); on (-2 pi, 0)
/// `fmod` is `a` itself and `rem_euclid` adds 2 pi, the one rounding this does too. Elsewhere
/// (and at -2 pi, where `fmod` gives -0), `rem_euclid`, lane by lane.
#[inline(always)]
fn rem_turn<T: Real>(a: T) -> T {
    let (zero, tau) = (T::splat(0.0), T::splat(TAU));
    let first = a.ge(zero) & a.lt(tau);
    let second = a.ge(tau) & a.lt(T::splat(2.0 * TAU));
    let below = a.lt(zero) & a.gt(-tau);
    let fast = T::select(second, a - tau, T::select(below, a + tau, a));
    let elsewhere = !(first | second | below);
    if T::any(elsewhere) { T::select(elsewhere, a.map(|v| v.rem_euclid(TAU)), fast) } else { fast }
}

/// `wrap(a)`: maps an angle into (-pi, pi].
#[inline(always)]
pub fn wrap<T: Real>(a: T) -> T {
    let r = rem_turn(a); // [0, 2 pi)
    T::select(r.gt(T::splat(PI)), r - T::splat(TAU), r)
}

/// `wrap2pi(a)`: maps an angle into [0, 2 pi).
#[inline(always)]
pub fn wrap2pi<T: Real>(a: T) -> T {
    let r = rem_turn(a);
    // rem_euclid can round up to exactly 2 pi for tiny negative inputs.
    T::select(r.ge(T::splat(TAU)), T::splat(0.0), r)
}

/// Shifts `a` by multiples of 2 pi so that it lies within pi of `reference`
/// (the vector field's "unwrap chi_c to within pi of the current course", model.md section 4).
#[inline(always)]
pub fn unwrap_near<T: Real>(a: T, reference: T) -> T {
    reference + wrap(a - reference)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_ranges() {
        for k in -40..=40 {
            let a = f64::from(k) * 0.37;
            let w = wrap(a);
            assert!(w > -PI && w <= PI, "wrap({a}) = {w}");
            assert!((w - a).rem_euclid(TAU).min(TAU - (w - a).rem_euclid(TAU)) < 1e-12);
            let w2 = wrap2pi(a);
            assert!((0.0..TAU).contains(&w2), "wrap2pi({a}) = {w2}");
        }
        assert_eq!(wrap(PI), PI);
        assert_eq!(wrap(-PI), PI);
        assert_eq!(wrap2pi(-1e-18), 0.0);
    }

    /// The fast path of `rem_turn` is `rem_euclid`, bit for bit: every double in a band around
    /// each boundary of its cases (0, +-2 pi, 4 pi, stepped by ulps), and a dense sweep of
    /// (-3 turns, 3 turns), including -0.0 and the extremes.
    #[test]
    fn rem_turn_is_rem_euclid() {
        let check = |a: f64| assert_eq!(rem_turn::<f64>(a).to_bits(), a.rem_euclid(TAU).to_bits(), "a = {a:e}");
        for edge in [0.0, TAU, -TAU, 2.0 * TAU, PI, -PI, 1e-300, -1e-300] {
            let mut up = edge;
            let mut down = edge;
            for _ in 0..2000 {
                check(up);
                check(down);
                up = up.next_up();
                down = down.next_down();
            }
        }
        for k in -600_000..=600_000 {
            check(f64::from(k) * 3.0 * TAU / 600_000.0 + 1e-7);
        }
        for a in [-0.0, f64::MAX, f64::MIN, f64::MIN_POSITIVE, 1e20, -1e20] {
            check(a);
        }
        assert!(rem_turn::<f64>(f64::NAN).is_nan() && rem_turn::<f64>(f64::INFINITY).is_nan());
    }

    /// In lanes, `wrap` and `wrap2pi` are the scalar functions lane by lane, bit for bit, also
    /// when a block mixes angles of the fast cases with one that takes `rem_euclid`.
    #[test]
    fn wraps_in_lanes_are_the_scalar_ones() {
        use crate::model::lanes::F64x4;
        let values: Vec<f64> = (-300..300).map(|k| f64::from(k) * 0.0937 + 1e-9).chain([-TAU, 5e3, -0.0, PI]).collect();
        for block in values.windows(4) {
            let v = F64x4([block[0], block[1], block[2], block[3]]);
            let (w, w2) = (wrap(v), wrap2pi(v));
            for (k, &a) in block.iter().enumerate() {
                assert_eq!(w.0[k].to_bits(), wrap(a).to_bits(), "wrap({a})");
                assert_eq!(w2.0[k].to_bits(), wrap2pi(a).to_bits(), "wrap2pi({a})");
            }
        }
    }

    #[test]
    fn unwrap_stays_within_pi() {
        let u = unwrap_near(0.1, 20.0);
        assert!((u - 20.0).abs() <= PI);
        assert!((wrap(u) - wrap(0.1)).abs() < 1e-12);
    }
}
