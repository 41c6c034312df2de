//! Logging through the importer's `fmi2CallbackLogger`, never to stdout or stderr.

use std::ffi::CString;
use std::fmt;

use crate::model::Log;
use crate::types::{fmi2CallbackFunctions, fmi2CallbackLogger, fmi2ComponentEnvironment, fmi2Status};

/// The log categories declared in every `modelDescription.xml`.
pub const LOG_CATEGORIES: [(&str, &str); 5] = [
    (
        "logEvents",
        "Events of the model, e.g. an attack alarm raised or cleared",
    ),
    ("logStatusWarning", "Messages with status fmi2Warning"),
    ("logStatusError", "Messages with status fmi2Error (always sent)"),
    ("logStatusFatal", "Messages with status fmi2Fatal (always sent)"),
    ("logAll", "All of the above"),
];

/// The importer's logger with the instance name and the categories switched on.
pub struct Logger {
    callback: fmi2CallbackLogger,
    environment: fmi2ComponentEnvironment,
    instance_name: CString,
    debug_logging: bool,
    events: bool,
    warnings: bool,
}

// SAFETY: the environment pointer is only handed back to the importer's own logger, which
// the FMI standard requires to be callable from any thread the importer calls the FMU from.
unsafe impl Send for Logger {}

impl Logger {
    pub fn new(functions: Option<&fmi2CallbackFunctions>, instance_name: &str, logging_on: bool) -> Self {
        Logger {
            callback: functions.and_then(|f| f.logger),
            environment: functions.map_or(std::ptr::null_mut(), |f| f.component_environment),
            instance_name: c_string(instance_name),
            debug_logging: logging_on,
            events: true,
            warnings: true,
        }
    }

    /// `fmi2SetDebugLogging`: with no categories, all are switched; else only the named ones.
    /// Returns the first unknown category name.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> Result<(), String> {
        if let Some(bad) = categories.iter().find(|c| !LOG_CATEGORIES.iter().any(|(n, _)| n == c)) {
            return Err(bad.clone());
        }
        self.debug_logging = on;
        let all = categories.is_empty() || categories.iter().any(|c| c == "logAll");
        self.events = if all || categories.iter().any(|c| c == "logEvents") {
            on
        } else {
            self.events
        };
        self.warnings = if all || categories.iter().any(|c| c == "logStatusWarning") {
            on
        } else {
            self.warnings
        };
        Ok(())
    }

    /// Errors and fatal messages are always sent; the rest only with debug logging on.
    pub fn log(&self, status: fmi2Status, category: &str, message: &str) {
        let wanted = match status {
            fmi2Status::Error | fmi2Status::Fatal => true,
            fmi2Status::Warning | fmi2Status::Discard => self.debug_logging && self.warnings,
            _ => self.debug_logging && (self.events || category != "logEvents"),
        };
        let Some(callback) = self.callback else { return };
        if !wanted {
            return;
        }
        let category = c_string(category);
        let message = c_string(&message.replace('%', "%%"));
        // SAFETY: `callback` is the importer's logger from fmi2CallbackFunctions; all string
        // arguments are NUL-terminated and outlive the call, and the message contains no
        // unescaped `%`, so no variadic argument is read.
        unsafe {
            callback(
                self.environment,
                self.instance_name.as_ptr(),
                status as libc::c_int,
                category.as_ptr(),
                message.as_ptr(),
            );
        }
    }

    pub fn error(&self, message: &str) {
        self.log(fmi2Status::Error, "logStatusError", message);
    }
}

impl Log for Logger {
    fn event(&self, message: fmt::Arguments<'_>) {
        if self.debug_logging && self.events && self.callback.is_some() {
            self.log(fmi2Status::OK, "logEvents", &message.to_string());
        }
    }

    fn warning(&self, message: fmt::Arguments<'_>) {
        self.log(fmi2Status::Warning, "logStatusWarning", &message.to_string());
    }
}

/// A C string from any text: interior NULs are replaced, so nothing is lost silently.
fn c_string(s: &str) -> CString {
    CString::new(s.replace('\0', "\\0")).expect("NULs were replaced")
}
