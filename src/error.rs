//! Error types of the library. Every error a user can cause names the value
//! that was wrong, the range it must lie in and why.

use thiserror::Error;

/// Errors of the braidworm library.
#[derive(Debug, Error)]
pub enum Error {
    /// A numeric input lies outside the domain of a model equation.
    #[error("{name} = {value} is out of range: {allowed} ({reason})")]
    OutOfDomain {
        /// Name of the input, as the user wrote it (`alpha_deg`, `--contraction`).
        name: String,
        /// The offending value, formatted.
        value: String,
        /// The allowed range, e.g. `0 <= c < d`.
        allowed: String,
        /// Why the range exists.
        reason: String,
    },
    /// A scenario file (or one key of it) is invalid.
    #[error("{location}invalid scenario: {key} = {value}: {reason}")]
    InvalidScenario {
        /// `file:line:column: ` or empty.
        location: String,
        /// Dotted key, e.g. `geometry.alpha_deg`.
        key: String,
        /// The offending value, formatted.
        value: String,
        /// Allowed range and reason.
        reason: String,
    },
    /// A scenario file is not valid TOML for the schema (syntax, unknown key,
    /// wrong type), with the toml parser's own message.
    #[error("{location}invalid scenario: {message}")]
    ScenarioSyntax {
        /// `file:line:column: ` or `file: `.
        location: String,
        /// The parser's message (it names the key).
        message: String,
    },
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// A plot could not be drawn.
    #[error("plot {path}: {message}")]
    Plot {
        /// The PNG being drawn.
        path: String,
        /// What went wrong.
        message: String,
    },
}

impl Error {
    /// Shorthand for [`Error::OutOfDomain`].
    pub fn out_of_domain(
        name: impl Into<String>,
        value: impl std::fmt::Display,
        allowed: impl Into<String>,
        reason: impl Into<String>,
    ) -> Self {
        Error::OutOfDomain {
            name: name.into(),
            value: value.to_string(),
            allowed: allowed.into(),
            reason: reason.into(),
        }
    }

    /// True for errors caused by bad user input (CLI exit code 2).
    pub fn is_user_input(&self) -> bool {
        matches!(
            self,
            Error::OutOfDomain { .. }
                | Error::InvalidScenario { .. }
                | Error::ScenarioSyntax { .. }
        )
    }
}

/// Result alias of the library.
pub type Result<T> = std::result::Result<T, Error>;

/// Checks that `value` is finite, naming it otherwise.
pub fn require_finite(name: &str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(Error::out_of_domain(
            name,
            value,
            "a finite number",
            "NaN and infinity have no physical meaning",
        ))
    }
}
