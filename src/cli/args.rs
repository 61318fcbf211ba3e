//! Flags shared by several commands, and turning them into run settings.

use std::path::{Path, PathBuf};

use clap::Args;
use rl_core::{Result, RlError};
use rl_runner::EnvCatalog;
use rl_runner::checkpoint::TrainedOn;
use rl_runner::config::RunConfig;
use rl_runner::evaluation::Perturbation;
/// The loader every command that reads a policy uses (policy.json or a run's checkpoint.json).
pub use rl_runner::run_dir::load_policy;
use rl_runner::spec::EnvChoice;

/// The main job's preset: what `train` runs when neither `--config` nor `--env` is given,
/// built into the binary with the preset it extends.
const DEFAULT_CONFIG: [(&str, &str); 2] = [
    (
        "cassie-operational-space-tuned.json",
        include_str!("../../configs/cassie-operational-space-tuned.json"),
    ),
    (
        "cassie-operational-space-study.json",
        include_str!("../../configs/cassie-operational-space-study.json"),
    ),
];

/// `--threads` of the commands that evaluate a saved policy (`evaluate`, `robustness`,
/// `sweep`).
#[derive(Args, Clone, Copy, Debug, Default)]
pub struct EvalThreadsArgs {
    /// Episodes run side by side, one env per thread [default: one per core]; any number
    /// gives the same numbers.
    #[arg(long, value_parser = positive, allow_negative_numbers = true)]
    pub threads: Option<u64>,
}

impl EvalThreadsArgs {
    /// The threads: the flag's, or one per core.
    pub fn get(self) -> usize {
        threads_or_cores(self.threads)
    }
}

/// Which env: flags win over the config file's `env` section, which wins over the defaults.
#[derive(Args, Clone, Debug, Default)]
pub struct EnvArgs {
    /// The env, by its catalog name (`cassie-rl envs` lists them) [default: the config's;
    /// `train` without --config runs the main job's preset on cassie-stand, `compare` the
    /// pendulum].
    #[arg(long)]
    pub env: Option<String>,
    /// Shorthand for `--set env.action_space=VALUE` (cassie-stand: torque or
    /// operational-space).
    #[arg(long)]
    pub action_space: Option<String>,
    /// Shorthand for `--set env.model=FILE`: a model file for envs that take one
    /// (cassie-stand: a Cassie MJCF, free-floating like MuJoCo Menagerie's cassie.xml, or
    /// planar); stored absolute with a fingerprint.
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Shorthand for `--set env.command=M/S` (cassie-walk: walk at this speed in every
    /// episode, e.g. to evaluate at 0.5 and 1.0 m/s).
    #[arg(long, allow_negative_numbers = true)]
    pub command: Option<f64>,
}

impl EnvArgs {
    /// `--set`'s items over the config with these flags: `--env` first (it drops the
    /// options of another env the config named, not the `--set env.*` items given with it),
    /// then the items in order, then the shorthands.
    ///
    /// # Errors
    /// As [`apply_sets`] and [`RunConfig::set`].
    pub fn apply_with_sets(&self, config: &mut RunConfig, sets: &[String]) -> Result<()> {
        if let Some(name) = &self.env {
            config.set_env_name(name);
        }
        apply_sets(config, sets)?;
        self.apply_shorthands(config)
    }

    /// Applies the flags to `config`'s env section: `--env` replaces the env (and drops the
    /// options of another one), the shorthands set options.
    ///
    /// # Errors
    /// As [`RunConfig::set`].
    pub fn apply(&self, config: &mut RunConfig) -> Result<()> {
        if let Some(name) = &self.env {
            config.set_env_name(name);
        }
        self.apply_shorthands(config)
    }

    /// The shorthands (`--action-space`, `--command`, `--model`) as env options.
    fn apply_shorthands(&self, config: &mut RunConfig) -> Result<()> {
        if let Some(space) = &self.action_space {
            config.set("env.action_space", space)?;
        }
        if let Some(speed) = self.command {
            config.set("env.command", &speed.to_string())?;
        }
        if let Some(model) = &self.model {
            let text = serde_json::to_string(model).expect("a path serialises");
            config.set("env.model", &text)?;
        }
        Ok(())
    }

    /// The env a saved policy is evaluated on: what it was trained on (if it says), with
    /// these flags over it.
    ///
    /// # Errors
    /// An unknown env or option.
    pub fn over(&self, catalog: &EnvCatalog, trained_on: Option<&TrainedOn>) -> Result<EnvChoice> {
        let mut config = RunConfig::default();
        if let Some(t) = trained_on {
            config.set_env_name(&t.env.name);
            for (key, value) in &t.env.options {
                config.set(&format!("env.{key}"), &value.to_string())?;
            }
        }
        self.apply(&mut config)?;
        let name = config
            .env()
            .name
            .clone()
            .unwrap_or_else(|| rl_runner::spec::DEFAULT_ENV.to_string());
        let options = catalog.get(&name)?.resolve_options(&config.env().options)?;
        Ok(EnvChoice { name, options })
    }
}

/// `--push-step`'s default: `robustness`' push time, a second into the episode.
const DEFAULT_PUSH_STEP: usize = 200;

/// Harder starts for `evaluate` and `render` (envs with perturbations, e.g. cassie-stand).
#[derive(Args, Clone, Debug)]
pub struct PerturbationArgs {
    /// Reset noise as a multiple of the task's default.
    #[arg(long, default_value_t = 1.0)]
    pub reset_noise_scale: f64,
    /// Push with this impulse (N s; negative: backwards).
    #[arg(long, allow_negative_numbers = true)]
    pub push_impulse: Option<f64>,
    /// The control step of the push.
    #[arg(long, default_value_t = DEFAULT_PUSH_STEP)]
    pub push_step: usize,
}

impl PerturbationArgs {
    /// No perturbation: the task's own reset noise, no push.
    pub fn none() -> Self {
        Self {
            reset_noise_scale: 1.0,
            push_impulse: None,
            push_step: DEFAULT_PUSH_STEP,
        }
    }

    /// The perturbation.
    pub fn get(&self) -> Perturbation {
        Perturbation {
            reset_noise_scale: self.reset_noise_scale,
            push: self.push_impulse.map(|i| (self.push_step, i)),
        }
    }
}

/// The config of `--config FILE`; without one, none (the env's defaults), or the built-in
/// main-job preset when `builtin` is set.
///
/// # Errors
/// As [`RunConfig::load`].
pub fn load_config(path: Option<&Path>, builtin: bool) -> Result<RunConfig> {
    match path {
        Some(path) => RunConfig::load(path),
        None if builtin => {
            RunConfig::from_embedded(&DEFAULT_CONFIG, "cassie-operational-space-tuned.json")
        }
        None => Ok(RunConfig::default()),
    }
}

/// Applies every `--set KEY=VALUE` to the config, in order.
///
/// # Errors
/// A malformed item, or as [`RunConfig::set`].
pub fn apply_sets(config: &mut RunConfig, sets: &[String]) -> Result<()> {
    for item in sets {
        let (key, value) = item.split_once('=').ok_or_else(|| {
            RlError::InvalidConfig(format!(
                "--set {item}: expected KEY=VALUE, e.g. trpo.step_size=0.01"
            ))
        })?;
        config.set(key.trim(), value.trim())?;
    }
    Ok(())
}

/// The program's command line, as command.txt records it.
pub fn command_line() -> Vec<String> {
    std::env::args().collect()
}

/// `runs/<name>-<unix time>`.
pub fn default_dir(name: &str) -> PathBuf {
    let time = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    PathBuf::from("runs").join(format!("{name}-{time}"))
}

/// A count that must be positive, with a message naming the value.
pub fn positive(text: &str) -> Result<u64, String> {
    match text.parse::<i128>() {
        Ok(n) if n > 0 => u64::try_from(n).map_err(|_| format!("{text} is too large")),
        Ok(_) => Err(format!("must be positive, not {text}")),
        Err(_) => Err(format!("must be a positive integer, not {text:?}")),
    }
}

/// A flag's count as a `usize` (saturating on a 32-bit host).
pub fn to_usize(v: Option<u64>) -> Option<usize> {
    v.map(|v| usize::try_from(v).unwrap_or(usize::MAX))
}

/// A `--threads` flag's count, or one thread per core without it.
pub fn threads_or_cores(flag: Option<u64>) -> usize {
    to_usize(flag).unwrap_or_else(rl_runner::spec::default_threads)
}
