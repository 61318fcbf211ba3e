//! What an env gives the runner: [`CatalogEnv`], implemented once per env in its own file,
//! with its options, defaults and factory.

use std::collections::BTreeMap;
use std::sync::Arc;

use rl_algos::{PpoConfig, ReinforceConfig, TrpoConfig};
use rl_core::{Env, PolicyGradientConfig, Result, RlError};
use serde::{Serialize, de::DeserializeOwned};

use crate::Algorithm;
use crate::config::BaselineConfig;
use crate::evaluation::{Metric, Perturbation, Success};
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
    /// The baseline of every algorithm not in `algorithm_baselines`.
    pub baseline: BaselineConfig,
    /// The algorithms whose preset has a baseline of its own, and theirs.
    pub algorithm_baselines: BTreeMap<Algorithm, BaselineConfig>,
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
            algorithm_baselines: BTreeMap::new(),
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
/// once per env, in its own file, and registered in an [`EnvCatalog`](crate::EnvCatalog).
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

/// The error of an env that needs MuJoCo in a build without the `mujoco` feature.
#[cfg_attr(feature = "mujoco", allow(dead_code))]
pub(super) fn needs_mujoco(name: &str) -> RlError {
    RlError::InvalidConfig(format!(
        "{name} needs MuJoCo: build with --features mujoco (cargo xtask does)"
    ))
}
