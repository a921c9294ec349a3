//! What the formation reports at each communication point.

use super::aircraft::AircraftReport;
use serde::{Deserialize, Serialize};

/// One UAV's outputs; frozen at their last values once the UAV is lost.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct UavOutputs {
    pub aircraft: AircraftReport,
    /// Orbit angle phi_i, wrapped into (-pi, pi].
    pub phase: f64,
    /// Distance to the target d_i.
    pub radius: f64,
    pub speed_cmd: f64,
    /// xt_i = en_i - ep_i.
    pub interaction: f64,
    /// Phase shift to the current successor (0 when none).
    pub shift_next: f64,
    /// en_i (0 when no successor).
    pub error_next: f64,
    /// ep_i (0 when no predecessor).
    pub error_prev: f64,
    /// The agent's own (adapted) copies dn_i and dp_i.
    pub desired_next: f64,
    pub desired_prev: f64,
    pub alive: bool,
}

/// The whole formation's outputs.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FormationOutputs {
    pub uavs: Vec<UavOutputs>,
    /// E = 1/4 sum over alive agents of (en_i^2 + ep_i^2) (paper eq. 2, per-agent form).
    pub objective: f64,
    /// Mean airspeed of the alive UAVs (0 when none is left).
    pub formation_speed: f64,
    pub alive_count: i32,
}

impl FormationOutputs {
    /// The largest phase-shift error |en| or |ep| of the alive agents (0 when none is left).
    pub fn max_error(&self) -> f64 {
        self.uavs.iter().filter(|u| u.alive).map(|u| u.error_next.abs().max(u.error_prev.abs())).fold(0.0, f64::max)
    }
}
