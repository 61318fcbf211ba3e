//! The envs the runner knows: each one implements [`CatalogEnv`] in its own file (its name,
//! options, presets, factory, evaluation metrics and, optionally, a renderer) and is
//! registered once in an [`EnvCatalog`]. The runner, progress.csv and the CLI know no env by
//! name: they ask the catalog.
//!
//! Adding an env is its file and one [`EnvCatalog::register`] call:
//!
//! ```
//! use rl_runner::catalog::{CatalogEnv, EnvCatalog, EnvDefaults, Factory};
//! use rl_runner::NoOptions;
//!
//! /// Pendulum-v1 again, under another name.
//! struct MyPendulum;
//!
//! impl CatalogEnv for MyPendulum {
//!     type Options = NoOptions;
//!     type Env = rl_envs::Pendulum;
//!     fn name(&self) -> &'static str { "my-pendulum" }
//!     fn about(&self) -> &'static str { "Pendulum-v1 registered by a user" }
//!     fn defaults(&self, _: &NoOptions) -> EnvDefaults {
//!         EnvDefaults::for_env(rl_envs::Pendulum::preset())
//!     }
//!     fn factory(&self, _: &NoOptions) -> rl_core::Result<Factory<rl_envs::Pendulum>> {
//!         Ok(Factory::new(rl_envs::Pendulum::new))
//!     }
//! }
//!
//! let mut catalog = EnvCatalog::builtin();
//! catalog.register(MyPendulum).unwrap();
//! assert!(catalog.get("my-pendulum").is_ok());
//! let unknown = catalog.get("hopper").err().unwrap().to_string();
//! assert!(unknown.contains("my-pendulum"), "{unknown}");
//! ```

mod cassie;
mod entry;
mod pendulum;
mod point_mass;

use std::sync::Arc;

use rl_algos::{PpoConfig, ReinforceConfig, TrpoConfig};
use rl_core::{Env, PolicyGradientConfig, Result, RlError};
use serde::{Serialize, de::DeserializeOwned};

pub use cassie::{CassieStandEnv, CassieStandOptions};
pub use entry::EnvEntry;
pub(crate) use entry::ensure_policy_fits;
pub use pendulum::PendulumEnv;
pub use point_mass::PointMassEnv;

use crate::config::BaselineConfig;
use crate::evaluation::{EvalSummary, Perturbation};
use crate::render::Renderer;

/// What an env trains with before any config file: each algorithm's preset and the baseline.
#[derive(Clone, Debug)]
pub struct EnvDefaults {
    /// TRPO's.
    pub trpo: TrpoConfig,
    /// REINFORCE's.
    pub reinforce: ReinforceConfig,
    /// PPO's.
    pub ppo: PpoConfig,
    /// The baseline.
    pub baseline: BaselineConfig,
}

impl EnvDefaults {
    /// Every algorithm's defaults on the env settings `common` (batch, path length, discount,
    /// policy), with an MLP value baseline.
    ///
    /// ```
    /// let d = rl_runner::catalog::EnvDefaults::for_env(rl_envs::Pendulum::preset());
    /// assert_eq!(d.trpo.common.batch_size, d.ppo.common.batch_size);
    /// ```
    pub fn for_env(common: PolicyGradientConfig) -> Self {
        Self {
            trpo: TrpoConfig::for_env(common.clone()),
            reinforce: ReinforceConfig::for_env(common.clone()),
            ppo: PpoConfig::for_env(common),
            baseline: BaselineConfig::Mlp(rl_core::MlpBaselineConfig::default()),
        }
    }
}

/// Builds an env of one kind, any number of times, from any thread (what a sampler needs).
pub struct Factory<E>(Arc<dyn Fn() -> E + Send + Sync>);

impl<E> Clone for Factory<E> {
    fn clone(&self) -> Self {
        Self(Arc::clone(&self.0))
    }
}

impl<E> Factory<E> {
    /// A factory calling `make`.
    pub fn new(make: impl Fn() -> E + Send + Sync + 'static) -> Self {
        Self(Arc::new(make))
    }

    /// A new env.
    pub fn make(&self) -> E {
        (self.0)()
    }
}

/// A named value measured in evaluation episodes: averaged over each episode's steps, then
/// over the episodes; progress.csv has it as the column `Eval<name>`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Metric {
    /// The column name after `Eval`, e.g. `HeightError`.
    pub name: &'static str,
    /// How the console says it, e.g. `height error (m)`.
    pub label: &'static str,
}

/// An env's options (the config's `env` section besides `name`): JSON in configs and
/// checkpoints, typed in the env's code. Unknown fields should be errors
/// (`#[serde(deny_unknown_fields)]`).
pub trait EnvOptions:
    Serialize + DeserializeOwned + Default + Clone + std::fmt::Debug + Send + Sync + 'static
{
}

impl<T: Serialize + DeserializeOwned + Default + Clone + std::fmt::Debug + Send + Sync + 'static>
    EnvOptions for T
{
}

/// The options of an env that has none: an empty `env` section.
#[derive(Clone, Debug, Default, PartialEq, Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoOptions {}

/// An env the runner can train on, evaluate, compare and (optionally) render: implemented
/// once per env, in its own file, and registered in an [`EnvCatalog`].
pub trait CatalogEnv: Send + Sync + 'static {
    /// Its options, from the config's `env` section (besides `name`).
    type Options: EnvOptions;
    /// The env it makes.
    type Env: Env + Send + 'static;

    /// Its name in configs, progress.csv, checkpoints and on the command line
    /// (`cassie-stand`).
    fn name(&self) -> &'static str;

    /// One line on what it is, for `--help` and errors.
    fn about(&self) -> &'static str;

    /// Its settings before any config file, for these options.
    fn defaults(&self, options: &Self::Options) -> EnvDefaults;

    /// A factory of envs with these options; the work done once (loading a model) is done
    /// here, so that a bad option is an error here and not a panic in the factory.
    ///
    /// # Errors
    /// If an env with these options cannot be built.
    fn factory(&self, options: &Self::Options) -> Result<Factory<Self::Env>>;

    /// The files the options name (a model file), made absolute when a run is set up and
    /// fingerprinted in its checkpoints, to notice a file changed since.
    fn files<'a>(&self, options: &'a mut Self::Options) -> Vec<&'a mut std::path::PathBuf> {
        let _ = options;
        Vec::new()
    }

    /// What evaluation episodes measure besides the return: the names of the values
    /// [`measure`](Self::measure) writes.
    fn metrics(&self) -> &'static [Metric] {
        &[]
    }

    /// The [`metrics`](Self::metrics) after one evaluation step, into `values` (as long as
    /// the metrics).
    fn measure(&self, env: &Self::Env, values: &mut [f64]) {
        let _ = (env, values);
    }

    /// Whether an evaluation counts as a success (Cassie: it stands), and what a success is
    /// called; `None`: the env has no success criterion.
    fn success(&self) -> Option<Success> {
        None
    }

    /// An env with harder starts, for robustness sweeps and `evaluate --push-impulse`.
    ///
    /// # Errors
    /// By default: the env has no perturbations.
    fn perturbed(&self, options: &Self::Options, perturbation: &Perturbation) -> Result<Self::Env> {
        let _ = options;
        if perturbation.is_none() {
            return Ok(self.factory(options)?.make());
        }
        Err(RlError::InvalidConfig(format!(
            "{} has no perturbations (reset noise, pushes)",
            self.name()
        )))
    }

    /// How to draw its episodes, if it can be drawn.
    fn renderer(&self) -> Option<&dyn Renderer<Self::Env>> {
        None
    }
}

/// An env's success criterion on an evaluation.
#[derive(Clone, Copy, Debug)]
pub struct Success {
    /// What a success is called (`stands`).
    pub label: &'static str,
    /// What it takes, for the docs and the console (`>= 90% full length, error <= 5 cm`).
    pub criterion: &'static str,
    /// Whether an evaluation succeeded.
    pub test: fn(&EvalSummary) -> bool,
}

/// The envs a runner can use, by name.
#[derive(Clone, Default)]
pub struct EnvCatalog {
    entries: Vec<Arc<dyn EnvEntry>>,
}

impl EnvCatalog {
    /// An empty catalog.
    pub fn new() -> Self {
        Self::default()
    }

    /// The envs this workspace ships: `pendulum`, `point-mass`, `cassie-stand` (which needs the
    /// `mujoco` feature to run).
    pub fn builtin() -> Self {
        let mut catalog = Self::new();
        catalog.register(PendulumEnv).expect("a fresh name");
        catalog.register(PointMassEnv).expect("a fresh name");
        catalog.register(CassieStandEnv).expect("a fresh name");
        catalog
    }

    /// Adds `env`.
    ///
    /// # Errors
    /// If the catalog already has an env of that name.
    pub fn register<T: CatalogEnv>(&mut self, env: T) -> Result<()> {
        if self.entries.iter().any(|e| e.name() == env.name()) {
            return Err(RlError::InvalidConfig(format!(
                "the catalog already has an env named {}",
                env.name()
            )));
        }
        self.entries.push(Arc::new(entry::Registered(Arc::new(env))));
        Ok(())
    }

    /// The env named `name`.
    ///
    /// # Errors
    /// An unknown name, with the names it knows.
    pub fn get(&self, name: &str) -> Result<&dyn EnvEntry> {
        self.entries
            .iter()
            .find(|e| e.name() == name)
            .map(|e| e.as_ref())
            .ok_or_else(|| {
                RlError::InvalidConfig(format!(
                    "unknown env \"{name}\" (expected one of {})",
                    self.names().join(", ")
                ))
            })
    }

    /// Every name, in registration order.
    pub fn names(&self) -> Vec<&'static str> {
        self.entries.iter().map(|e| e.name()).collect()
    }

    /// Every env, in registration order.
    pub fn entries(&self) -> impl Iterator<Item = &dyn EnvEntry> {
        self.entries.iter().map(|e| e.as_ref())
    }
}

impl std::fmt::Debug for EnvCatalog {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(self.names()).finish()
    }
}
