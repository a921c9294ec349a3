//! What the importer can set (parameters and inputs) and what it reads.

use crate::model::environment::Environment;
use crate::model::outputs::FormationOutputs;
use crate::model::params::FormationParams;
use serde::{Deserialize, Serialize};

/// Every settable value: parameters, continuous inputs and the latched `uav[i].failed` inputs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    pub params: FormationParams,
    pub environment: Environment,
    /// The `uav[i].failed` inputs as last set (the loss itself is latched in the model).
    pub failed: Vec<bool>,
}

impl Settings {
    /// Start values for `n` UAVs.
    pub fn defaults(n: usize) -> Self {
        Settings { params: FormationParams::defaults(n), environment: Environment::default(), failed: vec![false; n] }
    }
}

/// What getters read: the settings and the outputs of the last communication point.
#[derive(Clone, Copy)]
pub struct View<'a> {
    pub settings: &'a Settings,
    pub outputs: &'a FormationOutputs,
}
