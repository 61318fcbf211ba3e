//! Resolving a config into [`RunSettings`] against its env in a catalog, and the checks that
//! can be made before the first step.

use std::collections::BTreeMap;

use rl_core::{Result, RlError};

use crate::Algorithm;
use crate::catalog::{EnvCatalog, EnvDefaults};
use crate::config::{BaselineConfig, RunConfig};
use crate::spec::{
    DEFAULT_ENV, DEFAULT_EVAL_EPISODES, DEFAULT_EVAL_EVERY, DEFAULT_STEPS, EnvChoice, Overrides,
    RunSettings, default_threads,
};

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
    pub fn resolve(
        catalog: &EnvCatalog,
        config: &RunConfig,
        overrides: &Overrides,
    ) -> Result<Self> {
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
        let positive =
            |flag: Option<usize>, file: Option<usize>, default: usize, what: &str| match flag
                .or(file)
            {
                Some(0) => Err(RlError::InvalidConfig(format!("{what} must be positive"))),
                other => Ok(other.unwrap_or(default)),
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
            baseline: config.baseline(defaults.baseline.clone())?,
            algorithm_baselines: algorithm_baselines(config, &defaults)?,
            trpo: config.trpo(defaults.trpo)?,
            reinforce: config.reinforce(defaults.reinforce)?,
            ppo: config.ppo(defaults.ppo)?,
        })
    }

    /// Checks what can be checked before the first step: `algorithm`'s config is valid, its
    /// batch fits the budget, and a batch fits in memory.
    ///
    /// # Errors
    /// Naming the setting and what would fit.
    pub fn check(&self, catalog: &EnvCatalog, algorithm: Algorithm) -> Result<()> {
        self.check_sizes(algorithm)?;
        let (obs, act) = catalog.get(&self.env.name)?.dims(&self.env.options)?;
        self.check_memory(algorithm, obs, act)
    }

    /// The checks of [`check`](Self::check) that need no env: counts, `algorithm`'s config,
    /// its batch against the budget.
    pub(crate) fn check_sizes(&self, algorithm: Algorithm) -> Result<()> {
        rl_core::error::require(self.eval_every > 0, "eval_every must be positive")?;
        rl_core::error::require(self.eval_episodes > 0, "eval_episodes must be positive")?;
        rl_core::error::require(self.threads > 0, "threads must be positive")?;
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
        Ok(())
    }

    /// Whether a batch of `algorithm` fits in memory on an env of `obs` observations and
    /// `act` actions.
    pub(crate) fn check_memory(&self, algorithm: Algorithm, obs: usize, act: usize) -> Result<()> {
        let batch = self.common(algorithm).batch_size;
        let needed = batch as f64 * bytes_per_step(obs, act);
        if let Some(available) = available_memory()
            && needed > available as f64
        {
            return Err(RlError::InvalidConfig(format!(
                "{algorithm}.batch_size {batch} needs about {:.1} GiB for one batch, more \
                 than the {:.1} GiB of memory available",
                needed / GIB,
                available as f64 / GIB
            )));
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

/// The baselines of the algorithms that have their own: in the env's preset or the file's
/// algorithm section (`ppo.baseline`), each over the shared one.
fn algorithm_baselines(
    config: &RunConfig,
    defaults: &EnvDefaults,
) -> Result<BTreeMap<Algorithm, BaselineConfig>> {
    let mut own = BTreeMap::new();
    for algorithm in Algorithm::ALL {
        let preset = defaults.algorithm_baselines.get(&algorithm);
        let in_file = config.has_algorithm_baseline(algorithm.name());
        if preset.is_some() || in_file {
            let default = preset.unwrap_or(&defaults.baseline).clone();
            own.insert(
                algorithm,
                config.algorithm_baseline(algorithm.name(), default)?,
            );
        }
    }
    Ok(own)
}
