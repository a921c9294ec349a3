//! The inputs of the formation that change at run time (the FMU's continuous inputs).

use super::aircraft::Wind;
use serde::{Deserialize, Serialize};

/// Target position and velocity and the wind, held constant over a communication step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Environment {
    pub target_north: f64,
    pub target_east: f64,
    /// The target's ground velocity (feed-forward of the guidance).
    pub target_velocity_north: f64,
    pub target_velocity_east: f64,
    pub wind: Wind,
}

impl Environment {
    pub fn target(&self) -> (f64, f64) {
        (self.target_north, self.target_east)
    }
}
