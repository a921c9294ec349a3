//! One row of a variable table: a scalar, or an array of variables with `{i}` in the name.

use super::rules::Rule;
use super::units::Unit;
use crate::model::Model;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    Input,
    Output,
    /// Computed by the run and visible, but not an output (continuous states and their
    /// derivatives).
    Local,
}

impl Causality {
    pub fn xml(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
        }
    }

    /// Read from the run (outputs and locals), not from the settings.
    pub fn is_computed(self) -> bool {
        matches!(self, Causality::Output | Causality::Local)
    }
}

/// What a Real row is to Model Exchange.
pub enum Role<M: Model> {
    Plain,
    /// Continuous states: read by the row's getter, written by `set` (SetContinuousStates), with
    /// their nominal magnitude.
    State {
        set: fn(&mut M, usize, f64),
        nominal: f64,
    },
    /// The time derivatives of the state row named `of` (element by element).
    Derivative {
        of: &'static str,
    },
    /// Event indicators (Model Exchange): the importer's integrator stops where one changes sign
    /// and the model handles the event (a switch of its right-hand side).
    Indicator,
}

impl<M: Model> Clone for Role<M> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<M: Model> Copy for Role<M> {}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

impl Variability {
    pub fn xml(self) -> &'static str {
        match self {
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }
}

/// The FMI 2.0 base types. No model of ours has String variables; the layer refuses String
/// calls by this type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
    String,
}

/// A value of a variable (start values, the documentation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
}

impl Value {
    /// As written in modelDescription.xml: the shortest text that reads back to the same f64.
    pub fn to_xml(&self) -> String {
        match self {
            Value::Real(x) => format!("{x:?}"),
            Value::Integer(x) => x.to_string(),
            Value::Boolean(x) => x.to_string(),
        }
    }
}

/// Reads element `i` (0 for a scalar): from the settings (parameters, inputs: these have start
/// values) or from the run (outputs).
pub enum Getter<M: Model, T> {
    Setting(fn(&M::Settings, usize) -> T),
    Output(fn(&M, usize) -> T),
}

impl<M: Model, T> Clone for Getter<M, T> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<M: Model, T> Copy for Getter<M, T> {}

/// Writes element `i` of the settings (called only with a value that passed the row's rule).
pub type Setter<M, T> = fn(&mut <M as Model>::Settings, usize, T);

/// How a row is read and written.
pub enum Access<M: Model> {
    Real(Getter<M, f64>, Option<Setter<M, f64>>),
    Integer(Getter<M, i32>, Option<Setter<M, i32>>),
    Boolean(Getter<M, bool>, Option<Setter<M, bool>>),
}

impl<M: Model> Clone for Access<M> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<M: Model> Copy for Access<M> {}

impl<M: Model> Access<M> {
    pub fn var_type(&self) -> VarType {
        match self {
            Access::Real(..) => VarType::Real,
            Access::Integer(..) => VarType::Integer,
            Access::Boolean(..) => VarType::Boolean,
        }
    }

    /// The start value of element `i`, for rows read from the settings.
    pub fn start(&self, settings: &M::Settings, i: usize) -> Option<Value> {
        match *self {
            Access::Real(Getter::Setting(get), _) => Some(Value::Real(get(settings, i))),
            Access::Integer(Getter::Setting(get), _) => Some(Value::Integer(get(settings, i))),
            Access::Boolean(Getter::Setting(get), _) => Some(Value::Boolean(get(settings, i))),
            _ => None,
        }
    }
}

/// One row: a scalar (`count` 1, no `{i}` in the name) or `count` variables named with `{i}`
/// replaced by 1..count.
pub struct VarSpec<M: Model> {
    pub name: &'static str,
    pub count: usize,
    pub causality: Causality,
    pub variability: Variability,
    /// Reals only; `None` is not allowed for a Real by [`crate::variables::Table::new`].
    pub unit: Option<&'static Unit>,
    /// `{i}` is replaced by the index, as in the name.
    pub description: &'static str,
    pub rule: Rule,
    pub access: Access<M>,
    pub role: Role<M>,
}

impl<M: Model> Clone for VarSpec<M> {
    fn clone(&self) -> Self {
        VarSpec { ..*self }
    }
}

impl<M: Model> VarSpec<M> {
    fn new(name: &'static str, causality: Causality, variability: Variability, access: Access<M>) -> Self {
        VarSpec {
            name,
            count: 1,
            causality,
            variability,
            unit: None,
            description: "",
            rule: Rule::Finite,
            access,
            role: Role::Plain,
        }
    }

    /// A parameter read from and written to the settings.
    pub fn parameter(name: &'static str, variability: Variability, access: Access<M>) -> Self {
        Self::new(name, Causality::Parameter, variability, access)
    }

    /// An input: continuous for a Real, discrete otherwise (FMI 2.0 allows no other).
    pub fn input(name: &'static str, access: Access<M>) -> Self {
        let variability =
            if access.var_type() == VarType::Real { Variability::Continuous } else { Variability::Discrete };
        Self::new(name, Causality::Input, variability, access)
    }

    /// An output computed by the run: continuous for a Real, discrete otherwise.
    pub fn output(name: &'static str, access: Access<M>) -> Self {
        let variability =
            if access.var_type() == VarType::Real { Variability::Continuous } else { Variability::Discrete };
        Self::new(name, Causality::Output, variability, access)
    }

    /// A local Real computed by the run (continuous states, derivatives).
    pub fn local(name: &'static str, get: fn(&M, usize) -> f64) -> Self {
        Self::new(name, Causality::Local, Variability::Continuous, Access::real_output(get))
    }

    /// Marks the row's elements as continuous states of Model Exchange, written by `set`.
    pub fn state(mut self, set: fn(&mut M, usize, f64), nominal: f64) -> Self {
        self.role = Role::State { set, nominal };
        self
    }

    /// Marks the row's elements as event indicators.
    pub fn indicator(mut self) -> Self {
        self.role = Role::Indicator;
        self
    }

    /// Marks the row's elements as the derivatives of the state row named `of`.
    pub fn derivative_of(mut self, of: &'static str) -> Self {
        self.role = Role::Derivative { of };
        self
    }

    pub fn unit(mut self, unit: &'static Unit) -> Self {
        self.unit = Some(unit);
        self
    }
    pub fn rule(mut self, rule: Rule) -> Self {
        self.rule = rule;
        self
    }
    pub fn describe(mut self, description: &'static str) -> Self {
        self.description = description;
        self
    }
    /// `count` variables, one per index (the name must contain `{i}`).
    pub fn per(mut self, count: usize) -> Self {
        self.count = count;
        self
    }

    pub fn is_indexed(&self) -> bool {
        self.name.contains("{i}")
    }

    /// The name of element `i` (0-based; shown 1-based).
    pub fn name_of(&self, i: usize) -> String {
        if self.is_indexed() { self.name.replace("{i}", &(i + 1).to_string()) } else { self.name.to_string() }
    }

    /// The description of element `i`, with the codes of a choice appended.
    pub fn description_of(&self, i: usize) -> String {
        let text = self.description.replace("{i}", &(i + 1).to_string());
        match self.rule {
            Rule::Choice(c) => format!("{text} ({})", c.list()),
            _ => text,
        }
    }
}

/// Shorthands for the accessors of a table.
impl<M: Model> Access<M> {
    pub fn real(get: fn(&M::Settings, usize) -> f64, set: Setter<M, f64>) -> Self {
        Access::Real(Getter::Setting(get), Some(set))
    }
    pub fn integer(get: fn(&M::Settings, usize) -> i32, set: Setter<M, i32>) -> Self {
        Access::Integer(Getter::Setting(get), Some(set))
    }
    pub fn boolean(get: fn(&M::Settings, usize) -> bool, set: Setter<M, bool>) -> Self {
        Access::Boolean(Getter::Setting(get), Some(set))
    }
    pub fn real_output(get: fn(&M, usize) -> f64) -> Self {
        Access::Real(Getter::Output(get), None)
    }
    pub fn integer_output(get: fn(&M, usize) -> i32) -> Self {
        Access::Integer(Getter::Output(get), None)
    }
    pub fn boolean_output(get: fn(&M, usize) -> bool) -> Self {
        Access::Boolean(Getter::Output(get), None)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Model;
    use crate::test_model::{Decay, Settings};
    use crate::variables::Choices;
    use crate::variables::units::ONE;

    type V = VarSpec<Decay>;
    type A = Access<Decay>;

    fn settings() -> Settings {
        Decay::default_settings(2)
    }

    #[test]
    fn causalities_and_variabilities_have_the_standards_names() {
        let causalities = [Causality::Parameter, Causality::Input, Causality::Output, Causality::Local];
        assert_eq!(causalities.map(Causality::xml), ["parameter", "input", "output", "local"]);
        assert_eq!(causalities.map(Causality::is_computed), [false, false, true, true], "outputs and locals");
        let variabilities = [Variability::Fixed, Variability::Tunable, Variability::Discrete, Variability::Continuous];
        assert_eq!(variabilities.map(Variability::xml), ["fixed", "tunable", "discrete", "continuous"]);
    }

    /// FMI 2.0 allows a continuous input or output only for a Real.
    #[test]
    fn inputs_and_outputs_are_continuous_only_if_real() {
        let real = V::input("u", A::real(|s, _| s.u, |s, _, x| s.u = x));
        let integer = V::input("n", A::integer(|s, _| s.behaviour, |s, _, x| s.behaviour = x));
        assert_eq!((real.variability, integer.variability), (Variability::Continuous, Variability::Discrete));
        let real = V::output("y", A::real_output(|m, _| m.x));
        let boolean = V::output("b", A::boolean_output(|m, _| m.x > 0.0));
        assert_eq!((real.variability, boolean.variability), (Variability::Continuous, Variability::Discrete));
        assert_eq!((real.causality, boolean.causality), (Causality::Output, Causality::Output));
    }

    /// Start values are read from the settings for every base type; a computed row has none.
    #[test]
    fn start_values_of_every_type() {
        let s = Settings { u: 0.25, behaviour: 3, ..settings() };
        let real = A::real(|s, _| s.u, |s, _, x| s.u = x);
        let integer = A::integer(|s, _| s.behaviour, |s, _, x| s.behaviour = x);
        let boolean = A::boolean(|s, _| s.behaviour == 3, |_, _, _| {});
        assert_eq!(real.start(&s, 0), Some(Value::Real(0.25)));
        assert_eq!(integer.start(&s, 0), Some(Value::Integer(3)));
        assert_eq!(boolean.start(&s, 0), Some(Value::Boolean(true)));
        assert_eq!(A::real_output(|m, _| m.x).start(&s, 0), None);
        assert_eq!(A::boolean_output(|m, _| m.x > 0.0).start(&s, 0), None);
        assert_eq!(boolean.var_type(), VarType::Boolean);
    }

    /// Indexed rows are shown 1-based: element 0 of "gain[{i}]" is "gain[1]", and its
    /// description says so too; a choice lists its codes after the description.
    #[test]
    fn names_and_descriptions_of_elements() {
        let row = V::parameter("gain[{i}]", Variability::Fixed, A::real(|s, i| s.gains[i], |s, i, x| s.gains[i] = x))
            .unit(&ONE)
            .describe("gain of UAV {i}")
            .per(2);
        assert!(row.is_indexed());
        assert_eq!((row.name_of(0), row.name_of(1)), ("gain[1]".to_string(), "gain[2]".to_string()));
        assert_eq!(row.description_of(1), "gain of UAV 2");
        let scalar =
            V::parameter("k", Variability::Tunable, A::real(|s, _| s.k, |s, _, x| s.k = x)).describe("decay rate");
        assert!(!scalar.is_indexed());
        assert_eq!((scalar.name_of(0), scalar.description_of(0)), ("k".to_string(), "decay rate".to_string()));
        const MODES: Choices = Choices { type_name: "Mode", items: &[(0, "off"), (1, "on")] };
        let choice =
            V::parameter("mode", Variability::Fixed, A::integer(|s, _| s.behaviour, |s, _, x| s.behaviour = x))
                .describe("what to do")
                .rule(Rule::Choice(&MODES));
        assert_eq!(choice.description_of(0), "what to do (0 = off, 1 = on)");
    }
}
