//! The transcendental functions of the RK4 stages, written once over `Real` (`lanes.rs`), so
//! that the stage evaluates them four UAVs at a time and a single UAV (the outputs, Model
//! Exchange) gets the same bits: arctangent and sine/cosine by Cephes' rational and polynomial
//! approximations in the branch-free form of Agner Fog's vector class library
//! (`vectormath_trig.h`), the form the `wide` crate uses too.
//!
//! Why not `wide`: it picks its instruction set when it is compiled, so the portable build
//! would never run it four-wide; written over `Real`, the same source compiles to SSE2 and, in
//! the stage's AVX2 version, to four-wide instructions, with the same bits (no fused
//! multiply-add: every operation is a correctly rounded IEEE one or an exact selection).
//!
//! The constants (coefficients, reduction bounds) are `lanes::Constants`: in the stage, where
//! the lanes are four UAVs, read as 32-byte memory operands (`Loaded`, 1,067 -> 1,008
//! instructions per kinematic UAV-step at N = 64); in the 6-DOF's own lanes, one aircraft's
//! angles, as splats the compiler sees (`seen::`).
//!
//! Against the platform's libm the values are within 2 ulps (the tests bound the error); the
//! domain is what the model meets: finite numbers, |x| < 2^50 for sine and cosine (larger ones
//! go to libm, lane by lane; infinite or NaN inputs give NaN).

// Cephes' coefficients as published (more digits than a double holds; each rounds to its double).
#![allow(clippy::excessive_precision)]

use super::lanes::{Constants, Real};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

/// How this module's functions take their constants (`lanes::Constants`).
trait Fetch {
    fn fetch<T: Real, const K: usize>(table: &'static Constants<K>) -> [T; K];
}

/// As 32-byte loads (`Real::constants`): where the lanes are four UAVs (the stage's
/// functions, the module's `atan`, `atan2` and `sin_cos`), whose constants AVX2 would otherwise
/// broadcast at every use.
struct Loaded;

impl Fetch for Loaded {
    #[inline(always)]
    fn fetch<T: Real, const K: usize>(table: &'static Constants<K>) -> [T; K] {
        T::constants(table)
    }
}

/// As splats the compiler sees (`Constants::seen`): where the lanes are one aircraft's
/// quantities (the 6-DOF's angles, `seen`), which it computes in part in narrower registers;
/// loaded, the 6-DOF cost 5 % more (callgrind, N = 64: 6,043 -> 6,372 instructions per UAV-step).
struct Seen;

impl Fetch for Seen {
    #[inline(always)]
    fn fetch<T: Real, const K: usize>(table: &'static Constants<K>) -> [T; K] {
        table.seen()
    }
}

/// `atan`, `atan2` and `sin_cos` with the constants as splats the compiler sees (`Seen`): the
/// same values, so the same bits.
pub mod seen {
    use super::{Real, Seen};

    /// atan(x).
    #[inline(always)]
    pub fn atan<T: Real>(x: T) -> T {
        super::atan_by::<Seen, T>(x)
    }

    /// atan2(y, x) in (-pi, pi].
    #[inline(always)]
    pub fn atan2<T: Real>(y: T, x: T) -> T {
        super::atan2_by::<Seen, T>(y, x)
    }

    /// (sin x, cos x).
    #[inline(always)]
    pub fn sin_cos<T: Real>(x: T) -> (T, T) {
        super::sin_cos_by::<Seen, T>(x)
    }
}

/// Horner-like evaluation c0 + c1 x + ... + c4 x^4 in VCL's order (`polynomial_4`).
#[inline(always)]
fn polynomial_4<T: Real>(x: T, c: [T; 5]) -> T {
    let (x2, x4) = (x * x, x * x * (x * x));
    (c[3] * x + c[2]) * x2 + (c[1] * x + c[0]) + c[4] * x4
}

/// c0 + c1 x + ... + c4 x^4 + x^5 (`polynomial_5n`: a monic fifth degree).
#[inline(always)]
fn polynomial_5n<T: Real>(x: T, c: [T; 5]) -> T {
    let (x2, x4) = (x * x, x * x * (x * x));
    x2 * (x * c[3] + c[2]) + (x4 * (c[4] + x) + (x * c[1] + c[0]))
}

/// c0 + c1 x + ... + c5 x^5 (`polynomial_5`).
#[inline(always)]
fn polynomial_5<T: Real>(x: T, c: [T; 6]) -> T {
    let (x2, x4) = (x * x, x * x * (x * x));
    (c[3] * x + c[2]) * x2 + ((c[5] * x + c[4]) * x4 + (c[1] * x + c[0]))
}

/// Cephes atan.c's rational approximation: atan(z) for |z| <= 0.66, plus `fac` (the low bits of
/// the reduction's offset) and then `base` (its high part: 0, pi/4 or pi/2).
#[inline(always)]
fn atan_reduced<F: Fetch, T: Real>(z: T, fac: T, base: T) -> T {
    static P: Constants<5> = Constants::new([
        -6.485021904942025371773E1,
        -1.228866684490136173410E2,
        -7.500855792314704667340E1,
        -1.615753718733365076637E1,
        -8.750608600031904122785E-1,
    ]);
    static Q: Constants<5> = Constants::new([
        1.945506571482613964425E2,
        4.853903996359136964868E2,
        4.328810604912902668951E2,
        1.650270098316988542046E2,
        2.485846490142306297962E1,
    ]);
    let zz = z * z;
    let re = polynomial_4(zz, F::fetch::<T, _>(&P)) / polynomial_5n(zz, F::fetch::<T, _>(&Q)) * (z * zz) + z;
    // Cephes adds the correction to the small part first: base + fac would round back to base
    // (fac is below half an ulp of pi/4 and pi/2) and lose it.
    (re + fac) + base
}

/// pi/2 - FRAC_PI_2: the low bits of pi/2.
const MORE_BITS: f64 = 6.123233995736765886130E-17;

/// atan(t) for t >= 0 (Cephes atan.c): t reduced to |z| <= tan(pi/8) by
/// z = t (t < 0.66), (t - 1)/(t + 1) (up to tan(3 pi/8) = 1 + sqrt 2), -1/t (beyond),
/// with pi/4 or pi/2 (and the low bits of pi/2) added back.
#[inline(always)]
fn atan_nonnegative<F: Fetch, T: Real>(t: T) -> T {
    static BOUNDS: Constants<7> =
        Constants::new([std::f64::consts::SQRT_2 + 1.0, 0.66, FRAC_PI_4, FRAC_PI_2, MORE_BITS * 0.5, MORE_BITS, 1.0]);
    let [big, small, quarter, half, more_half, more, one] = F::fetch::<T, _>(&BOUNDS);
    let zero = T::splat(0.0);
    let not_big = t.le(big);
    let not_small = t.ge(small);
    let base = T::select(not_small, T::select(not_big, quarter, half), zero);
    let fac = T::select(not_small, T::select(not_big, more_half, more), zero);
    let a = T::select(not_big, t, zero);
    let a = T::select(not_small, a - one, a);
    let b = T::select(not_big, one, zero);
    let b = T::select(not_small, b + t, b);
    atan_reduced::<F, T>(a / b, fac, base)
}

/// atan(num / den) for 0 <= num <= den (so num / den <= 1): `atan_nonnegative`'s reduction
/// taken from num and den in one division, z = num / den below 0.66 and
/// (num - den) / (num + den) = (t - 1) / (t + 1) from there, instead of dividing twice (a
/// division is the stage's slowest instruction). Two roundings before the approximation
/// instead of three: num - den is exact there (Sterbenz: den / 2 <= num <= den), as t - 1 was.
/// For the magnitudes the model meets: num + den overflows only beyond 8.9e307.
#[inline(always)]
fn atan_of_ratio<F: Fetch, T: Real>(num: T, den: T) -> T {
    static BOUNDS: Constants<3> = Constants::new([0.66, FRAC_PI_4, MORE_BITS * 0.5]);
    let [small, quarter, more_half] = F::fetch::<T, _>(&BOUNDS);
    let zero = T::splat(0.0);
    let not_small = num.ge(small * den);
    let base = T::select(not_small, quarter, zero);
    let fac = T::select(not_small, more_half, zero);
    let a = T::select(not_small, num - den, num);
    let b = T::select(not_small, num + den, den);
    atan_reduced::<F, T>(a / b, fac, base)
}

/// atan(x).
#[inline(always)]
pub fn atan<T: Real>(x: T) -> T {
    atan_by::<Loaded, T>(x)
}

#[inline(always)]
fn atan_by<F: Fetch, T: Real>(x: T) -> T {
    let re = atan_nonnegative::<F, T>(x.abs());
    T::select(x.sign_bit(), -re, re)
}

/// atan2(y, x) in (-pi, pi], with atan2(+-0, +-0) = +-0 or +-pi by the signs as libm.
#[inline(always)]
pub fn atan2<T: Real>(y: T, x: T) -> T {
    atan2_by::<Loaded, T>(y, x)
}

#[inline(always)]
fn atan2_by<F: Fetch, T: Real>(y: T, x: T) -> T {
    let (x1, y1) = (x.abs(), y.abs());
    let swap = y1.gt(x1);
    let (num, den) = (T::select(swap, x1, y1), T::select(swap, y1, x1));
    let re = atan_of_ratio::<F, T>(num, den); // 0/0 when both are zero: replaced below
    let zero = T::splat(0.0);
    let re = T::select(x.eq(zero) & y.eq(zero), zero, re);
    let re = T::select(swap, T::splat(FRAC_PI_2) - re, re);
    let re = T::select(x.sign_bit(), T::splat(PI) - re, re);
    T::select(y.sign_bit(), -re, re)
}

/// (sin x, cos x) (Cephes sin.c): x reduced by the nearest multiple q of pi/2 in three parts
/// (Cody-Waite), the two polynomials on [-pi/4, pi/4], swapped and signed by q mod 4.
#[inline(always)]
pub fn sin_cos<T: Real>(x: T) -> (T, T) {
    sin_cos_by::<Loaded, T>(x)
}

#[inline(always)]
fn sin_cos_by<F: Fetch, T: Real>(x: T) -> (T, T) {
    static SIN: Constants<6> = Constants::new([
        -1.66666666666666307295E-1,
        8.33333333332211858878E-3,
        -1.98412698295895385996E-4,
        2.75573136213857245213E-6,
        -2.50507477628578072866E-8,
        1.58962301576546568060E-10,
    ]);
    static COS: Constants<6> = Constants::new([
        4.16666666666665929218E-2,
        -1.38888888888730564116E-3,
        2.48015872888517045348E-5,
        -2.75573141792967388112E-7,
        2.08757008419747316778E-9,
        -1.13585365213876817300E-11,
    ]);
    // pi/2 in three parts (DP1, DP2, DP3); adding 1.5 2^52 rounds to an integer (to nearest,
    // ties to even: the spacing there is 1) and leaves that integer q in the low bits of the
    // sum, for q < 2^51; beyond 2^50, libm.
    static REDUCTION: Constants<7> = Constants::new([
        2.0 / PI,
        1.5 * (1u64 << 52) as f64,
        7.853981554508209228515625E-1 * 2.,
        7.94662735614792836714E-9 * 2.,
        3.06161699786838294307E-17 * 2.,
        0.5,
        (1u64 << 50) as f64,
    ]);
    let [two_over_pi, rounder, dp1, dp2, dp3, half, largest] = F::fetch::<T, _>(&REDUCTION);
    let s = T::splat;
    let xa = x.abs();
    let shifted = xa * two_over_pi + rounder;
    let y = shifted - rounder;
    let r = xa - y * dp1;
    let r = r - y * dp2;
    let r = r - y * dp3;
    let r2 = r * r;
    let ps = polynomial_5(r2, F::fetch::<T, _>(&SIN));
    let pc = polynomial_5(r2, F::fetch::<T, _>(&COS));
    let sin_r = (r * r2) * ps + r;
    let cos_r = (r2 * r2) * pc + (s(1.0) - r2 * half);
    let (odd, two) = (shifted.bit(0), shifted.bit(1));
    let sin = T::select(odd, cos_r, sin_r);
    let cos = T::select(odd, sin_r, cos_r);
    let sin = T::select(two ^ x.sign_bit(), -sin, sin);
    let cos = T::select(odd ^ two, -cos, cos);
    let outside = !xa.lt(largest); // also NaN
    if T::any(outside) {
        let (libm_sin, libm_cos) = sin_cos_libm(x);
        return (T::select(outside, libm_sin, sin), T::select(outside, libm_cos, cos));
    }
    (sin, cos)
}

/// libm's sine and cosine lane by lane, for [`sin_cos`]'s huge or NaN arguments. Out of line and
/// cold: inlined, LLVM computes libm's `sincos` of every lane before the branch (the intrinsics
/// are speculatable), which more than doubled the cost of an inlined `sin_cos`.
#[cold]
#[inline(never)]
fn sin_cos_libm<T: Real>(x: T) -> (T, T) {
    (x.map(f64::sin), x.map(f64::cos))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::lanes::{F64x4, LANES};
    use std::f64::consts::{FRAC_PI_2, PI};

    /// atan2(y[i], x[i]) for every i into `out`, four lanes at a time (the last block padded).
    fn atan2_into(y: &[f64], x: &[f64], out: &mut Vec<f64>) {
        debug_assert_eq!(y.len(), x.len());
        out.clear();
        for (a, b) in y.chunks(LANES).zip(x.chunks(LANES)) {
            let v = atan2(F64x4::load(a, 0.0), F64x4::load(b, 1.0));
            out.extend_from_slice(&v.0[..a.len()]);
        }
    }

    /// sin(x[i]) and cos(x[i]) for every i into `sin` and `cos`.
    fn sin_cos_into(x: &[f64], sin: &mut Vec<f64>, cos: &mut Vec<f64>) {
        sin.clear();
        cos.clear();
        for c in x.chunks(LANES) {
            let (s, co) = sin_cos(F64x4::load(c, 0.0));
            sin.extend_from_slice(&s.0[..c.len()]);
            cos.extend_from_slice(&co.0[..c.len()]);
        }
    }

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
        assert_eq!(out.len(), ys.len(), "every point is checked");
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
        // NaN in either argument is NaN, as libm's (not the 0 that only both zeros give).
        for (y, x) in [(f64::NAN, 0.0), (0.0, f64::NAN), (f64::NAN, 1.0), (1.0, f64::NAN)] {
            assert!(atan2(y, x).is_nan(), "atan2({y}, {x}) = {}", atan2(y, x));
        }
    }

    /// Where the reduction adds pi/4 or pi/2 to a zero approximation (t = 1, y = x, t beyond any
    /// bound) the result is the double nearest the exact value: the low bits of pi/2 that
    /// Cephes carries (`MORE_BITS`, and half of them for pi/4) are below half an ulp of it, so
    /// they round away exactly when they are the right ones (twice them would round up).
    #[test]
    fn the_arctangents_of_the_reductions_offsets_are_correctly_rounded() {
        assert_eq!((atan(1.0), atan(-1.0)), (FRAC_PI_4, -FRAC_PI_4));
        assert_eq!((atan(1e300), atan(-1e300), atan(f64::INFINITY)), (FRAC_PI_2, -FRAC_PI_2, FRAC_PI_2));
        for y in [1e-3, 1.0, 7.5, 1e4] {
            assert_eq!(atan2(y, y), FRAC_PI_4, "atan2({y}, {y})");
            assert_eq!(atan2(-y, -y), (-y).atan2(-y), "atan2(-{y}, -{y}): -3 pi / 4");
            assert_eq!(atan2(y, 0.0), FRAC_PI_2, "atan2({y}, 0)");
        }
        let lanes = F64x4([1.0, -1.0, 1e300, 2.0]);
        assert_eq!(atan(lanes).0, [FRAC_PI_4, -FRAC_PI_4, FRAC_PI_2, atan(2.0)], "the lanes are the scalars");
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
        assert_eq!((s.len(), c.len()), (xs.len(), xs.len()), "every point is checked");
        for ((&x, &s), &c) in xs.iter().zip(&s).zip(&c) {
            for (got, want) in [(s, x.sin()), (c, x.cos())] {
                let err = (got - want).abs();
                assert!(err <= 2.0 * f64::EPSILON * want.abs().max(1.0 / 64.0), "{x}: {got} vs {want}");
            }
            assert_eq!((s.to_bits(), c.to_bits()), (sin_cos(x).0.to_bits(), sin_cos(x).1.to_bits()));
        }
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
    }

    /// Beyond 2^50, where the reduction by pi/2 in three parts no longer holds, and for NaN, the
    /// lanes take libm's sine and cosine: its bits, lane by lane, next to in-range lanes.
    #[test]
    fn huge_and_nan_arguments_are_libms() {
        let x = F64x4([1e20, -3.0e15, f64::NAN, 0.5]);
        let (s, c) = sin_cos(x);
        for k in 0..2 {
            assert_eq!(
                (s.0[k].to_bits(), c.0[k].to_bits()),
                (x.0[k].sin().to_bits(), x.0[k].cos().to_bits()),
                "{}",
                x.0[k]
            );
        }
        assert!(s.0[2].is_nan() && c.0[2].is_nan());
        assert_eq!((s.0[3], c.0[3]), sin_cos(0.5), "the in-range lane keeps its own");
    }

    /// The two routes of the constants (`Loaded`: the module's functions; `Seen`: `seen::`)
    /// are the same values, so the same bits: in lanes and in one lane, over angles of several
    /// turns and ratios of every size.
    #[test]
    fn loaded_and_seen_constants_give_the_same_bits() {
        let (x, y) = (points(4000, 40.0), points(4000, 3e3));
        let bits = |v: F64x4| v.0.map(f64::to_bits);
        for ((a, b), t) in x.chunks(LANES).zip(y.chunks(LANES)).zip(points(1000, 1e4).chunks(LANES)) {
            let (a, b, t) = (F64x4::load(a, 0.0), F64x4::load(b, 0.0), F64x4::load(t, 0.0));
            let (s, c) = (sin_cos(a), seen::sin_cos(a));
            assert_eq!((bits(s.0), bits(s.1)), (bits(c.0), bits(c.1)), "sin_cos {a:?}");
            assert_eq!(bits(atan2(b, a)), bits(seen::atan2(b, a)), "atan2 {b:?} {a:?}");
            assert_eq!(bits(atan(t)), bits(seen::atan(t)), "atan {t:?}");
            for k in 0..LANES {
                assert_eq!(sin_cos(a.0[k]), seen::sin_cos(a.0[k]));
                assert_eq!(atan2(b.0[k], a.0[k]).to_bits(), seen::atan2(b.0[k], a.0[k]).to_bits());
                assert_eq!(atan(t.0[k]).to_bits(), seen::atan(t.0[k]).to_bits());
            }
        }
    }
}
