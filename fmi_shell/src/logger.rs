//! Logging through the importer's `fmi2CallbackLogger`, with the log categories declared in
//! modelDescription.xml and switched by `fmi2SetDebugLogging`.

use std::cell::RefCell;
use std::ffi::{c_char, c_void, CString};

/// `fmi2Status`.
#[repr(i32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
    Pending = 5,
}

/// `fmi2CallbackLogger`: variadic in C; the shell always passes the message as the argument
/// of a `"%s"` format so that a `%` in a message is never interpreted.
pub type CallbackLogger = unsafe extern "C" fn(
    environment: *mut c_void,
    instance_name: *const c_char,
    status: i32,
    category: *const c_char,
    message: *const c_char,
    ...
);

/// `fmi2CallbackFunctions` (FMI 2.0 §2.1.5).
#[repr(C)]
#[derive(Clone, Copy)]
pub struct CallbackFunctions {
    pub logger: Option<CallbackLogger>,
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, i32)>,
    pub component_environment: *mut c_void,
}

/// The log categories every FMU of this shell declares.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Category {
    /// Phase changes, initialisation, parameter and data-file loading, mode switches.
    Events = 0,
    /// Warnings (status fmi2Warning).
    StatusWarning = 1,
    /// Errors and fatal errors (status fmi2Error, fmi2Fatal); always logged.
    StatusError = 2,
    /// Everything, including each call into the FMU.
    All = 3,
}

/// Name and description of each [`Category`], in declaration order.
pub const CATEGORIES: &[(&str, &str)] = &[
    ("logEvents", "Phase changes, initialisation, loading of parameter and data files"),
    ("logStatusWarning", "Messages logged with status fmi2Warning"),
    ("logStatusError", "Messages logged with status fmi2Error or fmi2Fatal (always on)"),
    ("logAll", "Every message, including each function call"),
];

/// `fmi3LogMessageCallback` (FMI 3.0 §2.3.1): not variadic, no instance name.
pub type Fmi3LogMessage =
    unsafe extern "C" fn(environment: *mut c_void, status: i32, category: *const c_char, message: *const c_char);

/// Where the messages go.
enum Sink {
    /// The importer's callback.
    Callback { logger: CallbackLogger, environment: *mut c_void },
    /// The FMI 3.0 importer's callback.
    Fmi3 { logger: Fmi3LogMessage, environment: *mut c_void },
    /// Nowhere: an FMI 3.0 importer that passed no `logMessage` callback.
    Discard,
    /// Kept in memory: for unit tests and for use of a model without an FMI importer.
    Memory(RefCell<Vec<LogRecord>>),
}

/// One logged message as the [`Sink::Memory`] keeps it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LogRecord {
    pub status: Status,
    pub category: &'static str,
    pub message: String,
}

/// The logger of one FMU instance.
pub struct Logger {
    sink: Sink,
    instance_name: CString,
    enabled: [bool; 4],
    /// Messages name the FMI 3.0 functions and types ([`crate::fmi3::names`]).
    fmi3_names: bool,
}

impl Logger {
    /// A logger calling the importer's callback.
    pub fn from_callback(
        logger: CallbackLogger,
        environment: *mut c_void,
        instance_name: &str,
        logging_on: bool,
    ) -> Self {
        Logger {
            sink: Sink::Callback { logger, environment },
            instance_name: c_string(instance_name),
            enabled: [logging_on; 4],
            fmi3_names: false,
        }
    }

    /// A logger calling an FMI 3.0 importer's `logMessage` (none: messages are dropped).
    /// Messages name the FMI 3.0 functions and types.
    pub fn from_fmi3_callback(
        logger: Option<Fmi3LogMessage>,
        environment: *mut c_void,
        instance_name: &str,
        logging_on: bool,
    ) -> Self {
        Logger {
            sink: logger.map_or(Sink::Discard, |logger| Sink::Fmi3 { logger, environment }),
            instance_name: c_string(instance_name),
            enabled: [logging_on; 4],
            fmi3_names: true,
        }
    }

    /// This logger, its messages naming the FMI 3.0 functions and types.
    pub fn with_fmi3_names(mut self) -> Self {
        self.fmi3_names = true;
        self
    }

    /// A logger keeping its messages in memory (see [`Logger::records`]).
    pub fn in_memory(instance_name: &str, logging_on: bool) -> Self {
        Logger {
            sink: Sink::Memory(RefCell::new(Vec::new())),
            instance_name: c_string(instance_name),
            enabled: [logging_on; 4],
            fmi3_names: false,
        }
    }

    /// The messages kept by an in-memory logger (empty for a callback logger).
    pub fn records(&self) -> Vec<LogRecord> {
        match &self.sink {
            Sink::Memory(records) => records.borrow().clone(),
            Sink::Callback { .. } | Sink::Fmi3 { .. } | Sink::Discard => Vec::new(),
        }
    }

    /// The instance name given to `fmi2Instantiate`.
    pub fn instance_name(&self) -> &str {
        self.instance_name.to_str().unwrap_or("")
    }

    /// `fmi2SetDebugLogging`: with no categories, switches all; otherwise the named ones.
    /// Returns the first unknown category name, changing nothing in that case.
    pub fn set_debug_logging(&mut self, logging_on: bool, categories: &[&str]) -> Result<(), String> {
        if categories.is_empty() {
            self.enabled = [logging_on; 4];
            return Ok(());
        }
        let mut enabled = self.enabled;
        for name in categories {
            let index = CATEGORIES.iter().position(|(c, _)| c == name).ok_or_else(|| (*name).to_owned())?;
            enabled[index] = logging_on;
        }
        self.enabled = enabled;
        Ok(())
    }

    /// Whether a message of this category would reach the importer (errors always do).
    pub fn enabled(&self, category: Category) -> bool {
        category == Category::StatusError || self.enabled[category as usize] || self.enabled[Category::All as usize]
    }

    /// Logs a message with an explicit status and category.
    pub fn log(&self, status: Status, category: Category, message: &str) {
        if !self.enabled(category) {
            return;
        }
        let name = CATEGORIES[category as usize].0;
        let translated;
        let message = if self.fmi3_names {
            translated = crate::fmi3::names::fmi3_message(message);
            translated.as_str()
        } else {
            message
        };
        match &self.sink {
            Sink::Callback { logger, environment } => {
                let category = c_string(name);
                let message = c_string(message);
                // SAFETY: `logger` is the non-null function pointer the importer gave to
                // fmi2Instantiate; every string argument is a valid NUL-terminated string that
                // outlives the call, and the single variadic argument matches the "%s".
                unsafe {
                    logger(
                        *environment,
                        self.instance_name.as_ptr(),
                        status as i32,
                        category.as_ptr(),
                        c"%s".as_ptr(),
                        message.as_ptr(),
                    );
                }
            }
            Sink::Fmi3 { logger, environment } => {
                let category = c_string(name);
                let message = c_string(message);
                // SAFETY: `logger` is the non-null function pointer the importer gave to
                // fmi3InstantiateCoSimulation; both strings are valid and outlive the call.
                unsafe { logger(*environment, status as i32, category.as_ptr(), message.as_ptr()) };
            }
            Sink::Discard => {}
            Sink::Memory(records) => {
                records.borrow_mut().push(LogRecord { status, category: name, message: message.to_owned() })
            }
        }
    }

    /// An event message (category `logEvents`).
    pub fn event(&self, message: &str) {
        self.log(Status::Ok, Category::Events, message);
    }
    /// A warning (category `logStatusWarning`).
    pub fn warning(&self, message: &str) {
        self.log(Status::Warning, Category::StatusWarning, message);
    }
    /// An error (category `logStatusError`, always delivered).
    pub fn error(&self, message: &str) {
        self.log(Status::Error, Category::StatusError, message);
    }
    /// A fatal error (category `logStatusError`, always delivered).
    pub fn fatal(&self, message: &str) {
        self.log(Status::Fatal, Category::StatusError, message);
    }
    /// A trace message (category `logAll`), built only when that category is on.
    pub fn trace(&self, message: impl FnOnce() -> String) {
        if self.enabled(Category::All) {
            self.log(Status::Ok, Category::All, &message());
        }
    }
}

/// A C string of `text`, with interior NUL bytes replaced so nothing is lost silently.
fn c_string(text: &str) -> CString {
    CString::new(text.replace('\0', "\u{FFFD}")).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_always_pass_debug_messages_only_when_enabled() {
        let mut log = Logger::in_memory("x", false);
        log.event("hidden");
        log.error("shown");
        assert_eq!(log.records().len(), 1);
        log.set_debug_logging(true, &["logEvents"]).unwrap();
        log.event("now shown");
        log.warning("still hidden");
        assert_eq!(log.records().len(), 2);
        assert_eq!(log.records()[1].category, "logEvents");
        assert_eq!(log.set_debug_logging(true, &["logAll", "logNope"]), Err("logNope".to_owned()));
        log.warning("hidden: the failed call changed nothing");
        assert_eq!(log.records().len(), 2);
        log.set_debug_logging(true, &[]).unwrap();
        log.trace(|| "trace".to_owned());
        assert_eq!(log.records().len(), 3);
    }

    #[test]
    fn interior_nul_does_not_truncate() {
        assert_eq!(c_string("a\0b").to_str().unwrap(), "a\u{FFFD}b");
    }
}
