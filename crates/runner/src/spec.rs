//! A run's settings, resolved once: the config file's sections (and `--set`) over the env's
//! defaults, with the budget, threads and evaluation schedule. A run directory's config.json
//! is exactly [`RunSettings`], so a resumed run reads back what the first one ran with.

use rl_algos::{AlgorithmConfig, PpoConfig, ReinforceConfig, TrpoConfig};
use rl_core::{PolicyGradientConfig, Result, RlError};
use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

use crate::Algorithm;
use crate::catalog::EnvCatalog;
use crate::config::{BaselineConfig, RunConfig};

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
    /// The baseline.
    pub baseline: BaselineConfig,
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
    /// Resolves `config` with `overrides` over it against its env's defaults in `catalog`.
    ///
    /// ```
    /// use rl_runner::{EnvCatalog, Overrides, RunSettings, config::RunConfig};
    /// let config = RunConfig::from_json_str(r#"{"trpo": {"step_size": 0.02}}"#, "inline").unwrap();
    /// let settings = RunSettings::resolve(&EnvCatalog::builtin(), &config, &Overrides::default()).unwrap();
    /// assert_eq!(settings.env.name, "pendulum");
    /// assert_eq!(settings.trpo.step_size, 0.02);
    /// assert_eq!(settings.trpo.common.batch_size, 1000); // the pendulum's preset
    /// ```
    ///
    /// # Errors
    /// An unknown env or option, a bad section or field (named), a zero count.
    pub fn resolve(catalog: &EnvCatalog, config: &RunConfig, overrides: &Overrides) -> Result<Self> {
        let section = config.env();
        let name = overrides
            .env
            .clone()
            .or_else(|| section.name.clone())
            .unwrap_or_else(|| DEFAULT_ENV.to_string());
        let entry = catalog.get(&name)?;
        let options = entry
            .resolve_options(&section.options)
            .map_err(|e| in_source(config, e))?;
        let defaults = entry.defaults(&options)?;
        let positive = |flag: Option<usize>, file: Option<usize>, default: usize, what: &str| {
            match flag.or(file) {
                Some(0) => Err(RlError::InvalidConfig(format!("{what} must be positive"))),
                other => Ok(other.unwrap_or(default)),
            }
        };
        Ok(Self {
            env: EnvChoice { name, options },
            steps: positive(overrides.steps, config.steps()?, DEFAULT_STEPS, "--steps")?,
            threads: positive(
                overrides.threads,
                config.threads()?,
                default_threads(),
                "--threads",
            )?,
            eval_every: positive(
                overrides.eval_every,
                config.eval_every()?,
                DEFAULT_EVAL_EVERY,
                "--eval-every",
            )?,
            eval_episodes: positive(
                overrides.eval_episodes,
                config.eval_episodes()?,
                DEFAULT_EVAL_EPISODES,
                "--eval-episodes",
            )?,
            baseline: config.baseline(defaults.baseline)?,
            trpo: config.trpo(defaults.trpo)?,
            reinforce: config.reinforce(defaults.reinforce)?,
            ppo: config.ppo(defaults.ppo)?,
        })
    }

    /// The env settings `algorithm` runs with (batch, path length, discount, policy).
    pub fn common(&self, algorithm: Algorithm) -> &PolicyGradientConfig {
        match algorithm {
            Algorithm::Trpo => self.trpo.common(),
            Algorithm::Reinforce => self.reinforce.common(),
            Algorithm::Ppo => self.ppo.common(),
        }
    }

    /// As JSON for config.json (pretty).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("settings serialise")
    }

    /// Checks what can be checked before the first step: `algorithm`'s config is valid, its
    /// batch fits the budget, and a batch fits in memory.
    ///
    /// # Errors
    /// Naming the setting and what would fit.
    pub fn check(&self, catalog: &EnvCatalog, algorithm: Algorithm) -> Result<()> {
        match algorithm {
            Algorithm::Trpo => self.trpo.validate()?,
            Algorithm::Reinforce => self.reinforce.validate()?,
            Algorithm::Ppo => self.ppo.validate()?,
        }
        let batch = self.common(algorithm).batch_size;
        if batch > self.steps {
            return Err(RlError::InvalidConfig(format!(
                "{algorithm}.batch_size {batch} is larger than the budget of {} env steps: \
                 give a larger --steps or a smaller batch (--set {algorithm}.batch_size=N)",
                self.steps
            )));
        }
        let (obs, act) = catalog.get(&self.env.name)?.dims(&self.env.options)?;
        let needed = batch as f64 * bytes_per_step(obs, act);
        if let Some(available) = available_memory() {
            if needed > available as f64 {
                return Err(RlError::InvalidConfig(format!(
                    "{algorithm}.batch_size {batch} needs about {:.1} GiB for one batch, more \
                     than the {:.1} GiB of memory available",
                    needed / GIB,
                    available as f64 / GIB
                )));
            }
        }
        Ok(())
    }
}

const GIB: f64 = (1u64 << 30) as f64;

/// A generous estimate of the memory a batch holds per env step: observations, actions,
/// rewards, log-likelihoods, advantages and returns in `f32` and `f64`, in the batch, in
/// tensors and in their gradients.
fn bytes_per_step(obs: usize, act: usize) -> f64 {
    (obs + act + 8) as f64 * 8.0 * 4.0
}

/// The memory available to this process (Linux: `MemAvailable`), if known.
fn available_memory() -> Option<u64> {
    let info = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = info.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// An error from checking the options of `config`'s env section, naming the file.
fn in_source(config: &RunConfig, error: RlError) -> RlError {
    match error {
        RlError::InvalidConfig(msg) if !config.source().is_empty() => {
            RlError::InvalidConfig(format!("{}: {msg}", config.source()))
        }
        other => other,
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
