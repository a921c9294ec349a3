//! One number or four: the type the stage's equations are written over (`Real`), so that the
//! same source computes one UAV (`f64`: the outputs, Model Exchange) or four at a time (`F64x4`:
//! the RK4 stages), with the same operations in the same order and therefore the same bits.
//!
//! `F64x4` is a plain `[f64; 4]` whose operations are lane-by-lane loops that the compiler turns
//! into SIMD instructions: two-wide SSE2 in the portable x86-64 build, four-wide AVX2 in the
//! stage's version for CPUs that have it (`formation/isa.rs`, chosen at run time). Only
//! correctly rounded IEEE operations (+, -, *, /, sqrt) and exact ones (comparisons, selections,
//! sign flips) are used, never a fused multiply-add, so every instruction set gives the same
//! bits.
//!
//! Branches become selections: both sides are computed and a mask picks one per lane. A side
//! that is not picked may hold anything (a division by zero, say), as it never reaches a result.

use std::ops::{Add, BitAnd, BitOr, BitXor, Div, Mul, Neg, Not, Sub};

/// The lane width of `F64x4`.
pub const LANES: usize = 4;

/// A real number, or several side by side (lanes). The comparisons give masks; `select` picks
/// per lane. Implemented by `f64` (one lane, masks are `bool`) and `F64x4`.
pub trait Real:
    Copy
    + Default
    + std::fmt::Debug
    + PartialEq
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    type Mask: Copy
        + std::fmt::Debug
        + PartialEq
        + BitAnd<Output = Self::Mask>
        + BitOr<Output = Self::Mask>
        + BitXor<Output = Self::Mask>
        + Not<Output = Self::Mask>;

    fn splat(v: f64) -> Self;
    fn sqrt(self) -> Self;
    /// |x| (clears the sign bit).
    fn abs(self) -> Self;
    fn lt(self, o: Self) -> Self::Mask;
    fn le(self, o: Self) -> Self::Mask;
    fn gt(self, o: Self) -> Self::Mask;
    fn ge(self, o: Self) -> Self::Mask;
    fn eq(self, o: Self) -> Self::Mask;
    /// The sign bit is set (negative numbers and -0).
    fn sign_bit(self) -> Self::Mask;
    /// Bit `k` of the IEEE representation is set.
    fn bit(self, k: u32) -> Self::Mask;
    /// `a` where `m`, else `b`.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    /// Some lane of `m` is set.
    fn any(m: Self::Mask) -> bool;
    /// The constants of `table` in this type (`Constants`).
    fn constants<const K: usize>(table: &'static Constants<K>) -> [Self; K];
    /// `f` lane by lane (the exceptional cases that have no lane version).
    fn map(self, f: impl Fn(f64) -> f64) -> Self;

    /// `f64::clamp` for numbers (NaN stays NaN): lo where x < lo, hi where x > hi.
    #[inline(always)]
    fn clamp(self, lo: Self, hi: Self) -> Self {
        let x = Self::select(self.lt(lo), lo, self);
        Self::select(x.gt(hi), hi, x)
    }

    /// The larger of the two (`o` where self < o; NaN in self stays).
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        Self::select(self.lt(o), o, self)
    }
}

impl Real for f64 {
    type Mask = bool;

    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn lt(self, o: Self) -> bool {
        self < o
    }
    #[inline(always)]
    fn le(self, o: Self) -> bool {
        self <= o
    }
    #[inline(always)]
    fn gt(self, o: Self) -> bool {
        self > o
    }
    #[inline(always)]
    fn ge(self, o: Self) -> bool {
        self >= o
    }
    #[inline(always)]
    fn eq(self, o: Self) -> bool {
        self == o
    }
    #[inline(always)]
    fn sign_bit(self) -> bool {
        self.is_sign_negative()
    }
    #[inline(always)]
    fn bit(self, k: u32) -> bool {
        (self.to_bits() >> k) & 1 == 1
    }
    #[inline(always)]
    fn select(m: bool, a: Self, b: Self) -> Self {
        if m { a } else { b }
    }
    #[inline(always)]
    fn any(m: bool) -> bool {
        m
    }
    #[inline(always)]
    fn constants<const K: usize>(table: &'static Constants<K>) -> [f64; K] {
        table.scalars
    }
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        f(self)
    }
}

/// Four doubles, one per lane (`Default`: zeros).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C, align(32))]
pub struct F64x4(pub [f64; LANES]);

/// A mask of four lanes: all ones (set) or all zeros (`Default`: none set).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[repr(C, align(32))]
pub struct M64x4(pub [u64; LANES]);

impl F64x4 {
    /// The first `n` lanes from `values`, the others `pad` (a value at which the caller's
    /// function is defined).
    #[inline(always)]
    pub fn load(values: &[f64], pad: f64) -> Self {
        let mut lane = [pad; LANES];
        let n = values.len().min(LANES);
        lane[..n].copy_from_slice(&values[..n]);
        F64x4(lane)
    }

    /// Lane `k`.
    #[inline(always)]
    pub fn lane(self, k: usize) -> f64 {
        self.0[k]
    }
}

impl M64x4 {
    /// Lane `k` is set.
    #[inline(always)]
    pub fn lane(self, k: usize) -> bool {
        self.0[k] != 0
    }
}

/// `[e(0), e(1), e(2), e(3)]` for an expression `e` of the lane index `k`, written out as code
/// (a closure called four times is not always inlined, and a call per lane costs more than the
/// lane's arithmetic): `each_lane!(|k| angles[i + k].phi)`.
#[macro_export]
macro_rules! each_lane {
    (|$k:ident| $e:expr) => {
        [{ let $k = 0usize; $e }, { let $k = 1usize; $e }, { let $k = 2usize; $e }, { let $k = 3usize; $e }]
    };
}

/// The lanes `e(k)` of the first `n` (the rest `pad`) as an `F64x4`: a gather of a field of
/// n structs, `gather!(n, pad, |k| xs[k].north)`.
#[macro_export]
macro_rules! gather {
    ($n:expr, $pad:expr, |$k:ident| $e:expr) => {{
        let (n, pad): (usize, f64) = ($n, $pad);
        match n == $crate::model::lanes::LANES {
            // A full block (all but the last): no lane to pad, no test per lane.
            true => $crate::model::lanes::F64x4($crate::each_lane!(|$k| $e)),
            false => $crate::model::lanes::F64x4($crate::each_lane!(|$k| if $k < n { $e } else { pad })),
        }
    }};
}

/// The mask of the lanes where the condition `e(k)` holds.
#[macro_export]
macro_rules! mask {
    (|$k:ident| $e:expr) => {
        $crate::model::lanes::M64x4($crate::each_lane!(|$k| if $e { u64::MAX } else { 0 }))
    };
}

/// `[f(a[0], b[0]), ...]`, written out so that the compiler sees four independent lanes.
macro_rules! lanewise {
    ($a:expr, $b:expr, $f:expr) => {{
        let (a, b, f) = ($a, $b, $f);
        [f(a[0], b[0]), f(a[1], b[1]), f(a[2], b[2]), f(a[3], b[3])]
    }};
}

macro_rules! float_op {
    ($trait:ident, $method:ident, $op:tt) => {
        impl $trait for F64x4 {
            type Output = F64x4;
            #[inline(always)]
            fn $method(self, o: F64x4) -> F64x4 {
                F64x4(lanewise!(self.0, o.0, |a: f64, b: f64| a $op b))
            }
        }
    };
}
float_op!(Add, add, +);
float_op!(Sub, sub, -);
float_op!(Mul, mul, *);
float_op!(Div, div, /);

impl Neg for F64x4 {
    type Output = F64x4;
    #[inline(always)]
    fn neg(self) -> F64x4 {
        F64x4(self.0.map(|a| -a))
    }
}

macro_rules! mask_op {
    ($trait:ident, $method:ident, $op:tt) => {
        impl $trait for M64x4 {
            type Output = M64x4;
            #[inline(always)]
            fn $method(self, o: M64x4) -> M64x4 {
                M64x4(lanewise!(self.0, o.0, |a: u64, b: u64| a $op b))
            }
        }
    };
}
mask_op!(BitAnd, bitand, &);
mask_op!(BitOr, bitor, |);
mask_op!(BitXor, bitxor, ^);

impl Not for M64x4 {
    type Output = M64x4;
    #[inline(always)]
    fn not(self) -> M64x4 {
        M64x4(self.0.map(|a| !a))
    }
}

/// All ones where `c`.
#[inline(always)]
fn ones(c: bool) -> u64 {
    (c as u64).wrapping_neg()
}

impl Real for F64x4 {
    type Mask = M64x4;

    #[inline(always)]
    fn splat(v: f64) -> Self {
        F64x4([v; LANES])
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        F64x4(self.0.map(f64::sqrt))
    }
    #[inline(always)]
    fn abs(self) -> Self {
        F64x4(self.0.map(|a| f64::from_bits(a.to_bits() & !(1 << 63))))
    }
    #[inline(always)]
    fn lt(self, o: Self) -> M64x4 {
        M64x4(lanewise!(self.0, o.0, |a: f64, b: f64| ones(a < b)))
    }
    #[inline(always)]
    fn le(self, o: Self) -> M64x4 {
        M64x4(lanewise!(self.0, o.0, |a: f64, b: f64| ones(a <= b)))
    }
    #[inline(always)]
    fn gt(self, o: Self) -> M64x4 {
        M64x4(lanewise!(self.0, o.0, |a: f64, b: f64| ones(a > b)))
    }
    #[inline(always)]
    fn ge(self, o: Self) -> M64x4 {
        M64x4(lanewise!(self.0, o.0, |a: f64, b: f64| ones(a >= b)))
    }
    #[inline(always)]
    fn eq(self, o: Self) -> M64x4 {
        M64x4(lanewise!(self.0, o.0, |a: f64, b: f64| ones(a == b)))
    }
    #[inline(always)]
    fn sign_bit(self) -> M64x4 {
        M64x4(self.0.map(|a| ((a.to_bits() as i64) >> 63) as u64))
    }
    #[inline(always)]
    fn bit(self, k: u32) -> M64x4 {
        M64x4(self.0.map(|a| ((a.to_bits() >> k) & 1).wrapping_neg()))
    }
    #[inline(always)]
    fn select(m: M64x4, a: Self, b: Self) -> Self {
        // A lane is all ones or all zeros, so a test of it is the bitwise choice, and the
        // compiler makes it one blend instruction (not an and, an and-not and an or).
        let pick = |m: u64, (a, b): (f64, f64)| if m != 0 { a } else { b };
        let ab = lanewise!(a.0, b.0, |a, b| (a, b));
        F64x4(lanewise!(m.0, ab, pick))
    }
    #[inline(always)]
    fn any(m: M64x4) -> bool {
        (m.0[0] | m.0[1] | m.0[2] | m.0[3]) != 0
    }
    #[inline(always)]
    fn constants<const K: usize>(table: &'static Constants<K>) -> [F64x4; K] {
        let lanes = opaque(&table.lanes);
        // SAFETY: `opaque` returns the pointer it was given, to `table.lanes`, which is 'static.
        unsafe { *lanes }
    }
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        F64x4(self.0.map(f))
    }
}

/// Constants of the lanes' functions (polynomial coefficients, reduction bounds) with their
/// splats beside them. AVX2 has no broadcasting memory operand: a splat constant the compiler
/// can see costs a `vbroadcastsd` into a register at every use (78 per block and stage in the
/// kinematic rates), or a register held across the stage, which AVX2's sixteen cannot spare.
/// Read as `F64x4` through a pointer the optimizer does not see through (`opaque`), each
/// constant is a 32-byte load that can be folded into the one instruction that takes it. The
/// values, and so the bits, are the same; `f64` takes the scalars.
pub struct Constants<const K: usize> {
    scalars: [f64; K],
    lanes: [F64x4; K],
}

impl<const K: usize> Constants<K> {
    pub const fn new(scalars: [f64; K]) -> Self {
        let mut lanes = [F64x4([0.0; LANES]); K];
        let mut i = 0;
        while i < K {
            lanes[i] = F64x4([scalars[i]; LANES]);
            i += 1;
        }
        Constants { scalars, lanes }
    }

    /// The constants as splats whose values the compiler sees.
    #[inline(always)]
    pub fn seen<T: Real>(&'static self) -> [T; K] {
        // A loop, not `array::map`, which is not always inlined into the 6-DOF's stages.
        let mut splats = [T::splat(0.0); K];
        for (splat, &c) in splats.iter_mut().zip(&self.scalars) {
            *splat = T::splat(c);
        }
        splats
    }
}

/// `p` itself, through an empty `asm!` statement: the optimizer no longer knows what `p` points
/// at, so it loads what is read there instead of folding the known values into splats. The
/// statement reads and writes no memory (`pure, nomem`): it costs no instruction and may be
/// hoisted out of loops.
#[inline(always)]
fn opaque<P>(p: *const P) -> *const P {
    #[cfg(any(target_arch = "x86_64", target_arch = "aarch64"))]
    {
        let mut p = p;
        // SAFETY: an empty instruction template; it only claims to change the register that
        // holds `p`.
        #[allow(clippy::pointers_in_nomem_asm_block)] // it does not read through `p`
        unsafe {
            std::arch::asm!("/* {0} */", inout(reg) p, options(pure, nomem, nostack, preserves_flags))
        };
        p
    }
    #[cfg(not(any(target_arch = "x86_64", target_arch = "aarch64")))]
    p
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every operation of `F64x4` is its `f64` operation in each lane, masks included (the
    /// property the bit-for-bit agreement of scalar and lanes rests on).
    #[test]
    fn lanes_are_the_scalar_operations() {
        let a = F64x4([1.5, -0.0, 3.0, -7.25]);
        let b = F64x4([1.5, 0.0, -2.0, 8.0]);
        let each =
            |v: F64x4, f: &dyn Fn(f64, f64) -> f64| (0..4).all(|k| v.0[k].to_bits() == f(a.0[k], b.0[k]).to_bits());
        assert!(each(a + b, &|x, y| x + y) && each(a - b, &|x, y| x - y));
        assert!(each(a * b, &|x, y| x * y) && each(a / b, &|x, y| x / y));
        assert!(each(-a, &|x, _| -x) && each(a.abs(), &|x, _| x.abs()) && each(a.sqrt(), &|x, _| x.sqrt()));
        assert!(
            each(a.max(b), &|x, y| Real::max(x, y))
                && each(a.clamp(b, b + F64x4::splat(1.0)), &|x, y| x.clamp(y, y + 1.0))
        );
        type Comparison = fn(f64, f64) -> bool;
        let masks: [(M64x4, Comparison); 5] = [
            (a.lt(b), |x, y| x < y),
            (a.le(b), |x, y| x <= y),
            (a.gt(b), |x, y| x > y),
            (a.ge(b), |x, y| x >= y),
            (a.eq(b), |x, y| x == y),
        ];
        for (m, f) in masks {
            assert!((0..4).all(|k| m.lane(k) == f(a.0[k], b.0[k])));
            let picked = F64x4::select(m, a, b);
            assert!((0..4).all(|k| picked.0[k].to_bits() == f64::select(m.lane(k), a.0[k], b.0[k]).to_bits()));
        }
        assert_eq!(a.sign_bit(), crate::mask!(|k| [false, true, false, true][k]));
        // The lowest exponent bit: 1 (2^0, biased 1023), 2 and 3 (biased 1024), 4 (1025).
        assert_eq!(F64x4([1.0, 2.0, 3.0, 4.0]).bit(52), crate::mask!(|k| [true, false, false, true][k]));
        assert!(!F64x4::any(crate::mask!(|k| k > 3)) && F64x4::any(crate::mask!(|k| k == 2)));
        // Any number of set lanes, in any places (set lanes are all ones: two of them cancel in
        // an exclusive or).
        for set in 1..16_usize {
            assert!(F64x4::any(crate::mask!(|k| set >> k & 1 == 1)), "lanes {set:04b}");
        }
        // One lane: `any` is the mask itself. (Its callers only skip a slow path with it, whose
        // selection gives the fast path's bits where no lane needs it, so no result shows it.)
        assert!(!<f64 as Real>::any(false) && <f64 as Real>::any(true));
    }
}
