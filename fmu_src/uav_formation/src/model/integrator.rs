//! Fixed-step classical Runge-Kutta (RK4) over named state structs (model.md section 5, last paragraph).

/// A continuous state that RK4 can combine linearly. Implemented field by field on named structs,
/// so that no model needs to flatten itself into a numbered array.
pub trait StateVector: Clone {
    /// `self + h * rate`, where `rate` is a time derivative of the same shape.
    fn add_scaled(&self, h: f64, rate: &Self) -> Self;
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

#[cfg(test)]
mod tests {
    use super::*;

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
}
