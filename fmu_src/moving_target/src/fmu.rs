//! MovingTarget as the FMI layer sees it: the parameters are the settings, a run is the
//! trajectory and the time elapsed since the start. No FFI here.

use crate::motion::{MAX_WAYPOINTS, Motion, MotionError, MotionParams, TargetState, Trajectory};
use fmi_export::variables::Variability::Fixed;
use fmi_export::variables::units::{METRE, METRE_PER_SECOND, RADIAN};
use fmi_export::variables::{Access, Rule, VarSpec};
use fmi_export::{DefaultExperiment, EventLog, Model, ModelInfo, StepError};
use serde::{Deserialize, Serialize};
use std::fmt;

/// One run: where the target is at the current communication point.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct MovingTarget {
    trajectory: Trajectory,
    /// Time since the start (s).
    elapsed: f64,
    now: TargetState,
}

/// MovingTarget has one structure: eight waypoint slots.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct WaypointSlots(pub usize);

impl fmt::Display for WaypointSlots {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "waypoints={}", self.0)
    }
}

type Var = VarSpec<MovingTarget>;
type Acc = Access<MovingTarget>;

macro_rules! real {
    ($name:literal, $unit:expr, $rule:expr, $desc:literal, $field:ident) => {
        Var::parameter($name, Fixed, Acc::real(|p, _| p.$field, |p, _, x| p.$field = x))
            .unit(&$unit)
            .rule($rule)
            .describe($desc)
    };
}

macro_rules! waypoint {
    ($name:literal, $desc:literal, $field:ident) => {
        Var::parameter(
            $name,
            Fixed,
            Acc::real(
                |p, i| p.waypoint.get(i).map_or(0.0, |w| w.$field),
                |p, i, x| {
                    if let Some(w) = p.waypoint.get_mut(i) {
                        w.$field = x;
                    }
                },
            ),
        )
        .unit(&METRE)
        .describe($desc)
        .per(MAX_WAYPOINTS)
    };
}

macro_rules! output {
    ($name:literal, $unit:expr, $desc:literal, $field:ident) => {
        Var::output($name, Acc::real_output(|m, _| m.now.$field)).unit(&$unit).describe($desc)
    };
}

const DOCUMENTATION: &str = "<p>A ground target in the North-East plane that stands still, drives a straight \
line, drives a clockwise circle, or loops through up to eight waypoints at a set speed. Its position, \
velocity and course are closed-form functions of the time since the start, so any communication step \
gives the same, exact answer. Connect <code>north</code>, <code>east</code>, <code>velocity_north</code> \
and <code>velocity_east</code> to UavFormation's <code>target_north</code>, <code>target_east</code>, \
<code>target_velocity_north</code> and <code>target_velocity_east</code>.</p>";

impl Model for MovingTarget {
    type Settings = MotionParams;
    type Structure = WaypointSlots;
    type Error = MotionError;

    const INFO: ModelInfo = ModelInfo {
        name: "MovingTarget",
        package: env!("CARGO_PKG_NAME"),
        description: "A ground target on a closed-form path: stationary, straight line, circle or waypoint loop",
        author: "The UavFormation developers",
        license: "MIT OR Apache-2.0",
        copyright: "Copyright (c) 2026 The UavFormation developers",
        default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 900.0, step_size: 0.1 },
        documentation: DOCUMENTATION,
    };

    fn structure() -> WaypointSlots {
        WaypointSlots(MAX_WAYPOINTS)
    }

    fn variables(_: WaypointSlots) -> Vec<Var> {
        vec![
            Var::parameter(
                "motion",
                Fixed,
                Acc::integer(
                    |p, _| p.motion.code(),
                    |p, _, x| {
                        if let Some(m) = Motion::from_code(x) {
                            p.motion = m;
                        }
                    },
                ),
            )
            .rule(Rule::Choice(&Motion::CHOICES))
            .describe("Path of the target"),
            real!("north0", METRE, Rule::Finite, "Start position, north (not used by waypoints)", north0),
            real!("east0", METRE, Rule::Finite, "Start position, east (not used by waypoints)", east0),
            real!("speed", METRE_PER_SECOND, Rule::NonNegative, "Ground speed", speed),
            real!("course0", RADIAN, Rule::Finite, "Initial course (constant_velocity, circle)", course0),
            real!("radius", METRE, Rule::Positive, "Radius of the circle motion", radius),
            Var::parameter(
                "waypoints",
                Fixed,
                Acc::integer(
                    |p, _| i32::try_from(p.waypoints).unwrap_or(i32::MAX),
                    |p, _, x| p.waypoints = usize::try_from(x).unwrap_or(0),
                ),
            )
            .rule(Rule::IntRange(0, MAX_WAYPOINTS as i32))
            .describe("Number of waypoints the loop uses (>= 2 for motion = waypoints)"),
            waypoint!("waypoint[{i}].north", "Waypoint {i} of the loop, north", north),
            waypoint!("waypoint[{i}].east", "Waypoint {i} of the loop, east", east),
            output!("north", METRE, "Position, north", north),
            output!("east", METRE, "Position, east", east),
            output!("velocity_north", METRE_PER_SECOND, "Ground velocity, north", velocity_north),
            output!("velocity_east", METRE_PER_SECOND, "Ground velocity, east", velocity_east),
            output!("course", RADIAN, "Direction of motion, wrapped into (-pi, pi]", course),
        ]
    }

    fn default_settings(_: WaypointSlots) -> MotionParams {
        MotionParams::default()
    }

    fn check_settings(p: &MotionParams) -> Result<(), MotionError> {
        p.check()
    }

    fn instantiate(p: &MotionParams, _start_time: f64, _log: &mut dyn EventLog) -> Result<Self, MotionError> {
        let trajectory = Trajectory::new(p)?;
        Ok(MovingTarget { now: trajectory.at(0.0), trajectory, elapsed: 0.0 })
    }

    /// No parameter of MovingTarget is tunable.
    fn retune(&mut self, _: &MotionParams) {}

    fn step(&mut self, _: &MotionParams, elapsed_end: f64, _: &mut dyn EventLog) -> Result<(), StepError<MotionError>> {
        self.elapsed = elapsed_end;
        self.now = self.trajectory.at(elapsed_end);
        Ok(())
    }

    fn check_state(&self, p: &MotionParams, elapsed: f64) -> Result<(), MotionError> {
        if self.elapsed != elapsed {
            return Err(MotionError::Restored(format!(
                "the target is at {} s, the FMU's clock at {elapsed} s",
                self.elapsed
            )));
        }
        if Trajectory::new(p)? != self.trajectory {
            return Err(MotionError::Restored("the trajectory differs from the parameters".into()));
        }
        if !(self.elapsed.is_finite() && self.elapsed >= 0.0) {
            return Err(MotionError::Restored(format!("elapsed time {} must be finite and >= 0", self.elapsed)));
        }
        fmi_export::finite::check_finite(&self.now).map_err(|e| MotionError::Restored(e.to_string()))
    }

    /// Model Exchange with no continuous states: the motion is a closed form of time, so the
    /// importer's integrator only moves time, and every output is exact at any instant.
    const MODEL_EXCHANGE: bool = true;

    fn evaluate(&mut self, _: &MotionParams, elapsed: f64) {
        self.elapsed = elapsed;
        self.now = self.trajectory.at(elapsed);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi_export::variables::Table;

    #[test]
    fn the_table_keeps_the_conventions() {
        let table = Table::<MovingTarget>::of(MovingTarget::structure());
        table.check().expect("conventions");
        assert_eq!(table.count(), 7 + 2 * 8 + 5);
        assert_eq!(table.find("waypoint[8].east").map(|v| v.vr), Some(22));
    }
}
