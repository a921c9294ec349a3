//! One FMU instance: its state machine, settings, simulation, logging and FMU states.
//! Safe Rust over slices; the `extern "C"` surface in `exports` converts pointers and statuses.

use super::logger::{LogCategory, Logger};
use super::snapshot::{Snapshot, SnapshotRegistry, StateHandle};
use super::state_machine::ModelState;
use super::status::{FmiError, FmiResult, Status};
use crate::model::formation::FormationEvent;
use crate::model::outputs::FormationOutputs;
use crate::model::simulation::Simulation;
use crate::variables::layout::VarRef;
use crate::variables::table::Get;
use crate::variables::{Access, Causality, Layout, Settings, VarType, Variability, View};

/// Marks a live instance, so that a stale or foreign pointer is refused rather than used.
pub const INSTANCE_MAGIC: u64 = 0x5541_5646_6f72_6d21; // "UAVForm!"

pub struct Instance {
    pub magic: u64,
    pub logger: Logger,
    pub state: ModelState,
    layout: Layout,
    guid: String,
    settings: Settings,
    simulation: Option<Simulation>,
    start_time: f64,
    stop_time: Option<f64>,
    snapshots: SnapshotRegistry,
    /// What outputs read as while there is no simulation (all zero).
    no_outputs: FormationOutputs,
}

/// A validated assignment, applied only once every value of the call has passed.
type Assignment<T> = (fn(&mut Settings, usize, T), usize, T);

impl Instance {
    pub fn new(logger: Logger, layout: Layout, guid: String) -> Self {
        Instance {
            magic: INSTANCE_MAGIC,
            logger,
            state: ModelState::Instantiated,
            settings: Settings::defaults(layout.uavs),
            layout,
            guid,
            simulation: None,
            start_time: 0.0,
            stop_time: None,
            snapshots: SnapshotRegistry::default(),
            no_outputs: FormationOutputs::default(),
        }
    }

    pub fn log(&self, status: Status, category: LogCategory, message: &str) {
        self.logger.log(status, category, message);
    }

    // ----- logging -------------------------------------------------------------------------

    pub fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> FmiResult {
        if categories.is_empty() {
            self.logger.set_all(on);
            return Ok(());
        }
        let parsed: Vec<LogCategory> = categories
            .iter()
            .map(|name| {
                LogCategory::from_name(name).ok_or_else(|| {
                    let known: Vec<&str> = LogCategory::ALL.iter().map(|c| c.name()).collect();
                    FmiError::error(format!(
                        "fmi2SetDebugLogging: unknown log category \"{name}\" (known: {})",
                        known.join(", ")
                    ))
                })
            })
            .collect::<FmiResult<_>>()?;
        for c in parsed {
            self.logger.set(c, on);
        }
        Ok(())
    }

    // ----- life cycle ----------------------------------------------------------------------

    pub fn setup_experiment(&mut self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> FmiResult {
        if !start.is_finite() {
            return Err(FmiError::error(format!("fmi2SetupExperiment: startTime = {start} must be finite")));
        }
        if let Some(stop) = stop.filter(|stop| stop.is_nan() || *stop < start) {
            return Err(FmiError::error(format!(
                "fmi2SetupExperiment: stopTime = {stop} must not precede startTime = {start}"
            )));
        }
        if tolerance.is_some() {
            self.log(Status::Ok, LogCategory::Calls, "tolerance ignored: fixed-step RK4 with step_size");
        }
        self.start_time = start;
        self.stop_time = stop;
        Ok(())
    }

    pub fn enter_initialization_mode(&mut self) -> FmiResult {
        self.simulation = None;
        self.state = ModelState::InitializationMode;
        Ok(())
    }

    pub fn exit_initialization_mode(&mut self) -> FmiResult {
        self.ensure_simulation()?;
        self.state = ModelState::StepComplete;
        Ok(())
    }

    pub fn terminate(&mut self) -> FmiResult {
        self.state = ModelState::Terminated;
        Ok(())
    }

    /// Back to the instantiated state with default values (FMU states handed out stay valid).
    pub fn reset(&mut self) -> FmiResult {
        self.settings = Settings::defaults(self.layout.uavs);
        self.simulation = None;
        self.start_time = 0.0;
        self.stop_time = None;
        self.state = ModelState::Instantiated;
        Ok(())
    }

    /// Builds the run from the settings if there is none yet (initialization mode, after a
    /// change): checks the rules between parameters and applies latched failures.
    fn ensure_simulation(&mut self) -> FmiResult<&Simulation> {
        if self.simulation.is_none() {
            self.settings
                .params
                .check_consistency()
                .map_err(|rule| FmiError::error(format!("invalid parameters: {rule}")))?;
            let mut sim = Simulation::new(self.settings.params.clone(), self.settings.environment, self.start_time)
                .map_err(|e| FmiError::error(format!("invalid parameters: {e}")))?;
            let mut events = Vec::new();
            for (uav, _) in self.settings.failed.iter().enumerate().filter(|(_, f)| **f) {
                sim.lose_now(uav, &mut events);
            }
            self.log_events(&events);
            self.simulation = Some(sim);
        }
        self.simulation.as_ref().ok_or_else(|| FmiError::error("internal: no simulation"))
    }

    // ----- variables -----------------------------------------------------------------------

    fn resolve(&self, vr: u32, wanted: VarType) -> FmiResult<VarRef> {
        let v = self.layout.resolve(vr).ok_or_else(|| {
            FmiError::error(format!("unknown value reference {vr} (this FMU has 0..{})", self.layout.count() - 1))
        })?;
        let actual = v.spec.access.var_type();
        let compatible = actual == wanted || (wanted == VarType::Integer && actual == VarType::Enumeration);
        if !compatible {
            return Err(FmiError::error(format!(
                "value reference {vr} ({}) is a {actual:?}, not a {wanted:?}",
                v.name()
            )));
        }
        Ok(v)
    }

    fn view(&mut self) -> FmiResult<View<'_>> {
        if self.state == ModelState::InitializationMode {
            self.ensure_simulation()?;
        }
        let outputs = self.simulation.as_ref().map_or(&self.no_outputs, |s| s.outputs());
        Ok(View { settings: &self.settings, outputs })
    }

    /// Reads `vrs` into `out` with the getter `pick` finds in each variable's accessors.
    fn get_values<T>(
        &mut self,
        vrs: &[u32],
        out: &mut [T],
        wanted: VarType,
        pick: fn(&Access) -> Option<Get<T>>,
    ) -> FmiResult {
        let refs: Vec<VarRef> = vrs.iter().map(|&vr| self.resolve(vr, wanted)).collect::<FmiResult<_>>()?;
        let view = self.view()?;
        for (v, slot) in refs.iter().zip(out.iter_mut()) {
            if let Some(get) = pick(&v.spec.access) {
                *slot = get(&view, v.index);
            }
        }
        Ok(())
    }

    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> FmiResult {
        self.get_values(vrs, out, VarType::Real, Access::real_getter)
    }

    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> FmiResult {
        self.get_values(vrs, out, VarType::Integer, Access::integer_getter)
    }

    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [bool]) -> FmiResult {
        self.get_values(vrs, out, VarType::Boolean, Access::boolean_getter)
    }

    /// This FMU has no String variables: any value reference is refused.
    pub fn string_variable(&self, vr: u32) -> FmiError {
        match self.layout.resolve(vr) {
            Some(v) => FmiError::error(format!(
                "value reference {vr} ({}) is a {:?}, not a String (this FMU has no String variables)",
                v.name(),
                v.spec.access.var_type()
            )),
            None => FmiError::error(format!("unknown value reference {vr} (this FMU has no String variables)")),
        }
    }

    fn check_settable(&self, v: &VarRef) -> FmiResult {
        let name = v.name();
        match (v.spec.causality, v.spec.variability) {
            (Causality::Output, _) => Err(FmiError::error(format!("{name} is an output and cannot be set"))),
            (Causality::Parameter, Variability::Fixed) if self.state == ModelState::StepComplete => {
                Err(FmiError::error(format!(
                    "{name} is a fixed parameter: it can only be set before fmi2ExitInitializationMode"
                )))
            }
            _ => Ok(()),
        }
    }

    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> FmiResult {
        let mut plan: Vec<Assignment<f64>> = Vec::with_capacity(vrs.len());
        let mut parameters = false;
        for (&vr, &x) in vrs.iter().zip(values) {
            let v = self.resolve(vr, VarType::Real)?;
            self.check_settable(&v)?;
            v.spec.rule.check_real(&v.name(), x).map_err(|rule| reject(&v, &x.to_string(), &rule))?;
            if let Access::Real(_, Some(set)) = v.spec.access {
                plan.push((set, v.index, x));
                parameters |= v.spec.causality == Causality::Parameter;
            }
        }
        self.apply(plan, parameters)
    }

    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> FmiResult {
        let mut plan: Vec<Assignment<i32>> = Vec::with_capacity(vrs.len());
        let mut parameters = false;
        for (&vr, &x) in vrs.iter().zip(values) {
            let v = self.resolve(vr, VarType::Integer)?;
            self.check_settable(&v)?;
            if let Access::Integer(_, Some(set), enumeration) = v.spec.access {
                if let Some(e) = enumeration {
                    let items = (e.items)();
                    if !items.iter().any(|(code, _)| *code == x) {
                        let list: Vec<String> = items.iter().map(|(c, n)| format!("{c} = {n}")).collect();
                        return Err(reject(&v, &x.to_string(), &format!("{} is one of {}", v.name(), list.join(", "))));
                    }
                } else {
                    v.spec
                        .rule
                        .check_integer(&v.name(), x, self.layout.uavs)
                        .map_err(|rule| reject(&v, &x.to_string(), &rule))?;
                }
                plan.push((set, v.index, x));
                parameters |= v.spec.causality == Causality::Parameter;
            }
        }
        self.apply(plan, parameters)
    }

    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> FmiResult {
        let mut plan: Vec<Assignment<bool>> = Vec::with_capacity(vrs.len());
        for (&vr, &x) in vrs.iter().zip(values) {
            let v = self.resolve(vr, VarType::Boolean)?;
            self.check_settable(&v)?;
            if let Access::Boolean(_, Some(set)) = v.spec.access {
                plan.push((set, v.index, x));
            }
        }
        self.apply(plan, false)
    }

    /// Applies validated assignments. After initialization, parameter changes are checked
    /// against the rules between parameters first and handed to the running simulation.
    fn apply<T: Copy>(&mut self, plan: Vec<Assignment<T>>, parameters: bool) -> FmiResult {
        if plan.is_empty() {
            return Ok(());
        }
        if self.state == ModelState::StepComplete && parameters {
            let mut next = self.settings.clone();
            for (set, i, x) in plan {
                set(&mut next, i, x);
            }
            next.params
                .check_consistency()
                .map_err(|rule| FmiError::error(format!("rejected, nothing changed: {rule}")))?;
            if let Some(sim) = self.simulation.as_mut() {
                sim.retune(next.params.clone());
            }
            self.settings = next;
            return Ok(());
        }
        for (set, i, x) in plan {
            set(&mut self.settings, i, x);
        }
        if self.state != ModelState::StepComplete {
            self.simulation = None; // initial outputs follow parameters and inputs
        }
        Ok(())
    }

    // ----- stepping ------------------------------------------------------------------------

    pub fn do_step(&mut self, t: f64, h: f64) -> FmiResult {
        if !(h > 0.0 && h.is_finite()) {
            return Err(FmiError::error(format!(
                "fmi2DoStep: communicationStepSize = {h} must be positive and finite"
            )));
        }
        let Some(sim) = self.simulation.as_mut() else {
            return Err(FmiError::error("internal: no simulation in StepComplete"));
        };
        let now = sim.time();
        let tolerance = 1e-9 * now.abs().max(1.0);
        if !t.is_finite() || (t - now).abs() > tolerance {
            return Err(FmiError::error(format!(
                "fmi2DoStep: currentCommunicationPoint = {t} differs from the FMU's time {now} (steps must be contiguous; restore an FMU state to go back)"
            )));
        }
        let t_end = t + h;
        if let Some(stop) = self.stop_time.filter(|stop| t_end > stop + 1e-9 * stop.abs().max(1.0)) {
            return Err(FmiError::error(format!(
                "fmi2DoStep: the step to {t_end} goes beyond stopTime = {stop} of fmi2SetupExperiment"
            )));
        }
        sim.align_time(t);
        let mut events = Vec::new();
        for (uav, _) in self.settings.failed.iter().enumerate().filter(|(_, f)| **f) {
            sim.lose_now(uav, &mut events);
        }
        events.extend(sim.advance(t_end, self.settings.environment));
        let diverged = first_non_finite(sim.outputs());
        self.log_events(&events);
        if let Some(what) = diverged {
            self.state = ModelState::Error;
            return Err(FmiError::error(format!(
                "fmi2DoStep: the integration diverged before t = {t_end}: {what} is not finite"
            )));
        }
        Ok(())
    }

    fn log_events(&self, events: &[FormationEvent]) {
        for e in events {
            let text = match e {
                FormationEvent::Lost { uav, time } => format!("t = {time}: UAV {} lost", uav + 1),
                FormationEvent::Relinked { uav, time } => {
                    format!("t = {time}: loss of UAV {} detected, its neighbours re-linked", uav + 1)
                }
            };
            self.log(Status::Ok, LogCategory::Events, &text);
        }
    }

    pub fn last_successful_time(&self) -> f64 {
        self.simulation.as_ref().map_or(self.start_time, |s| s.time())
    }

    // ----- FMU states ----------------------------------------------------------------------

    fn snapshot(&self) -> Snapshot {
        Snapshot {
            state: self.state,
            settings: self.settings.clone(),
            simulation: self.simulation.clone(),
            start_time: self.start_time,
            stop_time: self.stop_time,
        }
    }

    /// fmi2GetFMUstate: a new state, or `existing` overwritten.
    pub fn get_fmu_state(&mut self, existing: Option<StateHandle>) -> FmiResult<StateHandle> {
        let snapshot = self.snapshot();
        match existing {
            None => Ok(self.snapshots.issue(snapshot)),
            Some(handle) => self.snapshots.overwrite(handle, snapshot).map(|()| handle),
        }
    }

    pub fn set_fmu_state(&mut self, handle: StateHandle) -> FmiResult {
        let s = self.snapshots.get(handle)?.clone();
        self.state = s.state;
        self.settings = s.settings;
        self.simulation = s.simulation;
        self.start_time = s.start_time;
        self.stop_time = s.stop_time;
        Ok(())
    }

    pub fn free_fmu_state(&mut self, handle: StateHandle) -> FmiResult {
        self.snapshots.free(handle)
    }

    pub fn serialize_fmu_state(&self, handle: StateHandle) -> FmiResult<Vec<u8>> {
        self.snapshots.get(handle)?.to_bytes(&self.guid)
    }

    pub fn deserialize_fmu_state(&mut self, bytes: &[u8]) -> FmiResult<StateHandle> {
        let s = Snapshot::from_bytes(bytes, &self.guid)?;
        if s.settings.failed.len() != self.layout.uavs {
            return Err(FmiError::error("serializedState has the wrong number of UAVs"));
        }
        Ok(self.snapshots.issue(s))
    }
}

/// The error for a value that breaks its variable's rule: names the variable, value and rule.
fn reject(v: &VarRef, value: &str, rule: &str) -> FmiError {
    let rule = if rule.is_empty() { v.spec.rule.describe(&v.name(), 0) } else { rule.to_string() };
    FmiError::error(format!("{} = {value} rejected (rule: {rule}); the previous value is kept", v.name()))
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
