//! MovingTarget: the ground target that the UavFormation FMU orbits, as its own model.
//!
//! The target moves in the horizontal North-East plane along one of four closed-form paths chosen
//! by the `motion` parameter: it stands still, drives a straight line, drives a circle, or loops
//! over up to eight waypoints. Its position, ground velocity and course at time tau since the
//! start of the run are exact functions of tau (no integration), so any step size gives the same
//! answer and long runs accumulate no error. [`motion`] holds the parameters, their validation and
//! the equations; docs/moving_target.md is the user-facing description.

pub mod fmu;
pub mod motion;

pub use fmu::MovingTarget;

#[cfg(any(test, feature = "fmu"))]
fmi_export::export_fmi!(crate::fmu::MovingTarget);
