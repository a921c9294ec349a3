//! One FMU instance of any model: state machine, settings, the run, the clock, logging and FMU
//! states. Safe Rust over slices; the generated `extern "C"` functions convert pointers.

use super::logger::{LogCategory, Logger, ModelLog};
use super::snapshot::{Clock, Snapshot, StateHandle, StateRegistry};
use super::state_machine::ModelState;
use super::status::{FmiError, FmiResult, Status};
use crate::capabilities::CO_SIMULATION;
use crate::model::{Model, StepError};
use crate::variables::{Access, Causality, Getter, Rule, Setter, Table, VarRef, VarType, Variability, guid};
use std::fmt::Display;
use std::sync::Arc;

/// A live instance of model `M`.
pub struct Instance<M: Model> {
    logger: Arc<Logger>,
    pub state: ModelState,
    table: Table<M>,
    structure: M::Structure,
    guid: String,
    settings: M::Settings,
    /// The run: built when initialization ends, or earlier when an output is read in
    /// initialization mode (initial outputs follow the parameters).
    run: Option<M>,
    clock: Clock,
    states: StateRegistry<M>,
    /// Set by fmi2FreeInstance: the guard unregisters the instance after the call.
    pub free_requested: bool,
    /// A warning was logged during the current call: it returns fmi2Warning.
    pub warned: bool,
}

/// The layer's view of an FMI base type: how to read its accessors and check its values.
trait Scalar: Copy + Display {
    const TYPE: VarType;
    fn getter<M: Model>(a: &Access<M>) -> Option<Getter<M, Self>>;
    fn setter<M: Model>(a: &Access<M>) -> Option<Setter<M, Self>>;
    fn check(rule: Rule, name: &str, x: Self) -> Result<(), String>;
}

/// The accessors of one base type; `check` is its rule check.
macro_rules! scalar {
    ($t:ty, $variant:ident, $check:expr) => {
        impl Scalar for $t {
            const TYPE: VarType = VarType::$variant;
            fn getter<M: Model>(a: &Access<M>) -> Option<Getter<M, $t>> {
                if let Access::$variant(g, _) = a { Some(*g) } else { None }
            }
            fn setter<M: Model>(a: &Access<M>) -> Option<Setter<M, $t>> {
                if let Access::$variant(_, s) = a { *s } else { None }
            }
            fn check(rule: Rule, name: &str, x: $t) -> Result<(), String> {
                $check(rule, name, x)
            }
        }
    };
}

scalar!(f64, Real, Rule::check_real);
scalar!(i32, Integer, Rule::check_integer);
scalar!(bool, Boolean, |_: Rule, _: &str, _: bool| Ok(()));

impl<M: Model> Instance<M> {
    /// A new instance in state Instantiated; `given_guid` must be this binary's GUID.
    pub fn new(logger: Arc<Logger>, given_guid: &str) -> FmiResult<Self> {
        let structure = M::structure();
        let table = Table::of(structure);
        let settings = M::default_settings(structure);
        let expected = guid(&table, &settings, structure, super::INTERFACE);
        if given_guid != expected {
            return Err(FmiError::refused(format!(
                "fmuGUID {given_guid:?} does not match this binary's GUID {expected}: modelDescription.xml and binary come from different builds"
            )));
        }
        Ok(Instance {
            logger,
            state: ModelState::Instantiated,
            table,
            structure,
            guid: expected,
            settings,
            run: None,
            clock: Clock::ZERO,
            states: StateRegistry::default(),
            free_requested: false,
            warned: false,
        })
    }

    // ----- logging -------------------------------------------------------------------------

    pub fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> FmiResult {
        if categories.is_empty() {
            self.logger.set_all(on);
            return Ok(());
        }
        let parsed = categories
            .iter()
            .map(|name| {
                LogCategory::from_name(name).ok_or_else(|| {
                    let known: Vec<&str> = LogCategory::ALL.iter().map(|c| c.name()).collect();
                    FmiError::refused(format!("unknown log category \"{name}\" (known: {})", known.join(", ")))
                })
            })
            .collect::<FmiResult<Vec<_>>>()?;
        for c in parsed {
            self.logger.set(c, on);
        }
        Ok(())
    }

    // ----- life cycle ----------------------------------------------------------------------

    pub fn setup_experiment(&mut self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> FmiResult {
        if !start.is_finite() {
            return Err(FmiError::refused(format!("startTime = {start} must be finite")));
        }
        if let Some(stop) = stop.filter(|stop| !stop.is_finite() || *stop < start) {
            return Err(FmiError::refused(format!(
                "stopTime = {stop} must be finite and not precede startTime = {start}"
            )));
        }
        if let Some(tolerance) = tolerance {
            self.logger.log(
                Status::Ok,
                LogCategory::Events,
                &format!("tolerance = {tolerance} ignored: the model integrates with its own fixed step"),
            );
        }
        self.clock = Clock { start, stop, elapsed: 0.0 };
        Ok(())
    }

    pub fn enter_initialization_mode(&mut self) -> FmiResult {
        self.run = None;
        self.state = ModelState::InitializationMode;
        Ok(())
    }

    pub fn exit_initialization_mode(&mut self) -> FmiResult {
        self.ensure_run()?;
        self.state = ModelState::StepComplete;
        Ok(())
    }

    pub fn terminate(&mut self) -> FmiResult {
        self.state = ModelState::Terminated;
        Ok(())
    }

    /// Back to the instantiated state with the start values (FMU states handed out stay valid).
    pub fn reset(&mut self) -> FmiResult {
        self.settings = M::default_settings(self.structure);
        self.run = None;
        self.clock = Clock::ZERO;
        self.state = ModelState::Instantiated;
        Ok(())
    }

    pub fn free(&mut self) -> FmiResult {
        self.free_requested = true;
        Ok(())
    }

    /// Builds the run from the settings if there is none (rules between variables first).
    fn ensure_run(&mut self) -> FmiResult<&M> {
        if self.run.is_none() {
            M::check_settings(&self.settings).map_err(|e| FmiError::refused(format!("invalid parameters: {e}")))?;
            let mut log = ModelLog { logger: &self.logger, warned: false };
            let run = M::instantiate(&self.settings, self.clock.start, &mut log)
                .map_err(|e| FmiError::refused(format!("invalid parameters: {e}")))?;
            self.warned |= log.warned;
            self.run = Some(run);
        }
        self.run.as_ref().ok_or_else(|| FmiError::failed("internal: no run after instantiation"))
    }

    // ----- variables -----------------------------------------------------------------------

    fn resolve(&self, vr: u32, wanted: VarType) -> FmiResult<VarRef<'_, M>> {
        let v = self.table.resolve(vr).ok_or_else(|| {
            FmiError::refused(format!(
                "unknown value reference {vr} (this FMU has 0..{})",
                self.table.count().saturating_sub(1)
            ))
        })?;
        let actual = v.spec.access.var_type();
        if actual != wanted {
            let extra = if wanted == VarType::String { " (this FMU has no String variables)" } else { "" };
            return Err(FmiError::refused(format!(
                "value reference {vr} ({}) is a {actual:?}, not a {wanted:?}{extra}",
                v.name()
            )));
        }
        Ok(v)
    }

    /// Reads `vrs` into `out`: every reference is checked before anything is written.
    fn get<T: Scalar>(&mut self, vrs: &[u32], out: &mut [T]) -> FmiResult {
        let mut outputs = false;
        for &vr in vrs {
            let v = self.resolve(vr, T::TYPE)?;
            outputs |= matches!(T::getter(&v.spec.access), Some(Getter::Output(_)));
        }
        if outputs && self.run.is_none() {
            if self.state != ModelState::InitializationMode {
                return Err(FmiError::refused("outputs are not available: the model was never initialized"));
            }
            self.ensure_run()?;
        }
        for (&vr, slot) in vrs.iter().zip(out.iter_mut()) {
            let v = self.resolve(vr, T::TYPE)?;
            *slot = match T::getter(&v.spec.access) {
                Some(Getter::Setting(get)) => get(&self.settings, v.index),
                Some(Getter::Output(get)) => match &self.run {
                    Some(run) => get(run, v.index),
                    None => return Err(FmiError::failed("internal: outputs without a run")),
                },
                None => return Err(FmiError::failed("internal: a row without a getter of its type")),
            };
        }
        Ok(())
    }

    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> FmiResult {
        self.get(vrs, out)
    }
    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> FmiResult {
        self.get(vrs, out)
    }
    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [bool]) -> FmiResult {
        self.get(vrs, out)
    }

    /// Models of this layer have no String variables: any value reference is refused by name.
    pub fn refuse_string(&self, vrs: &[u32]) -> FmiResult {
        vrs.first().map_or(Ok(()), |&vr| self.resolve(vr, VarType::String).map(drop))
    }

    fn check_settable(&self, v: &VarRef<'_, M>) -> FmiResult {
        let name = v.name();
        match (v.spec.causality, v.spec.variability) {
            (Causality::Output, _) => Err(FmiError::refused(format!("{name} is an output and cannot be set"))),
            (Causality::Parameter, Variability::Fixed)
                if !matches!(self.state, ModelState::Instantiated | ModelState::InitializationMode) =>
            {
                Err(FmiError::refused(format!(
                    "{name} is a fixed parameter: it can only be set before fmi2ExitInitializationMode"
                )))
            }
            _ => Ok(()),
        }
    }

    /// Sets `vrs` to `values` all or nothing: every value is checked against its variable's rule
    /// first; after initialization, a change of tunable parameters is checked against the rules
    /// between variables on a copy and handed to the run only if it passes.
    fn set<T: Scalar>(&mut self, vrs: &[u32], values: &[T]) -> FmiResult {
        let mut parameters = false;
        for (&vr, &x) in vrs.iter().zip(values) {
            let v = self.resolve(vr, T::TYPE)?;
            self.check_settable(&v)?;
            let name = v.name();
            T::check(v.spec.rule, &name, x).map_err(|rule| {
                FmiError::refused(format!("{name} = {x} rejected (rule: {rule}); the previous value is kept"))
            })?;
            parameters |= v.spec.causality == Causality::Parameter;
        }
        let mut next =
            if parameters && self.state == ModelState::StepComplete { Some(self.settings.clone()) } else { None };
        let target = next.as_mut().unwrap_or(&mut self.settings);
        for (&vr, &x) in vrs.iter().zip(values) {
            let v = self.table.resolve(vr).ok_or_else(|| FmiError::failed("internal: value reference vanished"))?;
            if let Some(set) = T::setter(&v.spec.access) {
                set(target, v.index, x);
            }
        }
        if let Some(next) = next {
            M::check_settings(&next).map_err(|e| FmiError::refused(format!("rejected, nothing changed: {e}")))?;
            if let Some(run) = self.run.as_mut() {
                run.retune(&next);
            }
            self.settings = next;
        } else if self.state != ModelState::StepComplete && !vrs.is_empty() {
            self.run = None; // initial outputs follow parameters and inputs
        }
        Ok(())
    }

    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> FmiResult {
        self.set(vrs, values)
    }
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> FmiResult {
        self.set(vrs, values)
    }
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> FmiResult {
        self.set(vrs, values)
    }

    // ----- stepping ------------------------------------------------------------------------

    /// How far an importer's communication point may be from the FMU's own time and still be
    /// taken as contiguous: 1 % of the step (an importer that skips or repeats a step is off by
    /// at least a whole step), but never less than 64 ulp of the time, so that an importer that
    /// accumulates `t += h` at an epoch start time is not refused for its own rounding.
    fn time_tolerance(h: f64, t: f64) -> f64 {
        (0.01 * h).max(64.0 * f64::EPSILON * t.abs())
    }

    pub fn do_step(&mut self, t: f64, h: f64) -> FmiResult {
        if !(h > 0.0 && h.is_finite()) {
            return Err(FmiError::refused(format!("communicationStepSize = {h} must be positive and finite")));
        }
        let now = self.clock.now();
        if !t.is_finite() || (t - now).abs() > Self::time_tolerance(h, now) {
            return Err(FmiError::refused(format!(
                "currentCommunicationPoint = {t} differs from the FMU's time {now} (steps must be contiguous; restore an FMU state to go back)"
            )));
        }
        let end = self.clock.elapsed + h;
        if let Some(stop) = self.clock.stop {
            let remaining = stop - now;
            if h > remaining + Self::time_tolerance(h, stop) {
                return Err(FmiError::refused(format!(
                    "the step to {} goes beyond stopTime = {stop} of fmi2SetupExperiment",
                    now + h
                )));
            }
        }
        let Some(run) = self.run.as_mut() else {
            return Err(FmiError::failed("internal: no run in StepComplete"));
        };
        let mut log = ModelLog { logger: &self.logger, warned: false };
        let result = run.step(&self.settings, end, &mut log);
        self.warned |= log.warned;
        match result {
            Ok(()) => {
                self.clock.elapsed = end;
                Ok(())
            }
            Err(StepError::Refused(e)) => Err(FmiError::refused(e.to_string())),
            Err(StepError::Failed(e)) => Err(FmiError::failed(e.to_string())),
        }
    }

    pub fn last_successful_time(&self) -> f64 {
        self.clock.now()
    }

    // ----- FMU states ----------------------------------------------------------------------

    fn snapshot(&self) -> Snapshot<M> {
        Snapshot { state: self.state, settings: self.settings.clone(), run: self.run.clone(), clock: self.clock }
    }

    /// fmi2GetFMUstate: a new state, or `existing` overwritten.
    pub fn get_fmu_state(&mut self, existing: Option<StateHandle>) -> FmiResult<StateHandle> {
        super::status::capability(CO_SIMULATION.can_get_and_set_fmu_state, "canGetAndSetFMUstate = false")?;
        let snapshot = self.snapshot();
        match existing {
            None => Ok(self.states.issue(snapshot)),
            Some(handle) => self.states.overwrite(handle, snapshot).map(|()| handle),
        }
    }

    pub fn set_fmu_state(&mut self, handle: StateHandle) -> FmiResult {
        let s = self.states.get(handle)?.clone();
        self.state = s.state;
        self.settings = s.settings;
        self.run = s.run;
        self.clock = s.clock;
        Ok(())
    }

    pub fn free_fmu_state(&mut self, handle: StateHandle) -> FmiResult {
        self.states.free(handle)
    }

    pub fn serialize_fmu_state(&self, handle: StateHandle) -> FmiResult<Vec<u8>> {
        super::status::capability(CO_SIMULATION.can_serialize_fmu_state, "canSerializeFMUstate = false")?;
        self.states.get(handle)?.to_bytes(&self.guid)
    }

    /// fmi2DeSerializeFMUstate: the bytes become a new state only if every part of their content
    /// passes the checks a live instance keeps; nothing of the instance changes either way.
    pub fn deserialize_fmu_state(&mut self, bytes: &[u8]) -> FmiResult<StateHandle> {
        super::status::capability(CO_SIMULATION.can_serialize_fmu_state, "canSerializeFMUstate = false")?;
        let s = Snapshot::<M>::from_bytes(bytes, &self.guid)?;
        self.check_snapshot(&s).map_err(|why| FmiError::refused(format!("serializedState refused: {why}")))?;
        Ok(self.states.issue(s))
    }

    /// The content checks of a restored state.
    fn check_snapshot(&self, s: &Snapshot<M>) -> Result<(), String> {
        use ModelState::*;
        match (s.state, &s.run) {
            (Instantiated | InitializationMode | Error, _) | (StepComplete | Terminated, Some(_)) => {}
            (StepComplete | Terminated, None) => return Err(format!("state {:?} without a run", s.state)),
            (other, _) => return Err(format!("state {other:?} cannot be saved, so it cannot be restored")),
        }
        let c = s.clock;
        let stop_ok = c.stop.is_none_or(|stop| stop.is_finite() && stop >= c.start);
        if !(c.start.is_finite() && c.elapsed.is_finite() && c.elapsed >= 0.0 && stop_ok) {
            return Err(format!("clock {c:?}: times must be finite, elapsed >= 0 and stopTime >= startTime"));
        }
        M::check_shape(&s.settings, self.structure).map_err(|e| e.to_string())?;
        for v in self.table.iter() {
            let Some(value) = v.spec.access.start(&s.settings, v.index) else { continue };
            let name = v.name();
            let checked = match value {
                crate::variables::Value::Real(x) => v.spec.rule.check_real(&name, x),
                crate::variables::Value::Integer(x) => v.spec.rule.check_integer(&name, x),
                crate::variables::Value::Boolean(_) => Ok(()),
            };
            checked.map_err(|rule| format!("{name} = {} breaks its rule {rule}", value.to_xml()))?;
        }
        M::check_settings(&s.settings).map_err(|e| e.to_string())?;
        if let Some(run) = &s.run {
            run.check_state(&s.settings, s.clock.elapsed).map_err(|e| e.to_string())?;
        }
        Ok(())
    }
}
