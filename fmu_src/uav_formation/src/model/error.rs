//! What can go wrong between the importer and the formation, by rule.

use super::aircraft::six_dof::trim::TrimError;
use thiserror::Error;

#[derive(Debug, Error, PartialEq)]
pub enum FormationError {
    #[error("V_min = {v_min} must be below V_max = {v_max}")]
    SpeedLimits { v_min: f64, v_max: f64 },
    #[error("V0 = {v0} must lie within [V_min, V_max] = [{v_min}, {v_max}]")]
    CruiseSpeed { v0: f64, v_min: f64, v_max: f64 },
    #[error("uav_model = six_dof, V0 = {v0}: {reason}")]
    Untrimmable {
        v0: f64,
        #[source]
        reason: TrimError,
    },
    #[error("{what} has {len} elements, this FMU has {expected} UAVs")]
    Shape { what: &'static str, len: usize, expected: usize },
    #[error("the restored run disagrees with its settings: {0}")]
    Inconsistent(String),
    #[error(
        "the step of {step:e} s needs {needed:e} internal RK4 steps of step_size = {step_size} s, more than max_internal_steps = {limit}: raise max_internal_steps or make the communication step shorter"
    )]
    TooManySteps { step: f64, needed: f64, step_size: f64, limit: i32 },
    #[error("the integration diverged before t = {time}: {what} is not finite")]
    Diverged { time: f64, what: String },
    #[error(
        "uav_model = six_dof runs in Co-Simulation only: Model Exchange integrates the kinematic aircraft's {per_uav} states per UAV that modelDescription.xml declares (and the gusts' noise is tied to the FMU's own RK4 grid)"
    )]
    ExchangeNeedsKinematic { per_uav: usize },
}
