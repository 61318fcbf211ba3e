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
    /// A saved training state does not fit the part it is restored into (another
    /// architecture, another seed) or is malformed.
    #[error("training state: {0}")]
    State(String),
    /// A checkpoint could not be read or written.
    #[error("checkpoint {path}: {reason}")]
    Checkpoint {
        /// The file.
        path: String,
        /// What went wrong.
        reason: String,
    },
    /// A distributed run's processes failed to cooperate: a rank went silent, died, or runs
    /// another configuration (see the `rl-mpi` crate).
    #[error("distributed sampling: {0}")]
    Distributed(String),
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

/// A [`HostAdam`](crate::optimizer::HostAdam) record that cannot be written, read or fitted
/// to its parameters is a training state that does not fit: [`RlError::State`], with the
/// record error's message.
impl From<rl_kernels::RecordError> for RlError {
    fn from(error: rl_kernels::RecordError) -> Self {
        RlError::State(error.to_string())
    }
}

/// Shorthand for results in this framework.
pub type Result<T, E = RlError> = std::result::Result<T, E>;

/// `Ok` if `ok`, else [`RlError::InvalidConfig`] with `message` (which names the field):
/// the building block of the configs' `validate`.
///
/// ```
/// assert!(rl_core::error::require(1 > 0, "batch_size must be positive").is_ok());
/// assert!(rl_core::error::require(false, "batch_size must be positive").is_err());
/// ```
pub fn require(ok: bool, message: &str) -> Result<()> {
    if ok {
        Ok(())
    } else {
        Err(RlError::InvalidConfig(message.into()))
    }
}

/// Checks the sampling settings every algorithm has.
///
/// # Errors
/// [`RlError::InvalidConfig`] naming the field that is zero.
pub fn require_sampling(batch_size: usize, max_path_length: usize) -> Result<()> {
    require(batch_size > 0, "batch_size must be positive")?;
    require(max_path_length > 0, "max_path_length must be positive")
}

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
