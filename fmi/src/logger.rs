//! Messages to the importer's `logger` callback.
//!
//! Messages are formatted completely in Rust; every `%` is doubled because
//! the standard lets importers treat the message as a printf format. Errors
//! and warnings always reach the logger (when one was given); debug messages
//! (`logCalls`) only with logging on and the category enabled.

use crate::fmi2::types::{fmi2CallbackLogger, fmi2ComponentEnvironment, fmi2Status};
use std::ffi::{CStr, CString};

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
    pub fn for_status(status: fmi2Status) -> Category {
        match status {
            fmi2Status::fmi2Warning | fmi2Status::fmi2Discard => Category::Warning,
            fmi2Status::fmi2Error => Category::Error,
            fmi2Status::fmi2Fatal => Category::Fatal,
            fmi2Status::fmi2OK | fmi2Status::fmi2Pending => Category::Calls,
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

/// The logger of one instance.
#[derive(Debug)]
pub struct Logger {
    callback: fmi2CallbackLogger,
    environment: fmi2ComponentEnvironment,
    instance_name: CString,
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
    /// A logger for an instance; `logging_on` enables every category.
    pub fn new(
        callback: fmi2CallbackLogger,
        environment: fmi2ComponentEnvironment,
        instance_name: &str,
        logging_on: bool,
    ) -> Logger {
        Logger {
            callback,
            environment,
            instance_name: to_c_string(instance_name),
            enabled: [logging_on; 4],
        }
    }

    /// `fmi2SetDebugLogging`: with no categories, all of them; unknown names
    /// are returned as an error and change nothing.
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
        self.callback.is_some() && self.enabled.get(category.index()).copied().unwrap_or(false)
    }

    /// Passes one message to the importer. Errors and warnings always go
    /// through; `logCalls` messages only when enabled.
    pub fn log(&self, status: fmi2Status, text: &str) {
        let category = Category::for_status(status);
        if category == Category::Calls && !self.debug_enabled(category) {
            return;
        }
        if let Some(callback) = self.callback {
            let message = to_c_message(text);
            // SAFETY: `callback` is the importer's logger, given to
            // fmi2Instantiate with the standard's signature; every pointer we
            // pass is a valid NUL-terminated string that outlives the call,
            // and the message has no unescaped `%`, so no variadic argument
            // is read.
            unsafe {
                callback(
                    self.environment,
                    self.instance_name.as_ptr(),
                    status,
                    category.c_name().as_ptr(),
                    message.as_ptr(),
                )
            }
        }
    }
}
