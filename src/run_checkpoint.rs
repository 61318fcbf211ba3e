//! Run checkpoints: `checkpoint.json` in a run directory, everything `train --resume` needs
//! to continue a run as if it had never stopped.
//!
//! The file is JSON (format [`FORMAT`], version [`VERSION`]):
//!
//! | field | what |
//! |---|---|
//! | `format`, `version` | the tag and the format's version |
//! | `algorithm`, `seed`, `steps` | what `train` was asked for (`steps`: the budget) |
//! | `eval_every`, `eval_episodes` | the evaluation schedule |
//! | `trained_on` | the env: name, action space, model file and its FNV-1a fingerprint |
//! | `training` | the agent's [`TrainingState`]: iteration and step counters, wall time, the algorithm's config, and the state of the policy (parameters, parameter ids, observation filter), the baseline (and its Adam and shuffler), the sampler (its path counter), the optimizer and the algorithm's random generator |
//!
//! The run's settings are the run directory's `config.json` (written once when the run
//! starts); `progress.csv` holds a row per iteration, of which the first
//! `training.iteration` are covered by the checkpoint. It is written atomically (temporary
//! file, `fsync`, rename): a crash leaves the previous checkpoint whole.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::experiment::Algorithm;
use crate::trained_on::TrainedOn;
use rl_algos::TrainingState;
use rl_core::{Result, RlError};

/// The tag that marks a file as a run checkpoint.
pub const FORMAT: &str = "cassie-rl/run-checkpoint";
/// The current version of the format.
pub const VERSION: u32 = 1;

/// A run checkpoint (see the [module docs](self)).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunCheckpoint {
    /// Always [`FORMAT`].
    pub format: String,
    /// Always [`VERSION`].
    pub version: u32,
    /// The algorithm.
    pub algorithm: Algorithm,
    /// The run's seed.
    pub seed: u64,
    /// The env-step budget.
    pub steps: usize,
    /// Evaluate every this many iterations (and at the end).
    pub eval_every: usize,
    /// Episodes per evaluation.
    pub eval_episodes: usize,
    /// The env.
    pub trained_on: TrainedOn,
    /// The agent's state.
    pub training: TrainingState,
}

impl RunCheckpoint {
    /// Writes the file atomically.
    ///
    /// # Errors
    /// [`RlError::Io`] naming the file; the previous file is then intact.
    pub fn save(&self, path: &Path) -> Result<()> {
        let json = serde_json::to_vec(self).map_err(|e| RlError::Checkpoint {
            path: path.display().to_string(),
            reason: format!("cannot serialise the run's state ({e})"),
        })?;
        rl_core::checkpoint::write_atomically(path, &json).map_err(|source| RlError::Io {
            path: path.display().to_string(),
            source,
        })
    }

    /// Reads and checks a run checkpoint.
    ///
    /// ```
    /// let path = std::env::temp_dir().join("doc-not-a-run-checkpoint.json");
    /// std::fs::write(&path, r#"{"format": "something else"}"#).unwrap();
    /// let err = cassie_rl::run_checkpoint::RunCheckpoint::load(&path).unwrap_err().to_string();
    /// assert!(err.contains("doc-not-a-run-checkpoint.json") && err.contains("not a run checkpoint"));
    /// ```
    ///
    /// # Errors
    /// One line naming the file: unreadable, not JSON (e.g. truncated), not a run
    /// checkpoint, another version, or malformed.
    pub fn load(path: &Path) -> Result<Self> {
        let value = rl_core::checkpoint::read_tagged_json(
            path,
            FORMAT,
            "a run checkpoint (a policy file such as policy.json cannot be resumed)",
        )?;
        let bad = |reason: String| RlError::Checkpoint {
            path: path.display().to_string(),
            reason,
        };
        match value.get("version").and_then(serde_json::Value::as_u64) {
            Some(v) if v == u64::from(VERSION) => {}
            other => {
                return Err(bad(format!(
                    "version {} is not supported (this program reads version {VERSION})",
                    other.map_or("(none)".into(), |v| v.to_string())
                )));
            }
        }
        serde_json::from_value(value).map_err(|e| bad(format!("malformed ({e})")))
    }
}
