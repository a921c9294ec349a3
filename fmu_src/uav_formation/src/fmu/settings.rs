//! What the importer sets: parameters, continuous inputs and the latched `uav[i].failed`.

use crate::model::environment::Environment;
use crate::model::params::FormationParams;
use serde::{Deserialize, Serialize};

/// Every settable value of UavFormation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    pub params: FormationParams,
    pub environment: Environment,
    /// The `uav[i].failed` inputs as last set (the loss itself is latched in the run).
    pub failed: Vec<bool>,
    /// Bound on the work of one fmi2DoStep, in internal RK4 steps.
    pub max_internal_steps: i32,
}

/// Default bound on internal steps per communication step: 10^6 steps are 10^4 s of model time
/// at the default step_size of 0.01 s (about 20 s of work for four 6-DOF aircraft).
pub const MAX_INTERNAL_STEPS: i32 = 1_000_000;

impl Settings {
    /// Start values for `n` UAVs.
    pub fn defaults(n: usize) -> Self {
        Settings {
            params: FormationParams::defaults(n),
            environment: Environment::default(),
            failed: vec![false; n],
            max_internal_steps: MAX_INTERNAL_STEPS,
        }
    }
}
