//! Parameters of the formation (model.md section 6 gives the defaults).

use super::error::FormationError;
use fmi_export::variables::Choices;
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_2_PI, PI, TAU};

/// A choice exposed through the FMU as an Integer with a declared type: its codes and names
/// once, and its variants in the same order.
pub trait Items: Sized + Copy + PartialEq + 'static {
    /// The declared Integer type: its name, codes and item names (the codes never change).
    const CHOICES: Choices;
    /// The variants, in the order of `CHOICES.items`.
    const VARIANTS: &'static [Self];

    fn code(self) -> i32 {
        let k = Self::VARIANTS.iter().position(|v| *v == self).unwrap_or(0);
        Self::CHOICES.items.get(k).map_or(0, |(code, _)| *code)
    }
    fn from_code(code: i32) -> Option<Self> {
        let k = Self::CHOICES.items.iter().position(|(c, _)| *c == code)?;
        Self::VARIANTS.get(k).copied()
    }
    fn name(self) -> &'static str {
        let k = Self::VARIANTS.iter().position(|v| *v == self).unwrap_or(0);
        Self::CHOICES.items.get(k).map_or("", |(_, name)| *name)
    }
}

/// Communication graph over the alive UAVs (model.md section 1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Topology {
    /// Open chain 1-2, ..., (N-1)-N (the paper's case).
    Chain,
    /// The chain plus the link N -> 1.
    Ring,
}

impl Items for Topology {
    const CHOICES: Choices = Choices { type_name: "Topology", items: &[(1, "chain"), (2, "ring")] };
    const VARIANTS: &'static [Self] = &[Self::Chain, Self::Ring];
}

/// When the adaptation law (paper eq. 4) runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum AdaptationMode {
    Off,
    /// From the moment a loss is detected (re-linking) on: the paper's use.
    AfterLoss,
    Always,
}

impl Items for AdaptationMode {
    const CHOICES: Choices =
        Choices { type_name: "Adaptation", items: &[(0, "off"), (1, "after_loss"), (2, "always")] };
    const VARIANTS: &'static [Self] = &[Self::Off, Self::AfterLoss, Self::Always];
}

/// The odd sigmoid `f_sigm` of paper eq. 4.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Sigmoid {
    Atan,
    Tanh,
}

impl Items for Sigmoid {
    const CHOICES: Choices = Choices { type_name: "Sigmoid", items: &[(1, "atan"), (2, "tanh")] };
    const VARIANTS: &'static [Self] = &[Self::Atan, Self::Tanh];
}

impl Sigmoid {
    /// f_sigm(x): the arctangent of `vector_math` (the one the stages take in lanes), or tanh
    /// (libm's, lane by lane).
    #[inline(always)]
    pub fn apply<T: crate::model::lanes::Real>(self, x: T) -> T {
        match self {
            Sigmoid::Atan => crate::model::vector_math::atan(x),
            Sigmoid::Tanh => x.map(f64::tanh),
        }
    }
}

/// Which aircraft model flies each UAV (model.md section 5).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum UavModelKind {
    Kinematic,
    /// Full nonlinear 6-DOF Zagi with its autopilot (model.md 5.2).
    SixDof,
}

impl Items for UavModelKind {
    const CHOICES: Choices = Choices { type_name: "UavModel", items: &[(1, "kinematic"), (2, "six_dof")] };
    const VARIANTS: &'static [Self] = &[Self::Kinematic, Self::SixDof];
}

/// Dryden gusts (Beard & McLain section 4.4, table 4.1 at low altitude); six_dof only.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum GustIntensity {
    Off,
    /// sigma_u = sigma_v = 1.06 m/s, sigma_w = 0.7 m/s.
    Light,
    /// sigma_u = sigma_v = 2.12 m/s, sigma_w = 1.4 m/s.
    Moderate,
}

impl Items for GustIntensity {
    const CHOICES: Choices = Choices { type_name: "Gusts", items: &[(0, "off"), (1, "light"), (2, "moderate")] };
    const VARIANTS: &'static [Self] = &[Self::Off, Self::Light, Self::Moderate];
}

/// Initial state of one UAV.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct InitialCondition {
    pub north: f64,
    pub east: f64,
    pub altitude: f64,
    pub course: f64,
}

/// Every parameter of the formation. Lengths of `pattern` and `initial` equal the number of UAVs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FormationParams {
    /// Nominal cruise airspeed V0 (m/s).
    pub v0: f64,
    /// Orbit radius rho (m).
    pub rho: f64,
    /// Largest speed correction v_f (m/s).
    pub v_f: f64,
    /// Phase-coordination gain k_theta.
    pub k_theta: f64,
    /// Vector-field gain k_orbit.
    pub k_orbit: f64,
    /// Orbit direction lambda: +1 clockwise seen from above, -1 counter-clockwise.
    pub orbit_direction: i32,
    pub topology: Topology,
    /// Desired phase shift D_k of link k (rad); D_N is used by the ring only.
    pub pattern: Vec<f64>,
    pub v_min: f64,
    pub v_max: f64,
    /// Commanded altitude h_c (m).
    pub altitude_cmd: f64,
    pub adaptation: AdaptationMode,
    /// Adaptation time-scale factor tau_p, 0 < tau_p < 1.
    pub tau_p: f64,
    /// Adaptation amplitude a_s.
    pub a_s: f64,
    pub sigmoid: Sigmoid,
    /// UAV lost at `loss_time` (1-based); 0 = none.
    pub lost_uav: i32,
    pub loss_time: f64,
    /// Loss to re-linking (s).
    pub detection_delay: f64,
    pub uav_model: UavModelKind,
    /// Internal RK4 step (s).
    pub step_size: f64,
    /// Dryden gusts on the 6-DOF aircraft (the kinematic model ignores them).
    pub gusts: GustIntensity,
    /// Seed of the gusts' white-noise generator (>= 0): same seed, same gusts.
    pub gust_seed: i32,
    /// Threads that share the UAVs of each RK4 stage (0 = one per core; default 1). The
    /// results are the same bits with any number (docs/performance.md).
    pub threads: i32,
    pub initial: Vec<InitialCondition>,
}

impl FormationParams {
    /// The defaults of model.md section 6 for `n` UAVs.
    pub fn defaults(n: usize) -> Self {
        FormationParams {
            v0: 12.0,
            rho: 100.0,
            v_f: 2.0,
            k_theta: 5.0,
            k_orbit: 4.0,
            orbit_direction: 1,
            topology: Topology::Chain,
            pattern: default_pattern(n),
            v_min: 10.0,
            v_max: 14.0,
            altitude_cmd: 100.0,
            adaptation: AdaptationMode::AfterLoss,
            tau_p: 0.1,
            a_s: FRAC_2_PI,
            sigmoid: Sigmoid::Atan,
            lost_uav: 0,
            loss_time: 300.0,
            detection_delay: 0.0,
            uav_model: UavModelKind::SixDof,
            step_size: 0.01,
            gusts: GustIntensity::Off,
            gust_seed: 1,
            threads: 1,
            initial: (0..n)
                .map(|i| InitialCondition {
                    north: -250.0,
                    east: -150.0 + 100.0 * i as f64,
                    altitude: 100.0,
                    course: 0.0,
                })
                .collect(),
        }
    }

    pub fn uavs(&self) -> usize {
        self.initial.len()
    }

    /// Orbit direction lambda as a real sign.
    pub fn lambda(&self) -> f64 {
        f64::from(self.orbit_direction.signum())
    }

    /// Cross-parameter rules, checked when initialization ends and before a tunable change.
    pub fn check_consistency(&self) -> Result<(), FormationError> {
        if self.v_min >= self.v_max {
            return Err(FormationError::SpeedLimits { v_min: self.v_min, v_max: self.v_max });
        }
        if !(self.v_min..=self.v_max).contains(&self.v0) {
            return Err(FormationError::CruiseSpeed { v0: self.v0, v_min: self.v_min, v_max: self.v_max });
        }
        Ok(())
    }
}

/// The paper's pattern P_d = [2pi/3, 9pi/13, 18pi/29] for N = 4 (with D_4 closing the ring),
/// otherwise D_k = 2 pi / N (model.md section 6).
pub fn default_pattern(n: usize) -> Vec<f64> {
    if n == 4 {
        let first = [2.0 * PI / 3.0, 9.0 * PI / 13.0, 18.0 * PI / 29.0];
        let closing = TAU - first.iter().sum::<f64>();
        vec![first[0], first[1], first[2], closing]
    } else {
        vec![TAU / n as f64; n]
    }
}
