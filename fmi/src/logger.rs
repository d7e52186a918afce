//! Messages to the importer's logger callback, for every FMI version.
//!
//! Messages are formatted completely in Rust. FMI 2.0's `fmi2CallbackLogger`
//! takes the instance name and treats the message as a printf format, so
//! every `%` is doubled for it; FMI 3.0's `fmi3LogMessageCallback` takes
//! neither (the message is plain text). Errors always reach the logger
//! (when one was given); warnings and debug messages (`logCalls`) only with
//! their category enabled ([`Logger::log`]).

use crate::fmi2::types::{fmi2CallbackLogger, fmi2ComponentEnvironment, fmi2Status};
use crate::fmi3::types::{fmi3InstanceEnvironment, fmi3LogMessageCallback, fmi3Status};
use std::ffi::{CStr, CString};

/// The outcome of a call, the same five values in FMI 2.0 and 3.0
/// (`OK`, `Warning`, `Discard`, `Error`, `Fatal`, numbered 0 to 4 in both).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    /// All well.
    Ok,
    /// Done, but something was questionable (logged).
    Warning,
    /// Not done as asked; the importer may retry differently.
    Discard,
    /// Refused or failed (logged).
    Error,
    /// The instance is irreparably corrupted.
    Fatal,
}

impl From<fmi2Status> for Status {
    /// `fmi2Pending` is never logged (steps are synchronous); it maps to `Ok`.
    fn from(status: fmi2Status) -> Status {
        match status {
            fmi2Status::fmi2OK | fmi2Status::fmi2Pending => Status::Ok,
            fmi2Status::fmi2Warning => Status::Warning,
            fmi2Status::fmi2Discard => Status::Discard,
            fmi2Status::fmi2Error => Status::Error,
            fmi2Status::fmi2Fatal => Status::Fatal,
        }
    }
}

impl From<Status> for fmi2Status {
    fn from(status: Status) -> fmi2Status {
        match status {
            Status::Ok => fmi2Status::fmi2OK,
            Status::Warning => fmi2Status::fmi2Warning,
            Status::Discard => fmi2Status::fmi2Discard,
            Status::Error => fmi2Status::fmi2Error,
            Status::Fatal => fmi2Status::fmi2Fatal,
        }
    }
}

impl From<Status> for fmi3Status {
    fn from(status: Status) -> fmi3Status {
        match status {
            Status::Ok => fmi3Status::fmi3OK,
            Status::Warning => fmi3Status::fmi3Warning,
            Status::Discard => fmi3Status::fmi3Discard,
            Status::Error => fmi3Status::fmi3Error,
            Status::Fatal => fmi3Status::fmi3Fatal,
        }
    }
}

/// A log category of `<LogCategories>`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Category {
    /// `logStatusWarning`.
    Warning,
    /// `logStatusError`.
    Error,
    /// `logStatusFatal`.
    Fatal,
    /// `logCalls`: one debug line per call.
    Calls,
}

impl Category {
    const ALL: [Category; 4] = [
        Category::Warning,
        Category::Error,
        Category::Fatal,
        Category::Calls,
    ];

    const fn c_name(self) -> &'static CStr {
        match self {
            Category::Warning => c"logStatusWarning",
            Category::Error => c"logStatusError",
            Category::Fatal => c"logStatusFatal",
            Category::Calls => c"logCalls",
        }
    }

    /// The category's name as declared in the model description.
    pub const fn name(self) -> &'static str {
        match self {
            Category::Warning => "logStatusWarning",
            Category::Error => "logStatusError",
            Category::Fatal => "logStatusFatal",
            Category::Calls => "logCalls",
        }
    }

    /// The category of a message with this status.
    pub fn for_status(status: Status) -> Category {
        match status {
            Status::Warning | Status::Discard => Category::Warning,
            Status::Error => Category::Error,
            Status::Fatal => Category::Fatal,
            Status::Ok => Category::Calls,
        }
    }

    fn index(self) -> usize {
        match self {
            Category::Warning => 0,
            Category::Error => 1,
            Category::Fatal => 2,
            Category::Calls => 3,
        }
    }

    /// The category with this name, if declared.
    pub fn from_name(name: &str) -> Option<Category> {
        Category::ALL.into_iter().find(|c| c.name() == name)
    }
}

/// The names of the log categories, in the order every model description
/// of this workspace declares them in `<LogCategories>`.
pub const LOG_CATEGORIES: [&str; 4] = [
    Category::Warning.name(),
    Category::Error.name(),
    Category::Fatal.name(),
    Category::Calls.name(),
];

/// Where the messages go: the importer's callback of one FMI version.
#[derive(Debug)]
enum Sink {
    /// No callback was given.
    Nowhere,
    /// `fmi2CallbackLogger(env, instanceName, status, category, format, ...)`.
    Fmi2 {
        callback: crate::fmi2::types::fmi2LoggerFunction,
        environment: fmi2ComponentEnvironment,
        instance_name: CString,
    },
    /// `fmi3LogMessageCallback(env, status, category, message)`.
    Fmi3 {
        callback: crate::fmi3::types::fmi3LogMessageFunction,
        environment: fmi3InstanceEnvironment,
    },
}

/// The logger of one instance.
#[derive(Debug)]
pub struct Logger {
    sink: Sink,
    enabled: [bool; 4],
}

/// `text` with NUL bytes removed, ready for C.
fn to_c_string(text: &str) -> CString {
    CString::new(text.replace('\0', "")).unwrap_or_default()
}

/// A message with `%` doubled (the importer may read it as a format) and
/// NUL bytes removed.
fn to_c_message(text: &str) -> CString {
    to_c_string(&text.replace('%', "%%"))
}

impl Logger {
    /// A logger calling an FMI 2.0 importer's `logger`; `logging_on` enables
    /// every category.
    pub fn fmi2(
        callback: fmi2CallbackLogger,
        environment: fmi2ComponentEnvironment,
        instance_name: &str,
        logging_on: bool,
    ) -> Logger {
        let sink = match callback {
            Some(callback) => Sink::Fmi2 {
                callback,
                environment,
                instance_name: to_c_string(instance_name),
            },
            None => Sink::Nowhere,
        };
        Logger {
            sink,
            enabled: [logging_on; 4],
        }
    }

    /// A logger calling an FMI 3.0 importer's `logMessage`; `logging_on`
    /// enables every category.
    pub fn fmi3(
        callback: fmi3LogMessageCallback,
        environment: fmi3InstanceEnvironment,
        logging_on: bool,
    ) -> Logger {
        let sink = match callback {
            Some(callback) => Sink::Fmi3 {
                callback,
                environment,
            },
            None => Sink::Nowhere,
        };
        Logger {
            sink,
            enabled: [logging_on; 4],
        }
    }

    /// `fmi2SetDebugLogging` / `fmi3SetDebugLogging`: with no categories,
    /// all of them; unknown names are returned as an error and change nothing.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Result<(), String> {
        let mut enabled = self.enabled;
        if categories.is_empty() {
            enabled = [on; 4];
        }
        for name in categories {
            let c = Category::from_name(name).ok_or_else(|| {
                format!(
                    "unknown log category \"{name}\"; the categories are {}",
                    LOG_CATEGORIES.join(", ")
                )
            })?;
            if let Some(slot) = enabled.get_mut(c.index()) {
                *slot = on;
            }
        }
        self.enabled = enabled;
        Ok(())
    }

    /// Whether debug messages of this category would be passed on.
    pub fn debug_enabled(&self, category: Category) -> bool {
        !matches!(self.sink, Sink::Nowhere)
            && self.enabled.get(category.index()).copied().unwrap_or(false)
    }

    /// Passes one message to the importer. Errors (`Error`, `Fatal`) always
    /// go through; warnings and `logCalls` messages only when their category
    /// is enabled (by `loggingOn` at instantiation or by `SetDebugLogging`).
    ///
    /// This is FMI 3.0's rule for `loggingOn` (§2.3.1: with logging off the
    /// callback "must not be called by the FMU, except for error
    /// conditions", which it "should" log regardless of the settings),
    /// followed in both versions: FMI 2.0 says no more than that logging is
    /// disabled.
    pub fn log(&self, status: impl Into<Status>, text: &str) {
        let status = status.into();
        let category = Category::for_status(status);
        let always = matches!(status, Status::Error | Status::Fatal);
        if !always && !self.debug_enabled(category) {
            return;
        }
        match &self.sink {
            Sink::Nowhere => {}
            Sink::Fmi2 {
                callback,
                environment,
                instance_name,
            } => {
                let message = to_c_message(text);
                // SAFETY: `callback` is the importer's logger, given to
                // fmi2Instantiate with the standard's signature; every pointer we
                // pass is a valid NUL-terminated string that outlives the call,
                // and the message has no unescaped `%`, so no variadic argument
                // is read.
                unsafe {
                    callback(
                        *environment,
                        instance_name.as_ptr(),
                        status.into(),
                        category.c_name().as_ptr(),
                        message.as_ptr(),
                    )
                }
            }
            Sink::Fmi3 {
                callback,
                environment,
            } => {
                let message = to_c_string(text);
                // SAFETY: `callback` is the importer's logMessage, given to
                // fmi3Instantiate… with the standard's (non-variadic)
                // signature; both strings are valid and NUL-terminated for
                // the duration of the call.
                unsafe {
                    callback(
                        *environment,
                        status.into(),
                        category.c_name().as_ptr(),
                        message.as_ptr(),
                    )
                }
            }
        }
    }
}
