//! An agent's whole training state, for checkpoints that a run resumes from bit for bit.

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::Agent;
use rl_core::Result;
use rl_core::resume::ensure;

/// Everything an agent needs to continue training exactly where it stood: the counters, the
/// algorithm's config (checked on restore) and the [`Resumable`](rl_core::resume::Resumable)
/// state of each part. Restored into an agent built from the same config, the run goes on
/// as if it had never stopped: the same batches, updates and statistics, bit for bit.
///
/// ```
/// use rl_algos::{Agent, ResumableAgent, Trpo, TrpoConfig};
/// use rl_core::PolicyGradientConfig;
/// use rl_envs::Pendulum;
/// let config = TrpoConfig::for_env(PolicyGradientConfig { batch_size: 200, ..Pendulum::preset() });
/// let mut agent = Trpo::new(rl_envs::Pendulum::new, config.clone()).unwrap();
/// agent.train_iteration().unwrap();
/// let saved = agent.training_state().unwrap();
///
/// let mut resumed = Trpo::new(rl_envs::Pendulum::new, config).unwrap();
/// resumed.restore(&saved).unwrap();
/// let (a, b) = (agent.train_iteration().unwrap(), resumed.train_iteration().unwrap());
/// assert_eq!(a.without_times(), b.without_times());
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainingState {
    /// "trpo" or "reinforce".
    pub algorithm: String,
    /// The algorithm's config as JSON (a restore into an agent with another config fails).
    pub config: Value,
    /// Iterations done.
    pub iteration: usize,
    /// Env steps taken.
    pub total_env_steps: usize,
    /// Seconds of training so far (the resumed run's wall clock goes on from here).
    pub wall_time: f64,
    /// The policy's state.
    pub policy: Value,
    /// The baseline's state.
    pub baseline: Value,
    /// The sampler's state (its path counter).
    pub sampler: Value,
    /// The algorithm's optimizer's state (Adam's moments for REINFORCE; none for TRPO).
    pub optimizer: Value,
    /// The algorithm's own random generators (TRPO's Fisher subsampling).
    pub rng: Value,
}

impl TrainingState {
    /// `Ok` if this state was saved by `algorithm` with `config`.
    ///
    /// # Errors
    /// [`rl_core::RlError::State`] naming the first field that differs.
    pub fn ensure_matches(&self, algorithm: &str, config: &Value) -> Result<()> {
        ensure(self.algorithm == algorithm, || {
            format!("saved by {}, restored into {algorithm}", self.algorithm)
        })?;
        ensure(&self.config == config, || {
            format!(
                "saved with another {algorithm} config: {}",
                first_difference(&self.config, config, algorithm)
            )
        })
    }
}

/// The path and the two values of the first leaf where `saved` and `current` differ.
fn first_difference(saved: &Value, current: &Value, path: &str) -> String {
    match (saved, current) {
        (Value::Object(a), Value::Object(b)) => {
            for (key, value) in a {
                match b.get(key) {
                    Some(other) if other == value => {}
                    Some(other) => return first_difference(value, other, &format!("{path}.{key}")),
                    None => return format!("{path}.{key} is not in this run's config"),
                }
            }
            match b.keys().find(|k| !a.contains_key(*k)) {
                Some(key) => format!("{path}.{key} is not in the saved config"),
                None => format!("{path} differs"),
            }
        }
        _ => format!("{path} was {saved}, is {current}"),
    }
}

/// An [`Agent`] whose parts are all [`Resumable`](rl_core::resume::Resumable): it can save
/// its [`TrainingState`] and be restored from one. Implemented by [`Trpo`](crate::Trpo) and
/// [`Reinforce`](crate::Reinforce) whenever their policy, baseline, sampler and optimizer are.
pub trait ResumableAgent: Agent {
    /// The state to save.
    ///
    /// # Errors
    /// If a part's state cannot be serialised.
    fn training_state(&self) -> Result<TrainingState>;

    /// Continues from `state`, saved by an agent with the same algorithm and config.
    ///
    /// # Errors
    /// [`rl_core::RlError::State`] if the state was saved by another algorithm or config
    /// (the agent is then unchanged), or a part's state does not fit (the policy and counters
    /// are then unchanged, other parts may not be: build a fresh agent).
    fn restore(&mut self, state: &TrainingState) -> Result<()>;
}
