//! Statuses and errors of the layer, and their FMI codes (the same numbers in FMI 2.0 and 3.0).

use fmi_sys::{fmi2, fmi3};

/// The statuses a call returns (and the status of a log message).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    Ok,
    Warning,
    Discard,
    Error,
    Fatal,
}

impl Status {
    /// The `fmi2Status`.
    pub fn code(self) -> fmi2::fmi2Status {
        match self {
            Status::Ok => fmi2::fmi2Status_fmi2OK,
            Status::Warning => fmi2::fmi2Status_fmi2Warning,
            Status::Discard => fmi2::fmi2Status_fmi2Discard,
            Status::Error => fmi2::fmi2Status_fmi2Error,
            Status::Fatal => fmi2::fmi2Status_fmi2Fatal,
        }
    }

    /// The `fmi3Status`.
    pub fn code3(self) -> fmi3::fmi3Status {
        match self {
            Status::Ok => fmi3::fmi3Status_fmi3OK,
            Status::Warning => fmi3::fmi3Status_fmi3Warning,
            Status::Discard => fmi3::fmi3Status_fmi3Discard,
            Status::Error => fmi3::fmi3Status_fmi3Error,
            Status::Fatal => fmi3::fmi3Status_fmi3Fatal,
        }
    }
}

/// The FMI version of an instance's C surface.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fmi {
    V2,
    V3,
}

impl Fmi {
    /// "fmi2" or "fmi3": the prefix of the version's function names.
    pub fn prefix(self) -> &'static str {
        match self {
            Fmi::V2 => "fmi2",
            Fmi::V3 => "fmi3",
        }
    }
}

/// A call that did not succeed: its status, the message for the importer's logger, and whether
/// the instance can go on.
#[derive(Clone, Debug, PartialEq)]
pub struct FmiError {
    pub status: Status,
    pub message: String,
    /// The call left the instance unusable: it moves to the error state.
    pub enters_error_state: bool,
}

impl FmiError {
    /// Refused before anything changed: fmi2Error, the instance stays as it was.
    pub fn refused(message: impl Into<String>) -> Self {
        FmiError { status: Status::Error, message: message.into(), enters_error_state: false }
    }
    /// The instance cannot go on: fmi2Error and the error state.
    pub fn failed(message: impl Into<String>) -> Self {
        FmiError { status: Status::Error, message: message.into(), enters_error_state: true }
    }
    /// fmi2Discard: the requested information is not available (status queries).
    pub fn discard(message: impl Into<String>) -> Self {
        FmiError { status: Status::Discard, message: message.into(), enters_error_state: false }
    }
}

pub type FmiResult<T = ()> = Result<T, FmiError>;

/// Refuses a function whose capability flag is off, quoting the flag.
pub fn capability(enabled: bool, flag: &str) -> FmiResult {
    if enabled { Ok(()) } else { Err(FmiError::refused(format!("not supported: {flag} in modelDescription.xml"))) }
}
