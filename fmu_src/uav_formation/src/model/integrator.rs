//! Fixed-step classical Runge-Kutta (RK4) over named state structs (model.md section 5, last paragraph).

/// A continuous state that RK4 can combine linearly. Implemented field by field on named structs,
/// so that no model needs to flatten itself into a numbered array.
pub trait StateVector: Clone {
    /// `self + h * rate`, where `rate` is a time derivative of the same shape.
    fn add_scaled(&self, h: f64, rate: &Self) -> Self;

    /// The numbers of `states` in order, for a state that is nothing but its `f64` fields (a
    /// `#[repr(C)]` struct, `bytemuck::Pod`) and whose `add_scaled` is `x + h r` field by field:
    /// the buffers' combinations then run over one slice of numbers, which the compiler
    /// vectorizes, with the same operations and so the same bits. `None` (the default): state by
    /// state through `add_scaled`.
    fn numbers(states: &[Self]) -> Option<&[f64]> {
        let _ = states;
        None
    }

    /// [`StateVector::numbers`], writable.
    fn numbers_mut(states: &mut [Self]) -> Option<&mut [f64]> {
        let _ = states;
        None
    }
}

/// `out = x + h rate` element by element (over the numbers where the state has them), in the
/// widest version of the loop this CPU runs.
pub fn set_scaled_slice<T: StateVector>(out: &mut [T], x: &[T], h: f64, rate: &[T]) {
    if let (Some(xs), Some(rs), Some(os)) = (T::numbers(x), T::numbers(rate), T::numbers_mut(out)) {
        return numbers::set_scaled(os, xs, h, rs);
    }
    set_scaled_slice_in(out, x, h, rate)
}

/// [`set_scaled_slice`] inlined into its caller, compiled for the caller's instruction set: for
/// a caller that has chosen it already (the formation's one-thread RK4 step,
/// `formation/one_thread_step.rs`, compiled twice in `formation/isa.rs`).
#[inline(always)]
pub fn set_scaled_slice_in<T: StateVector>(out: &mut [T], x: &[T], h: f64, rate: &[T]) {
    if let (Some(xs), Some(rs), Some(os)) = (T::numbers(x), T::numbers(rate), T::numbers_mut(out)) {
        return numbers::set_scaled_in(os, xs, h, rs);
    }
    for ((o, x), r) in out.iter_mut().zip(x).zip(rate) {
        *o = x.add_scaled(h, r);
    }
}

/// `x = (((x + h1 k1) + h2 k2) + h3 k3) + h4 k4` element by element (over the numbers where the
/// state has them): the operations of `rk4_step_at`'s last line in its order, in the widest
/// version of the loop this CPU runs.
pub fn add_scaled4_slice<T: StateVector>(x: &mut [T], terms: [(f64, &[T]); 4]) {
    let [(h1, k1), (h2, k2), (h3, k3), (h4, k4)] = terms;
    let numbers = (T::numbers(k1), T::numbers(k2), T::numbers(k3), T::numbers(k4));
    if let ((Some(a), Some(b), Some(c), Some(d)), Some(xs)) = (numbers, T::numbers_mut(x)) {
        return numbers::add_scaled4(xs, [(h1, a), (h2, b), (h3, c), (h4, d)]);
    }
    add_scaled4_slice_in(x, terms)
}

/// `out = (((x + h1 k1) + h2 k2) + h3 k3) + h4 k4` element by element: [`add_scaled4_slice`]
/// into another buffer (the pooled step's end state, `formation/pooled_step.rs`), the same
/// operations in the same order.
pub fn set_sum4_slice<T: StateVector>(out: &mut [T], x: &[T], terms: [(f64, &[T]); 4]) {
    let [(h1, k1), (h2, k2), (h3, k3), (h4, k4)] = terms;
    let numbers = (T::numbers(k1), T::numbers(k2), T::numbers(k3), T::numbers(k4));
    if let ((Some(a), Some(b), Some(c), Some(d)), Some(xs), Some(os)) = (numbers, T::numbers(x), T::numbers_mut(out)) {
        return numbers::set_sum4(os, xs, [(h1, a), (h2, b), (h3, c), (h4, d)]);
    }
    for (((((o, x), a), b), c), d) in out.iter_mut().zip(x).zip(k1).zip(k2).zip(k3).zip(k4) {
        *o = x.add_scaled(h1, a).add_scaled(h2, b).add_scaled(h3, c).add_scaled(h4, d);
    }
}

/// [`add_scaled4_slice`] inlined into its caller, like [`set_scaled_slice_in`].
#[inline(always)]
pub fn add_scaled4_slice_in<T: StateVector>(x: &mut [T], [(h1, k1), (h2, k2), (h3, k3), (h4, k4)]: [(f64, &[T]); 4]) {
    let numbers = (T::numbers(k1), T::numbers(k2), T::numbers(k3), T::numbers(k4));
    if let ((Some(a), Some(b), Some(c), Some(d)), Some(xs)) = (numbers, T::numbers_mut(x)) {
        return numbers::add_scaled4_in(xs, [(h1, a), (h2, b), (h3, c), (h4, d)]);
    }
    for ((((x, a), b), c), d) in x.iter_mut().zip(k1).zip(k2).zip(k3).zip(k4) {
        *x = x.add_scaled(h1, a).add_scaled(h2, b).add_scaled(h3, c).add_scaled(h4, d);
    }
}

impl StateVector for f64 {
    fn add_scaled(&self, h: f64, rate: &Self) -> Self {
        self + h * rate
    }
}

impl<T: StateVector> StateVector for Vec<T> {
    fn add_scaled(&self, h: f64, rate: &Self) -> Self {
        debug_assert_eq!(self.len(), rate.len());
        self.iter().zip(rate).map(|(x, r)| x.add_scaled(h, r)).collect()
    }
}

/// The combinations over slices of numbers, compiled for the build's baseline and, on an x86-64
/// CPU that has it, for AVX2 (four numbers per instruction; plain IEEE operations, no fused
/// multiply-add, so both give the same bits), chosen when called, as the stage's halves are
/// (`formation/isa.rs`).
mod numbers {
    /// Numbers per pass of the loops below: one AVX2 register. In passes of four and then one by
    /// one, so that the short slices of a small formation (20 numbers for 4 kinematic UAVs) do not
    /// pay for the compiler's wider unrolled loop and its long remainder.
    const WIDTH: usize = 4;

    #[inline(always)]
    pub(super) fn set_scaled_in(out: &mut [f64], x: &[f64], h: f64, r: &[f64]) {
        let n = out.len().min(x.len()).min(r.len());
        let (out, x, r) = (&mut out[..n], &x[..n], &r[..n]);
        let wide = out.chunks_exact_mut(WIDTH).zip(x.chunks_exact(WIDTH)).zip(r.chunks_exact(WIDTH));
        for ((o, x), r) in wide {
            for k in 0..WIDTH {
                o[k] = x[k] + h * r[k];
            }
        }
        let rest = n - n % WIDTH;
        for ((o, x), r) in out[rest..].iter_mut().zip(&x[rest..]).zip(&r[rest..]) {
            *o = x + h * r;
        }
    }

    #[inline(always)]
    pub(super) fn add_scaled4_in(x: &mut [f64], [(h1, a), (h2, b), (h3, c), (h4, d)]: [(f64, &[f64]); 4]) {
        let n = x.len().min(a.len()).min(b.len()).min(c.len()).min(d.len());
        let (x, a, b, c, d) = (&mut x[..n], &a[..n], &b[..n], &c[..n], &d[..n]);
        let one = |x: &mut f64, a: f64, b: f64, c: f64, d: f64| *x = (((*x + h1 * a) + h2 * b) + h3 * c) + h4 * d;
        let wide = x.chunks_exact_mut(WIDTH).zip(a.chunks_exact(WIDTH)).zip(b.chunks_exact(WIDTH));
        for (((x, a), b), (c, d)) in wide.zip(c.chunks_exact(WIDTH).zip(d.chunks_exact(WIDTH))) {
            for k in 0..WIDTH {
                one(&mut x[k], a[k], b[k], c[k], d[k]);
            }
        }
        for k in n - n % WIDTH..n {
            one(&mut x[k], a[k], b[k], c[k], d[k]);
        }
    }

    /// `out = (((x + h1 a) + h2 b) + h3 c) + h4 d`, number by number (long slices: one loop).
    #[inline(always)]
    fn set_sum4_in(out: &mut [f64], x: &[f64], [(h1, a), (h2, b), (h3, c), (h4, d)]: [(f64, &[f64]); 4]) {
        let n = out.len().min(x.len()).min(a.len()).min(b.len()).min(c.len()).min(d.len());
        let (out, x, a, b, c, d) = (&mut out[..n], &x[..n], &a[..n], &b[..n], &c[..n], &d[..n]);
        for k in 0..n {
            out[k] = (((x[k] + h1 * a[k]) + h2 * b[k]) + h3 * c[k]) + h4 * d[k];
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn set_sum4_avx2(out: &mut [f64], x: &[f64], terms: [(f64, &[f64]); 4]) {
        set_sum4_in(out, x, terms)
    }

    /// `out = (((x + h1 a) + h2 b) + h3 c) + h4 d`, in the widest version this CPU runs.
    pub(super) fn set_sum4(out: &mut [f64], x: &[f64], terms: [(f64, &[f64]); 4]) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: `set_sum4_avx2` needs AVX2, which the CPU has (checked just above).
            return unsafe { set_sum4_avx2(out, x, terms) };
        }
        set_sum4_in(out, x, terms)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn set_scaled_avx2(out: &mut [f64], x: &[f64], h: f64, r: &[f64]) {
        set_scaled_in(out, x, h, r)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn add_scaled4_avx2(x: &mut [f64], terms: [(f64, &[f64]); 4]) {
        add_scaled4_in(x, terms)
    }

    /// `out = x + h r`, number by number.
    pub(super) fn set_scaled(out: &mut [f64], x: &[f64], h: f64, r: &[f64]) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: `set_scaled_avx2` needs AVX2, which the CPU has (checked just above).
            return unsafe { set_scaled_avx2(out, x, h, r) };
        }
        set_scaled_in(out, x, h, r)
    }

    /// `x = (((x + h1 a) + h2 b) + h3 c) + h4 d`, number by number.
    pub(super) fn add_scaled4(x: &mut [f64], terms: [(f64, &[f64]); 4]) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: `add_scaled4_avx2` needs AVX2, which the CPU has (checked just above).
            return unsafe { add_scaled4_avx2(x, terms) };
        }
        add_scaled4_in(x, terms)
    }
}

/// One RK4 step of length `h` for `x' = f(x)` (the right-hand side is autonomous over a step:
/// inputs are held constant across a communication step, co-simulation's zero-order hold).
pub fn rk4_step<S: StateVector>(x: &S, h: f64, mut f: impl FnMut(&S) -> S) -> S {
    rk4_step_at(0.0, x, h, |_, x| f(x))
}

/// One RK4 step of length `h` from time `t` for `x' = f(t, x)`: the stages are evaluated at
/// t, t + h/2, t + h/2 and t + h (the formation's target moves within a communication step).
pub fn rk4_step_at<S: StateVector>(t: f64, x: &S, h: f64, mut f: impl FnMut(f64, &S) -> S) -> S {
    let k1 = f(t, x);
    let k2 = f(t + 0.5 * h, &x.add_scaled(0.5 * h, &k1));
    let k3 = f(t + 0.5 * h, &x.add_scaled(0.5 * h, &k2));
    let k4 = f(t + h, &x.add_scaled(h, &k3));
    // x + h/6 (k1 + 2 k2 + 2 k3 + k4), written as successive scaled additions.
    x.add_scaled(h / 6.0, &k1).add_scaled(h / 3.0, &k2).add_scaled(h / 3.0, &k3).add_scaled(h / 6.0, &k4)
}

/// A state that RK4 can update in place, in buffers allocated once (the formation's: a vector
/// per UAV). The same arithmetic as [`StateVector::add_scaled`], element by element, so an
/// in-place step gives the same bits as [`rk4_step_at`].
pub trait StateBuffer {
    /// `self = x + h * rate`, reusing `self`'s storage.
    fn set_scaled(&mut self, x: &Self, h: f64, rate: &Self);
    /// `self = (((self + h1 k1) + h2 k2) + h3 k3) + h4 k4`, element by element: the step's end
    /// in one pass over the state, the operations of `rk4_step_at`'s last line in its order.
    fn add_scaled4_assign(&mut self, terms: [(f64, &Self); 4]);
}

impl<T: StateVector> StateBuffer for Vec<T> {
    fn set_scaled(&mut self, x: &Self, h: f64, rate: &Self) {
        debug_assert_eq!(x.len(), rate.len());
        if self.len() != x.len() {
            self.clone_from(x); // sized once; every element is overwritten below
        }
        set_scaled_slice(self, x, h, rate);
    }
    fn add_scaled4_assign(&mut self, [(h1, k1), (h2, k2), (h3, k3), (h4, k4)]: [(f64, &Self); 4]) {
        debug_assert!([k1, k2, k3, k4].iter().all(|k| k.len() == self.len()));
        add_scaled4_slice(self, [(h1, k1), (h2, k2), (h3, k3), (h4, k4)]);
    }
}

/// The stage rates k1..k4 and the stage state of an in-place RK4 step.
#[derive(Clone, Debug, Default)]
pub struct Rk4Buffers<S> {
    pub rates: [S; 4],
    pub stage: S,
}

/// [`rk4_step_at`] in place: `x` becomes the step's end, the right-hand side `f(t, x, rate)`
/// writes into `rate`, and nothing is allocated once the buffers have the state's size. The
/// operations and their order are those of `rk4_step_at`, so the result is the same bits.
pub fn rk4_step_in_place<S: StateBuffer>(
    t: f64,
    x: &mut S,
    h: f64,
    buffers: &mut Rk4Buffers<S>,
    mut f: impl FnMut(f64, &S, &mut S),
) {
    let Rk4Buffers { rates: [k1, k2, k3, k4], stage } = buffers;
    f(t, x, k1);
    stage.set_scaled(x, 0.5 * h, k1);
    f(t + 0.5 * h, stage, k2);
    stage.set_scaled(x, 0.5 * h, k2);
    f(t + 0.5 * h, stage, k3);
    stage.set_scaled(x, h, k3);
    f(t + h, stage, k4);
    x.add_scaled4_assign([(h / 6.0, k1), (h / 3.0, k2), (h / 3.0, k3), (h / 6.0, k4)]);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The combinations over numbers are `x + h r` and the step's end number by number, in the
    /// version this CPU runs (AVX2 where it has it) and in the baseline's, the same bits, over
    /// every length up to three passes of four and beyond: passes and remainder both, each
    /// element written once from its own numbers.
    #[test]
    fn combinations_over_numbers_give_the_baseline_bits() {
        let v = |seed: f64, n: usize| -> Vec<f64> {
            (0..n).map(|i| (seed * (i as f64 + 0.5)).sin() * 1e3f64.powf((i % 5) as f64 - 2.0)).collect()
        };
        let bits = |v: &[f64]| v.iter().map(|f| f.to_bits()).collect::<Vec<_>>();
        for n in (0..=13).chain([17, 64]) {
            let (x, a, b, c, d) = (v(0.3, n), v(1.7, n), v(-2.1, n), v(0.9, n), v(3.3, n));
            let want: Vec<f64> = (0..n).map(|i| x[i] + 0.005 * a[i]).collect();
            let (mut fast, mut base) = (vec![f64::NAN; n], vec![f64::NAN; n]);
            numbers::set_scaled(&mut fast, &x, 0.005, &a);
            numbers::set_scaled_in(&mut base, &x, 0.005, &a);
            assert_eq!((bits(&fast), bits(&base)), (bits(&want), bits(&want)), "x + h r, {n} numbers");
            let (h1, h2) = (0.01 / 6.0, 0.01 / 3.0);
            let terms = [(h1, &a[..]), (h2, &b[..]), (h2, &c[..]), (h1, &d[..])];
            let want: Vec<f64> = (0..n).map(|i| (((x[i] + h1 * a[i]) + h2 * b[i]) + h2 * c[i]) + h1 * d[i]).collect();
            let (mut fast, mut base) = (x.clone(), x.clone());
            numbers::add_scaled4(&mut fast, terms);
            numbers::add_scaled4_in(&mut base, terms);
            assert_eq!((bits(&fast), bits(&base)), (bits(&want), bits(&want)), "the step's end, {n} numbers");
        }
    }

    /// Global error of RK4 on x' = -x over [0, 1] falls as h^4: halving h divides it by ~16.
    #[test]
    fn fourth_order_convergence() {
        let err = |n: u32| {
            let h = 1.0 / f64::from(n);
            let mut x = 1.0_f64;
            for _ in 0..n {
                x = rk4_step(&x, h, |x| -x);
            }
            (x - (-1.0_f64).exp()).abs()
        };
        let (e1, e2) = (err(10), err(20));
        let order = (e1 / e2).log2();
        assert!((order - 4.0).abs() < 0.1, "observed order {order}");
    }

    /// The in-place step is the allocating step, bit for bit: the same operations in the same
    /// order, on a time-dependent right-hand side with components of different scales.
    #[test]
    fn in_place_step_is_the_same_bits() {
        let f = |t: f64, x: &f64| -0.7 * x + (3.0 * t).sin() * 1e3 + x * x * 1e-4;
        let mut xs: Vec<f64> = vec![1.0, -2.5e3, 7.25e-3, 0.0];
        let mut buffers = Rk4Buffers::default();
        let mut t = 0.125;
        for _ in 0..50 {
            let expected: Vec<f64> = rk4_step_at(t, &xs, 0.01, |t, x: &Vec<f64>| x.iter().map(|x| f(t, x)).collect());
            rk4_step_in_place(t, &mut xs, 0.01, &mut buffers, |t, x: &Vec<f64>, rate: &mut Vec<f64>| {
                rate.clear();
                rate.extend(x.iter().map(|x| f(t, x)));
            });
            assert_eq!(
                xs.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                expected.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
            );
            t += 0.01;
        }
    }
}
