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

#[cfg(test)]
mod tests {
    use super::*;

    /// The SI exponents a unit's name spells: factors separated by '/', each a base unit with an
    /// optional integer exponent ("rad2"), "1" for none.
    fn exponents_of(name: &str) -> Vec<(String, i32)> {
        let mut out = Vec::new();
        for (k, part) in name.split('/').enumerate() {
            let sign = if k == 0 { 1 } else { -1 };
            if part == "1" {
                continue;
            }
            let digits = part.trim_start_matches(|c: char| c.is_ascii_alphabetic());
            let base = &part[..part.len() - digits.len()];
            let power = if digits.is_empty() { 1 } else { digits.parse().unwrap_or(0) };
            out.push((base.to_string(), sign * power));
        }
        out
    }

    #[test]
    fn every_unit_has_the_exponents_its_name_spells() {
        for unit in [ONE, METRE, SECOND, METRE_PER_SECOND, RADIAN, RADIAN_SQUARED, RADIAN_PER_SECOND, PER_RADIAN] {
            let base: Vec<(String, i32)> = unit.base.iter().map(|(b, e)| (b.to_string(), *e)).collect();
            assert_eq!(base, exponents_of(unit.name), "{}", unit.name);
        }
    }

    /// A display unit converts the SI value: pi rad is 180 deg, pi rad/s is 180 deg/s.
    #[test]
    fn angles_are_displayed_in_degrees() {
        for (unit, display) in [(RADIAN, "deg"), (RADIAN_PER_SECOND, "deg/s")] {
            let d = unit.display.expect(unit.name);
            assert_eq!(d.name, display);
            assert!((d.factor * std::f64::consts::PI + d.offset - 180.0).abs() < 1e-12, "{}: {d:?}", unit.name);
        }
        assert_eq!(METRE.display, None);
    }
}
