//! One FMU instance of any model, for any FMI version and interface: state machine, settings,
//! the run, the clock, logging, FMU states and Model Exchange's view of the run. Safe Rust over
//! slices; the generated `extern "C"` functions convert pointers.

use crate::capabilities::{CO_SIMULATION, MODEL_EXCHANGE};
use crate::logger::{LogCategory, Logger, ModelLog};
use crate::model::{Model, StepError};
use crate::snapshot::{Clock, Snapshot, StateHandle, StateRegistry};
use crate::state_machine::{Interface, ModelState};
use crate::status::{Fmi, FmiError, FmiResult, Status};
use crate::variables::{Access, Causality, Getter, Role, Rule, Setter, Table, VarRef, VarType, Variability};
use std::fmt::Display;
use std::sync::Arc;

/// A live instance of model `M`.
pub struct Instance<M: Model> {
    logger: Arc<Logger>,
    pub state: ModelState,
    pub interface: Interface,
    fmi: Fmi,
    table: Table<M>,
    /// FMI 3.0's independent variable `time`: the value reference after the model's variables.
    time_vr: Option<u32>,
    /// Model Exchange: the value references of the continuous states, in state-vector order.
    state_vrs: Vec<u32>,
    /// Model Exchange: the value references of the event indicators.
    indicator_vrs: Vec<u32>,
    /// Model Exchange: time, states or inputs changed since the run was last evaluated.
    dirty: bool,
    structure: M::Structure,
    guid: String,
    settings: M::Settings,
    /// The run: built when initialization ends, or earlier when an output is read in
    /// initialization mode (initial outputs follow the parameters).
    run: Option<M>,
    /// The last run, set aside when a set before the end of initialization made it stale: the
    /// next build hands it to `Model::rebuild`. Not part of the instance's state (never saved).
    stale: Option<M>,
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
    /// Whether `rule` admits `x` (no allocation: the setters' path).
    fn admits(rule: Rule, x: Self) -> bool;
    /// What `rule` says about `name` when it does not admit `x` (`Ok` when it does).
    fn check(rule: Rule, name: &str, x: Self) -> Result<(), String>;
    /// The value of `time` (Reals only).
    fn from_time(_t: f64) -> Option<Self> {
        None
    }
}

/// The accessors of one base type; `check` is its rule check.
macro_rules! scalar {
    ($t:ty, $variant:ident, $admits:expr, $check:expr, $time:expr) => {
        impl Scalar for $t {
            const TYPE: VarType = VarType::$variant;
            fn getter<M: Model>(a: &Access<M>) -> Option<Getter<M, $t>> {
                if let Access::$variant(g, _) = a { Some(*g) } else { None }
            }
            fn setter<M: Model>(a: &Access<M>) -> Option<Setter<M, $t>> {
                if let Access::$variant(_, s) = a { *s } else { None }
            }
            fn admits(rule: Rule, x: $t) -> bool {
                $admits(rule, x)
            }
            fn check(rule: Rule, name: &str, x: $t) -> Result<(), String> {
                $check(rule, name, x)
            }
            fn from_time(t: f64) -> Option<$t> {
                $time(t)
            }
        }
    };
}

scalar!(f64, Real, Rule::admits_real, Rule::check_real, Some);
scalar!(i32, Integer, Rule::admits_integer, Rule::check_integer, |_| None);
scalar!(bool, Boolean, |_: Rule, _: bool| true, |_: Rule, _: &str, _: bool| Ok(()), |_| None);

/// The name of a base type in FMI version `fmi`.
pub fn type_name(t: VarType, fmi: Fmi) -> &'static str {
    match (t, fmi) {
        (VarType::Real, Fmi::V2) => "Real",
        (VarType::Real, Fmi::V3) => "Float64",
        (VarType::Integer, Fmi::V2) => "Integer",
        (VarType::Integer, Fmi::V3) => "Int32",
        (VarType::Boolean, _) => "Boolean",
        (VarType::String, _) => "String",
    }
}

/// What an event update tells the importer (fmi2EventInfo, fmi3UpdateDiscreteStates).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EventInfo {
    /// The next time event in model time.
    pub next_event_time: Option<f64>,
}

impl<M: Model> Instance<M> {
    /// A new instance in state Instantiated for `interface` of FMI version `fmi`; `given_token`
    /// must be this binary's GUID (FMI 2.0) or instantiation token (FMI 3.0) for that version.
    pub fn new(logger: Arc<Logger>, interface: Interface, fmi: Fmi, given_token: &str) -> FmiResult<Self> {
        let structure = M::structure();
        let table = Table::of(structure);
        let settings = M::default_settings(structure);
        let expected = crate::guid_of::<M>(structure, fmi);
        if given_token != expected {
            let what = if fmi == Fmi::V2 { "fmuGUID" } else { "instantiationToken" };
            return Err(FmiError::refused(format!(
                "{what} {given_token:?} does not match this binary's {expected}: modelDescription.xml and binary come from different builds"
            )));
        }
        if interface == Interface::ModelExchange && !M::MODEL_EXCHANGE {
            return Err(FmiError::refused(format!("{} offers Co-Simulation only", M::INFO.name)));
        }
        let time_vr = (fmi == Fmi::V3).then(|| table.count());
        let state_vrs = table.state_references();
        let indicator_vrs = table.indicator_references();
        Ok(Instance {
            logger,
            state: ModelState::Instantiated,
            interface,
            fmi,
            time_vr,
            state_vrs,
            indicator_vrs,
            dirty: true,
            table,
            structure,
            guid: expected,
            settings,
            run: None,
            stale: None,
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
        if let Some(run) = self.run.take() {
            self.stale = Some(run);
        }
        self.state = ModelState::InitializationMode;
        Ok(())
    }

    /// Co-Simulation continues in Step Mode (FMI 2.0's StepComplete), Model Exchange in Event
    /// Mode.
    pub fn exit_initialization_mode(&mut self) -> FmiResult {
        if self.interface == Interface::ModelExchange {
            M::check_exchange(&self.settings)
                .map_err(|e| FmiError::refused(format!("invalid parameters for Model Exchange: {e}")))?;
        }
        self.ensure_run()?;
        self.state = match self.interface {
            Interface::CoSimulation => ModelState::StepComplete,
            Interface::ModelExchange => ModelState::EventMode,
        };
        self.dirty = true;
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
        self.stale = None;
        self.clock = Clock::ZERO;
        self.state = ModelState::Instantiated;
        self.dirty = true;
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
            let run = match self.stale.take() {
                Some(previous) => M::rebuild(previous, &self.settings, self.clock.start, &mut log),
                None => M::instantiate(&self.settings, self.clock.start, &mut log),
            }
            .map_err(|e| FmiError::refused(format!("invalid parameters: {e}")))?;
            self.warned |= log.warned;
            self.run = Some(run);
        }
        self.run.as_ref().ok_or_else(|| FmiError::failed("internal: no run after instantiation"))
    }

    // ----- variables -----------------------------------------------------------------------

    fn unknown(&self, vr: u32) -> FmiError {
        let last = self.time_vr.unwrap_or(self.table.count().saturating_sub(1));
        FmiError::refused(format!("unknown value reference {vr} (this FMU has 0..{last})"))
    }

    fn wrong_type(&self, vr: u32, name: &str, actual: &str, wanted: &str) -> FmiError {
        let standard = [VarType::Real, VarType::Integer, VarType::Boolean].map(|t| type_name(t, self.fmi));
        let extra =
            if standard.contains(&wanted) { String::new() } else { format!(" (this FMU has no {wanted} variables)") };
        FmiError::refused(format!("value reference {vr} ({name}) is a {actual}, not a {wanted}{extra}"))
    }

    fn resolve(&self, vr: u32, wanted: VarType) -> FmiResult<VarRef<'_, M>> {
        self.resolve_as(vr, wanted, type_name(wanted, self.fmi))
    }

    fn resolve_as(&self, vr: u32, wanted: VarType, wanted_name: &str) -> FmiResult<VarRef<'_, M>> {
        if Some(vr) == self.time_vr {
            return Err(self.wrong_type(vr, "time", type_name(VarType::Real, self.fmi), wanted_name));
        }
        let v = self.table.resolve(vr).ok_or_else(|| self.unknown(vr))?;
        let actual = v.spec.access.var_type();
        if actual != wanted || type_name(wanted, self.fmi) != wanted_name {
            return Err(self.wrong_type(vr, &v.name(), type_name(actual, self.fmi), wanted_name));
        }
        Ok(v)
    }

    /// Reads `vrs` into `out`: every reference is checked before anything is written.
    /// Reads `vrs`, handing the k-th value to `put(k, value)` (so that a caller converting to
    /// another representation, FMI 2.0's int Booleans, needs no buffer).
    fn get<T: Scalar>(&mut self, vrs: &[u32], mut put: impl FnMut(usize, T)) -> FmiResult {
        let mut outputs = false;
        for &vr in vrs {
            if Some(vr) == self.time_vr && T::TYPE == VarType::Real {
                continue;
            }
            let v = self.resolve(vr, T::TYPE)?;
            outputs |= matches!(T::getter(&v.spec.access), Some(Getter::Output(_)));
        }
        if outputs && self.run.is_none() {
            if self.state != ModelState::InitializationMode {
                return Err(FmiError::refused("outputs are not available: the model was never initialized"));
            }
            self.ensure_run()?;
        }
        if outputs {
            self.evaluate();
        }
        for (k, &vr) in vrs.iter().enumerate() {
            if Some(vr) == self.time_vr
                && let Some(time) = T::from_time(self.clock.now())
            {
                put(k, time);
                continue;
            }
            let v = self.resolve(vr, T::TYPE)?;
            let value = match T::getter(&v.spec.access) {
                Some(Getter::Setting(get)) => get(&self.settings, v.index),
                Some(Getter::Output(get)) => match &self.run {
                    Some(run) => get(run, v.index),
                    None => return Err(FmiError::failed("internal: outputs without a run")),
                },
                None => return Err(FmiError::failed("internal: a row without a getter of its type")),
            };
            put(k, value);
        }
        Ok(())
    }

    /// [`Instance::get`] into `out`, as many values as both `vrs` and `out` have.
    fn get_into<T: Scalar>(&mut self, vrs: &[u32], out: &mut [T]) -> FmiResult {
        let n = vrs.len().min(out.len());
        self.get(&vrs[..n], |k, x| out[k] = x)
    }

    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> FmiResult {
        self.get_into(vrs, out)
    }
    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> FmiResult {
        self.get_into(vrs, out)
    }
    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [bool]) -> FmiResult {
        self.get_into(vrs, out)
    }
    /// Booleans as FMI 2.0's ints (1 true, 0 false), as many as both `vrs` and `out` have.
    pub fn get_boolean_ints(&mut self, vrs: &[u32], out: &mut [i32]) -> FmiResult {
        let n = vrs.len().min(out.len());
        self.get(&vrs[..n], |k, x: bool| out[k] = i32::from(x))
    }

    /// Models of this layer have variables of three types only: any value reference of another
    /// type (`wanted`, the version's name: String, Float32, Int8, ...) is refused by name.
    pub fn refuse_type(&self, vrs: &[u32], wanted: &str) -> FmiResult {
        match vrs.first() {
            None => Ok(()),
            Some(&vr) => self.resolve_as(vr, VarType::String, wanted).map(drop),
        }
    }

    /// An array argument of FMI 3.0's getters and setters: one value per scalar variable.
    pub fn check_values(&self, n_vr: usize, n_values: usize) -> FmiResult {
        if n_vr == n_values {
            Ok(())
        } else {
            Err(FmiError::refused(format!(
                "nValues = {n_values} differs from nValueReferences = {n_vr} (every variable of this FMU is a scalar)"
            )))
        }
    }

    /// Whether `v` may be set now; the messages (and the variable's name) are made only for a
    /// refusal, so that an importer's every-step input setting allocates nothing.
    fn check_settable(&self, v: &VarRef<'_, M>) -> FmiResult {
        let name = || v.name();
        let continuous_time = self.state == ModelState::ContinuousTimeMode;
        match (v.spec.causality, v.spec.variability) {
            (Causality::Output, _) => Err(FmiError::refused(format!("{} is an output and cannot be set", name()))),
            (Causality::Local, _) => {
                Err(FmiError::refused(format!("{} is computed by the model and cannot be set", name())))
            }
            (Causality::Parameter, Variability::Fixed)
                if !matches!(self.state, ModelState::Instantiated | ModelState::InitializationMode) =>
            {
                let exit = format!("{}ExitInitializationMode", self.fmi.prefix());
                Err(FmiError::refused(format!("{} is a fixed parameter: it can only be set before {exit}", name())))
            }
            (Causality::Parameter, _) | (Causality::Input, Variability::Discrete) if continuous_time => {
                Err(FmiError::refused(format!(
                    "{} can change only at an event: set it in Event Mode, not in Continuous-Time Mode",
                    name()
                )))
            }
            _ => Ok(()),
        }
    }

    /// Sets `vrs` to `values` all or nothing: every value is checked against its variable's rule
    /// first; after initialization, a change of tunable parameters is checked against the rules
    /// between variables on a copy and handed to the run only if it passes.
    /// `value(k)` is the k-th value (so that a caller converting from another representation,
    /// FMI 2.0's int Booleans, needs no buffer).
    fn set<T: Scalar>(&mut self, vrs: &[u32], value: impl Fn(usize) -> T) -> FmiResult {
        let mut parameters = false;
        for (k, &vr) in vrs.iter().enumerate() {
            let x = value(k);
            if Some(vr) == self.time_vr {
                return Err(FmiError::refused(format!(
                    "value reference {vr} is time, the independent variable: it moves with the steps (or {}SetTime)",
                    self.fmi.prefix()
                )));
            }
            let v = self.resolve(vr, T::TYPE)?;
            self.check_settable(&v)?;
            if !T::admits(v.spec.rule, x) {
                let name = v.name();
                let rule = T::check(v.spec.rule, &name, x).err().unwrap_or_default();
                return Err(FmiError::refused(format!(
                    "{name} = {x} rejected (rule: {rule}); the previous value is kept"
                )));
            }
            parameters |= v.spec.causality == Causality::Parameter;
        }
        let running = self.state.is_running();
        let mut next = if parameters && running { Some(self.settings.clone()) } else { None };
        let target = next.as_mut().unwrap_or(&mut self.settings);
        for (k, &vr) in vrs.iter().enumerate() {
            let v = self.table.resolve(vr).ok_or_else(|| FmiError::failed("internal: value reference vanished"))?;
            if let Some(set) = T::setter(&v.spec.access) {
                set(target, v.index, value(k));
            }
        }
        if let Some(next) = next {
            M::check_settings(&next).map_err(|e| FmiError::refused(format!("rejected, nothing changed: {e}")))?;
            if let Some(run) = self.run.as_mut() {
                run.retune(&next);
            }
            self.settings = next;
        } else if !running && !vrs.is_empty() {
            // Initial outputs follow parameters and inputs: the run is rebuilt at the next read.
            if let Some(run) = self.run.take() {
                self.stale = Some(run);
            }
        }
        self.dirty |= !vrs.is_empty();
        Ok(())
    }

    /// [`Instance::set`] from `values`, as many as both `vrs` and `values` have.
    fn set_from<T: Scalar>(&mut self, vrs: &[u32], values: &[T]) -> FmiResult {
        let n = vrs.len().min(values.len());
        self.set(&vrs[..n], |k| values[k])
    }

    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> FmiResult {
        self.set_from(vrs, values)
    }
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> FmiResult {
        self.set_from(vrs, values)
    }
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> FmiResult {
        self.set_from(vrs, values)
    }
    /// Booleans from FMI 2.0's ints (non-zero true), as many as both `vrs` and `values` have.
    pub fn set_boolean_ints(&mut self, vrs: &[u32], values: &[i32]) -> FmiResult {
        let n = vrs.len().min(values.len());
        self.set(&vrs[..n], |k| values[k] != 0)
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

    // ----- Model Exchange ------------------------------------------------------------------

    /// Brings a Model Exchange run to the current time, states and inputs before anything is
    /// read from it (co-simulation runs are current after every step).
    fn evaluate(&mut self) {
        if self.interface != Interface::ModelExchange || !self.dirty {
            return;
        }
        if let Some(run) = self.run.as_mut() {
            run.evaluate(&self.settings, self.clock.elapsed);
            self.dirty = false;
        }
    }

    fn running_run(&mut self) -> FmiResult<&mut M> {
        self.evaluate();
        self.run.as_mut().ok_or_else(|| FmiError::failed("internal: no run after initialization"))
    }

    /// The number of continuous states.
    pub fn state_count(&self) -> usize {
        self.state_vrs.len()
    }

    fn check_count(&self, n: usize, what: &str) -> FmiResult {
        let nx = self.state_count();
        if n == nx {
            Ok(())
        } else {
            Err(FmiError::refused(format!("{what} = {n}, but this FMU has {nx} continuous states")))
        }
    }

    /// SetTime: model time `t`; the run moves there when it is next evaluated.
    pub fn set_time(&mut self, t: f64) -> FmiResult {
        if !t.is_finite() || t < self.clock.start {
            return Err(FmiError::refused(format!(
                "time = {t} must be finite and not before startTime = {}",
                self.clock.start
            )));
        }
        self.clock.elapsed = t - self.clock.start;
        self.dirty = true;
        Ok(())
    }

    /// SetContinuousStates: all or nothing (every value finite before any is written).
    pub fn set_continuous_states(&mut self, x: &[f64]) -> FmiResult {
        self.check_count(x.len(), "nx")?;
        if let Some(k) = x.iter().position(|v| !v.is_finite()) {
            let name = self.table.resolve(self.state_vrs[k]).map(|v| v.name()).unwrap_or_default();
            return Err(FmiError::refused(format!("x[{k}] ({name}) = {} is not finite; nothing was set", x[k])));
        }
        let Some(run) = self.run.as_mut() else { return Err(FmiError::failed("internal: no run")) };
        for (&vr, &value) in self.state_vrs.iter().zip(x) {
            if let Some(v) = self.table.resolve(vr)
                && let Role::State { set, .. } = v.spec.role
            {
                set(run, v.index, value);
            }
        }
        self.dirty = true;
        Ok(())
    }

    /// GetContinuousStates.
    pub fn get_continuous_states(&mut self, out: &mut [f64]) -> FmiResult {
        self.check_count(out.len(), "nx")?;
        let vrs = std::mem::take(&mut self.state_vrs); // no copy on the integrator's path
        let result = self.get_into(&vrs, out);
        self.state_vrs = vrs;
        result
    }

    /// GetDerivatives (FMI 2.0) / GetContinuousStateDerivatives (FMI 3.0).
    pub fn get_derivatives(&mut self, out: &mut [f64]) -> FmiResult {
        self.check_count(out.len(), "nx")?;
        self.running_run()?.derivatives(out);
        if let Some(k) = out.iter().position(|d| !d.is_finite()) {
            return Err(FmiError::failed(format!("the derivative of state {k} is not finite: the model diverged")));
        }
        Ok(())
    }

    /// GetNominalsOfContinuousStates: the `nominal` of each state row.
    pub fn get_nominals(&self, out: &mut [f64]) -> FmiResult {
        self.check_count(out.len(), "nx")?;
        for (slot, &vr) in out.iter_mut().zip(&self.state_vrs) {
            *slot = match self.table.resolve(vr).map(|v| v.spec.role) {
                Some(Role::State { nominal, .. }) => nominal,
                _ => 1.0,
            };
        }
        Ok(())
    }

    /// The number of event indicators.
    pub fn indicator_count(&self) -> usize {
        self.indicator_vrs.len()
    }

    /// GetEventIndicators: the indicator rows at the evaluated point.
    pub fn get_event_indicators(&mut self, out: &mut [f64]) -> FmiResult {
        let ni = self.indicator_count();
        if out.len() != ni {
            return Err(FmiError::refused(format!("ni = {}, but this FMU has {ni} event indicators", out.len())));
        }
        let vrs = std::mem::take(&mut self.indicator_vrs); // no copy on the integrator's path
        let result = self.get_into(&vrs, out);
        self.indicator_vrs = vrs;
        result
    }

    /// NewDiscreteStates / UpdateDiscreteStates: the event at the current time.
    pub fn update_discrete_states(&mut self) -> FmiResult<EventInfo> {
        self.evaluate();
        let start = self.clock.start;
        let mut log = ModelLog { logger: &self.logger, warned: false };
        let run = self.run.as_mut().ok_or_else(|| FmiError::failed("internal: no run after initialization"))?;
        let next = run.event_update(&self.settings, &mut log).map_err(|e| FmiError::failed(e.to_string()))?;
        self.warned |= log.warned;
        self.dirty = true;
        Ok(EventInfo { next_event_time: next.map(|elapsed| start + elapsed) })
    }

    pub fn enter_event_mode(&mut self) -> FmiResult {
        self.state = ModelState::EventMode;
        Ok(())
    }

    pub fn enter_continuous_time_mode(&mut self) -> FmiResult {
        self.state = ModelState::ContinuousTimeMode;
        Ok(())
    }

    /// CompletedIntegratorStep: the model checks its warnings; no event is ever requested here
    /// (time events come with `nextEventTime`, state events with the event indicators).
    pub fn completed_integrator_step(&mut self) -> FmiResult {
        self.evaluate();
        let mut log = ModelLog { logger: &self.logger, warned: false };
        let run = self.run.as_mut().ok_or_else(|| FmiError::failed("internal: no run after initialization"))?;
        run.completed_integrator_step(&self.settings, &mut log);
        self.warned |= log.warned;
        Ok(())
    }

    // ----- FMU states ----------------------------------------------------------------------

    fn snapshot(&self) -> Snapshot<M> {
        Snapshot { state: self.state, settings: self.settings.clone(), run: self.run.clone(), clock: self.clock }
    }

    /// fmi2GetFMUstate: a new state, or `existing` overwritten.
    fn can_get_and_set_fmu_state(&self) -> FmiResult {
        let flag = match self.interface {
            Interface::CoSimulation => CO_SIMULATION.can_get_and_set_fmu_state,
            Interface::ModelExchange => MODEL_EXCHANGE.can_get_and_set_fmu_state,
        };
        crate::status::capability(flag, "canGetAndSetFMUstate = false")
    }

    fn can_serialize_fmu_state(&self) -> FmiResult {
        let flag = match self.interface {
            Interface::CoSimulation => CO_SIMULATION.can_serialize_fmu_state,
            Interface::ModelExchange => MODEL_EXCHANGE.can_serialize_fmu_state,
        };
        crate::status::capability(flag, "canSerializeFMUstate = false")
    }

    pub fn get_fmu_state(&mut self, existing: Option<StateHandle>) -> FmiResult<StateHandle> {
        self.can_get_and_set_fmu_state()?;
        self.evaluate(); // a Model Exchange run at the clock's time, as restored states are checked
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
        self.stale = None;
        self.clock = s.clock;
        self.dirty = true;
        Ok(())
    }

    pub fn free_fmu_state(&mut self, handle: StateHandle) -> FmiResult {
        self.states.free(handle)
    }

    pub fn serialize_fmu_state(&self, handle: StateHandle) -> FmiResult<Vec<u8>> {
        self.can_serialize_fmu_state()?;
        self.states.get(handle)?.to_bytes(&self.guid)
    }

    /// fmi2DeSerializeFMUstate: the bytes become a new state only if every part of their content
    /// passes the checks a live instance keeps; nothing of the instance changes either way.
    pub fn deserialize_fmu_state(&mut self, bytes: &[u8]) -> FmiResult<StateHandle> {
        self.can_serialize_fmu_state()?;
        let s = Snapshot::<M>::from_bytes(bytes, &self.guid)?;
        self.check_snapshot(&s).map_err(|why| FmiError::refused(format!("serializedState refused: {why}")))?;
        Ok(self.states.issue(s))
    }

    /// The content checks of a restored state.
    fn check_snapshot(&self, s: &Snapshot<M>) -> Result<(), String> {
        use ModelState::*;
        let running = match self.interface {
            Interface::CoSimulation => matches!(s.state, StepComplete | Terminated),
            Interface::ModelExchange => matches!(s.state, EventMode | ContinuousTimeMode | Terminated),
        };
        match (s.state, &s.run) {
            (Instantiated | InitializationMode | Error, _) => {}
            (_, Some(_)) if running => {}
            (_, None) if running => return Err(format!("state {:?} without a run", s.state)),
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

#[cfg(test)]
mod tests {
    //! The parts of the instance that the test model of `fmi2/tests.rs` and `fmi3/tests.rs`
    //! cannot show, with a second model driven through [`Instance`] directly: two continuous
    //! states with a nominal other than 1, an event indicator, a counter of the model's
    //! evaluations, and the defaults of every optional method of [`Model`].

    use super::*;
    use crate::variables::units::ONE;
    use crate::variables::{VarSpec, Variability};
    use crate::{DefaultExperiment, EventLog, ModelInfo};
    use serde::{Deserialize, Serialize};
    use std::ffi::CString;

    /// x' = -a x for two states; z = x1 - x2 is an event indicator.
    #[derive(Clone, Debug, Serialize, Deserialize)]
    struct Pair {
        x: [f64; 2],
        a: f64,
        /// How often the layer called `evaluate`.
        evaluations: i32,
    }

    #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
    struct PairSettings {
        a: f64,
    }

    impl Model for Pair {
        type Settings = PairSettings;
        type Structure = usize;
        type Error = String;

        const INFO: ModelInfo = ModelInfo {
            name: "Pair",
            package: "fmi_export",
            description: "x' = -a x, two states",
            author: "tests",
            license: "MIT",
            copyright: "none",
            default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 1.0, step_size: 0.1 },
            documentation: "",
        };
        const MODEL_EXCHANGE: bool = true;

        fn structure() -> usize {
            2
        }

        fn variables(n: usize) -> Vec<VarSpec<Pair>> {
            vec![
                VarSpec::parameter(
                    "a",
                    Variability::Tunable,
                    Access::real(|s: &PairSettings, _| s.a, |s: &mut PairSettings, _, x| s.a = x),
                )
                .unit(&ONE),
                VarSpec::output("x[{i}]", Access::real_output(|m: &Pair, i| m.x[i]))
                    .unit(&ONE)
                    .per(n)
                    .state(|m, i, x| m.x[i] = x, 10.0),
                VarSpec::local("der(x[{i}])", |m: &Pair, i| -m.a * m.x[i]).unit(&ONE).per(n).derivative_of("x[{i}]"),
                VarSpec::local("z", |m: &Pair, _| m.x[0] - m.x[1]).unit(&ONE).indicator(),
                VarSpec::output("evaluations", Access::integer_output(|m: &Pair, _| m.evaluations)),
            ]
        }

        fn default_settings(_: usize) -> PairSettings {
            PairSettings { a: 1.0 }
        }

        fn instantiate(s: &PairSettings, _: f64, _: &mut dyn EventLog) -> Result<Self, String> {
            Ok(Pair { x: [3.0, 1.0], a: s.a, evaluations: 0 })
        }

        fn retune(&mut self, s: &PairSettings) {
            self.a = s.a;
        }

        fn step(&mut self, _: &PairSettings, _: f64, _: &mut dyn EventLog) -> Result<(), StepError<String>> {
            Ok(())
        }

        fn check_state(&self, _: &PairSettings, _: f64) -> Result<(), String> {
            Ok(())
        }

        fn evaluate(&mut self, s: &PairSettings, _: f64) {
            self.a = s.a;
            self.evaluations += 1;
        }

        fn derivatives(&mut self, dx: &mut [f64]) {
            for (d, x) in dx.iter_mut().zip(self.x) {
                *d = -self.a * x;
            }
        }
    }

    fn running(interface: Interface) -> Instance<Pair> {
        let logger =
            Arc::new(Logger::new(crate::logger::Sink::Fmi2(None, std::ptr::null_mut()), CString::from(c"pair"), false));
        let table = Table::<Pair>::of(2);
        assert_eq!(table.check(), Ok(()));
        let mut inst = Instance::<Pair>::new(logger, interface, Fmi::V2, &crate::guid_of::<Pair>(2, Fmi::V2))
            .unwrap_or_else(|e| panic!("{}", e.message));
        inst.enter_initialization_mode().unwrap_or_else(|e| panic!("{}", e.message));
        inst.exit_initialization_mode().unwrap_or_else(|e| panic!("{}", e.message));
        inst
    }

    fn vr(name: &str) -> u32 {
        Table::<Pair>::of(2).find(name).map(|v| v.vr).unwrap_or(u32::MAX)
    }

    fn evaluations(inst: &mut Instance<Pair>) -> i32 {
        let mut n = [-1];
        assert_eq!(inst.get_integer(&[vr("evaluations")], &mut n), Ok(()));
        n[0]
    }

    #[test]
    fn states_nominals_and_indicators_come_from_their_rows() {
        let mut inst = running(Interface::ModelExchange);
        assert_eq!((inst.state_count(), inst.indicator_count()), (2, 1));
        let mut x = [0.0; 2];
        assert_eq!(inst.get_continuous_states(&mut x), Ok(()));
        assert_eq!(x, [3.0, 1.0]);
        let mut nominals = [0.0; 2];
        assert_eq!(inst.get_nominals(&mut nominals), Ok(()));
        assert_eq!(nominals, [10.0, 10.0], "the rows' nominal, not the default 1");
        let mut z = [f64::NAN];
        assert_eq!(inst.get_event_indicators(&mut z), Ok(()));
        assert_eq!(z, [2.0], "z = x1 - x2");
        let e = inst.get_event_indicators(&mut []).expect_err("ni = 0");
        assert_eq!(e.message, "ni = 0, but this FMU has 1 event indicators");
        let e = inst.get_nominals(&mut [0.0]).expect_err("nx = 1");
        assert_eq!(e.message, "nx = 1, but this FMU has 2 continuous states");
        assert_eq!(inst.set_continuous_states(&[4.0, 2.0]), Ok(()));
        let mut dx = [0.0; 2];
        assert_eq!(inst.get_derivatives(&mut dx), Ok(()));
        assert_eq!(dx, [-4.0, -2.0]);
    }

    /// A model without time events (the default `event_update`) gives no next event time; a
    /// model without its own `dependencies` lets the XML list every state and input.
    #[test]
    fn the_defaults_of_the_optional_methods() {
        let mut inst = running(Interface::ModelExchange);
        assert_eq!(inst.update_discrete_states(), Ok(EventInfo { next_event_time: None }));
        assert_eq!(Pair::dependencies(2, &Table::of(2), 0), None);
        assert_eq!(Pair::check_settings(&PairSettings { a: -1e300 }), Ok(()));
        assert_eq!(Pair::check_exchange(&PairSettings { a: -1e300 }), Ok(()));
        assert_eq!(Pair::check_shape(&PairSettings { a: 1.0 }, 7), Ok(()));
        assert_eq!(Pair::structure_of_size(None), Ok(2));
        assert_eq!(Pair::structure_of_size(Some(3)), Err("Pair has no size to choose (got 3)".to_string()));
    }

    /// The run is evaluated before a read only after time, states or inputs changed, and a
    /// Co-Simulation run never (it is current after every step).
    #[test]
    fn the_run_is_evaluated_only_when_something_changed() {
        let mut me = running(Interface::ModelExchange);
        assert_eq!(evaluations(&mut me), 1, "once after initialization");
        assert_eq!(evaluations(&mut me), 1, "nothing changed since");
        let mut dx = [0.0; 2];
        assert_eq!(me.get_derivatives(&mut dx), Ok(()));
        assert_eq!(evaluations(&mut me), 1);
        assert_eq!(me.set_time(0.5), Ok(()));
        assert_eq!(evaluations(&mut me), 2, "time changed");
        assert_eq!(me.set_real(&[vr("a")], &[2.0]), Ok(()));
        assert_eq!(me.get_derivatives(&mut dx), Ok(()));
        assert_eq!(dx, [-6.0, -2.0], "the new a acts on the derivatives");
        assert_eq!(evaluations(&mut me), 3, "a parameter changed");
        assert_eq!(me.set_real(&[], &[]), Ok(()));
        assert_eq!(evaluations(&mut me), 3, "an empty set changes nothing");
        let mut cs = running(Interface::CoSimulation);
        assert_eq!(cs.do_step(0.0, 0.1), Ok(()));
        assert_eq!(evaluations(&mut cs), 0);
        assert_eq!(cs.set_real(&[vr("a")], &[2.0]), Ok(()));
        assert_eq!(evaluations(&mut cs), 0, "Co-Simulation runs are never evaluated");
    }
}
