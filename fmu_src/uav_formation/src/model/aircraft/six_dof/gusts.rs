//! Dryden gusts (Beard & McLain, Small Unmanned Aircraft, 2012, section 4.4, eqs. 4.14-4.16 and
//! table 4.1): the body-frame gust velocity (u_wg, v_wg, w_wg) is white noise of unit intensity
//! shaped by
//!
//!   H_u(s) = sigma_u sqrt(2 V_a / L_u) / (s + V_a / L_u)
//!   H_v(s) = sigma_v sqrt(3 V_a / L_v) (s + V_a / (sqrt(3) L_v)) / (s + V_a / L_v)^2
//!   H_w(s) = sigma_w sqrt(3 V_a / L_w) (s + V_a / (sqrt(3) L_w)) / (s + V_a / L_w)^2
//!
//! With white noise n of unit intensity (E[n(t) n(t + tau)] = delta(tau)) each output has the
//! variance (1/2 pi) int |H(j w)|^2 dw = sigma^2: for H_u, sigma^2 2a / (2a) with a = V_a / L;
//! for H_v, sigma^2 3a (1/(4a) + (a^2/3)/(4 a^3)) = sigma^2. (Texts that put 1/pi under the
//! square roots use noise of intensity pi, the one-sided spectral convention of MIL-F-8785C.)
//!
//! V_a in the time constants is the airspeed at which the autopilot was designed and the aircraft
//! trimmed (V0), held constant as the book's simulation does: the filters are then linear and
//! time-invariant, the variance above holds exactly, and the gust does not feed back through the
//! airspeed it disturbs. The filters are strictly proper, so the gust velocity is a function of the
//! filter states alone; the white noise enters only their derivatives.

use crate::model::aircraft::GustNoise;
use crate::model::integrator::StateVector;
use crate::model::params::GustIntensity;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// The Dryden model's parameters (table 4.1) and the airspeed in its time constants.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Dryden {
    /// Turbulence intensities sigma_u, sigma_v, sigma_w (m/s).
    pub sigma: Vector3<f64>,
    /// Spatial wavelengths L_u, L_v, L_w (m).
    pub length: Vector3<f64>,
    /// V_a of eqs. 4.14-4.16 (m/s): the design (trim) airspeed.
    pub airspeed: f64,
}

/// The states of the three filters, in the cascade realisation
///
///   u' = -a_u u + n_u,                          u_wg = sigma_u sqrt(2 a_u) u
///   v1' = -a_v v1 + n_v,  v2' = -a_v v2 + v1,   v_wg = sigma_v sqrt(3 a_v) (v1 + (1/sqrt(3) - 1) a_v v2)
///
/// and w like v (a = V_a / L): (s + a/sqrt(3)) / (s + a)^2 = 1/(s + a) + (a/sqrt(3) - a)/(s + a)^2.
/// A state is the noise filtered once (v1) or twice (v2) by 1/(s + a); all start at zero (calm
/// air), so the gusts build up over the correlation times L/V_a (4 s for w, 17 s for u and v).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct GustState {
    pub u: f64,
    pub v1: f64,
    pub v2: f64,
    pub w1: f64,
    pub w2: f64,
}

impl StateVector for GustState {
    #[inline]
    fn add_scaled(&self, h: f64, r: &Self) -> Self {
        GustState {
            u: self.u + h * r.u,
            v1: self.v1 + h * r.v1,
            v2: self.v2 + h * r.v2,
            w1: self.w1 + h * r.w1,
            w2: self.w2 + h * r.w2,
        }
    }
}

/// Low-altitude (50 m) rows of table 4.1: L_u = L_v = 200 m, L_w = 50 m.
const LENGTHS: [f64; 3] = [200.0, 200.0, 50.0];
/// Light turbulence: sigma_u = sigma_v = 1.06 m/s, sigma_w = 0.7 m/s.
const LIGHT: [f64; 3] = [1.06, 1.06, 0.7];
/// Moderate turbulence: sigma_u = sigma_v = 2.12 m/s, sigma_w = 1.4 m/s.
const MODERATE: [f64; 3] = [2.12, 2.12, 1.4];

impl Dryden {
    /// The table-4.1 model for `intensity` (None when off) with V_a = `airspeed`.
    pub fn of(intensity: GustIntensity, airspeed: f64) -> Option<Dryden> {
        let sigma = match intensity {
            GustIntensity::Off => return None,
            GustIntensity::Light => LIGHT,
            GustIntensity::Moderate => MODERATE,
        };
        Some(Dryden { sigma: Vector3::from(sigma), length: Vector3::from(LENGTHS), airspeed })
    }

    /// The break frequencies a = V_a / L (1/s) of the three filters.
    pub fn rates(&self) -> Vector3<f64> {
        self.length.map(|l| self.airspeed / l)
    }

    /// Filter state derivative under the white-noise inputs `noise` (1/sqrt(s)).
    pub fn derivative(&self, x: &GustState, noise: &GustNoise) -> GustState {
        let a = self.rates();
        GustState {
            u: -a.x * x.u + noise.u,
            v1: -a.y * x.v1 + noise.v,
            v2: -a.y * x.v2 + x.v1,
            w1: -a.z * x.w1 + noise.w,
            w2: -a.z * x.w2 + x.w1,
        }
    }

    /// The gust velocity (u_wg, v_wg, w_wg) in body axes (m/s).
    pub fn velocity(&self, x: &GustState) -> Vector3<f64> {
        let a = self.rates();
        let s = self.sigma;
        let second_order = |sigma: f64, a: f64, x1: f64, x2: f64| {
            sigma * (3.0 * a).sqrt() * (x1 + (1.0 / 3.0_f64.sqrt() - 1.0) * a * x2)
        };
        Vector3::new(
            s.x * (2.0 * a.x).sqrt() * x.u,
            second_order(s.y, a.y, x.v1, x.v2),
            second_order(s.z, a.z, x.w1, x.w2),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::integrator::rk4_step;
    use nalgebra::{Matrix2, Matrix4, Vector2, Vector4};
    use rand_chacha::ChaCha8Rng;
    use rand_chacha::rand_core::SeedableRng;
    use rand_distr::{Distribution, StandardNormal};

    const H: f64 = 0.01;
    const V0: f64 = 12.0;

    fn light() -> Dryden {
        Dryden::of(GustIntensity::Light, V0).expect("on")
    }

    /// The filter's transfer function, checked at s = j omega against eqs. 4.14-4.16: the
    /// cascade realisation C (sI - A)^-1 B computed by hand for H_v.
    #[test]
    fn realisation_matches_the_transfer_functions() {
        use nalgebra::Complex;
        let d = light();
        let a = d.rates();
        for omega in [0.0, 0.01, 0.1, 1.0, 10.0] {
            let s = Complex::new(0.0, omega);
            let book = d.sigma.y * (3.0 * a.y).sqrt() * (s + a.y / 3.0_f64.sqrt()) / ((s + a.y) * (s + a.y));
            // v1 = N/(s + a), v2 = v1/(s + a), output from `velocity`'s coefficients.
            let v1 = 1.0 / (s + a.y);
            let v2 = v1 / (s + a.y);
            let ours = d.sigma.y * (3.0 * a.y).sqrt() * (v1 + (1.0 / 3.0_f64.sqrt() - 1.0) * a.y * v2);
            assert!((book - ours).norm() < 1e-12 * book.norm(), "omega {omega}: {book} vs {ours}");
            let book_u = d.sigma.x * (2.0 * a.x).sqrt() / (s + a.x);
            let x = GustState { u: 1.0, ..GustState::default() };
            let ours_u = d.velocity(&x).x / (s + a.x);
            assert!((book_u - ours_u).norm() < 1e-12 * book_u.norm());
        }
    }

    /// One RK4 step of the filters with the noise held over the step, as `Formation::advance`
    /// integrates them.
    fn step(d: &Dryden, x: &GustState, noise: &GustNoise, h: f64) -> GustState {
        rk4_step(x, h, |s| d.derivative(s, noise))
    }

    /// Exact stationary variance of the discretised filter. One RK4 step with the noise held is
    /// linear: x_{k+1} = Phi x_k + Gamma n_k, with n_k = xi_k / sqrt(h), xi_k ~ N(0, 1). Phi and
    /// Gamma are read off the implementation itself (steps from unit states and from a unit
    /// noise). The stationary covariance solves the discrete Lyapunov equation
    /// Sigma = Phi Sigma Phi^T + Gamma Gamma^T / h, and var(y) = C Sigma C^T.
    ///
    /// Tolerance: the continuous filter has var = sigma^2 exactly; for the first-order filter with
    /// the noise held over a step and the exact e^(-a h), Sigma = tanh(a h / 2) / (a^2 h) =
    /// 1/(2a) (1 - (a h)^2 / 12 + ...), and RK4's Phi differs from e^(-a h) by (a h)^5 / 120. So
    /// the relative variance error is ~ (a h)^2 / 12 = 4.8e-7 for w (a h = 0.0024); we require
    /// < (a h)^2, twelve times that, for each filter (the second-order ones are of the same order).
    #[test]
    fn discretised_filters_have_variance_sigma_squared() {
        let d = light();
        let a = d.rates();
        // u: scalar.
        let phi = step(&d, &GustState { u: 1.0, ..GustState::default() }, &GustNoise::ZERO, H).u;
        let gamma = step(&d, &GustState::default(), &GustNoise { u: 1.0, v: 0.0, w: 0.0 }, H).u;
        let var_state = gamma * gamma / H / (1.0 - phi * phi);
        let var_u = d.velocity(&GustState { u: 1.0, ..GustState::default() }).x.powi(2) * var_state;
        let rel_u = var_u / d.sigma.x.powi(2) - 1.0;
        // v and w: 2x2 Lyapunov equation, vec(Sigma) = (I - Phi (x) Phi)^-1 vec(Gamma Gamma^T / h).
        let second = |which: usize| {
            let pick = |x: &GustState| if which == 1 { Vector2::new(x.v1, x.v2) } else { Vector2::new(x.w1, x.w2) };
            let put = |p: f64, q: f64| {
                if which == 1 {
                    GustState { v1: p, v2: q, ..GustState::default() }
                } else {
                    GustState { w1: p, w2: q, ..GustState::default() }
                }
            };
            let c0 = pick(&step(&d, &put(1.0, 0.0), &GustNoise::ZERO, H));
            let c1 = pick(&step(&d, &put(0.0, 1.0), &GustNoise::ZERO, H));
            let phi = Matrix2::from_columns(&[c0, c1]);
            let unit =
                if which == 1 { GustNoise { u: 0.0, v: 1.0, w: 0.0 } } else { GustNoise { u: 0.0, v: 0.0, w: 1.0 } };
            let gamma = pick(&step(&d, &GustState::default(), &unit, H));
            let q = gamma * gamma.transpose() / H;
            let kron = phi.kronecker(&phi);
            let lhs = Matrix4::identity() - kron;
            let vec_sigma = lhs.lu().solve(&Vector4::new(q[(0, 0)], q[(1, 0)], q[(0, 1)], q[(1, 1)])).expect("solve");
            let sigma = Matrix2::new(vec_sigma[0], vec_sigma[2], vec_sigma[1], vec_sigma[3]);
            let out = |x: &GustState| d.velocity(x)[which];
            let c = Vector2::new(out(&put(1.0, 0.0)), out(&put(0.0, 1.0)));
            (c.transpose() * sigma * c)[(0, 0)]
        };
        let rel_v = second(1) / d.sigma.y.powi(2) - 1.0;
        let rel_w = second(2) / d.sigma.z.powi(2) - 1.0;
        eprintln!("discretised Dryden (h = {H} s): var / sigma^2 - 1 = u {rel_u:.3e}, v {rel_v:.3e}, w {rel_w:.3e}");
        for (rel, a) in [(rel_u, a.x), (rel_v, a.y), (rel_w, a.z)] {
            assert!(rel.abs() < (a * H).powi(2), "relative variance error {rel} for a h = {}", a * H);
        }
    }

    /// A long simulation of the filters alone, driven as the formation drives them (one N(0, 1)
    /// sample per filter per step, scaled by 1/sqrt(h)): sample standard deviations, means and
    /// the autocorrelation at lag 1/a agree with the theory.
    ///
    /// Tolerances from the effective number of independent samples. For a stationary Gaussian
    /// process with autocorrelation rho, over a record of length T: var(sample variance) =
    /// (2 sigma^4 / T) int rho^2 dtau, and var(sample mean) = (sigma^2 / T) int rho dtau. Dryden u
    /// has rho = e^(-a|tau|): int rho^2 = 1/a, int rho = 2/a; v and w have rho = (1 - a|tau|/2)
    /// e^(-a|tau|): int rho^2 = 5/(8a), int rho = 1/a. Using the larger (u) values for all, the
    /// relative standard error of the sample std is sqrt(1 / (2 a T)) and that of the mean
    /// sigma sqrt(2 / (a T)); for the autocorrelation estimate at lag 1/a we take the standard
    /// error sqrt(2 / (a T)) of a normalised second moment. We allow 4 standard errors (the seed
    /// is fixed, so the test is deterministic; 4 errors leave room for a different, equally valid
    /// generator). With T = 2e5 s and a_u = 0.06 1/s: 2.6 % on the std.
    #[test]
    fn simulated_filters_have_the_dryden_statistics() {
        let d = light();
        let a = d.rates();
        let t_total = 2.0e5;
        let steps = (t_total / H) as usize;
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let scale = 1.0 / H.sqrt();
        let mut x = GustState::default();
        // Warm up for 20 correlation times of the slowest filter.
        let warm = (20.0 / a.x / H) as usize;
        let lags: Vector3<usize> = a.map(|a| (1.0 / a / H).round() as usize);
        let mut history: Vec<Vector3<f64>> = Vec::with_capacity(steps);
        for k in 0..warm + steps {
            let mut draw = || Distribution::<f64>::sample(&StandardNormal, &mut rng);
            let noise = GustNoise { u: scale * draw(), v: scale * draw(), w: scale * draw() };
            x = step(&d, &x, &noise, H);
            if k >= warm {
                history.push(d.velocity(&x));
            }
        }
        let n = history.len() as f64;
        let mean = history.iter().sum::<Vector3<f64>>() / n;
        let var = history.iter().map(|g| (g - mean).component_mul(&(g - mean))).sum::<Vector3<f64>>() / n;
        let std = var.map(f64::sqrt);
        let expected_rho = [(-1.0_f64).exp(), 0.5 * (-1.0_f64).exp(), 0.5 * (-1.0_f64).exp()];
        for i in 0..3 {
            let lag = lags[i];
            let rho =
                history.iter().zip(&history[lag..]).map(|(p, q)| (p[i] - mean[i]) * (q[i] - mean[i])).sum::<f64>()
                    / (n - lag as f64)
                    / var[i];
            let se_std = (1.0 / (2.0 * a[i] * t_total)).sqrt();
            let se_mean = d.sigma[i] * (2.0 / (a[i] * t_total)).sqrt();
            let se_rho = (2.0 / (a[i] * t_total)).sqrt();
            eprintln!(
                "component {i}: std {:.4} (sigma {:.4}, rel err {:+.4}, tol {:.4}); mean {:+.4} (tol {:.4}); \
                 rho(1/a) {:.4} (theory {:.4}, tol {:.4})",
                std[i],
                d.sigma[i],
                std[i] / d.sigma[i] - 1.0,
                4.0 * se_std,
                mean[i],
                4.0 * se_mean,
                rho,
                expected_rho[i],
                4.0 * se_rho
            );
            assert!((std[i] / d.sigma[i] - 1.0).abs() < 4.0 * se_std, "std {} vs sigma {}", std[i], d.sigma[i]);
            assert!(mean[i].abs() < 4.0 * se_mean, "mean {}", mean[i]);
            assert!((rho - expected_rho[i]).abs() < 4.0 * se_rho, "rho {rho} vs {}", expected_rho[i]);
        }
    }
}
