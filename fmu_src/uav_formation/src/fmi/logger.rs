//! Logging through the importer's `fmi2CallbackLogger`, with the log categories declared in
//! modelDescription.xml.

use super::status::Status;
use fmi_sys::fmi2;
use std::ffi::CString;

/// The log categories of modelDescription.xml.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LogCategory {
    /// Losses and re-linking of the formation.
    Events,
    /// Every FMI call with its arguments.
    Calls,
    StatusWarning,
    StatusError,
    StatusFatal,
}

impl LogCategory {
    pub const ALL: [LogCategory; 5] = [
        LogCategory::Events,
        LogCategory::Calls,
        LogCategory::StatusWarning,
        LogCategory::StatusError,
        LogCategory::StatusFatal,
    ];

    pub fn name(self) -> &'static str {
        match self {
            LogCategory::Events => "logEvents",
            LogCategory::Calls => "logCalls",
            LogCategory::StatusWarning => "logStatusWarning",
            LogCategory::StatusError => "logStatusError",
            LogCategory::StatusFatal => "logStatusFatal",
        }
    }

    pub fn description(self) -> &'static str {
        match self {
            LogCategory::Events => "UAV losses and re-linking of the formation",
            LogCategory::Calls => "Every FMI function call",
            LogCategory::StatusWarning => "Messages with status fmi2Warning",
            LogCategory::StatusError => "Messages with status fmi2Error (on unless switched off explicitly)",
            LogCategory::StatusFatal => "Messages with status fmi2Fatal (on unless switched off explicitly)",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|c| c.name() == name)
    }

    fn bit(self) -> u8 {
        1 << (self as u8)
    }

    /// The category of a message with this status.
    pub fn of_status(status: Status) -> Self {
        match status {
            Status::Ok => LogCategory::Calls,
            Status::Warning | Status::Discard => LogCategory::StatusWarning,
            Status::Error => LogCategory::StatusError,
            Status::Fatal => LogCategory::StatusFatal,
        }
    }
}

/// The importer's logger, the instance name, and which categories are on.
pub struct Logger {
    callback: fmi2::fmi2CallbackLogger,
    environment: fmi2::fmi2ComponentEnvironment,
    instance_name: CString,
    enabled: u8,
}

// SAFETY: the logger is a C function pointer and the environment an opaque pointer the importer
// gave us; FMI 2.0 lets the importer call an instance from any thread (one at a time), and we
// pass both back unchanged.
unsafe impl Send for Logger {}

impl Logger {
    /// With `logging_on` every category is on; otherwise only errors and fatal errors are.
    pub fn new(callbacks: &fmi2::fmi2CallbackFunctions, instance_name: CString, logging_on: bool) -> Self {
        let mut logger = Logger {
            callback: callbacks.logger,
            environment: callbacks.componentEnvironment,
            instance_name,
            enabled: 0,
        };
        logger.set_all(logging_on);
        logger
    }

    pub fn instance_name(&self) -> &str {
        self.instance_name.to_str().unwrap_or("?")
    }

    /// fmi2SetDebugLogging with nCategories = 0.
    pub fn set_all(&mut self, on: bool) {
        self.enabled = if on {
            LogCategory::ALL.iter().fold(0, |b, c| b | c.bit())
        } else {
            LogCategory::StatusError.bit() | LogCategory::StatusFatal.bit()
        };
    }

    pub fn set(&mut self, category: LogCategory, on: bool) {
        if on {
            self.enabled |= category.bit();
        } else {
            self.enabled &= !category.bit();
        }
    }

    pub fn is_enabled(&self, category: LogCategory) -> bool {
        self.enabled & category.bit() != 0
    }

    /// Sends `message` to the importer if its category is on.
    pub fn log(&self, status: Status, category: LogCategory, message: &str) {
        if !self.is_enabled(category) {
            return;
        }
        let Some(logger) = self.callback else { return };
        // Interior NULs cannot cross the C boundary; the message is passed as an argument of a
        // constant "%s" format, so '%' in it is never interpreted.
        let text = CString::new(message.replace('\0', " ")).unwrap_or_default();
        let category = CString::new(category.name()).unwrap_or_default();
        // SAFETY: the importer's logger with its own environment, NUL-terminated strings that
        // live until the call returns.
        unsafe {
            logger(
                self.environment,
                self.instance_name.as_ptr(),
                status.code(),
                category.as_ptr(),
                c"%s".as_ptr(),
                text.as_ptr(),
            );
        }
    }
}
