//! The one error type of the framework.

use thiserror::Error;

/// Everything that can go wrong in the framework, each variant naming what was wrong.
///
/// ```
/// use rl_core::RlError;
/// let e = RlError::ActionLength { expected: 1, got: 3 };
/// assert_eq!(e.to_string(), "action has 3 values, the action space has 1");
/// ```
#[derive(Debug, Error)]
pub enum RlError {
    /// An action of the wrong length was passed to an env.
    #[error("action has {got} values, the action space has {expected}")]
    ActionLength {
        /// The action space's dimension.
        expected: usize,
        /// The length received.
        got: usize,
    },
    /// A value that must be finite was NaN or infinite.
    #[error("non-finite value in {what}")]
    NonFinite {
        /// Where it was found, e.g. "rewards of the sampled batch".
        what: String,
    },
    /// A configuration value is out of its valid range.
    #[error("invalid configuration: {0}")]
    InvalidConfig(String),
    /// Dimensions that must agree do not.
    #[error("dimension mismatch: {0}")]
    Dimension(String),
    /// A checkpoint could not be read or written.
    #[error("checkpoint {path}: {reason}")]
    Checkpoint {
        /// The file.
        path: String,
        /// What went wrong.
        reason: String,
    },
    /// An I/O error with the file it concerns.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
}

/// Shorthand for results in this framework.
pub type Result<T, E = RlError> = std::result::Result<T, E>;

/// Returns an error naming `what` if any value is NaN or infinite.
///
/// ```
/// assert!(rl_core::error::ensure_finite([1.0, 2.0], "x").is_ok());
/// assert!(rl_core::error::ensure_finite([f64::NAN], "x").is_err());
/// ```
pub fn ensure_finite<I, T>(values: I, what: &str) -> Result<()>
where
    I: IntoIterator<Item = T>,
    T: Into<f64>,
{
    if values.into_iter().all(|v| v.into().is_finite()) {
        Ok(())
    } else {
        Err(RlError::NonFinite {
            what: what.to_string(),
        })
    }
}
