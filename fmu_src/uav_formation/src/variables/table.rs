//! The declarative table of every FMU variable, in value-reference order.
//!
//! Each row gives the name, causality, variability, unit, description, validation rule and the
//! accessors that read and write the value. Start values are not typed here: they are read with
//! the same getters from `Settings::defaults`, so the XML and the FMU cannot disagree.

use super::rules::Rule;
use super::settings::{Settings, View};
use crate::model::outputs::UavOutputs;
use crate::model::params::{AdaptationMode, GustIntensity, Items, Sigmoid, Topology, UavModelKind};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    Input,
    Output,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

/// A scalar, or one variable per UAV (or per link) with `{i}` in its name, i = 1..N.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Indexing {
    Scalar,
    PerUav,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VarType {
    Real,
    Integer,
    Enumeration,
    Boolean,
}

/// An enumeration type of modelDescription.xml.
#[derive(Clone, Copy, Debug)]
pub struct EnumType {
    pub name: &'static str,
    pub items: fn() -> Vec<(i32, &'static str)>,
}

fn items_of<T: Items>() -> Vec<(i32, &'static str)> {
    T::ITEMS.iter().map(|(c, n, _)| (*c, *n)).collect()
}

const fn enum_type<T: Items>() -> EnumType {
    EnumType { name: T::TYPE_NAME, items: items_of::<T> }
}

/// Reads variable i (0 for a scalar).
pub type Get<T> = fn(&View, usize) -> T;
type Set<T> = Option<fn(&mut Settings, usize, T)>;

/// How a variable is read and written.
#[derive(Clone, Copy)]
pub enum Access {
    Real(Get<f64>, Set<f64>),
    Integer(Get<i32>, Set<i32>, Option<EnumType>),
    Boolean(Get<bool>, Set<bool>),
}

impl Access {
    pub fn real_getter(&self) -> Option<Get<f64>> {
        if let Access::Real(get, _) = self { Some(*get) } else { None }
    }
    pub fn integer_getter(&self) -> Option<Get<i32>> {
        if let Access::Integer(get, _, _) = self { Some(*get) } else { None }
    }
    pub fn boolean_getter(&self) -> Option<Get<bool>> {
        if let Access::Boolean(get, _) = self { Some(*get) } else { None }
    }

    pub fn var_type(&self) -> VarType {
        match self {
            Access::Real(..) => VarType::Real,
            Access::Integer(_, _, None) => VarType::Integer,
            Access::Integer(_, _, Some(_)) => VarType::Enumeration,
            Access::Boolean(..) => VarType::Boolean,
        }
    }
}

/// One row of the table.
#[derive(Clone, Copy)]
pub struct VarSpec {
    pub name: &'static str,
    pub indexing: Indexing,
    pub causality: Causality,
    pub variability: Variability,
    pub unit: Option<&'static str>,
    pub description: &'static str,
    pub rule: Rule,
    pub access: Access,
}

impl VarSpec {
    /// The variable's name for index `i` (0-based; shown 1-based).
    pub fn name_of(&self, i: usize) -> String {
        match self.indexing {
            Indexing::Scalar => self.name.to_string(),
            Indexing::PerUav => self.name.replace("{i}", &(i + 1).to_string()),
        }
    }
    pub fn description_of(&self, i: usize) -> String {
        self.description.replace("{i}", &(i + 1).to_string())
    }
}

fn uav(v: &View, i: usize) -> UavOutputs {
    v.outputs.uavs.get(i).copied().unwrap_or_default()
}

use Causality::{Input, Output, Parameter};
use Indexing::{PerUav, Scalar};
use Variability::{Continuous, Discrete, Fixed, Tunable};

const M: Option<&str> = Some("m");
const MPS: Option<&str> = Some("m/s");
const RAD: Option<&str> = Some("rad");
const SEC: Option<&str> = Some("s");

macro_rules! real_param {
    ($name:literal, $var:expr, $unit:expr, $rule:expr, $desc:literal, $field:ident) => {
        VarSpec {
            name: $name,
            indexing: Scalar,
            causality: Parameter,
            variability: $var,
            unit: $unit,
            description: $desc,
            rule: $rule,
            access: Access::Real(|v, _| v.settings.params.$field, Some(|s, _, x| s.params.$field = x)),
        }
    };
}

macro_rules! enum_param {
    ($name:literal, $var:expr, $ty:ty, $desc:literal, $field:ident) => {
        VarSpec {
            name: $name,
            indexing: Scalar,
            causality: Parameter,
            variability: $var,
            unit: None,
            description: $desc,
            rule: Rule::EnumItem,
            access: Access::Integer(
                |v, _| v.settings.params.$field.code(),
                Some(|s, _, x| {
                    if let Some(e) = <$ty>::from_code(x) {
                        s.params.$field = e;
                    }
                }),
                Some(enum_type::<$ty>()),
            ),
        }
    };
}

macro_rules! initial {
    ($name:literal, $unit:expr, $desc:literal, $field:ident) => {
        VarSpec {
            name: $name,
            indexing: PerUav,
            causality: Parameter,
            variability: Fixed,
            unit: $unit,
            description: $desc,
            rule: Rule::Finite,
            access: Access::Real(
                |v, i| v.settings.params.initial[i].$field,
                Some(|s, i, x| s.params.initial[i].$field = x),
            ),
        }
    };
}

macro_rules! real_input {
    ($name:literal, $unit:expr, $desc:literal, $($field:ident).+) => {
        VarSpec {
            name: $name,
            indexing: Scalar,
            causality: Input,
            variability: Continuous,
            unit: $unit,
            description: $desc,
            rule: Rule::Finite,
            access: Access::Real(|v, _| v.settings.environment.$($field).+, Some(|s, _, x| s.environment.$($field).+ = x)),
        }
    };
}

macro_rules! uav_output {
    ($name:literal, $unit:expr, $desc:literal, $($field:ident).+) => {
        VarSpec {
            name: $name,
            indexing: PerUav,
            causality: Output,
            variability: Continuous,
            unit: $unit,
            description: $desc,
            rule: Rule::Finite,
            access: Access::Real(|v, i| uav(v, i).$($field).+, None),
        }
    };
}

/// Scalar variables, value references 0.. in this order.
pub const SCALARS: &[VarSpec] = &[
    real_param!("V0", Tunable, MPS, Rule::Positive, "Nominal cruise airspeed", v0),
    real_param!("rho", Fixed, M, Rule::Positive, "Orbit radius", rho),
    real_param!("v_f", Tunable, MPS, Rule::NonNegative, "Largest speed correction of the phase layer", v_f),
    real_param!("k_theta", Tunable, None, Rule::NonNegative, "Phase-coordination gain", k_theta),
    real_param!("k_orbit", Tunable, None, Rule::Positive, "Vector-field gain of the orbit guidance", k_orbit),
    VarSpec {
        name: "orbit_direction",
        indexing: Scalar,
        causality: Parameter,
        variability: Fixed,
        unit: None,
        description: "Orbit direction lambda: 1 clockwise seen from above, -1 counter-clockwise",
        rule: Rule::Sign,
        access: Access::Integer(
            |v, _| v.settings.params.orbit_direction,
            Some(|s, _, x| s.params.orbit_direction = x),
            None,
        ),
    },
    enum_param!("topology", Fixed, Topology, "Communication graph: chain or ring", topology),
    real_param!("V_min", Tunable, MPS, Rule::Positive, "Lower speed-command limit (V_min < V0 <= V_max)", v_min),
    real_param!("V_max", Tunable, MPS, Rule::Positive, "Upper speed-command limit", v_max),
    real_param!("altitude_cmd", Tunable, M, Rule::Finite, "Commanded altitude h_c", altitude_cmd),
    enum_param!("adaptation", Tunable, AdaptationMode, "When the adaptation law (paper eq. 4) runs", adaptation),
    real_param!("tau_p", Tunable, None, Rule::Open(0.0, 1.0), "Adaptation time-scale factor, 0 < tau_p < 1", tau_p),
    real_param!("a_s", Tunable, None, Rule::Positive, "Adaptation amplitude a_s", a_s),
    enum_param!("sigmoid", Tunable, Sigmoid, "Sigmoid f_sigm of the adaptation law", sigmoid),
    VarSpec {
        name: "lost_uav",
        indexing: Scalar,
        causality: Parameter,
        variability: Fixed,
        unit: None,
        description: "UAV lost at loss_time (1..N); 0 = none",
        rule: Rule::UavOrNone,
        access: Access::Integer(|v, _| v.settings.params.lost_uav, Some(|s, _, x| s.params.lost_uav = x), None),
    },
    real_param!("loss_time", Fixed, SEC, Rule::NonNegative, "Time at which lost_uav is lost", loss_time),
    real_param!(
        "detection_delay",
        Fixed,
        SEC,
        Rule::NonNegative,
        "Delay from a loss to the re-linking of its neighbours",
        detection_delay
    ),
    enum_param!("uav_model", Fixed, UavModelKind, "Aircraft model flying every UAV", uav_model),
    real_param!("step_size", Fixed, SEC, Rule::Open(0.0, 1.0), "Internal fixed RK4 step", step_size),
    enum_param!(
        "gusts",
        Fixed,
        GustIntensity,
        "Dryden gusts on the six_dof aircraft (Beard & McLain table 4.1, low altitude): off, light or moderate",
        gusts
    ),
    VarSpec {
        name: "gust_seed",
        indexing: Scalar,
        causality: Parameter,
        variability: Fixed,
        unit: None,
        description: "Seed of the gusts' white noise (>= 0): the same seed and parameters give the same run",
        rule: Rule::NonNegative,
        access: Access::Integer(|v, _| v.settings.params.gust_seed, Some(|s, _, x| s.params.gust_seed = x), None),
    },
    real_input!("target_north", M, "North position of the orbit centre (target)", target_north),
    real_input!("target_east", M, "East position of the orbit centre (target)", target_east),
    real_input!("wind_north", MPS, "Steady wind, north component", wind.north),
    real_input!("wind_east", MPS, "Steady wind, east component", wind.east),
    real_input!("wind_down", MPS, "Steady wind, down component", wind.down),
    VarSpec {
        name: "E",
        indexing: Scalar,
        causality: Output,
        variability: Continuous,
        unit: None,
        description: "Objective E = 1/4 sum of the alive agents' squared phase-shift errors (paper eq. 2)",
        rule: Rule::Finite,
        access: Access::Real(|v, _| v.outputs.objective, None),
    },
    VarSpec {
        name: "formation_speed",
        indexing: Scalar,
        causality: Output,
        variability: Continuous,
        unit: MPS,
        description: "Mean airspeed of the alive UAVs",
        rule: Rule::Finite,
        access: Access::Real(|v, _| v.outputs.formation_speed, None),
    },
    VarSpec {
        name: "alive_count",
        indexing: Scalar,
        causality: Output,
        variability: Discrete,
        unit: None,
        description: "Number of UAVs still flying",
        rule: Rule::Finite,
        access: Access::Integer(|v, _| v.outputs.alive_count, None, None),
    },
];

/// Per-UAV (or per-link) variables; value references follow the scalars, N per row.
pub const INDEXED: &[VarSpec] = &[
    VarSpec {
        name: "D[{i}]",
        indexing: PerUav,
        causality: Parameter,
        variability: Fixed,
        unit: RAD,
        description: "Desired phase shift of link {i} (link N only in the ring)",
        rule: Rule::Finite,
        access: Access::Real(|v, i| v.settings.params.pattern[i], Some(|s, i, x| s.params.pattern[i] = x)),
    },
    initial!("uav[{i}].north0", M, "Initial north position of UAV {i}", north),
    initial!("uav[{i}].east0", M, "Initial east position of UAV {i}", east),
    initial!("uav[{i}].altitude0", M, "Initial altitude of UAV {i}", altitude),
    initial!("uav[{i}].course0", RAD, "Initial course of UAV {i}", course),
    VarSpec {
        name: "uav[{i}].failed",
        indexing: PerUav,
        causality: Input,
        variability: Discrete,
        unit: None,
        description: "Latched failure of UAV {i}: once true, the UAV is lost for good (from the next step on)",
        rule: Rule::AnyBoolean,
        access: Access::Boolean(|v, i| v.settings.failed[i], Some(|s, i, x| s.failed[i] = x)),
    },
    uav_output!("uav[{i}].north", M, "North position of UAV {i}", aircraft.motion.north),
    uav_output!("uav[{i}].east", M, "East position of UAV {i}", aircraft.motion.east),
    uav_output!("uav[{i}].altitude", M, "Altitude of UAV {i}", aircraft.motion.altitude),
    uav_output!("uav[{i}].airspeed", MPS, "Airspeed of UAV {i}", aircraft.motion.airspeed),
    uav_output!("uav[{i}].groundspeed", MPS, "Groundspeed of UAV {i}", aircraft.motion.groundspeed),
    uav_output!("uav[{i}].course", RAD, "Course over ground of UAV {i}", aircraft.motion.course),
    uav_output!("uav[{i}].phase", RAD, "Orbit angle of UAV {i} about the target, wrapped into (-pi, pi]", phase),
    uav_output!("uav[{i}].radius", M, "Distance of UAV {i} to the target", radius),
    uav_output!("uav[{i}].speed_cmd", MPS, "Airspeed command of UAV {i} from the phase layer", speed_cmd),
    uav_output!("uav[{i}].interaction", RAD, "Interaction xt = en - ep of agent {i}", interaction),
    uav_output!(
        "uav[{i}].shift_next",
        RAD,
        "Phase shift from UAV {i} to its current successor (0 when none)",
        shift_next
    ),
    uav_output!(
        "uav[{i}].error_next",
        RAD,
        "Phase-shift error en of agent {i} to its successor (0 when none)",
        error_next
    ),
    uav_output!(
        "uav[{i}].error_prev",
        RAD,
        "Phase-shift error ep of agent {i} from its predecessor (0 when none)",
        error_prev
    ),
    uav_output!(
        "uav[{i}].desired_next",
        RAD,
        "Agent {i}'s own (adapted) copy of the desired shift to its successor",
        desired_next
    ),
    uav_output!(
        "uav[{i}].desired_prev",
        RAD,
        "Agent {i}'s own (adapted) copy of the desired shift from its predecessor",
        desired_prev
    ),
    VarSpec {
        name: "uav[{i}].alive",
        indexing: PerUav,
        causality: Output,
        variability: Discrete,
        unit: None,
        description: "UAV {i} is still flying",
        rule: Rule::AnyBoolean,
        access: Access::Boolean(|v, i| uav(v, i).alive, None),
    },
    uav_output!("uav[{i}].roll", RAD, "Roll angle of UAV {i} (kinematic: coordinated-turn bank angle)", aircraft.roll),
    uav_output!("uav[{i}].pitch", RAD, "Pitch angle of UAV {i} (kinematic: flight-path angle)", aircraft.pitch),
    uav_output!(
        "uav[{i}].heading",
        RAD,
        "Heading of UAV {i} (kinematic: direction of the air-relative velocity)",
        aircraft.heading
    ),
    uav_output!("uav[{i}].throttle", None, "Throttle of UAV {i}, 0..1 (kinematic: 0, no actuators)", aircraft.throttle),
    uav_output!(
        "uav[{i}].elevator",
        RAD,
        "Elevator deflection of UAV {i} (kinematic: 0, no actuators)",
        aircraft.elevator
    ),
    uav_output!(
        "uav[{i}].aileron",
        RAD,
        "Aileron deflection of UAV {i} (kinematic: 0, no actuators)",
        aircraft.aileron
    ),
];
