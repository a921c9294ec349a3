//! Validation rules of single variables. Each names its rule in the error message and, where it
//! is a range, gives the `min`/`max` attributes of modelDescription.xml.

/// A rule a value must satisfy before it is accepted (a rejected value changes nothing).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Rule {
    /// Any finite number.
    Finite,
    /// x > 0.
    Positive,
    /// x >= 0.
    NonNegative,
    /// lo < x < hi.
    Open(f64, f64),
    /// lo <= x <= hi.
    Closed(f64, f64),
    /// x is +1 or -1.
    Sign,
    /// 0 <= x <= N (a UAV number or 0 for none).
    UavOrNone,
    /// One of the enumeration's item values.
    EnumItem,
    /// Any Boolean.
    AnyBoolean,
}

impl Rule {
    /// Checks a real value; `Err` carries the rule as text (e.g. "0 < tau_p < 1").
    pub fn check_real(self, name: &str, x: f64) -> Result<(), String> {
        if !x.is_finite() {
            return Err(format!("{name} must be finite"));
        }
        let ok = match self {
            Rule::Finite => true,
            Rule::Positive => x > 0.0,
            Rule::NonNegative => x >= 0.0,
            Rule::Open(lo, hi) => lo < x && x < hi,
            Rule::Closed(lo, hi) => (lo..=hi).contains(&x),
            _ => true,
        };
        if ok { Ok(()) } else { Err(self.describe(name, 0)) }
    }

    /// Checks an integer value for `n` UAVs; enumeration items are checked by the caller.
    pub fn check_integer(self, name: &str, x: i32, n: usize) -> Result<(), String> {
        let ok = match self {
            Rule::Sign => x == 1 || x == -1,
            Rule::UavOrNone => x >= 0 && (x as i64) <= n as i64,
            Rule::NonNegative => x >= 0,
            _ => true,
        };
        if ok { Ok(()) } else { Err(self.describe(name, n)) }
    }

    /// The rule as a sentence about `name`.
    pub fn describe(self, name: &str, n: usize) -> String {
        match self {
            Rule::Finite => format!("{name} must be finite"),
            Rule::Positive => format!("{name} > 0"),
            Rule::NonNegative => format!("{name} >= 0"),
            Rule::Open(lo, hi) => format!("{lo} < {name} < {hi}"),
            Rule::Closed(lo, hi) => format!("{lo} <= {name} <= {hi}"),
            Rule::Sign => format!("{name} is 1 or -1"),
            Rule::UavOrNone => format!("0 <= {name} <= {n} (0 = none)"),
            Rule::EnumItem => format!("{name} is one of its enumeration's items"),
            Rule::AnyBoolean => format!("{name} is a Boolean"),
        }
    }

    /// `min`/`max` attributes for the XML (closed bounds only; open ones are stated in the
    /// description and enforced here).
    pub fn bounds(self, n: usize) -> (Option<f64>, Option<f64>) {
        match self {
            Rule::Positive | Rule::NonNegative => (Some(0.0), None),
            Rule::Open(lo, hi) | Rule::Closed(lo, hi) => (Some(lo), Some(hi)),
            Rule::Sign => (Some(-1.0), Some(1.0)),
            Rule::UavOrNone => (Some(0.0), Some(n as f64)),
            _ => (None, None),
        }
    }
}
