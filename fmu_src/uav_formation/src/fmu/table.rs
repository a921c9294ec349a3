//! The one table of UavFormation's variables, in value-reference order: names, causality,
//! variability, units, rules and accessors. Start values are the defaults of `Settings`, read
//! through the same accessors, so the XML and the FMU cannot disagree.

use super::UavFormation;
use super::settings::Settings;
use crate::model::outputs::UavOutputs;
use crate::model::params::{AdaptationMode, GustIntensity, InitialCondition, Items, Sigmoid, Topology, UavModelKind};
use fmi_export::variables::Variability::{Fixed, Tunable};
use fmi_export::variables::units::{
    METRE, METRE_PER_SECOND, ONE, PER_RADIAN, RADIAN, RADIAN_PER_SECOND, RADIAN_SQUARED, SECOND,
};
use fmi_export::variables::{Access, Rule, Unit, VarSpec};

type Var = VarSpec<UavFormation>;
type Acc = Access<UavFormation>;

fn uav(m: &UavFormation, i: usize) -> UavOutputs {
    m.outputs().uavs.get(i).copied().unwrap_or_default()
}

fn initial(s: &mut Settings, i: usize) -> Option<&mut InitialCondition> {
    s.params.initial.get_mut(i)
}

fn initial_of(s: &Settings, i: usize) -> InitialCondition {
    s.params.initial.get(i).copied().unwrap_or(InitialCondition { north: 0.0, east: 0.0, altitude: 0.0, course: 0.0 })
}

/// A tunable or fixed Real parameter of `FormationParams`.
macro_rules! param {
    ($name:literal, $var:expr, $unit:expr, $rule:expr, $desc:literal, $field:ident) => {
        Var::parameter($name, $var, Acc::real(|s, _| s.params.$field, |s, _, x| s.params.$field = x))
            .unit(&$unit)
            .rule($rule)
            .describe($desc)
    };
}

/// A choice: an Integer with its declared type, codes from the model's enum.
macro_rules! choice {
    ($name:literal, $var:expr, $ty:ty, $desc:literal, $field:ident) => {
        Var::parameter(
            $name,
            $var,
            Acc::integer(
                |s, _| s.params.$field.code(),
                |s, _, x| {
                    if let Some(e) = <$ty>::from_code(x) {
                        s.params.$field = e;
                    }
                },
            ),
        )
        .rule(Rule::Choice(&<$ty>::CHOICES))
        .describe($desc)
    };
}

/// A continuous Real input of the environment.
macro_rules! input {
    ($name:literal, $unit:expr, $desc:literal, $($field:ident).+) => {
        Var::input($name, Acc::real(|s, _| s.environment.$($field).+, |s, _, x| s.environment.$($field).+ = x))
            .unit(&$unit)
            .describe($desc)
    };
}

/// A per-UAV initial condition.
macro_rules! start {
    ($name:literal, $unit:expr, $desc:literal, $field:ident, $n:expr) => {
        Var::parameter(
            $name,
            Fixed,
            Acc::real(
                |s, i| initial_of(s, i).$field,
                |s, i, x| {
                    if let Some(init) = initial(s, i) {
                        init.$field = x;
                    }
                },
            ),
        )
        .unit(&$unit)
        .describe($desc)
        .per($n)
    };
}

/// A per-UAV Real output.
macro_rules! output {
    ($name:literal, $unit:expr, $desc:literal, $($field:ident).+; $n:expr) => {
        Var::output($name, Acc::real_output(|m, i| uav(m, i).$($field).+)).unit(&$unit).describe($desc).per($n)
    };
}

/// A per-UAV continuous state (component `$k` of `UavFormation::exchange_state`) and its
/// derivative: locals, the states Model Exchange integrates (NaN with the 6-DOF aircraft, which
/// runs in Co-Simulation only).
macro_rules! state {
    ($name:literal, $der:literal, $k:expr, $unit:expr, $rate:expr, $nominal:expr, $desc:literal, $n:expr) => {
        vec![
            Var::local($name, |m, i| m.exchange_state(i, $k))
                .unit(&$unit)
                .describe(concat!("Continuous state of UAV {i}: ", $desc, " (kinematic aircraft; NaN with six_dof)"))
                .per($n)
                .state(|m, i, x| m.set_exchange_state(i, $k, x), $nominal),
            Var::local($der, |m, i| m.exchange_rate(i, $k))
                .unit(&$rate)
                .describe(concat!("Time derivative of UAV {i}'s continuous state: ", $desc))
                .per($n)
                .derivative_of($name),
        ]
    };
}

/// m/s^2, for the derivative of the airspeed.
const METRE_PER_SECOND_SQUARED: Unit = Unit { name: "m/s2", base: &[("m", 1), ("s", -2)], display: None };

/// Every variable of a formation of `n` UAVs.
pub fn variables(n: usize) -> Vec<Var> {
    let last = i32::try_from(n).unwrap_or(i32::MAX);
    vec![
        vec![
        // ----- parameters -------------------------------------------------------------------
        param!("V0", Tunable, METRE_PER_SECOND, Rule::Positive, "Nominal cruise airspeed", v0),
        param!("rho", Fixed, METRE, Rule::Positive, "Orbit radius", rho),
        param!("v_f", Tunable, METRE_PER_SECOND, Rule::NonNegative, "Largest speed correction of the phase layer", v_f),
        param!("k_theta", Tunable, PER_RADIAN, Rule::NonNegative, "Phase-coordination gain", k_theta),
        param!("k_orbit", Tunable, ONE, Rule::Positive, "Vector-field gain of the orbit guidance", k_orbit),
        Var::parameter(
            "orbit_direction",
            Fixed,
            Acc::integer(|s, _| s.params.orbit_direction, |s, _, x| s.params.orbit_direction = x),
        )
        .rule(Rule::Sign)
        .describe("Orbit direction lambda: 1 clockwise seen from above, -1 counter-clockwise"),
        choice!("topology", Fixed, Topology, "Communication graph", topology),
        param!(
            "V_min",
            Tunable,
            METRE_PER_SECOND,
            Rule::Positive,
            "Lower speed-command limit (V_min <= V0 <= V_max, V_min < V_max)",
            v_min
        ),
        param!("V_max", Tunable, METRE_PER_SECOND, Rule::Positive, "Upper speed-command limit", v_max),
        param!("altitude_cmd", Tunable, METRE, Rule::Finite, "Commanded altitude h_c", altitude_cmd),
        choice!("adaptation", Tunable, AdaptationMode, "When the adaptation law (paper eq. 4) runs", adaptation),
        param!(
            "tau_p",
            Tunable,
            PER_RADIAN,
            Rule::Open(0.0, 1.0),
            "Adaptation time-scale factor, 0 < tau_p < 1",
            tau_p
        ),
        param!("a_s", Tunable, RADIAN_PER_SECOND, Rule::Positive, "Adaptation amplitude a_s", a_s),
        choice!("sigmoid", Tunable, Sigmoid, "Sigmoid f_sigm of the adaptation law", sigmoid),
        Var::parameter("lost_uav", Fixed, Acc::integer(|s, _| s.params.lost_uav, |s, _, x| s.params.lost_uav = x))
            .rule(Rule::IntRange(0, last))
            .describe("UAV lost at loss_time (1..N); 0 = none"),
        param!("loss_time", Fixed, SECOND, Rule::Finite, "Model time at which lost_uav is lost", loss_time),
        param!(
            "detection_delay",
            Fixed,
            SECOND,
            Rule::NonNegative,
            "Delay from a loss to the re-linking of its neighbours",
            detection_delay
        ),
        choice!("uav_model", Fixed, UavModelKind, "Aircraft model flying every UAV", uav_model),
        param!("step_size", Fixed, SECOND, Rule::Open(0.0, 1.0), "Internal fixed RK4 step", step_size),
        Var::parameter(
            "max_internal_steps",
            Tunable,
            Acc::integer(|s, _| s.max_internal_steps, |s, _, x| s.max_internal_steps = x),
        )
        .rule(Rule::IntRange(1, i32::MAX))
        .describe("Largest number of internal RK4 steps one fmi2DoStep may take (a longer step is refused)"),
        choice!(
            "gusts",
            Fixed,
            GustIntensity,
            "Dryden gusts on the six_dof aircraft (Beard & McLain table 4.1, low altitude)",
            gusts
        ),
        Var::parameter("gust_seed", Fixed, Acc::integer(|s, _| s.params.gust_seed, |s, _, x| s.params.gust_seed = x))
            .rule(Rule::NonNegative)
            .describe("Seed of the gusts' white noise (>= 0): the same seed and parameters give the same run"),
        Var::parameter("threads", Fixed, Acc::integer(|s, _| s.params.threads, |s, _, x| s.params.threads = x))
            .rule(Rule::NonNegative)
            .describe("Threads sharing the UAVs of each step (0 = one per core); any number gives the same results"),
        // ----- inputs -----------------------------------------------------------------------
        input!("target_north", METRE, "North position of the orbit centre (target)", target_north),
        input!("target_east", METRE, "East position of the orbit centre (target)", target_east),
        input!(
            "target_velocity_north",
            METRE_PER_SECOND,
            "Ground velocity of the target, north (guidance feed-forward)",
            target_velocity_north
        ),
        input!(
            "target_velocity_east",
            METRE_PER_SECOND,
            "Ground velocity of the target, east (guidance feed-forward)",
            target_velocity_east
        ),
        input!("wind_north", METRE_PER_SECOND, "Steady wind, north component", wind.north),
        input!("wind_east", METRE_PER_SECOND, "Steady wind, east component", wind.east),
        input!("wind_down", METRE_PER_SECOND, "Steady wind, down component", wind.down),
        // ----- formation outputs ------------------------------------------------------------
        Var::output("E", Acc::real_output(|m, _| m.outputs().objective))
            .unit(&RADIAN_SQUARED)
            .describe("Objective E = 1/4 sum of the alive agents' squared phase-shift errors (paper eq. 2)"),
        Var::output("formation_speed", Acc::real_output(|m, _| m.outputs().formation_speed))
            .unit(&METRE_PER_SECOND)
            .describe("Mean airspeed of the alive UAVs"),
        Var::output("alive_count", Acc::integer_output(|m, _| m.outputs().alive_count))
            .describe("Number of UAVs still flying"),
        // ----- per link and per UAV ---------------------------------------------------------
        Var::parameter(
            "D[{i}]",
            Fixed,
            Acc::real(
                |s, i| s.params.pattern.get(i).copied().unwrap_or(0.0),
                |s, i, x| {
                    if let Some(d) = s.params.pattern.get_mut(i) {
                        *d = x;
                    }
                },
            ),
        )
        .unit(&RADIAN)
        .describe("Desired phase shift of link {i} (link N only in the ring)")
        .per(n),
        start!("uav[{i}].north0", METRE, "Initial north position of UAV {i}", north, n),
        start!("uav[{i}].east0", METRE, "Initial east position of UAV {i}", east, n),
        start!("uav[{i}].altitude0", METRE, "Initial altitude of UAV {i}", altitude, n),
        start!("uav[{i}].course0", RADIAN, "Initial course of UAV {i}", course, n),
        Var::input(
            "uav[{i}].failed",
            Acc::boolean(
                |s, i| s.failed.get(i).copied().unwrap_or(false),
                |s, i, x| {
                    if let Some(f) = s.failed.get_mut(i) {
                        *f = x;
                    }
                },
            ),
        )
        .describe("Latched failure of UAV {i}: once true, the UAV is lost for good (from the next step on)")
        .per(n),
        output!("uav[{i}].north", METRE, "North position of UAV {i}", aircraft.motion.north; n),
        output!("uav[{i}].east", METRE, "East position of UAV {i}", aircraft.motion.east; n),
        output!("uav[{i}].altitude", METRE, "Altitude of UAV {i}", aircraft.motion.altitude; n),
        output!("uav[{i}].airspeed", METRE_PER_SECOND, "Airspeed of UAV {i}", aircraft.motion.airspeed; n),
        output!("uav[{i}].groundspeed", METRE_PER_SECOND, "Groundspeed of UAV {i}", aircraft.motion.groundspeed; n),
        output!("uav[{i}].course", RADIAN, "Course over ground of UAV {i}", aircraft.motion.course; n),
        output!("uav[{i}].phase", RADIAN, "Orbit angle of UAV {i} about the target, wrapped into (-pi, pi]", phase; n),
        output!("uav[{i}].radius", METRE, "Distance of UAV {i} to the target", radius; n),
        output!("uav[{i}].speed_cmd", METRE_PER_SECOND, "Airspeed command of UAV {i} from the phase layer", speed_cmd; n),
        output!("uav[{i}].interaction", RADIAN, "Interaction xt = en - ep of agent {i}", interaction; n),
        output!("uav[{i}].shift_next", RADIAN, "Phase shift from UAV {i} to its current successor (0 when none)", shift_next; n),
        output!("uav[{i}].error_next", RADIAN, "Phase-shift error en of agent {i} to its successor (0 when none)", error_next; n),
        output!("uav[{i}].error_prev", RADIAN, "Phase-shift error ep of agent {i} from its predecessor (0 when none)", error_prev; n),
        output!("uav[{i}].desired_next", RADIAN, "Agent {i}'s own (adapted) copy of the desired shift to its successor", desired_next; n),
        output!("uav[{i}].desired_prev", RADIAN, "Agent {i}'s own (adapted) copy of the desired shift from its predecessor", desired_prev; n),
        Var::output("uav[{i}].alive", Acc::boolean_output(|m, i| uav(m, i).alive))
            .describe("UAV {i} is still flying")
            .per(n),
        output!("uav[{i}].roll", RADIAN, "Roll angle of UAV {i} (kinematic: coordinated-turn bank angle)", aircraft.roll; n),
        output!("uav[{i}].pitch", RADIAN, "Pitch angle of UAV {i} (kinematic: flight-path angle)", aircraft.pitch; n),
        output!("uav[{i}].heading", RADIAN, "Heading of UAV {i} (kinematic: direction of the air-relative velocity)", aircraft.heading; n),
        output!("uav[{i}].throttle", ONE, "Throttle of UAV {i}, 0..1 (kinematic: 0, no actuators)", aircraft.throttle; n),
        output!("uav[{i}].elevator", RADIAN, "Elevator deflection of UAV {i} (kinematic: 0, no actuators)", aircraft.elevator; n),
        output!("uav[{i}].aileron", RADIAN, "Aileron deflection of UAV {i} (kinematic: 0, no actuators)", aircraft.aileron; n),
        ],
        // ----- continuous states and their derivatives (Model Exchange; kinematic aircraft) ----
        state!("uav[{i}].x.north", "der(uav[{i}].x.north)", 0, METRE, METRE_PER_SECOND, 100.0, "North position", n),
        state!("uav[{i}].x.east", "der(uav[{i}].x.east)", 1, METRE, METRE_PER_SECOND, 100.0, "East position", n),
        state!("uav[{i}].x.altitude", "der(uav[{i}].x.altitude)", 2, METRE, METRE_PER_SECOND, 100.0, "Altitude", n),
        state!("uav[{i}].x.airspeed", "der(uav[{i}].x.airspeed)", 3, METRE_PER_SECOND, METRE_PER_SECOND_SQUARED, 10.0, "Airspeed", n),
        state!("uav[{i}].x.heading", "der(uav[{i}].x.heading)", 4, RADIAN, RADIAN_PER_SECOND, 1.0, "Air-relative heading chi (not wrapped)", n),
        state!("uav[{i}].x.desired_next", "der(uav[{i}].x.desired_next)", 5, RADIAN, RADIAN_PER_SECOND, 1.0, "Desired-shift copy to the successor", n),
        state!("uav[{i}].x.desired_prev", "der(uav[{i}].x.desired_prev)", 6, RADIAN, RADIAN_PER_SECOND, 1.0, "Desired-shift copy from the predecessor", n),
        // ----- event indicators (Model Exchange): the switches of the wrapped phase errors ------
        vec![
            Var::local("uav[{i}].z.error_next", |m, i| m.exchange_indicator(i, 0))
                .unit(&RADIAN)
                .describe("Event indicator pi - |en| of agent {i}: changes sign where its error to the successor switches at +-pi")
                .per(n)
                .indicator(),
            Var::local("uav[{i}].z.error_prev", |m, i| m.exchange_indicator(i, 1))
                .unit(&RADIAN)
                .describe("Event indicator pi - |ep| of agent {i}: changes sign where its error from the predecessor switches at +-pi")
                .per(n)
                .indicator(),
        ],
    ]
    .into_iter()
    .flatten()
    .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi_export::Model;
    use fmi_export::variables::Table;

    #[test]
    fn the_table_keeps_the_conventions_for_every_size() {
        for n in [2, 4, 7] {
            let table = Table::new(variables(n));
            table.check().expect("conventions");
            assert_eq!(
                table.count() as usize,
                33 + 44 * n,
                "33 scalars and 44 rows per UAV (28, 7 states, 7 derivatives, 2 event indicators)"
            );
            for v in table.iter() {
                assert_eq!(table.resolve(v.vr).map(|r| r.name()), Some(v.name()), "resolve inverts iter");
            }
            assert!(table.resolve(table.count()).is_none());
        }
    }

    #[test]
    fn choice_codes_round_trip() {
        fn round_trip<T: Items + std::fmt::Debug>() {
            assert_eq!(T::VARIANTS.len(), T::CHOICES.items.len(), "{}", T::CHOICES.type_name);
            for v in T::VARIANTS {
                assert_eq!(T::from_code(v.code()), Some(*v));
            }
        }
        round_trip::<Topology>();
        round_trip::<AdaptationMode>();
        round_trip::<Sigmoid>();
        round_trip::<UavModelKind>();
        round_trip::<GustIntensity>();
        assert_eq!(UavFormation::default_settings(super::super::UAVS).params.lost_uav, 0, "no loss by default");
    }
}
