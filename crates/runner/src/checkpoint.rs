//! Run checkpoints: `checkpoint.json` in a run directory, everything `train --resume` needs
//! besides the run's settings (config.json) to continue a run as if it had never stopped.
//!
//! The file is JSON (format [`FORMAT`], version [`VERSION`]):
//!
//! | field | what |
//! |---|---|
//! | `format`, `version` | the tag and the format's version |
//! | `algorithm`, `seed`, `steps` | what `train` was asked for (`steps`: the budget) |
//! | `trained_on` | the env: name, options and the FNV-1a fingerprint of the files they name |
//! | `training` | the agent's [`TrainingState`]: iteration and step counters, wall time, the algorithm's config, and the state of the policy (parameters, parameter ids, observation filter), the baseline (and its Adam and shuffler), the sampler (its path counter), the optimizer and the algorithm's random generator |
//!
//! The run's settings are the run directory's `config.json` ([`crate::RunSettings`]);
//! `progress.csv` holds a row per iteration, of which the first `training.iteration` are
//! covered by the checkpoint. It is written atomically (temporary file, `fsync`, rename): a
//! crash leaves the previous checkpoint whole.

use std::path::Path;

use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

use crate::Algorithm;
use crate::catalog::EnvCatalog;
pub use crate::fingerprint::fnv1a;
use crate::spec::EnvChoice;
use rl_algos::TrainingState;
use rl_core::{Result, RlError};

/// The tag that marks a file as a run checkpoint.
pub const FORMAT: &str = "cassie-rl/run-checkpoint";
/// The current version of the format (2: the env as catalog name and options, the
/// evaluation schedule in config.json).
pub const VERSION: u32 = 2;

/// Whether the file at `path` is a run checkpoint (its `format` tag), not a policy file:
/// false for anything unreadable, so that the caller's own loading reports that.
pub fn is_run_checkpoint(path: &Path) -> bool {
    rl_core::checkpoint::read_tagged_json(path, FORMAT, "a run checkpoint").is_ok()
}

/// Which env a policy or a run was trained on: enough to evaluate a policy or resume a run
/// without naming the env again, and to notice a file that changed since.
///
/// ```
/// use rl_runner::{EnvCatalog, checkpoint::TrainedOn, spec::EnvChoice};
/// let pendulum = EnvChoice { name: "pendulum".into(), options: Default::default() };
/// let t = TrainedOn::of(&EnvCatalog::builtin(), &pendulum).unwrap();
/// assert_eq!(serde_json::to_string(&t).unwrap(), r#"{"name":"pendulum"}"#);
/// assert!(!t.files_changed(&EnvCatalog::builtin()));
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainedOn {
    /// The env and its options.
    #[serde(flatten)]
    pub env: EnvChoice,
    /// FNV-1a (64 bit) of the bytes of the files the options name, to notice a file
    /// changed since.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub files_fnv1a: Option<String>,
}

impl TrainedOn {
    /// The identity of `env` (its files read now).
    ///
    /// # Errors
    /// An unknown env; a file that cannot be read.
    pub fn of(catalog: &EnvCatalog, env: &EnvChoice) -> Result<Self> {
        Ok(Self {
            env: env.clone(),
            files_fnv1a: catalog.get(&env.name)?.fingerprint(&env.options)?,
        })
    }

    /// Whether the files the options name now hold other bytes than when this was recorded
    /// (a file that cannot be read counts as unchanged: opening it will say what is wrong).
    pub fn files_changed(&self, catalog: &EnvCatalog) -> bool {
        let now = catalog
            .get(&self.env.name)
            .and_then(|e| e.fingerprint(&self.env.options));
        matches!(now, Ok(now) if now != self.files_fnv1a)
    }
}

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
    /// The env.
    pub trained_on: TrainedOn,
    /// The agent's state.
    pub training: TrainingState,
}

impl RunCheckpoint {
    /// The checkpoint of `algorithm`'s run on `seed` with a budget of `steps` env steps, on
    /// the env `trained_on`, at `training` (this version's format tag).
    pub fn new(
        algorithm: Algorithm,
        seed: u64,
        steps: usize,
        trained_on: TrainedOn,
        training: TrainingState,
    ) -> Self {
        Self {
            format: FORMAT.into(),
            version: VERSION,
            algorithm,
            seed,
            steps,
            trained_on,
            training,
        }
    }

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
    /// let err = rl_runner::checkpoint::RunCheckpoint::load(&path).unwrap_err().to_string();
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
        match value.get("version").and_then(Value::as_u64) {
            Some(v) if v == u64::from(VERSION) => {}
            other => {
                return Err(bad(format!(
                    "run checkpoint format version {} is not supported (this program reads \
                     version {VERSION}; a run started by an older cassie-rl resumes with that \
                     version)",
                    other.map_or("(none)".into(), |v| v.to_string())
                )));
            }
        }
        serde_json::from_value(value).map_err(|e| bad(format!("malformed ({e})")))
    }
}

/// The env recorded in a policy checkpoint's `env` field, if it is one this version reads.
pub fn trained_on_of_policy(env: Option<&Value>) -> Option<TrainedOn> {
    let value = env?.clone();
    serde_json::from_value::<TrainedOn>(value)
        .ok()
        .filter(|t| !t.env.name.is_empty())
}

/// The options as a one-line description (`action_space=operational-space`), empty for none.
pub fn describe_options(options: &Map<String, Value>) -> String {
    options
        .iter()
        .map(|(k, v)| match v {
            Value::String(s) => format!("{k}={s}"),
            other => format!("{k}={other}"),
        })
        .collect::<Vec<_>>()
        .join(", ")
}
