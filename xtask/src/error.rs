//! The error type of the tasks: a message that says what went wrong and what
//! to do about it, optionally with the underlying error that caused it.

use std::error::Error;
use std::fmt;

/// The result of a task.
pub type Result<T> = std::result::Result<T, TaskError>;

/// A task failure with a human-readable message and an optional cause.
#[derive(Debug)]
pub struct TaskError {
    message: String,
    source: Option<Box<dyn Error + Send + Sync + 'static>>,
}

impl TaskError {
    /// An error with only a message (no underlying cause).
    pub fn msg(message: impl Into<String>) -> Self {
        Self {
            message: message.into(),
            source: None,
        }
    }
}

/// A message from the model-description reader.
impl From<String> for TaskError {
    fn from(message: String) -> Self {
        TaskError::msg(message)
    }
}

impl fmt::Display for TaskError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.source {
            Some(source) => write!(f, "{}: {}", self.message, source),
            None => f.write_str(&self.message),
        }
    }
}

impl Error for TaskError {
    fn source(&self) -> Option<&(dyn Error + 'static)> {
        self.source.as_deref().map(|e| e as &(dyn Error + 'static))
    }
}

/// Adds a message to the error of a `Result`, turning it into a [`TaskError`].
pub trait Context<T> {
    /// Wraps the error with the message built by `message`.
    fn context<M: Into<String>>(self, message: impl FnOnce() -> M) -> Result<T>;
}

impl<T, E> Context<T> for std::result::Result<T, E>
where
    E: Error + Send + Sync + 'static,
{
    fn context<M: Into<String>>(self, message: impl FnOnce() -> M) -> Result<T> {
        self.map_err(|e| TaskError {
            message: message().into(),
            source: Some(Box::new(e)),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn display_joins_message_and_cause() {
        let io = std::io::Error::new(std::io::ErrorKind::NotFound, "gone");
        let err = Err::<(), _>(io).context(|| "reading x").unwrap_err();
        assert_eq!(err.to_string(), "reading x: gone");
        assert!(err.source().is_some());
        assert_eq!(TaskError::msg("plain").to_string(), "plain");
    }
}
