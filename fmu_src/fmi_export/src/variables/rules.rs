//! Rules a single value must satisfy before it is accepted. Each names itself in the error
//! message and gives the `min`/`max` attributes of modelDescription.xml where it is a range.

/// The codes and names of an Integer choice, declared once as an Integer type
/// (`TypeDefinitions`, with min and max) and listed in the variable's description.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Choices {
    /// Name of the declared type in modelDescription.xml.
    pub type_name: &'static str,
    /// (code, name) pairs.
    pub items: &'static [(i32, &'static str)],
}

impl Choices {
    /// "1 = chain, 2 = ring".
    pub fn list(&self) -> String {
        self.items.iter().map(|(code, name)| format!("{code} = {name}")).collect::<Vec<_>>().join(", ")
    }
    pub fn contains(&self, code: i32) -> bool {
        self.items.iter().any(|(c, _)| *c == code)
    }
    pub fn min(&self) -> i32 {
        self.items.iter().map(|(c, _)| *c).min().unwrap_or(0)
    }
    pub fn max(&self) -> i32 {
        self.items.iter().map(|(c, _)| *c).max().unwrap_or(0)
    }
    /// The code of `name`, if it is one of the items.
    pub fn code_of(&self, name: &str) -> Option<i32> {
        self.items.iter().find(|(_, n)| *n == name).map(|(c, _)| *c)
    }
}

/// A rule on one variable's value (a rejected value changes nothing).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Rule {
    /// Any finite number (any Integer, any Boolean).
    Finite,
    /// x > 0.
    Positive,
    /// x >= 0.
    NonNegative,
    /// lo < x < hi.
    Open(f64, f64),
    /// lo <= x <= hi.
    Closed(f64, f64),
    /// lo <= x <= hi for an Integer.
    IntRange(i32, i32),
    /// x is +1 or -1.
    Sign,
    /// One of the codes of a choice.
    Choice(&'static Choices),
}

impl Rule {
    /// Checks a Real; `Err` is the rule as a sentence about `name` (e.g. "0 < tau_p < 1").
    pub fn check_real(self, name: &str, x: f64) -> Result<(), String> {
        match (x.is_finite(), self.admits_real(x)) {
            (false, _) => Err(format!("{name} must be finite")),
            (true, true) => Ok(()),
            (true, false) => Err(self.describe(name)),
        }
    }

    /// Whether a Real `x` keeps the rule (`check_real` without its message).
    pub fn admits_real(self, x: f64) -> bool {
        x.is_finite()
            && match self {
                Rule::Positive => x > 0.0,
                Rule::NonNegative => x >= 0.0,
                Rule::Open(lo, hi) => lo < x && x < hi,
                Rule::Closed(lo, hi) => (lo..=hi).contains(&x),
                Rule::Finite | Rule::IntRange(..) | Rule::Sign | Rule::Choice(_) => true,
            }
    }

    /// Checks an Integer.
    pub fn check_integer(self, name: &str, x: i32) -> Result<(), String> {
        if self.admits_integer(x) { Ok(()) } else { Err(self.describe(name)) }
    }

    /// Whether an Integer `x` keeps the rule (`check_integer` without its message).
    pub fn admits_integer(self, x: i32) -> bool {
        match self {
            Rule::Positive => x > 0,
            Rule::NonNegative => x >= 0,
            Rule::IntRange(lo, hi) => (lo..=hi).contains(&x),
            Rule::Sign => x == 1 || x == -1,
            Rule::Choice(c) => c.contains(x),
            Rule::Open(lo, hi) => lo < f64::from(x) && f64::from(x) < hi,
            Rule::Closed(lo, hi) => (lo..=hi).contains(&f64::from(x)),
            Rule::Finite => true,
        }
    }

    /// The rule as a sentence about `name`.
    pub fn describe(self, name: &str) -> String {
        match self {
            Rule::Finite => format!("{name} must be finite"),
            Rule::Positive => format!("{name} > 0"),
            Rule::NonNegative => format!("{name} >= 0"),
            Rule::Open(lo, hi) => format!("{lo} < {name} < {hi}"),
            Rule::Closed(lo, hi) => format!("{lo} <= {name} <= {hi}"),
            Rule::IntRange(lo, hi) => format!("{lo} <= {name} <= {hi}"),
            Rule::Sign => format!("{name} is 1 or -1"),
            Rule::Choice(c) => format!("{name} is one of {}", c.list()),
        }
    }

    /// `min`/`max` attributes for the XML. Open bounds are written as min/max too (the value at
    /// the bound itself is refused at run time, and the description says so).
    pub fn bounds(self) -> (Option<f64>, Option<f64>) {
        match self {
            Rule::Positive | Rule::NonNegative => (Some(0.0), None),
            Rule::Open(lo, hi) | Rule::Closed(lo, hi) => (Some(lo), Some(hi)),
            Rule::IntRange(lo, hi) => (Some(f64::from(lo)), Some(f64::from(hi))),
            Rule::Sign => (Some(-1.0), Some(1.0)),
            Rule::Finite | Rule::Choice(_) => (None, None),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TOPOLOGY: Choices = Choices { type_name: "Topology", items: &[(1, "chain"), (2, "ring")] };

    #[test]
    fn rules_accept_and_refuse_at_their_bounds() {
        assert_eq!(Rule::Open(0.0, 1.0).check_real("tau_p", 0.0), Err("0 < tau_p < 1".into()));
        assert_eq!(Rule::Open(0.0, 1.0).check_real("tau_p", 1.0), Err("0 < tau_p < 1".into()));
        assert!(Rule::Open(0.0, 1.0).check_real("tau_p", 0.5).is_ok());
        assert_eq!(Rule::Positive.check_real("rho", 0.0), Err("rho > 0".into()));
        assert!(Rule::NonNegative.check_real("t", 0.0).is_ok());
        assert_eq!(Rule::NonNegative.check_real("t", -1e-300), Err("t >= 0".into()));
        assert_eq!(Rule::Finite.check_real("x", f64::NAN), Err("x must be finite".into()));
        assert_eq!(Rule::Closed(1.0, 2.0).check_real("x", f64::INFINITY), Err("x must be finite".into()));
        assert!(Rule::Closed(1.0, 2.0).check_real("x", 2.0).is_ok());
        assert_eq!(Rule::IntRange(0, 4).check_integer("lost_uav", 5), Err("0 <= lost_uav <= 4".into()));
        assert!(Rule::IntRange(0, 4).check_integer("lost_uav", 0).is_ok());
        assert_eq!(Rule::Sign.check_integer("d", 0), Err("d is 1 or -1".into()));
        assert!(Rule::Sign.check_integer("d", -1).is_ok());
        assert_eq!(
            Rule::Choice(&TOPOLOGY).check_integer("topology", 3),
            Err("topology is one of 1 = chain, 2 = ring".into())
        );
        assert!(Rule::Choice(&TOPOLOGY).check_integer("topology", 2).is_ok());
        assert_eq!(Rule::NonNegative.check_integer("seed", -1), Err("seed >= 0".into()));
    }

    #[test]
    fn integer_rules_at_their_bounds() {
        assert_eq!(Rule::Positive.check_integer("n", 0), Err("n > 0".into()));
        assert!(Rule::Positive.check_integer("n", 1).is_ok());
        assert!(Rule::NonNegative.check_integer("n", 0).is_ok());
        assert_eq!(Rule::Open(0.0, 2.0).check_integer("n", 2), Err("0 < n < 2".into()));
        assert!(Rule::Closed(0.0, 2.0).check_integer("n", 2).is_ok());
        const MODES: Choices = Choices { type_name: "M", items: &[(0, "off"), (2, "on")] };
        let modes = MODES;
        assert_eq!((modes.min(), modes.max()), (0, 2));
        assert!(Rule::Choice(&MODES).check_integer("m", 1).is_err(), "between the codes is not a code");
    }

    #[test]
    fn choices_know_their_range_and_names() {
        assert_eq!((TOPOLOGY.min(), TOPOLOGY.max()), (1, 2));
        assert_eq!(TOPOLOGY.code_of("ring"), Some(2));
        assert_eq!(TOPOLOGY.code_of("star"), None);
        assert_eq!(Rule::IntRange(0, 8).bounds(), (Some(0.0), Some(8.0)));
    }

    /// The `min`/`max` of the XML are the extreme values the checks accept (or, for open
    /// bounds, the values just beyond them), and an Integer's open range excludes both ends.
    #[test]
    fn bounds_are_the_values_the_checks_accept() {
        assert_eq!(Rule::Sign.bounds(), (Some(-1.0), Some(1.0)));
        assert!(Rule::Sign.check_integer("d", -1).is_ok() && Rule::Sign.check_integer("d", 1).is_ok());
        assert_eq!(Rule::IntRange(-3, 4).bounds(), (Some(-3.0), Some(4.0)));
        assert_eq!(Rule::Closed(-2.0, 5.0).bounds(), (Some(-2.0), Some(5.0)));
        assert_eq!(Rule::Open(-2.0, 5.0).bounds(), (Some(-2.0), Some(5.0)));
        assert_eq!((Rule::Positive.bounds(), Rule::NonNegative.bounds()), ((Some(0.0), None), (Some(0.0), None)));
        assert_eq!((Rule::Finite.bounds(), Rule::Sign.check_integer("d", 0).is_err()), ((None, None), true));
        let open = Rule::Open(0.0, 2.0);
        assert_eq!(open.check_integer("n", 0), Err("0 < n < 2".into()), "the lower end is excluded");
        assert_eq!(open.check_integer("n", 1), Ok(()), "between the ends");
        assert_eq!(open.check_integer("n", -1), Err("0 < n < 2".into()));
        assert_eq!(open.check_integer("n", 3), Err("0 < n < 2".into()));
    }
}
