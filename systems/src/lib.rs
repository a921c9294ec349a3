//! The co-simulation systems shipped next to the FMUs (docs/systems.md).
//!
//! A [`System`] is a set of FMU instances ([`Component`]s), the connections between their
//! variables and named [`ParameterSet`]s. It is written as
//!
//! - an OSP system structure ([`osp`]): `OspSystemStructure.xml` with the default set as initial
//!   values, and `OspSystemStructure.<set>.xml` for every other set, which libcosim loads with
//!   the FMUs beside them;
//! - an SSP 1.0 archive ([`ssp`]): `SystemStructure.ssd`, the FMUs under `resources/` and one
//!   SSV file per component and set, which Ecos, libcosim, fmpy and other SSP tools load.
//!
//! Everything a system names is checked against the models' own variable tables when the system
//! is built ([`System::new`]): connectors exist with the kind they claim, connections go from an
//! output to an input of the same type, and every parameter set passes the models' rules (each
//! value its variable's rule, the set as a whole the model's rules between variables), so a
//! shipped set cannot fail in `fmi2ExitInitializationMode`.
//!
//! [`uav_formation_system`] is the project's system: MovingTarget -> UavFormation.

pub mod archive;
pub mod osp;
pub mod ssp;
mod xml;

use fmi_export::variables::{Access, Causality, Rule, Table, Value, VarType};
use fmi_export::{DefaultExperiment, Model};
use std::path::{Path, PathBuf};

/// A variable of a component, as a connector or a parameter sees it.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    pub name: String,
    pub causality: Causality,
    pub var_type: VarType,
}

type SetCheck = Box<dyn Fn(&[(&str, Value)]) -> Result<(), String>>;

/// One FMU instance of a system.
pub struct Component {
    /// Instance name in the system (the SSP element, the OSP simulator).
    pub name: String,
    /// Model name, which is also the FMU's file stem (`<model>.fmu`).
    pub model: &'static str,
    /// The GUID of the FMU this component was built for.
    pub guid: String,
    pub default_experiment: DefaultExperiment,
    variables: Vec<Variable>,
    /// The table's rows: (name pattern, element names), to expand `uav[{i}].north`.
    rows: Vec<(&'static str, Vec<String>)>,
    /// Choices: variable name -> its codes and names.
    choices: Vec<(String, &'static fmi_export::variables::Choices)>,
    /// Applies values to the model's start values and checks them as fmi2ExitInitializationMode
    /// would.
    check: SetCheck,
    /// Variables shown as connectors besides the connected ones (outputs to record).
    exposed: Vec<String>,
}

impl Component {
    /// The instance `name` of model `M` built for `structure`.
    pub fn of<M: Model>(name: &str, structure: M::Structure) -> Self {
        let table = Table::<M>::of(structure);
        let variables = table
            .iter()
            .map(|v| Variable { name: v.name(), causality: v.spec.causality, var_type: v.spec.access.var_type() })
            .collect();
        let rows = table.rows().iter().map(|r| (r.name, (0..r.count).map(|i| r.name_of(i)).collect())).collect();
        let choices = table
            .iter()
            .filter_map(|v| match v.spec.rule {
                Rule::Choice(c) => Some((v.name(), c)),
                _ => None,
            })
            .collect();
        let check: SetCheck = Box::new(move |values| {
            let mut settings = M::default_settings(structure);
            for (name, value) in values {
                let v = table.find(name).ok_or_else(|| format!("{} has no variable {name}", M::INFO.name))?;
                match (v.spec.access, *value) {
                    (Access::Real(_, Some(set)), Value::Real(x)) => {
                        v.spec.rule.check_real(name, x)?;
                        set(&mut settings, v.index, x);
                    }
                    (Access::Integer(_, Some(set)), Value::Integer(x)) => {
                        v.spec.rule.check_integer(name, x)?;
                        set(&mut settings, v.index, x);
                    }
                    (Access::Boolean(_, Some(set)), Value::Boolean(x)) => set(&mut settings, v.index, x),
                    (access, value) if access.var_type() != value_type(&value) => {
                        return Err(format!(
                            "{name} is a {:?} variable, the set gives a {:?}",
                            access.var_type(),
                            value_type(&value)
                        ));
                    }
                    _ => return Err(format!("{name} cannot be set (an output)")),
                }
            }
            M::check_settings(&settings).map_err(|e| e.to_string())
        });
        Component {
            name: name.into(),
            model: M::INFO.name,
            guid: fmi_export::fmi2::guid_of::<M>(structure),
            default_experiment: M::INFO.default_experiment,
            variables,
            rows,
            choices,
            check,
            exposed: Vec::new(),
        }
    }

    /// The FMU's file name.
    pub fn file(&self) -> String {
        format!("{}.fmu", self.model)
    }

    pub fn variable(&self, name: &str) -> Option<&Variable> {
        self.variables.iter().find(|v| v.name == name)
    }

    fn variable_or_err(&self, name: &str) -> Result<&Variable, String> {
        self.variable(name).ok_or_else(|| format!("{} ({}) has no variable {name}", self.name, self.model))
    }

    /// Every variable of the table row named `pattern` (e.g. `uav[{i}].north`: one per UAV).
    pub fn expand(&self, pattern: &str) -> Result<Vec<String>, String> {
        self.rows
            .iter()
            .find(|(p, _)| *p == pattern)
            .map(|(_, names)| names.clone())
            .ok_or_else(|| format!("{} ({}) has no variable row {pattern}", self.name, self.model))
    }

    /// The code of choice `choice` of the Integer variable `variable` (e.g. uav_model, kinematic).
    pub fn code(&self, variable: &str, choice: &str) -> Result<i32, String> {
        let (_, c) = self
            .choices
            .iter()
            .find(|(n, _)| n == variable)
            .ok_or_else(|| format!("{} ({}) has no choice variable {variable}", self.name, self.model))?;
        c.code_of(choice).ok_or_else(|| format!("{variable} has no choice {choice} ({})", c.list()))
    }

    /// Shows `names` (outputs, usually) as connectors of the component, besides the connected
    /// variables.
    pub fn expose(mut self, names: impl IntoIterator<Item = String>) -> Result<Self, String> {
        for name in names {
            self.variable_or_err(&name)?;
            if !self.exposed.contains(&name) {
                self.exposed.push(name);
            }
        }
        Ok(self)
    }

    /// Checks `values` as the FMU would at the end of initialization.
    pub fn check_values(&self, values: &[(&str, Value)]) -> Result<(), String> {
        (self.check)(values)
    }
}

fn value_type(value: &Value) -> VarType {
    match value {
        Value::Real(_) => VarType::Real,
        Value::Integer(_) => VarType::Integer,
        Value::Boolean(_) => VarType::Boolean,
    }
}

/// One end of a connection.
#[derive(Clone, Debug, PartialEq)]
pub struct Endpoint {
    pub component: String,
    pub variable: String,
}

impl Endpoint {
    pub fn new(component: &str, variable: &str) -> Self {
        Endpoint { component: component.into(), variable: variable.into() }
    }
}

/// A connection from an output to an input, held by the master over each communication step.
#[derive(Clone, Debug, PartialEq)]
pub struct Connection {
    pub from: Endpoint,
    pub to: Endpoint,
}

/// A named set of start values (parameters) for the components of a system.
#[derive(Clone, Debug, PartialEq)]
pub struct ParameterSet {
    pub name: String,
    pub description: String,
    /// (component, variable, value), in the order they are applied.
    pub values: Vec<(String, String, Value)>,
}

impl ParameterSet {
    /// The values of the set for `component`, in order.
    pub fn of(&self, component: &str) -> Vec<(&str, Value)> {
        self.values.iter().filter(|(c, _, _)| c == component).map(|(_, n, v)| (n.as_str(), *v)).collect()
    }
}

/// Start, stop and the master's fixed communication step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Experiment {
    pub start_time: f64,
    pub stop_time: f64,
    pub step_size: f64,
}

/// A checked system: see [`System::new`].
pub struct System {
    pub name: String,
    pub description: String,
    pub components: Vec<Component>,
    pub connections: Vec<Connection>,
    /// The first set is the default one.
    pub parameter_sets: Vec<ParameterSet>,
    pub experiment: Experiment,
}

impl System {
    /// Checks and assembles a system. Refused: two components of one name; a connection whose
    /// ends do not exist, that does not go from an output to an input, joins two types, or feeds
    /// an input that another connection feeds already; no parameter set, two of one name, or sets
    /// that do not all give the same variables (so that a tool applying all of a component's
    /// bindings in order, as SSP 1.0 says, ends with exactly the last one); a value of a
    /// variable that does not exist, is not a parameter or input, has another type or breaks a
    /// rule of the model; a step that is not positive or does not divide into whole nanoseconds
    /// (libcosim's clock).
    pub fn new(
        name: &str,
        description: &str,
        components: Vec<Component>,
        connections: Vec<Connection>,
        parameter_sets: Vec<ParameterSet>,
        experiment: Experiment,
    ) -> Result<Self, String> {
        let system = System {
            name: name.into(),
            description: description.into(),
            components,
            connections,
            parameter_sets,
            experiment,
        };
        system.check()?;
        Ok(system)
    }

    fn check(&self) -> Result<(), String> {
        for (k, c) in self.components.iter().enumerate() {
            if self.components[..k].iter().any(|d| d.name == c.name) {
                return Err(format!("two components are called {}", c.name));
            }
        }
        for (k, c) in self.connections.iter().enumerate() {
            let from = self.component_or_err(&c.from.component)?.variable_or_err(&c.from.variable)?;
            let to = self.component_or_err(&c.to.component)?.variable_or_err(&c.to.variable)?;
            let what = format!("{}.{} -> {}.{}", c.from.component, c.from.variable, c.to.component, c.to.variable);
            if from.causality != Causality::Output || to.causality != Causality::Input {
                return Err(format!("{what}: a connection goes from an output to an input"));
            }
            if from.var_type != to.var_type {
                return Err(format!("{what}: joins a {:?} to a {:?}", from.var_type, to.var_type));
            }
            if self.connections[..k].iter().any(|d| d.to == c.to) {
                return Err(format!("{what}: the input is connected twice"));
            }
        }
        let first = self.parameter_sets.first().ok_or("a system needs at least one parameter set")?;
        let keys = |s: &ParameterSet| {
            let mut k: Vec<(String, String)> = s.values.iter().map(|(c, n, _)| (c.clone(), n.clone())).collect();
            k.sort();
            k
        };
        for (k, set) in self.parameter_sets.iter().enumerate() {
            if set.name.is_empty() || self.parameter_sets[..k].iter().any(|s| s.name == set.name) {
                return Err(format!("parameter set names must be unique and not empty ({:?})", set.name));
            }
            if keys(set) != keys(first) {
                return Err(format!("parameter set {} does not give the same variables as {}", set.name, first.name));
            }
            for (component, _, _) in &set.values {
                self.component_or_err(component)?;
            }
            for c in &self.components {
                c.check_values(&set.of(&c.name)).map_err(|e| format!("parameter set {}: {}: {e}", set.name, c.name))?;
            }
        }
        let e = self.experiment;
        let ns = e.step_size * 1e9;
        if !(e.step_size > 0.0 && (ns - ns.round()).abs() < 1e-6 && e.stop_time > e.start_time) {
            return Err(format!("experiment {e:?}: a positive step of whole nanoseconds and stop > start"));
        }
        Ok(())
    }

    pub fn component(&self, name: &str) -> Option<&Component> {
        self.components.iter().find(|c| c.name == name)
    }

    fn component_or_err(&self, name: &str) -> Result<&Component, String> {
        self.component(name).ok_or_else(|| format!("the system has no component {name}"))
    }

    pub fn parameter_set(&self, name: &str) -> Option<&ParameterSet> {
        self.parameter_sets.iter().find(|s| s.name == name)
    }

    /// The connectors of a component: its connected variables, then the exposed ones, each once.
    pub fn connectors<'a>(&self, component: &'a Component) -> Vec<&'a Variable> {
        let connected =
            self.connections.iter().flat_map(|c| [&c.from, &c.to]).filter(|e| e.component == component.name);
        let mut names: Vec<&str> = Vec::new();
        for name in connected.map(|e| e.variable.as_str()).chain(component.exposed.iter().map(String::as_str)) {
            if !names.contains(&name) {
                names.push(name);
            }
        }
        names.iter().filter_map(|n| component.variable(n)).collect()
    }
}

/// Instance names of the project's system.
pub const TARGET: &str = "target";
pub const FORMATION: &str = "formation";

/// MovingTarget output -> UavFormation input, the four connections of docs/interface.md.
pub const TARGET_CONNECTIONS: [(&str, &str); 4] = [
    ("north", "target_north"),
    ("east", "target_east"),
    ("velocity_north", "target_velocity_north"),
    ("velocity_east", "target_velocity_east"),
];

/// The formation's per-UAV outputs shown as connectors (what an SSP tool such as fmpy records).
const FORMATION_OUTPUT_ROWS: [&str; 10] = [
    "uav[{i}].north",
    "uav[{i}].east",
    "uav[{i}].altitude",
    "uav[{i}].airspeed",
    "uav[{i}].radius",
    "uav[{i}].interaction",
    "uav[{i}].desired_next",
    "uav[{i}].desired_prev",
    "uav[{i}].speed_cmd",
    "uav[{i}].alive",
];
const FORMATION_OUTPUTS: [&str; 3] = ["alive_count", "formation_speed", "E"];
const TARGET_OUTPUTS: [&str; 5] = ["north", "east", "velocity_north", "velocity_east", "course"];

/// The system MovingTarget -> UavFormation: `target` (a MovingTarget) drives the target inputs
/// of `formation` (a UavFormation) through the four connections of [`TARGET_CONNECTIONS`]. Its
/// parameter sets, in this order (the first is the default):
///
/// - `nominal`: no loss (lost_uav = 0; loss_time = 300 s and adaptation = after_loss are the
///   FMU's defaults, given so that every set sets the same variables);
/// - `paper_no_adaptation`: the paper's loss of UAV 3 at 300 s, adaptation off (Fig. 4);
/// - `paper_adaptation`: the same loss with adaptation after the loss (Fig. 5).
///
/// Every set flies the kinematic aircraft (uav_model = kinematic: its orbit around a moving
/// target is exact, docs/guidance.md section 3) around a target moving north at 3 m/s
/// (motion = constant_velocity, speed = 3 m/s). The experiment is the formation's
/// DefaultExperiment (0 to 900 s, communication step 0.1 s).
pub fn uav_formation_system(target: Component, formation: Component) -> Result<System, String> {
    let mut exposed: Vec<String> = Vec::new();
    for row in FORMATION_OUTPUT_ROWS {
        exposed.extend(formation.expand(row)?);
    }
    exposed.extend(FORMATION_OUTPUTS.iter().map(|s| s.to_string()));
    let formation = formation.expose(exposed)?;
    let target = target.expose(TARGET_OUTPUTS.iter().map(|s| s.to_string()))?;

    let connections = TARGET_CONNECTIONS
        .iter()
        .map(|(from, to)| Connection { from: Endpoint::new(TARGET, from), to: Endpoint::new(FORMATION, to) })
        .collect();

    let motion = target.code("motion", "constant_velocity")?;
    let kinematic = formation.code("uav_model", "kinematic")?;
    let off = formation.code("adaptation", "off")?;
    let after_loss = formation.code("adaptation", "after_loss")?;
    let set = |name: &str, description: &str, lost_uav: i32, adaptation: i32| ParameterSet {
        name: name.into(),
        description: description.into(),
        values: vec![
            (TARGET.into(), "motion".into(), Value::Integer(motion)),
            (TARGET.into(), "speed".into(), Value::Real(3.0)),
            (FORMATION.into(), "uav_model".into(), Value::Integer(kinematic)),
            (FORMATION.into(), "lost_uav".into(), Value::Integer(lost_uav)),
            (FORMATION.into(), "loss_time".into(), Value::Real(300.0)),
            (FORMATION.into(), "adaptation".into(), Value::Integer(adaptation)),
        ],
    };
    let sets = vec![
        set("nominal", "No loss; kinematic aircraft around a target moving north at 3 m/s", 0, after_loss),
        set("paper_no_adaptation", "UAV 3 lost at 300 s, adaptation off (the paper's Fig. 4)", 3, off),
        set("paper_adaptation", "UAV 3 lost at 300 s, adaptation after the loss (the paper's Fig. 5)", 3, after_loss),
    ];
    let e = formation.default_experiment;
    System::new(
        "UavFormationSystem",
        "MovingTarget -> UavFormation: a decentralized UAV formation orbiting a moving ground target",
        vec![target, formation],
        connections,
        sets,
        Experiment { start_time: e.start_time, stop_time: e.stop_time, step_size: e.step_size },
    )
}

/// Writes every shipped file of `system` into `dir`, next to the FMUs it names (which must be
/// there, built for the components' GUIDs): the OSP system structures and the SSP archive
/// `<system name>.ssp`, whose zip entries carry the time `time` ([`archive::archive_time`]).
/// Returns the paths written.
pub fn write(system: &System, dir: &Path, time: zip::DateTime) -> Result<Vec<PathBuf>, String> {
    let mut fmus = Vec::new();
    for c in &system.components {
        let path = dir.join(c.file());
        let bytes = std::fs::read(&path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        archive::check_guid(&bytes, &c.guid).map_err(|e| format!("{}: {e}", path.display()))?;
        fmus.push((c, bytes));
    }
    let mut written = Vec::new();
    for (k, set) in system.parameter_sets.iter().enumerate() {
        let name = if k == 0 { osp::FILE.to_string() } else { osp::file_for(&set.name) };
        let xml = osp::system_structure(system, set).map_err(|e| format!("{name}: {e}"))?;
        let path = dir.join(name);
        archive::write_atomically(&path, xml.as_bytes())?;
        written.push(path);
    }
    let mut entries = vec![archive::Entry::text(ssp::SSD, ssp::ssd(system).map_err(|e| format!("{}: {e}", ssp::SSD))?)];
    entries.push(archive::Entry::directory(ssp::RESOURCES));
    for (c, bytes) in fmus {
        entries.push(archive::Entry::stored(&ssp::fmu_path(c), bytes));
    }
    for set in &system.parameter_sets {
        for c in &system.components {
            let xml = ssp::ssv(set, &c.name).map_err(|e| format!("{}: {e}", ssp::ssv_path(set, &c.name)))?;
            entries.push(archive::Entry::text(&ssp::ssv_path(set, &c.name), xml));
        }
    }
    let path = dir.join(format!("{}.ssp", system.name));
    archive::write_zip(&path, &entries, time)?;
    written.push(path);
    Ok(written)
}

#[cfg(test)]
mod tests;
