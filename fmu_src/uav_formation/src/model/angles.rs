//! Angle helpers of model.md ("Frames and units").

use std::f64::consts::{PI, TAU};

/// `wrap(a)`: maps an angle into (-pi, pi].
pub fn wrap(a: f64) -> f64 {
    let r = a.rem_euclid(TAU); // [0, 2 pi)
    if r > PI { r - TAU } else { r }
}

/// `wrap2pi(a)`: maps an angle into [0, 2 pi).
pub fn wrap2pi(a: f64) -> f64 {
    let r = a.rem_euclid(TAU);
    // rem_euclid can round up to exactly 2 pi for tiny negative inputs.
    if r >= TAU { 0.0 } else { r }
}

/// Shifts `a` by multiples of 2 pi so that it lies within pi of `reference`
/// (the vector field's "unwrap chi_c to within pi of the current course", model.md section 4).
pub fn unwrap_near(a: f64, reference: f64) -> f64 {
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

    #[test]
    fn unwrap_stays_within_pi() {
        let u = unwrap_near(0.1, 20.0);
        assert!((u - 20.0).abs() <= PI);
        assert!((wrap(u) - wrap(0.1)).abs() < 1e-12);
    }
}
