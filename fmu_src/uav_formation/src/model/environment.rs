//! The inputs of the formation that change at run time (the FMU's continuous inputs).

use super::aircraft::Wind;
use serde::{Deserialize, Serialize};

/// Target position and velocity and the wind, held constant over a communication step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Environment {
    /// Target (orbit centre) position at the start of the step (m).
    pub target_north: f64,
    pub target_east: f64,
    /// Target ground velocity (m/s; default 0): the guidance's feed-forward, and the rate at which
    /// the target position is extrapolated within the step (`target_at`).
    pub target_velocity_north: f64,
    pub target_velocity_east: f64,
    pub wind: Wind,
}

impl Environment {
    /// The target position input, i.e. the target at the start of the step.
    pub fn target(&self) -> (f64, f64) {
        (self.target_north, self.target_east)
    }

    /// The target velocity input (north, east).
    pub fn target_velocity(&self) -> (f64, f64) {
        (self.target_velocity_north, self.target_velocity_east)
    }

    /// The target `elapsed` seconds after the start of the step: a master holds the position
    /// input over the step while the real target moves on, so the position is extrapolated with
    /// the velocity input, target + v_t elapsed (exactly the input when v_t = 0).
    pub fn target_at(&self, elapsed: f64) -> (f64, f64) {
        (
            self.target_north + self.target_velocity_north * elapsed,
            self.target_east + self.target_velocity_east * elapsed,
        )
    }
}
