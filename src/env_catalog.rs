//! The envs the runner knows, each described in one place: its defaults (the presets it
//! trains with before any config file), how to build an agent on it and an env to evaluate
//! on. Adding an env to the command line is a variant of [`EnvName`] and its arm in
//! [`EnvName::entry`]; an env that needs no options is a [`SimpleEnv`].

use rl_algos::{PpoConfig, ReinforceConfig, TrpoConfig};
use rl_core::{Env, MlpBaselineConfig, Result};
use rl_envs::{Pendulum, PointMass};

use crate::config::BaselineConfig;
use crate::evaluation::Perturbation;
use crate::experiment::{CassieOptions, DynAgent, EnvDefaults, EnvName, RunSpec, agent_with};

/// What the runner needs of an env.
pub trait CatalogEnv: Sync {
    /// Its settings before any config file: TRPO's and REINFORCE's presets and the baseline.
    fn defaults(&self) -> EnvDefaults;

    /// The agent of `spec` (whose `env` is this one), with [`defaults`](Self::defaults) under
    /// the spec's config.
    ///
    /// # Errors
    /// If the env cannot be built or the config is invalid.
    fn agent(&self, spec: &RunSpec) -> Result<DynAgent>;

    /// A fresh env for evaluation episodes (`cassie` and `perturbation` are Cassie's; other
    /// envs ignore them).
    ///
    /// # Errors
    /// If the env cannot be built or the perturbation is invalid.
    fn evaluation_env(
        &self,
        cassie: &CassieOptions,
        perturbation: &Perturbation,
    ) -> Result<Box<dyn EvaluationEnv>>;

    /// Joins an MPI job on this env ([`crate::mpi_run::join`] with its env factory).
    ///
    /// # Errors
    /// As [`crate::mpi_run::join`].
    #[cfg(feature = "mpi")]
    fn join_mpi(&self, joining: crate::mpi_run::Joining<'_>) -> Result<bool>;
}

/// An env evaluated by mean-action episodes, with how far it is from its goal after each
/// step when that is measured (Cassie's pelvis height error; nothing for the sanity envs).
pub trait EvaluationEnv: Env {
    /// The error to average over an episode's steps, if the env has one.
    fn height_error(&self) -> Option<f64> {
        None
    }
}

impl EvaluationEnv for Pendulum {}
impl EvaluationEnv for PointMass {}

#[cfg(feature = "mujoco")]
impl EvaluationEnv for rl_envs::cassie::CassieStand {
    fn height_error(&self) -> Option<f64> {
        Some((self.pelvis_height() - self.target_height()).abs())
    }
}

/// An env built without options, with its presets.
pub struct SimpleEnv<E> {
    /// Builds the env.
    pub make: fn() -> E,
    /// Its presets.
    pub defaults: fn() -> EnvDefaults,
}

impl<E: EvaluationEnv + Send + 'static> CatalogEnv for SimpleEnv<E> {
    fn defaults(&self) -> EnvDefaults {
        (self.defaults)()
    }

    fn agent(&self, spec: &RunSpec) -> Result<DynAgent> {
        agent_with(self.make, spec, &self.defaults())
    }

    fn evaluation_env(
        &self,
        _: &CassieOptions,
        _: &Perturbation,
    ) -> Result<Box<dyn EvaluationEnv>> {
        Ok(Box::new((self.make)()))
    }

    #[cfg(feature = "mpi")]
    fn join_mpi(&self, joining: crate::mpi_run::Joining<'_>) -> Result<bool> {
        joining.with_factory(self.make)
    }
}

/// Pendulum-v1: its preset ([`Pendulum::preset`]: gamma 0.95, GAE 0.95, batches of 1000
/// steps, a 64 x 64 policy), the algorithms' small-task settings and an MLP value baseline.
fn pendulum_defaults() -> EnvDefaults {
    EnvDefaults {
        trpo: TrpoConfig::for_env(Pendulum::preset()),
        reinforce: ReinforceConfig::for_env(Pendulum::preset()),
        ppo: pendulum_ppo(),
        baseline: BaselineConfig::Mlp(MlpBaselineConfig::default()),
    }
}

/// PPO on Pendulum-v1: RL Zoo's PPO settings for it (GAE 0.95, 10 epochs, Adam at 1e-3,
/// clip 0.2) on the pendulum's 64 x 64 policy, with batches of 2048 steps, gamma 0.95 and an
/// entropy bonus of 0.01 where RL Zoo has 4 x 1024, 0.9 and none: without RL Zoo's gSDE
/// (state-dependent exploration, which this policy does not have) those learned better here
/// (docs/results.md).
fn pendulum_ppo() -> PpoConfig {
    PpoConfig {
        learning_rate: 1e-3,
        entropy_coefficient: 0.01,
        ..PpoConfig::for_env(rl_core::PolicyGradientConfig {
            batch_size: 2048,
            ..Pendulum::preset()
        })
    }
}

/// The point mass: its preset ([`PointMass::preset`]: 50-step episodes), a larger KL radius
/// (0.05) for TRPO, an MLP value baseline.
fn point_mass_defaults() -> EnvDefaults {
    EnvDefaults {
        trpo: TrpoConfig {
            step_size: 0.05,
            ..TrpoConfig::for_env(PointMass::preset())
        },
        reinforce: ReinforceConfig::for_env(PointMass::preset()),
        ppo: PpoConfig::for_env(PointMass::preset()),
        baseline: BaselineConfig::Mlp(MlpBaselineConfig::default()),
    }
}

/// cassie-stand in the action space and on the model of the spec's [`CassieOptions`].
struct CassieStandEnv;

impl CatalogEnv for CassieStandEnv {
    /// The study's settings (batch 15000, paths of 1000, gamma 0.99, KL 0.005, initial std
    /// 2.0) and rllab's linear baseline.
    fn defaults(&self) -> EnvDefaults {
        EnvDefaults {
            trpo: TrpoConfig::default(),
            reinforce: ReinforceConfig::default(),
            ppo: PpoConfig::default(),
            baseline: BaselineConfig::Linear,
        }
    }

    #[cfg(feature = "mujoco")]
    fn agent(&self, spec: &RunSpec) -> Result<DynAgent> {
        let (cassie, kind) = crate::experiment::standing_cassie(&spec.cassie)?;
        // Build one env first so that a failure is an error here, not a panic in the factory.
        cassie.env(kind)?;
        let factory = move || cassie.env(kind).expect("built once already");
        agent_with(factory, spec, &self.defaults())
    }

    #[cfg(feature = "mujoco")]
    fn evaluation_env(
        &self,
        cassie: &CassieOptions,
        perturbation: &Perturbation,
    ) -> Result<Box<dyn EvaluationEnv>> {
        Ok(Box::new(crate::evaluation::perturbed_cassie(
            cassie,
            perturbation,
        )?))
    }

    #[cfg(all(feature = "mpi", feature = "mujoco"))]
    fn join_mpi(&self, joining: crate::mpi_run::Joining<'_>) -> Result<bool> {
        let (cassie, kind) = crate::experiment::standing_cassie(joining.cassie)?;
        cassie.env(kind)?;
        joining.with_factory(move || cassie.env(kind).expect("built once already"))
    }

    #[cfg(all(feature = "mpi", not(feature = "mujoco")))]
    fn join_mpi(&self, _: crate::mpi_run::Joining<'_>) -> Result<bool> {
        Err(needs_mujoco())
    }

    #[cfg(not(feature = "mujoco"))]
    fn agent(&self, _: &RunSpec) -> Result<DynAgent> {
        Err(needs_mujoco())
    }

    #[cfg(not(feature = "mujoco"))]
    fn evaluation_env(
        &self,
        _: &CassieOptions,
        _: &Perturbation,
    ) -> Result<Box<dyn EvaluationEnv>> {
        Err(needs_mujoco())
    }
}

#[cfg(not(feature = "mujoco"))]
fn needs_mujoco() -> rl_core::RlError {
    rl_core::RlError::InvalidConfig(
        "cassie-stand needs MuJoCo: build with --features mujoco (cargo xtask does)".into(),
    )
}

impl EnvName {
    /// Every env the runner knows.
    pub const ALL: [EnvName; 3] = [EnvName::Pendulum, EnvName::PointMass, EnvName::CassieStand];

    /// What the runner knows about this env.
    ///
    /// ```
    /// use cassie_rl::experiment::EnvName;
    /// assert_eq!(EnvName::Pendulum.entry().defaults().trpo.common.batch_size, 1000);
    /// ```
    pub fn entry(self) -> &'static dyn CatalogEnv {
        match self {
            EnvName::Pendulum => &SimpleEnv {
                make: Pendulum::new,
                defaults: pendulum_defaults,
            },
            EnvName::PointMass => &SimpleEnv {
                make: PointMass::new,
                defaults: point_mass_defaults,
            },
            EnvName::CassieStand => &CassieStandEnv,
        }
    }
}
