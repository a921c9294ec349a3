//! The number of UAVs is fixed when the FMU is built (FMI 2.0 has no structural parameters):
//! `build_fmu --uavs N` compiles the library with `UAV_FORMATION_UAVS=N`.

use std::fmt;

/// The structure of a UavFormation binary: its number of UAVs (2..=10000).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Uavs(pub usize);

impl fmt::Display for Uavs {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "uavs={}", self.0)
    }
}

/// The smallest and largest formation a binary can be built for.
pub const UAV_RANGE: std::ops::RangeInclusive<usize> = 2..=10_000;

/// Number of UAVs of this binary (default 4, the paper's formation).
pub const UAVS: Uavs = Uavs(parse_uavs(option_env!("UAV_FORMATION_UAVS")));

/// Parses a decimal count at compile time; an invalid value fails the build.
const fn parse_uavs(text: Option<&str>) -> usize {
    let Some(text) = text else { return 4 };
    let bytes = text.as_bytes();
    assert!(!bytes.is_empty(), "UAV_FORMATION_UAVS is empty");
    let mut n = 0usize;
    let mut k = 0;
    while k < bytes.len() {
        let d = bytes[k];
        assert!(d.is_ascii_digit(), "UAV_FORMATION_UAVS must be a decimal number");
        n = n * 10 + (d - b'0') as usize;
        k += 1;
    }
    assert!(n >= *UAV_RANGE.start() && n <= *UAV_RANGE.end(), "UAV_FORMATION_UAVS must be within 2..=10000");
    n
}
