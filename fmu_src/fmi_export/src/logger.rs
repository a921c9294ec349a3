//! Logging through the importer's callback (FMI 2.0's `fmi2CallbackLogger` or FMI 3.0's
//! `fmi3LogMessageCallback`), with the log categories declared in modelDescription.xml; and the
//! model's [`EventLog`] on top of it.

use crate::model::{EventLog, LogKind};
use crate::status::Status;
use fmi_sys::{fmi2, fmi3};
use std::ffi::CString;
use std::fmt;
use std::sync::atomic::{AtomicU8, Ordering};

/// The log categories of every FMU of this layer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LogCategory {
    /// What happened in the model (its events).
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
            LogCategory::Events => "Events of the model (e.g. losses and re-linking of the formation)",
            LogCategory::Calls => "Every FMI function call with its arguments",
            LogCategory::StatusWarning => "Messages with status Warning or Discard",
            LogCategory::StatusError => "Messages with status Error (on unless switched off explicitly)",
            LogCategory::StatusFatal => "Messages with status Fatal (on unless switched off explicitly)",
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

/// Where messages go: the importer's callback of the instance's FMI version, with the
/// environment pointer it gave.
#[derive(Clone, Copy)]
pub enum Sink {
    Fmi2(fmi2::fmi2CallbackLogger, fmi2::fmi2ComponentEnvironment),
    Fmi3(fmi3::fmi3LogMessageCallback, fmi3::fmi3InstanceEnvironment),
}

/// The importer's logger, the instance name, and which categories are on.
pub struct Logger {
    sink: Sink,
    instance_name: CString,
    /// One bit per category; atomic so that a busy instance can still report why it refused.
    enabled: AtomicU8,
}

// SAFETY: the callback is a C function pointer and the environment an opaque pointer the
// importer gave us; both are passed back unchanged, from the thread that called the FMU (FMI
// lets an importer call an instance from any thread, one call at a time).
unsafe impl Send for Logger {}
unsafe impl Sync for Logger {}

impl Logger {
    /// With `logging_on` every category is on; otherwise only errors and fatal errors are.
    pub fn new(sink: Sink, instance_name: CString, logging_on: bool) -> Self {
        let logger = Logger { sink, instance_name, enabled: AtomicU8::new(0) };
        logger.set_all(logging_on);
        logger
    }

    /// SetDebugLogging with nCategories = 0.
    pub fn set_all(&self, on: bool) {
        let bits = if on {
            LogCategory::ALL.iter().fold(0, |b, c| b | c.bit())
        } else {
            LogCategory::StatusError.bit() | LogCategory::StatusFatal.bit()
        };
        self.enabled.store(bits, Ordering::Relaxed);
    }

    pub fn set(&self, category: LogCategory, on: bool) {
        if on {
            self.enabled.fetch_or(category.bit(), Ordering::Relaxed);
        } else {
            self.enabled.fetch_and(!category.bit(), Ordering::Relaxed);
        }
    }

    pub fn is_enabled(&self, category: LogCategory) -> bool {
        self.enabled.load(Ordering::Relaxed) & category.bit() != 0
    }

    /// Sends `message` to the importer if its category is on.
    pub fn log(&self, status: Status, category: LogCategory, message: &str) {
        if !self.is_enabled(category) {
            return;
        }
        // Interior NULs cannot cross the C boundary; in FMI 2.0 the message is the argument of
        // a constant "%s" format, so a '%' in it is never interpreted.
        let text = CString::new(message.replace('\0', " ")).unwrap_or_default();
        let category = CString::new(category.name()).unwrap_or_default();
        // SAFETY: the importer's logger with its own environment; NUL-terminated strings that
        // live until the call returns.
        match self.sink {
            Sink::Fmi2(Some(logger), environment) => unsafe {
                logger(
                    environment,
                    self.instance_name.as_ptr(),
                    status.code(),
                    category.as_ptr(),
                    c"%s".as_ptr(),
                    text.as_ptr(),
                );
            },
            Sink::Fmi3(Some(logger), environment) => unsafe {
                logger(environment, status.code3(), category.as_ptr(), text.as_ptr());
            },
            Sink::Fmi2(None, _) | Sink::Fmi3(None, _) => {}
        }
    }
}

/// The model's messages during one call: events at status OK in `logEvents`, warnings at
/// Warning in `logStatusWarning` (and the call then returns Warning).
pub struct ModelLog<'a> {
    pub logger: &'a Logger,
    pub warned: bool,
}

impl EventLog for ModelLog<'_> {
    fn log(&mut self, kind: LogKind, message: fmt::Arguments<'_>) {
        let (status, category) = match kind {
            LogKind::Event => (Status::Ok, LogCategory::Events),
            LogKind::Warning => {
                self.warned = true;
                (Status::Warning, LogCategory::StatusWarning)
            }
        };
        if self.logger.is_enabled(category) {
            self.logger.log(status, category, &message.to_string());
        }
    }
}
