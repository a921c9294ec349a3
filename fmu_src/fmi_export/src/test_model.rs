//! The layer's own test model (first-order decay, x' = -k (x - u), solved exactly in
//! co-simulation and offered for Model Exchange), exported through both FMI versions for the
//! misuse suites of `fmi2/tests.rs` and `fmi3/tests.rs`.

use crate::variables::units::{ONE, SECOND};
use crate::variables::{Access, Choices, Rule, VarSpec, Variability};
use crate::{DefaultExperiment, EventLog, LogKind, Model, ModelInfo, StepError};
use serde::{Deserialize, Serialize};

/// What a step of the test model does besides decaying.
const BEHAVIOUR: Choices =
    Choices { type_name: "Behaviour", items: &[(0, "decay"), (1, "panic"), (2, "fail"), (3, "warn"), (4, "refuse")] };

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct Settings {
    pub(crate) k: f64,
    pub(crate) x0: f64,
    pub(crate) u: f64,
    pub(crate) behaviour: i32,
    pub(crate) gains: Vec<f64>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub(crate) struct Decay {
    pub(crate) x: f64,
    pub(crate) elapsed: f64,
    /// Model Exchange: the gain and input at the evaluated point.
    pub(crate) k: f64,
    pub(crate) u: f64,
}

#[derive(Debug, thiserror::Error)]
pub(crate) enum DecayError {
    #[error("k = {0} must not exceed 100 x0 = {1}")]
    Gain(f64, f64),
    #[error("the model failed on purpose")]
    Failed,
    #[error("the step was refused on purpose")]
    Refused,
    #[error("gains has {0} elements, not 2")]
    Shape(usize),
    #[error("the run is at {0} s, the clock at {1} s")]
    Clock(f64, f64),
}

/// The unit of k.
const PER_SECOND: crate::variables::Unit = crate::variables::Unit { name: "1/s", base: &[("s", -1)], display: None };

type Var = VarSpec<Decay>;
type Acc = Access<Decay>;

impl Model for Decay {
    type Settings = Settings;
    type Structure = usize;
    type Error = DecayError;

    const INFO: ModelInfo = ModelInfo {
        name: "Decay",
        package: "fmi_export",
        description: "x' = -k (x - u)",
        author: "tests",
        license: "MIT",
        copyright: "none",
        default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 10.0, step_size: 0.1 },
        documentation: "",
    };

    fn structure() -> usize {
        2
    }

    fn variables(n: usize) -> Vec<Var> {
        vec![
            Var::parameter("k", Variability::Tunable, Acc::real(|s, _| s.k, |s, _, x| s.k = x))
                .unit(&PER_SECOND)
                .rule(Rule::Positive),
            Var::parameter("x0", Variability::Fixed, Acc::real(|s, _| s.x0, |s, _, x| s.x0 = x)).unit(&ONE),
            Var::input("u", Acc::real(|s, _| s.u, |s, _, x| s.u = x)).unit(&ONE),
            Var::parameter(
                "behaviour",
                Variability::Tunable,
                Acc::integer(|s, _| s.behaviour, |s, _, x| s.behaviour = x),
            )
            .rule(Rule::Choice(&BEHAVIOUR)),
            Var::parameter(
                "gain[{i}]",
                Variability::Fixed,
                Acc::real(|s, i| s.gains.get(i).copied().unwrap_or(0.0), |s, i, x| s.gains[i] = x),
            )
            .unit(&ONE)
            .per(n),
            Var::output("x", Acc::real_output(|m, _| m.x)).unit(&ONE).state(|m, _, x| m.x = x, 1.0),
            Var::output("elapsed", Acc::real_output(|m, _| m.elapsed)).unit(&SECOND),
            Var::local("der(x)", |m, _| -m.k * (m.x - m.u)).unit(&PER_SECOND).derivative_of("x"),
        ]
    }

    fn default_settings(n: usize) -> Settings {
        Settings { k: 1.0, x0: 1.0, u: 0.0, behaviour: 0, gains: vec![1.0; n] }
    }

    fn check_settings(s: &Settings) -> Result<(), DecayError> {
        if s.k > 100.0 * s.x0.abs() { Err(DecayError::Gain(s.k, s.x0)) } else { Ok(()) }
    }

    fn check_shape(s: &Settings, n: usize) -> Result<(), DecayError> {
        if s.gains.len() == n { Ok(()) } else { Err(DecayError::Shape(s.gains.len())) }
    }

    fn instantiate(s: &Settings, _start: f64, log: &mut dyn EventLog) -> Result<Self, DecayError> {
        if s.behaviour == 3 {
            log.log(LogKind::Warning, format_args!("a warning at instantiation"));
        }
        Ok(Decay { x: s.x0, elapsed: 0.0, k: s.k, u: s.u })
    }

    fn retune(&mut self, _: &Settings) {}

    fn step(&mut self, s: &Settings, end: f64, log: &mut dyn EventLog) -> Result<(), StepError<DecayError>> {
        match s.behaviour {
            1 => panic!("the model panicked on purpose"),
            2 => return Err(StepError::Failed(DecayError::Failed)),
            3 => log.log(LogKind::Warning, format_args!("a warning on purpose")),
            4 => return Err(StepError::Refused(DecayError::Refused)),
            _ => {}
        }
        let h = end - self.elapsed;
        self.x = s.u + (self.x - s.u) * (-s.k * h).exp();
        self.elapsed = end;
        log.log(LogKind::Event, format_args!("stepped to {end}"));
        Ok(())
    }

    const MODEL_EXCHANGE: bool = true;

    fn check_exchange(s: &Settings) -> Result<(), DecayError> {
        // "refuse" stands for settings a model cannot run as Model Exchange.
        if s.behaviour == 4 { Err(DecayError::Refused) } else { Ok(()) }
    }

    fn evaluate(&mut self, s: &Settings, elapsed: f64) {
        (self.elapsed, self.k, self.u) = (elapsed, s.k, s.u);
    }

    fn derivatives(&mut self, dx: &mut [f64]) {
        dx[0] = -self.k * (self.x - self.u);
    }

    fn event_update(&mut self, s: &Settings, log: &mut dyn EventLog) -> Result<Option<f64>, DecayError> {
        if s.behaviour == 3 {
            log.log(LogKind::Warning, format_args!("a warning at an event"));
        }
        // A time event every second (so that importers' event handling is exercised).
        Ok(Some(self.elapsed.floor() + 1.0))
    }

    fn completed_integrator_step(&mut self, s: &Settings, log: &mut dyn EventLog) {
        if s.behaviour == 3 {
            log.log(LogKind::Warning, format_args!("a warning after an integrator step"));
        }
    }

    fn check_state(&self, _: &Settings, elapsed: f64) -> Result<(), DecayError> {
        if self.elapsed != elapsed {
            return Err(DecayError::Clock(self.elapsed, elapsed));
        }
        crate::finite::check_finite(self).map_err(|_| DecayError::Failed)
    }
}

crate::export_fmi!(Decay);
