//! Units as SI base-unit exponents (FMI 2.0 section 2.2.2) with an optional display unit; the
//! XML writer declares every unit a table uses in `UnitDefinitions`.

/// A unit of measure: its name and its exponents of the SI base units (and rad).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Unit {
    pub name: &'static str,
    /// (base unit, exponent) pairs: "kg", "m", "s", "A", "K", "mol", "cd", "rad".
    pub base: &'static [(&'static str, i32)],
    /// The unit tools should show values in (also written as the variable's `displayUnit`).
    pub display: Option<DisplayUnit>,
}

/// value_in_display_unit = factor * value + offset.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DisplayUnit {
    pub name: &'static str,
    pub factor: f64,
    pub offset: f64,
}

const DEG: DisplayUnit = DisplayUnit { name: "deg", factor: 180.0 / std::f64::consts::PI, offset: 0.0 };
const DEG_PER_S: DisplayUnit = DisplayUnit { name: "deg/s", factor: 180.0 / std::f64::consts::PI, offset: 0.0 };

/// Dimensionless.
pub const ONE: Unit = Unit { name: "1", base: &[], display: None };
pub const METRE: Unit = Unit { name: "m", base: &[("m", 1)], display: None };
pub const SECOND: Unit = Unit { name: "s", base: &[("s", 1)], display: None };
pub const METRE_PER_SECOND: Unit = Unit { name: "m/s", base: &[("m", 1), ("s", -1)], display: None };
pub const RADIAN: Unit = Unit { name: "rad", base: &[("rad", 1)], display: Some(DEG) };
pub const RADIAN_SQUARED: Unit = Unit { name: "rad2", base: &[("rad", 2)], display: None };
pub const RADIAN_PER_SECOND: Unit = Unit { name: "rad/s", base: &[("rad", 1), ("s", -1)], display: Some(DEG_PER_S) };
pub const PER_RADIAN: Unit = Unit { name: "1/rad", base: &[("rad", -1)], display: None };
