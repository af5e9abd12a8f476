//! Errors of the study layer. A scenario error keeps the core's structured
//! [`iwmsim_core::Error`] (field, value, unit, what is allowed), so every shell (CLI, Python,
//! FMU) can report it in its own way.

use std::path::Path;

use thiserror::Error;

/// An error of the iwmsim study layer.
#[derive(Debug, Error)]
pub enum Error {
    /// A scenario that parses but fails validation, or a model that cannot be built.
    #[error("invalid scenario ({origin}): {error}")]
    Scenario {
        /// Where the scenario came from (a file, a preset, the embedded default).
        origin: String,
        /// The core's error, naming the field.
        error: iwmsim_core::Error,
    },
    /// A scenario or sweep file that does not parse (bad TOML, an unknown key, a wrong type).
    #[error("invalid {what} ({origin}): {message}")]
    Parse {
        /// `scenario` or `sweep file`.
        what: &'static str,
        /// Where it came from.
        origin: String,
        /// What is wrong, with a suggestion where there is one.
        message: String,
    },
    /// A key of a scenario that is unknown, of another `kind`, or of the wrong type or range.
    #[error("invalid scenario ({origin}): `{field}` {message}")]
    Key {
        /// Where the scenario came from.
        origin: String,
        /// The key, as a dotted path.
        field: String,
        /// What is wrong and what is allowed.
        message: String,
        /// What is allowed alone (a range with its unit, the names of a choice, the keys of
        /// the section), empty where the message is all there is.
        allowed: String,
    },
    /// A tyre property file (`.tir`) that cannot be used: a line that does not parse, a value
    /// that is not a number, a missing section, an unknown FITTYP.
    #[error("tyre file {file}{}: {message}", line.map_or(String::new(), |l| format!(", line {l}")))]
    Tire {
        /// The file, as given.
        file: String,
        /// The line (1-based), where there is one.
        line: Option<usize>,
        /// The key, empty where the error is about the file or a section.
        key: String,
        /// What is wrong and what is allowed.
        message: String,
    },
    /// An override `path = value` that cannot be applied.
    #[error("--set `{set}`: {message}")]
    Override {
        /// The override as the user wrote it.
        set: String,
        /// The parameter path.
        field: String,
        /// What is wrong and what is allowed.
        message: String,
        /// What is allowed alone, as for [`Error::Key`].
        allowed: String,
    },
    /// A run that failed (the air gap closed, a state diverged).
    #[error("the run failed: {0}")]
    Run(iwmsim_core::Error),
    /// Reading or writing a file failed.
    #[error("{what}: {error}")]
    Io {
        /// What was being done, with the path.
        what: String,
        /// The operating system's error (in the message already, so not also a `source`: a
        /// reader that prints the causes would print it twice).
        error: std::io::Error,
    },
    /// Stopped from outside before it finished (Ctrl-C, a progress callback saying stop).
    #[error("interrupted")]
    Interrupted,
    /// Any other bad input (an argument, a sweep definition), with what is allowed.
    #[error("{0}")]
    Input(String),
}

/// Result alias of the study layer.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// An I/O error while doing `what` on `path`.
    pub fn io(what: &str, path: &Path, error: std::io::Error) -> Self {
        Error::Io { what: format!("cannot {what} {}", path.display()), error }
    }

    /// The parameter this error is about, if it is about one: the core's field name, or the
    /// override's path.
    pub fn field(&self) -> Option<&str> {
        match self {
            Error::Scenario { error: iwmsim_core::Error::InvalidParameter { name, .. }, .. } => Some(name),
            Error::Override { field, .. } | Error::Key { field, .. } => Some(field),
            _ => None,
        }
    }
}

/// Adds the "while doing what, on which file" to an I/O result.
pub(crate) trait IoContext<T> {
    fn io(self, what: &str, path: &Path) -> Result<T>;
}

impl<T> IoContext<T> for std::io::Result<T> {
    fn io(self, what: &str, path: &Path) -> Result<T> {
        self.map_err(|e| Error::io(what, path, e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A file error says the OS's reason once, whether a reader prints the message alone or
    /// the message with its causes (it was printed twice).
    #[test]
    fn an_io_error_says_its_reason_once() {
        let e = std::fs::read_to_string("/nonexistent/iwmsim.toml").io("read", Path::new("/nonexistent/iwmsim.toml")).unwrap_err();
        let mut text = e.to_string();
        let mut cause = std::error::Error::source(&e);
        while let Some(c) = cause {
            text.push_str(&format!(": {c}"));
            cause = c.source();
        }
        assert_eq!(text.matches("No such file").count(), 1, "{text}");
        assert!(text.starts_with("cannot read /nonexistent/iwmsim.toml: "), "{text}");
    }
}
