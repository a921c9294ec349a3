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
use crate::model::formation::STATES_PER_UAV;
use crate::model::outputs::FormationOutputs;
use crate::model::params::UavModelKind;
use crate::model::simulation::Simulation;
use fmi_export::variables::{Causality, Table, VarSpec, Variability};
use fmi_export::{DefaultExperiment, EventLog, LogKind, Model, ModelInfo, StepError};
use serde::{Deserialize, Serialize};

/// One run of the FMU: the formation and nothing else (settings and clock live in the layer).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct UavFormation {
    sim: Simulation,
    /// The UAVs whose unorbitable warning was given (`warn_unorbitable`).
    warned_unorbitable: Vec<bool>,
}

impl UavFormation {
    /// The run around a freshly built simulation: latched failures applied, events and
    /// unorbitable targets logged.
    fn around(sim: Simulation, settings: &Settings, log: &mut dyn EventLog) -> Result<Self, FormationError> {
        let n = settings.failed.len();
        let mut run = UavFormation { sim, warned_unorbitable: vec![false; n] };
        let mut events = Vec::new();
        run.apply_failures(settings, &mut events);
        log_events(log, &events);
        warn_unorbitable(log, &run.sim, &mut run.warned_unorbitable);
        Ok(run)
    }

    pub fn simulation(&self) -> &Simulation {
        &self.sim
    }

    /// Component `k` of UAV `i`'s Model Exchange state (NaN with the 6-DOF aircraft, which has
    /// other states and runs in Co-Simulation only).
    fn exchange_state(&self, i: usize, k: usize) -> f64 {
        self.sim.kinematic().map_or(f64::NAN, |f| f.exchange_state(i, k))
    }

    fn set_exchange_state(&mut self, i: usize, k: usize, x: f64) {
        if let Some(f) = self.sim.kinematic_mut() {
            f.set_exchange_state(i, k, x);
        }
    }

    /// Event indicator `k` of UAV `i` (pi with the 6-DOF aircraft: no events).
    fn exchange_indicator(&self, i: usize, k: usize) -> f64 {
        self.sim.kinematic().map_or(std::f64::consts::PI, |f| f.exchange_indicator(i, k))
    }

    /// Its derivative at the current point (NaN with the 6-DOF aircraft).
    fn exchange_rate(&self, i: usize, k: usize) -> f64 {
        self.sim.kinematic().map_or(f64::NAN, |f| f.exchange_rate(i, k))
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
/// is too fast for its airspeed): for each flag the formation has set (`Simulation::unorbitable`,
/// which it sets once and keeps) that `warned` does not show yet, and marks it warned. No
/// allocation: a step of 10,000 UAVs copied their flags before.
fn warn_unorbitable(log: &mut dyn EventLog, sim: &Simulation, warned: &mut [bool]) {
    for (uav, (flag, warned)) in sim.unorbitable().iter().zip(warned).enumerate() {
        if let (Some(t), false) = (flag, *warned) {
            log.log(
                LogKind::Warning,
                format_args!(
                    "t = {}: UAV {} cannot orbit the target: the target's velocity relative to the wind is above 0.99 of its airspeed, so it trails the target until it can (docs/guidance.md)",
                    sim.start_time() + t,
                    uav + 1
                ),
            );
            *warned = true;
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
        Self::around(sim, settings, log)
    }

    /// Keeps the 6-DOF design of the previous run when V0 did not change (`Simulation::rebuilt`).
    fn rebuild(
        previous: Self,
        settings: &Settings,
        start_time: f64,
        log: &mut dyn EventLog,
    ) -> Result<Self, FormationError> {
        let sim = Simulation::rebuilt(previous.sim, settings.params.clone(), settings.environment, start_time)?;
        Self::around(sim, settings, log)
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
        self.apply_failures(settings, &mut events);
        events.extend(self.sim.advance(elapsed_end, settings.environment));
        log_events(log, &events);
        warn_unorbitable(log, &self.sim, &mut self.warned_unorbitable);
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
        if self.warned_unorbitable.len() != settings.failed.len() {
            let (len, expected) = (self.warned_unorbitable.len(), settings.failed.len());
            return Err(FormationError::Shape { what: "unorbitable warnings", len, expected });
        }
        fmi_export::finite::check_finite(&self.sim).map_err(|e| FormationError::Inconsistent(e.to_string()))
    }

    // ----- Model Exchange: the kinematic formation ---------------------------------------------
    //
    // The phase-shift errors switch at +-pi: they are state events (event indicators
    // `uav[i].z.error_next/prev`, formation/exchange.rs), time events are the scheduled loss and
    // the re-linkings.
    const MODEL_EXCHANGE: bool = true;

    fn check_exchange(settings: &Settings) -> Result<(), FormationError> {
        match settings.params.uav_model {
            UavModelKind::Kinematic => Ok(()),
            UavModelKind::SixDof => Err(FormationError::ExchangeNeedsKinematic { per_uav: STATES_PER_UAV }),
        }
    }

    fn evaluate(&mut self, settings: &Settings, elapsed: f64) {
        if let Some(f) = self.sim.kinematic_mut() {
            f.evaluate_at(elapsed, settings.environment);
        }
    }

    fn derivatives(&mut self, dx: &mut [f64]) {
        match self.sim.kinematic_mut() {
            Some(f) => f.exchange_derivatives(dx),
            None => dx.fill(f64::NAN),
        }
    }

    /// The scheduled loss, the re-linkings and the latched `failed` inputs act here.
    fn event_update(&mut self, settings: &Settings, log: &mut dyn EventLog) -> Result<Option<f64>, FormationError> {
        let mut events = Vec::new();
        self.apply_failures(settings, &mut events);
        let next = self.sim.kinematic_mut().and_then(|f| f.exchange_event(&mut events));
        log_events(log, &events);
        Ok(next)
    }

    fn completed_integrator_step(&mut self, _settings: &Settings, log: &mut dyn EventLog) {
        if let Some(f) = self.sim.kinematic_mut() {
            f.exchange_accept();
        }
        // The flags were set when the accepted point was evaluated; warn once per UAV.
        warn_unorbitable(log, &self.sim, &mut self.warned_unorbitable);
    }

    /// The derivative of UAV i's states depends on its own states, on the positions of every
    /// other UAV (after losses the re-linked graph can make any UAV a neighbour, so a
    /// neighbours-only pattern would be wrong after the first loss) and on the target and wind
    /// inputs; not on the others' airspeed, heading or desired copies.
    fn dependencies(structure: Uavs, table: &Table<Self>, k: usize) -> Option<Vec<u32>> {
        let n = structure.0;
        if n > MAX_LISTED_DEPENDENCIES {
            return None; // the list would grow as N^2: "depends on all" instead
        }
        let uav = k / STATES_PER_UAV;
        let states = table.state_references();
        let own = (0..STATES_PER_UAV).map(|c| states[uav * STATES_PER_UAV + c]);
        let positions = (0..n).filter(|&j| j != uav).flat_map(|j| [0, 1].map(|c| states[j * STATES_PER_UAV + c]));
        let inputs = table
            .iter()
            .filter(|v| v.spec.causality == Causality::Input && v.spec.variability == Variability::Continuous)
            .map(|v| v.vr);
        let mut deps: Vec<u32> = own.chain(positions).chain(inputs).collect();
        deps.sort_unstable();
        Some(deps)
    }
}

/// Up to this many UAVs ModelStructure lists each derivative's dependencies (2N + 12 entries per
/// derivative, 7N derivatives); above it the list is left out (depends on all knowns).
const MAX_LISTED_DEPENDENCIES: usize = 64;
