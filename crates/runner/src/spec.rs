//! A run's settings: the config file's sections (and `--set`) over the env's defaults, with
//! the budget, threads and evaluation schedule, resolved once ([`RunSettings::resolve`], in
//! `resolve.rs`). A run directory's config.json is exactly [`RunSettings`], so a resumed run
//! reads back what the first one ran with.

use std::collections::BTreeMap;

use rl_algos::{AlgorithmConfig, PpoConfig, ReinforceConfig, TrpoConfig};
use rl_core::PolicyGradientConfig;
use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

use crate::Algorithm;
use crate::config::BaselineConfig;

/// The env a config names when it names none.
pub const DEFAULT_ENV: &str = "pendulum";
/// The env-step budget when neither the command line nor the config gives one.
pub const DEFAULT_STEPS: usize = 100_000;
/// Evaluate every this many iterations, unless told otherwise.
pub const DEFAULT_EVAL_EVERY: usize = 10;
/// Episodes per evaluation, unless told otherwise.
pub const DEFAULT_EVAL_EPISODES: usize = 10;

/// The env of a run: its catalog name and its resolved options.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EnvChoice {
    /// The name in the catalog.
    pub name: String,
    /// Its options, checked, with defaults filled in and files absolute.
    #[serde(flatten)]
    pub options: Map<String, Value>,
}

/// Everything a run is set up with (config.json of a run directory).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSettings {
    /// The env.
    pub env: EnvChoice,
    /// The env-step budget.
    pub steps: usize,
    /// Sampler threads (any number gives the same run, bit for bit).
    pub threads: usize,
    /// Evaluate every this many iterations (and at the end).
    pub eval_every: usize,
    /// Episodes per evaluation.
    pub eval_episodes: usize,
    /// The baseline (value function) of every algorithm not in `algorithm_baselines`.
    pub baseline: BaselineConfig,
    /// The algorithms with a baseline of their own (an env's preset, or a `ppo.baseline`
    /// section), and theirs; [`RunSettings::baseline_of`] picks.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub algorithm_baselines: BTreeMap<Algorithm, BaselineConfig>,
    /// TRPO's settings.
    pub trpo: TrpoConfig,
    /// REINFORCE's settings.
    pub reinforce: ReinforceConfig,
    /// PPO's settings.
    pub ppo: PpoConfig,
}

/// What the command line says over the config file (each `None`: the file's, else the
/// default).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Overrides {
    /// The env's name.
    pub env: Option<String>,
    /// The budget.
    pub steps: Option<usize>,
    /// Sampler threads.
    pub threads: Option<usize>,
    /// Evaluation cadence in iterations.
    pub eval_every: Option<usize>,
    /// Episodes per evaluation.
    pub eval_episodes: Option<usize>,
}

impl RunSettings {
    /// The env settings `algorithm` runs with (batch, path length, discount, policy).
    pub fn common(&self, algorithm: Algorithm) -> &PolicyGradientConfig {
        match algorithm {
            Algorithm::Trpo => self.trpo.common(),
            Algorithm::Reinforce => self.reinforce.common(),
            Algorithm::Ppo => self.ppo.common(),
        }
    }

    /// The baseline `algorithm` runs with: its own, else the shared one.
    pub fn baseline_of(&self, algorithm: Algorithm) -> &BaselineConfig {
        self.algorithm_baselines
            .get(&algorithm)
            .unwrap_or(&self.baseline)
    }

    /// As JSON for config.json (pretty).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("settings serialise")
    }
}

/// The sampler threads to use when neither the command line nor the config says: one per
/// core the process may use.
pub fn default_threads() -> usize {
    std::thread::available_parallelism().map_or(1, usize::from)
}

/// How one training run is set up.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSpec {
    /// The algorithm.
    pub algorithm: Algorithm,
    /// The seed.
    pub seed: u64,
    /// Everything else.
    pub settings: RunSettings,
    /// Checkpoint every this many iterations (0: only at the end and when stopped).
    pub checkpoint_every: usize,
}

impl RunSpec {
    /// The seed of the first evaluation episode's reset: apart from training's resets (which
    /// the sampler seeds from `seed`), and apart between runs of neighbouring seeds.
    pub fn evaluation_seed(&self) -> u64 {
        1_000_000 + self.seed * 1000
    }
}
