//! Policy checkpoints: JSON files written atomically.

use serde::{Deserialize, Serialize};
use std::path::Path;

use crate::normalizer::ObservationNormalizer;
use crate::policy::{GaussianMlpConfig, GaussianMlpPolicy, Policy};
use crate::{Result, RlError};

/// The tag that marks a file as one of ours.
pub const FORMAT: &str = "cassie-rl/gaussian-mlp-policy";
/// The current format version. Version 2 added `observation_normalizer`, version 3 `env`;
/// older files (which have neither) still load.
pub const VERSION: u32 = 3;

/// A saved [`GaussianMlpPolicy`] with where training stood.
///
/// ```
/// use rl_core::checkpoint::PolicyCheckpoint;
/// use rl_core::{GaussianMlpConfig, GaussianMlpPolicy, Policy};
/// let device = rl_core::tensor::cpu_device();
/// let policy = GaussianMlpPolicy::new(3, 1, &GaussianMlpConfig::default(), 7, &device).unwrap();
/// let path = std::env::temp_dir().join("doc-checkpoint.json");
/// PolicyCheckpoint::new("trpo", &policy, 3, 600).save(&path).unwrap();
/// let restored = PolicyCheckpoint::load(&path).unwrap().policy(&device).unwrap();
/// assert_eq!(restored.flat_params(), policy.flat_params());
/// assert!(PolicyCheckpoint::load("no/such/file.json").is_err());
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PolicyCheckpoint {
    /// Always [`FORMAT`].
    pub format: String,
    /// Always [`VERSION`] for files this version writes.
    pub version: u32,
    /// The algorithm that trained it ("trpo", "reinforce").
    pub algorithm: String,
    /// Observation length.
    pub observation_dim: usize,
    /// Action length.
    pub action_dim: usize,
    /// The network's configuration.
    pub policy_config: GaussianMlpConfig,
    /// Flat parameters (see [`crate::flat`]).
    pub parameters: Vec<f64>,
    /// The policy's observation filter, when its config normalises observations.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub observation_normalizer: Option<ObservationNormalizer>,
    /// The env it was trained on, as the program that trained it describes it (the CLI: name,
    /// action space, model file and a hash of the model's bytes), so that it can be evaluated
    /// without naming the env again. Absent in files saved by the library alone.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub env: Option<serde_json::Value>,
    /// Iterations trained.
    pub iteration: usize,
    /// Env steps trained.
    pub total_env_steps: usize,
}

impl PolicyCheckpoint {
    /// A checkpoint of `policy`.
    pub fn new(
        algorithm: &str,
        policy: &GaussianMlpPolicy,
        iteration: usize,
        total_env_steps: usize,
    ) -> Self {
        Self {
            format: FORMAT.into(),
            version: VERSION,
            algorithm: algorithm.into(),
            observation_dim: policy.observation_dim(),
            action_dim: policy.action_dim(),
            policy_config: policy.config().clone(),
            parameters: policy.flat_params(),
            observation_normalizer: policy.normalizer().cloned(),
            env: None,
            iteration,
            total_env_steps,
        }
    }

    /// Writes the file with [`write_atomically`]: a crash never leaves a half-written
    /// checkpoint, and an existing one stays intact until replaced.
    ///
    /// # Errors
    /// [`RlError::Io`] naming the file.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = path.as_ref();
        let io = |source| RlError::Io {
            path: path.display().to_string(),
            source,
        };
        let json = serde_json::to_vec_pretty(self).expect("a checkpoint serialises");
        write_atomically(path, &json).map_err(io)
    }

    /// Reads and checks a checkpoint.
    ///
    /// # Errors
    /// [`RlError::Io`] if unreadable; [`RlError::Checkpoint`] if it is not JSON, not one of
    /// ours, of another version, or inconsistent (parameter count, non-finite values).
    pub fn load(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let value = read_tagged_json(path, FORMAT, "a policy checkpoint")?;
        let bad = |reason: String| RlError::Checkpoint {
            path: path.display().to_string(),
            reason,
        };
        let checkpoint: Self =
            serde_json::from_value(value).map_err(|e| bad(format!("malformed ({e})")))?;
        if !(1..=VERSION).contains(&checkpoint.version) {
            return Err(bad(format!(
                "version {} is not supported (expected 1 to {VERSION})",
                checkpoint.version
            )));
        }
        checkpoint
            .policy_config
            .validate()
            .map_err(|e| bad(e.to_string()))?;
        if checkpoint.parameters.iter().any(|p| !p.is_finite()) {
            return Err(bad("parameters hold NaN or infinity".into()));
        }
        match (
            &checkpoint.observation_normalizer,
            checkpoint.policy_config.normalize_observations,
        ) {
            (Some(n), true) => n
                .validate(checkpoint.observation_dim)
                .map_err(|e| bad(e.to_string()))?,
            (None, false) => {}
            (None, true) => {
                return Err(bad(
                    "the policy normalises observations but the file has no observation_normalizer"
                        .into(),
                ));
            }
            (Some(_), false) => {
                return Err(bad(
                    "an observation_normalizer for a policy that does not normalise".into(),
                ));
            }
        }
        Ok(checkpoint)
    }

    /// The policy, on `device`.
    ///
    /// # Errors
    /// If the parameter count does not match the architecture.
    pub fn policy(&self, device: &burn::prelude::Device) -> Result<GaussianMlpPolicy> {
        let policy = GaussianMlpPolicy::new(
            self.observation_dim,
            self.action_dim,
            &self.policy_config,
            0,
            device,
        )?;
        let expected = policy.flat_params().len();
        if self.parameters.len() != expected {
            return Err(RlError::Checkpoint {
                path: String::new(),
                reason: format!(
                    "{} parameters for an architecture with {expected}",
                    self.parameters.len()
                ),
            });
        }
        let mut policy = policy.with_flat_params(&self.parameters)?;
        if let Some(n) = &self.observation_normalizer {
            policy.set_normalizer(n.clone())?;
        }
        Ok(policy)
    }
}

/// The JSON object in the file at `path`, if its `format` field is `format` (a file of
/// ours, `kind` saying which in the error); every error names the file.
///
/// ```
/// let path = std::env::temp_dir().join("doc-read-tagged.json");
/// std::fs::write(&path, r#"{"format": "x", "a": 1}"#).unwrap();
/// assert_eq!(rl_core::checkpoint::read_tagged_json(&path, "x", "an x").unwrap()["a"], 1);
/// let err = rl_core::checkpoint::read_tagged_json(&path, "y", "a y").unwrap_err().to_string();
/// assert!(err.contains("doc-read-tagged.json") && err.contains("not a y"));
/// ```
///
/// # Errors
/// [`RlError::Io`] if unreadable; [`RlError::Checkpoint`] if it is not JSON (truncated or
/// corrupt) or has another `format`.
pub fn read_tagged_json(path: &Path, format: &str, kind: &str) -> Result<serde_json::Value> {
    let name = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| RlError::Io {
        path: name.clone(),
        source,
    })?;
    let bad = |reason: String| RlError::Checkpoint {
        path: name.clone(),
        reason,
    };
    let value: serde_json::Value = serde_json::from_slice(&bytes)
        .map_err(|e| bad(format!("not valid JSON, truncated or corrupt? ({e})")))?;
    if value.get("format").and_then(|f| f.as_str()) != Some(format) {
        return Err(bad(format!("not {kind} (expected format \"{format}\")")));
    }
    Ok(value)
}

/// A policy the agents can save: how it is written to a checkpoint file, with the algorithm
/// that trained it and where training stood. [`GaussianMlpPolicy`] writes a
/// [`PolicyCheckpoint`]; a policy of your own picks its own format (write it atomically, as
/// [`PolicyCheckpoint::save`] does).
pub trait SavePolicy: Policy {
    /// Writes the policy to `path`.
    ///
    /// # Errors
    /// On I/O errors (an existing file is then left as it was).
    fn save_checkpoint(
        &self,
        algorithm: &str,
        iteration: usize,
        total_env_steps: usize,
        path: &Path,
    ) -> Result<()>;
}

impl SavePolicy for GaussianMlpPolicy {
    fn save_checkpoint(
        &self,
        algorithm: &str,
        iteration: usize,
        total_env_steps: usize,
        path: &Path,
    ) -> Result<()> {
        PolicyCheckpoint::new(algorithm, self, iteration, total_env_steps).save(path)
    }
}

/// Writes `bytes` to `path` so that `path` holds either its old contents or all of the new
/// ones, whatever happens (crash, power loss, a full disk): a temporary file beside it,
/// written and flushed to disk (`fsync`), renamed over `path`, then the folder flushed so
/// the rename itself is durable.
///
/// ```
/// let path = std::env::temp_dir().join("doc-write-atomically.txt");
/// rl_core::checkpoint::write_atomically(&path, b"all or nothing").unwrap();
/// assert_eq!(std::fs::read(&path).unwrap(), b"all or nothing");
/// ```
///
/// # Errors
/// Any I/O error; `path` is then unchanged (a stale temporary file may remain).
pub fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    use std::io::Write;
    use std::sync::atomic::{AtomicU64, Ordering};
    // A temporary name of this process's and this write's own: two processes (two `suite`s
    // on one directory) or threads writing the same file must not rename each other's file.
    static WRITES: AtomicU64 = AtomicU64::new(0);
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(format!(
        ".{}-{}.tmp",
        std::process::id(),
        WRITES.fetch_add(1, Ordering::Relaxed)
    ));
    let tmp = path.with_file_name(name);
    {
        let mut file = std::fs::File::create(&tmp)?;
        file.write_all(bytes)?;
        file.sync_all()?;
    }
    std::fs::rename(&tmp, path)?;
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty());
    if let Ok(dir) = std::fs::File::open(dir.unwrap_or(Path::new("."))) {
        // Not every platform can flush a folder; the file itself is already on disk.
        let _ = dir.sync_all();
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::write_atomically;

    /// Writers of one file at the same time (two `suite`s recording their command in one
    /// directory) each succeed, and the file ends as one of their whole contents.
    #[test]
    fn simultaneous_atomic_writes_of_one_file_all_succeed() {
        let path = std::env::temp_dir().join(format!("rl-core-atomic-{}.txt", std::process::id()));
        let writers: Vec<_> = (0..8)
            .map(|w| {
                let path = path.clone();
                std::thread::spawn(move || {
                    for _ in 0..50 {
                        write_atomically(&path, format!("writer {w}").as_bytes()).unwrap();
                    }
                })
            })
            .collect();
        for w in writers {
            w.join().expect("every write succeeds");
        }
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(
            text.starts_with("writer ") && text.len() == "writer 0".len(),
            "{text}"
        );
        std::fs::remove_file(&path).unwrap();
    }
}
