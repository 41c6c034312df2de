//! Logging through the importer's `fmi2CallbackLogger`, never to stdout or stderr.

use std::ffi::CString;
use std::fmt;

use crate::model::Log;
use crate::types::{fmi2CallbackFunctions, fmi2CallbackLogger, fmi2ComponentEnvironment, fmi2Status};

/// The log categories declared in every `modelDescription.xml`.
pub const LOG_CATEGORIES: [(&str, &str); 5] = [
    (
        "logEvents",
        "Events of the model, e.g. an attack alarm raised or cleared (with loggingOn)",
    ),
    ("logStatusWarning", "Messages with status fmi2Warning (with loggingOn)"),
    (
        "logStatusError",
        "Messages with status fmi2Error (sent unless this category is switched off by name)",
    ),
    (
        "logStatusFatal",
        "Messages with status fmi2Fatal (sent unless this category is switched off by name)",
    ),
    ("logAll", "All of the above"),
];

/// The importer's logger with the instance name and the categories switched on.
///
/// Each category is its own switch. `loggingOn` at instantiation, and `fmi2SetDebugLogging`
/// without categories, switch the debug categories (`logEvents`, `logStatusWarning`);
/// errors and fatal errors are not debug messages and are sent unless their own category
/// (or `logAll`) is switched off by name.
pub struct Logger {
    callback: fmi2CallbackLogger,
    environment: fmi2ComponentEnvironment,
    instance_name: CString,
    events: bool,
    warnings: bool,
    errors: bool,
    fatal: bool,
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
            events: logging_on,
            warnings: logging_on,
            errors: true,
            fatal: true,
        }
    }

    /// `fmi2SetDebugLogging`: with no categories, the debug categories are switched; else
    /// exactly the named ones. Returns the first unknown category name (and changes nothing).
    pub fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> Result<(), String> {
        if let Some(bad) = categories.iter().find(|c| !LOG_CATEGORIES.iter().any(|(n, _)| n == c)) {
            return Err(bad.clone());
        }
        if categories.is_empty() {
            self.events = on;
            self.warnings = on;
            return Ok(());
        }
        for c in categories {
            match c.as_str() {
                "logEvents" => self.events = on,
                "logStatusWarning" => self.warnings = on,
                "logStatusError" => self.errors = on,
                "logStatusFatal" => self.fatal = on,
                _ => {
                    self.events = on;
                    self.warnings = on;
                    self.errors = on;
                    self.fatal = on;
                }
            }
        }
        Ok(())
    }

    /// Whether a message of this status and category is sent now.
    pub fn wants(&self, status: fmi2Status, category: &str) -> bool {
        match status {
            fmi2Status::Error => self.errors,
            fmi2Status::Fatal => self.fatal,
            fmi2Status::Warning | fmi2Status::Discard => self.warnings,
            _ => self.events || category != "logEvents",
        }
    }

    /// Sends `message` when its category is switched on.
    pub fn log(&self, status: fmi2Status, category: &str, message: &str) {
        let Some(callback) = self.callback else { return };
        if !self.wants(status, category) {
            return;
        }
        let category = c_string(category);
        let message = c_string(&printable(message));
        // SAFETY: `callback` is the importer's logger from fmi2CallbackFunctions; all string
        // arguments are NUL-terminated and outlive the call, and the message contains no
        // `%`, so no variadic argument is read whether or not the importer formats it.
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
        if self.events && self.callback.is_some() {
            self.log(fmi2Status::OK, "logEvents", &message.to_string());
        }
    }

    fn warning(&self, message: fmt::Arguments<'_>) {
        self.log(fmi2Status::Warning, "logStatusWarning", &message.to_string());
    }
}

/// The logger's message argument is a printf format for importers that format it (FMI
/// Library) and plain text for those that do not (fmpy): escaping `%` as `%%` shows doubled
/// in the latter, so every `%` is sent as the fullwidth percent sign U+FF05 instead, which
/// reads the same and is no directive.
fn printable(message: &str) -> String {
    message.replace('%', "\u{ff05}")
}

/// A C string from any text: interior NULs are replaced, so nothing is lost silently.
fn c_string(s: &str) -> CString {
    CString::new(s.replace('\0', "\\0")).expect("NULs were replaced")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cats(names: &[&str]) -> Vec<String> {
        names.iter().map(|s| s.to_string()).collect()
    }

    fn wanted(l: &Logger) -> [bool; 4] {
        [
            l.wants(fmi2Status::OK, "logEvents"),
            l.wants(fmi2Status::Warning, "logStatusWarning"),
            l.wants(fmi2Status::Error, "logStatusError"),
            l.wants(fmi2Status::Fatal, "logStatusFatal"),
        ]
    }

    #[test]
    fn categories_are_independent() {
        let mut l = Logger::new(None, "x", true);
        assert_eq!(wanted(&l), [true; 4]);
        l.set_debug_logging(false, &cats(&["logEvents"])).unwrap();
        assert_eq!(wanted(&l), [false, true, true, true]);
        l.set_debug_logging(false, &cats(&["logStatusError"])).unwrap();
        assert_eq!(wanted(&l), [false, true, false, true]);
        l.set_debug_logging(false, &cats(&["logStatusFatal"])).unwrap();
        assert_eq!(wanted(&l), [false, true, false, false]);
        l.set_debug_logging(true, &cats(&["logAll"])).unwrap();
        assert_eq!(wanted(&l), [true; 4]);
        // Without categories only the debug ones switch: errors are not debug messages.
        l.set_debug_logging(false, &[]).unwrap();
        assert_eq!(wanted(&l), [false, false, true, true]);
        assert_eq!(
            l.set_debug_logging(true, &cats(&["logEvents", "nonsense"])),
            Err("nonsense".into())
        );
        assert_eq!(
            wanted(&l),
            [false, false, true, true],
            "an unknown category changes nothing"
        );
        let quiet = Logger::new(None, "x", false);
        assert_eq!(wanted(&quiet), [false, false, true, true]);
    }

    #[test]
    fn no_percent_reaches_the_importer() {
        assert_eq!(printable("98.3 % of 5%s"), "98.3 \u{ff05} of 5\u{ff05}s");
        assert_eq!(printable("plain"), "plain");
    }
}
