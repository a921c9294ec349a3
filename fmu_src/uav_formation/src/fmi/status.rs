//! Statuses and errors of the instance layer, and their FMI 2.0 codes.

use fmi_sys::fmi2;

/// The statuses this FMU returns.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    Ok,
    Warning,
    Discard,
    Error,
    Fatal,
}

impl Status {
    pub fn code(self) -> fmi2::fmi2Status {
        match self {
            Status::Ok => fmi2::fmi2Status_fmi2OK,
            Status::Warning => fmi2::fmi2Status_fmi2Warning,
            Status::Discard => fmi2::fmi2Status_fmi2Discard,
            Status::Error => fmi2::fmi2Status_fmi2Error,
            Status::Fatal => fmi2::fmi2Status_fmi2Fatal,
        }
    }
}

/// A refused call: its status and the message for the importer's logger.
#[derive(Clone, Debug, PartialEq)]
pub struct FmiError {
    pub status: Status,
    pub message: String,
}

impl FmiError {
    pub fn error(message: impl Into<String>) -> Self {
        FmiError { status: Status::Error, message: message.into() }
    }
    pub fn discard(message: impl Into<String>) -> Self {
        FmiError { status: Status::Discard, message: message.into() }
    }
}

pub type FmiResult<T = ()> = Result<T, FmiError>;
