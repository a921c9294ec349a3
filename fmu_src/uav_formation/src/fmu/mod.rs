//! The formation as the FMI layer sees it: settings, the variable table, and what
//! instantiation and a step do. No FFI here: `fmi_export` owns the C surface.

mod settings;
mod structure;
mod table;
#[cfg(test)]
mod tests;

pub use settings::{MAX_INTERNAL_STEPS, Settings};
pub use structure::{UAV_RANGE, UAVS, Uavs};

use crate::model::error::FormationError;
use crate::model::formation::FormationEvent;
use crate::model::outputs::FormationOutputs;
use crate::model::simulation::Simulation;
use fmi_export::variables::VarSpec;
use fmi_export::{DefaultExperiment, EventLog, LogKind, Model, ModelInfo, StepError};
use serde::{Deserialize, Serialize};

/// One run of the FMU: the formation and nothing else (settings and clock live in the layer).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct UavFormation {
    sim: Simulation,
}

impl UavFormation {
    pub fn simulation(&self) -> &Simulation {
        &self.sim
    }
    pub fn outputs(&self) -> &FormationOutputs {
        self.sim.outputs()
    }

    /// Loses every UAV whose `failed` input is set and that is still flying (a latched failure is
    /// acted on once; afterwards the input is only read).
    fn apply_failures(&mut self, settings: &Settings, events: &mut Vec<FormationEvent>) {
        for (uav, _) in settings.failed.iter().enumerate().filter(|(_, f)| **f) {
            if self.sim.status().get(uav).is_some_and(|s| s.alive) {
                self.sim.lose_now(uav, events);
            }
        }
    }
}

fn log_events(log: &mut dyn EventLog, events: &[FormationEvent]) {
    for e in events {
        match e {
            FormationEvent::Lost { uav, time } => {
                log.log(LogKind::Event, format_args!("t = {time}: UAV {} lost", uav + 1))
            }
            FormationEvent::Relinked { uav, time } => log.log(
                LogKind::Event,
                format_args!("t = {time}: loss of UAV {} detected, its neighbours re-linked", uav + 1),
            ),
        }
    }
}

/// Warns once per UAV when it first cannot orbit the target (the target, relative to the wind,
/// is too fast for its airspeed); `before` are the flags at the start of the call.
fn warn_unorbitable(log: &mut dyn EventLog, sim: &Simulation, before: &[Option<f64>]) {
    for (uav, (now, then)) in sim.unorbitable().iter().zip(before).enumerate() {
        if let (Some(t), None) = (now, then) {
            log.log(
                LogKind::Warning,
                format_args!(
                    "t = {}: UAV {} cannot orbit the target: the target's velocity relative to the wind is above 0.99 of its airspeed, so it trails the target until it can (docs/guidance.md)",
                    sim.start_time() + t,
                    uav + 1
                ),
            );
        }
    }
}

/// The first output that is NaN or infinite, by name.
fn first_non_finite(o: &FormationOutputs) -> Option<String> {
    if !o.objective.is_finite() {
        return Some("E".into());
    }
    o.uavs.iter().enumerate().find_map(|(i, u)| {
        let a = &u.aircraft.motion;
        [a.north, a.east, a.altitude, a.airspeed, u.speed_cmd, u.desired_next, u.desired_prev]
            .iter()
            .any(|x| !x.is_finite())
            .then(|| format!("an output of uav[{}]", i + 1))
    })
}

const DOCUMENTATION: &str = include_str!("documentation.html");

impl Model for UavFormation {
    type Settings = Settings;
    type Structure = Uavs;
    type Error = FormationError;

    const INFO: ModelInfo = ModelInfo {
        name: "UavFormation",
        package: env!("CARGO_PKG_NAME"),
        description: "Decentralized UAV circular formation with loss adaptation (Muslimov), {structure}",
        author: "The UavFormation developers",
        license: "MIT OR Apache-2.0",
        copyright: "Copyright (c) 2026 The UavFormation developers",
        default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 900.0, step_size: 0.1 },
        documentation: DOCUMENTATION,
    };

    fn structure() -> Uavs {
        UAVS
    }

    const SIZE_VARIABLE: Option<&'static str> = Some("UAV_FORMATION_UAVS");

    fn structure_of_size(size: Option<usize>) -> Result<Uavs, String> {
        match size {
            None => Ok(UAVS),
            Some(n) if UAV_RANGE.contains(&n) => Ok(Uavs(n)),
            Some(n) => Err(format!("--uavs {n}: a formation has {} to {} UAVs", UAV_RANGE.start(), UAV_RANGE.end())),
        }
    }

    fn variables(structure: Uavs) -> Vec<VarSpec<Self>> {
        table::variables(structure.0)
    }

    fn default_settings(structure: Uavs) -> Settings {
        Settings::defaults(structure.0)
    }

    fn check_settings(settings: &Settings) -> Result<(), FormationError> {
        settings.params.check_consistency()
    }

    fn check_shape(settings: &Settings, structure: Uavs) -> Result<(), FormationError> {
        let n = structure.0;
        let p = &settings.params;
        let lengths =
            [("D", p.pattern.len()), ("the initial states", p.initial.len()), ("failed", settings.failed.len())];
        match lengths.into_iter().find(|(_, len)| *len != n) {
            Some((what, len)) => Err(FormationError::Shape { what, len, expected: n }),
            None => Ok(()),
        }
    }

    fn instantiate(settings: &Settings, start_time: f64, log: &mut dyn EventLog) -> Result<Self, FormationError> {
        let sim = Simulation::new(settings.params.clone(), settings.environment, start_time)?;
        let mut run = UavFormation { sim };
        let mut events = Vec::new();
        run.apply_failures(settings, &mut events);
        log_events(log, &events);
        warn_unorbitable(log, &run.sim, &vec![None; settings.failed.len()]);
        Ok(run)
    }

    fn retune(&mut self, settings: &Settings) {
        self.sim.retune(settings.params.clone());
    }

    fn step(
        &mut self,
        settings: &Settings,
        elapsed_end: f64,
        log: &mut dyn EventLog,
    ) -> Result<(), StepError<FormationError>> {
        let step_size = settings.params.step_size;
        let h = elapsed_end - self.sim.time();
        let needed = (h / step_size).ceil();
        if needed > f64::from(settings.max_internal_steps) {
            return Err(StepError::Refused(FormationError::TooManySteps {
                step: h,
                needed,
                step_size,
                limit: settings.max_internal_steps,
            }));
        }
        let mut events = Vec::new();
        let unorbitable = self.sim.unorbitable().to_vec();
        self.apply_failures(settings, &mut events);
        events.extend(self.sim.advance(elapsed_end, settings.environment));
        log_events(log, &events);
        warn_unorbitable(log, &self.sim, &unorbitable);
        match first_non_finite(self.sim.outputs()) {
            Some(what) => {
                Err(StepError::Failed(FormationError::Diverged { time: self.sim.start_time() + elapsed_end, what }))
            }
            None => Ok(()),
        }
    }

    fn check_state(&self, settings: &Settings, elapsed: f64) -> Result<(), FormationError> {
        if self.sim.time() != elapsed {
            return Err(FormationError::Inconsistent(format!(
                "the formation is at {} s, the FMU's clock at {elapsed} s",
                self.sim.time()
            )));
        }
        self.sim.check(&settings.params)?;
        fmi_export::finite::check_finite(&self.sim).map_err(|e| FormationError::Inconsistent(e.to_string()))
    }
}
