//! The transcendental functions of the RK4 stages, four UAVs at a time: `wide`'s `f64x4`
//! arctangent and sine/cosine (Agner Fog's vector class library, Cephes' rational and polynomial
//! approximations), branch-free, so that a stage evaluates them over the formation in lanes
//! instead of calling the platform's libm once per UAV.
//!
//! Every lane computes the same operations, so the scalar functions below (one value in lane 0)
//! give the same bits as the batched ones: the outputs at communication points, the stage's
//! derivative and any split of the UAVs (threads) agree bit for bit. Against the platform's libm
//! the values are within a few ulps (the tests below bound the error); the results of a run are
//! then the same equations with other roundings (docs/performance.md).

use wide::f64x4;

const LANES: usize = 4;

/// The chunks of `x` as lanes, the last one padded with `pad` (a value at which the caller's
/// function is defined), with the number of real values in each.
fn lanes(x: &[f64], pad: f64) -> impl Iterator<Item = (f64x4, usize)> + '_ {
    x.chunks(LANES).map(move |c| {
        let mut lane = [pad; LANES];
        lane[..c.len()].copy_from_slice(c);
        (f64x4::from_array(lane), c.len())
    })
}

/// atan2(y[i], x[i]) for every i into `out`.
pub fn atan2_into(y: &[f64], x: &[f64], out: &mut Vec<f64>) {
    debug_assert_eq!(y.len(), x.len());
    out.clear();
    for ((a, n), (b, _)) in lanes(y, 0.0).zip(lanes(x, 1.0)) {
        out.extend_from_slice(&a.atan2(b).to_array()[..n]);
    }
}

/// sin(x[i]) and cos(x[i]) for every i into `sin` and `cos`.
pub fn sin_cos_into(x: &[f64], sin: &mut Vec<f64>, cos: &mut Vec<f64>) {
    sin.clear();
    cos.clear();
    for (v, n) in lanes(x, 0.0) {
        let (s, c) = v.sin_cos();
        sin.extend_from_slice(&s.to_array()[..n]);
        cos.extend_from_slice(&c.to_array()[..n]);
    }
}

/// atan2(y, x) as [`atan2_into`] computes it.
pub fn atan2(y: f64, x: f64) -> f64 {
    f64x4::splat(y).atan2(f64x4::splat(x)).to_array()[0]
}

/// atan(x) in one lane.
pub fn atan(x: f64) -> f64 {
    f64x4::splat(x).atan().to_array()[0]
}

/// (sin x, cos x) as [`sin_cos_into`] computes them.
pub fn sin_cos(x: f64) -> (f64, f64) {
    let (s, c) = f64x4::splat(x).sin_cos();
    (s.to_array()[0], c.to_array()[0])
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    /// Distance in ulps between two finite doubles of the same sign region.
    fn ulps(a: f64, b: f64) -> f64 {
        ((a - b).abs() / (b.abs().max(f64::MIN_POSITIVE) * f64::EPSILON)).max(0.0)
    }

    /// A deterministic spread of test points (a linear congruential generator).
    fn points(n: usize, scale: f64) -> Vec<f64> {
        let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
        (0..n)
            .map(|_| {
                s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                ((s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0) * scale
            })
            .collect()
    }

    /// Within 2 ulps of the platform's libm (itself within 1 ulp of the exact value) over the
    /// quadrants and magnitudes the model meets: positions of +-10 km about a target, cross and
    /// dot products of unit vectors and airspeeds, and the exact special cases the model relies
    /// on (atan2(0, 0) = 0 at the target; the signs of zeros, +-pi on the negative axis).
    #[test]
    fn atan2_is_within_two_ulps_of_libm() {
        let (ys, xs) = (points(20_000, 1e4), points(20_000, 1e4).into_iter().rev().collect::<Vec<_>>());
        let mut out = Vec::new();
        atan2_into(&ys, &xs, &mut out);
        for ((&y, &x), &got) in ys.iter().zip(&xs).zip(&out) {
            let want = y.atan2(x);
            assert!(ulps(got, want) <= 2.0, "atan2({y}, {x}) = {got}, libm {want}");
            assert_eq!(got.to_bits(), atan2(y, x).to_bits(), "the scalar is the same lane");
        }
        for (y, x, want) in [(0.0, 0.0, 0.0), (0.0, 1.0, 0.0), (1.0, 0.0, FRAC_PI_2), (-1.0, 0.0, -FRAC_PI_2)] {
            assert_eq!(atan2(y, x), want, "atan2({y}, {x})");
        }
        assert!(
            (atan2(0.0, -1.0) - PI).abs() <= f64::EPSILON * PI && (atan2(-0.0, -1.0) + PI).abs() <= 4.0 * f64::EPSILON
        );
        assert!(atan2(1e-300, 1.0) > 0.0 && atan2(-1e-300, 1.0) < 0.0);
    }

    /// atan within 2 ulps of libm from 1e-8 to 1e8 in magnitude, both signs; atan(0) = 0.
    #[test]
    fn atan_is_within_two_ulps_of_libm() {
        for &x in &points(20_000, 1.0) {
            for scale in [1e-8, 1e-3, 0.5, 1.0, 2.4, 10.0, 1e3, 1e8] {
                let v = x * scale;
                assert!(ulps(atan(v), v.atan()) <= 2.0, "atan({v}) = {}, libm {}", atan(v), v.atan());
            }
        }
        assert_eq!(atan(0.0), 0.0);
    }

    /// sin and cos within 2 ulps of libm where they are not near a zero (relative error is
    /// meaningless there: within 2 ulps of 1 absolute) for headings of up to +-1000 rad, which an
    /// unwrapped heading state of a long run reaches; the scalars are the same lanes.
    #[test]
    fn sin_cos_are_within_two_ulps_of_libm() {
        let xs = points(20_000, 1e3);
        let (mut s, mut c) = (Vec::new(), Vec::new());
        sin_cos_into(&xs, &mut s, &mut c);
        for ((&x, &s), &c) in xs.iter().zip(&s).zip(&c) {
            for (got, want) in [(s, x.sin()), (c, x.cos())] {
                let err = (got - want).abs();
                assert!(err <= 2.0 * f64::EPSILON * want.abs().max(1.0 / 64.0), "{x}: {got} vs {want}");
            }
            assert_eq!((s.to_bits(), c.to_bits()), (sin_cos(x).0.to_bits(), sin_cos(x).1.to_bits()));
        }
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
    }
}
