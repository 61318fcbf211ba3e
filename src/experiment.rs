//! Training runs with periodic evaluation: the learning curves of the CLI.

use std::ops::ControlFlow;
use std::time::Instant;

use rl_algos::{
    IterationStats, Ppo, PpoConfig, Reinforce, ReinforceConfig, ResumableAgent, TrainingState,
    Trpo, TrpoConfig,
};
use rl_core::{Env, GaussianMlpPolicy, LinearFeatureBaseline, MlpBaseline, Result, ZeroBaseline};
use serde::{Deserialize, Serialize};

use crate::config::{BaselineConfig, RunConfig};
use crate::evaluation::{EvalSummary, Evaluator, Perturbation};

/// An agent picked at run time: any algorithm training a [`GaussianMlpPolicy`], with a
/// training state to checkpoint and resume.
pub type DynAgent = Box<dyn ResumableAgent<Policy = GaussianMlpPolicy>>;

/// The algorithms the runner knows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Algorithm {
    /// Trust Region Policy Optimization.
    Trpo,
    /// Vanilla policy gradient.
    Reinforce,
    /// Proximal Policy Optimization (clipped surrogate).
    Ppo,
}

impl Algorithm {
    /// Every algorithm, in the order `compare` runs them.
    pub const ALL: [Algorithm; 3] = [Algorithm::Trpo, Algorithm::Reinforce, Algorithm::Ppo];

    /// The name configs, checkpoints and the command line use (`trpo`): its config section.
    pub fn name(self) -> &'static str {
        match self {
            Algorithm::Trpo => "trpo",
            Algorithm::Reinforce => "reinforce",
            Algorithm::Ppo => "ppo",
        }
    }
}

/// The envs the runner knows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "kebab-case")]
pub enum EnvName {
    /// Gymnasium's Pendulum-v1.
    Pendulum,
    /// The LQR-solvable point mass.
    PointMass,
    /// The planar Cassie standing task (needs the `mujoco` feature; see `--action-space`, `--model`).
    CassieStand,
}

/// The action space of `cassie-stand` (see `rl_envs::cassie::CassieActionSpace`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "kebab-case")]
pub enum ActionSpace {
    /// 6 motor torques.
    #[default]
    Torque,
    /// 7 task-space accelerations through the operational-space controller.
    OperationalSpace,
}

/// Which `cassie-stand` a run uses (ignored by the other envs).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CassieOptions {
    /// Action space of cassie-stand.
    pub action_space: ActionSpace,
    /// A Cassie MJCF file for cassie-stand (free-floating, like MuJoCo Menagerie's
    /// cassie.xml, or planar) instead of the built-in model.
    pub model: Option<std::path::PathBuf>,
}

/// One point of a learning curve.
#[derive(Clone, Debug, Serialize)]
pub struct CurvePoint {
    /// Algorithm.
    pub algorithm: Algorithm,
    /// Env.
    pub env: EnvName,
    /// Seed.
    pub seed: u64,
    /// The iteration's statistics (rllab names).
    #[serde(flatten)]
    pub stats: IterationStats,
    /// Mean deterministic return over the evaluation episodes (NaN when not evaluated).
    pub eval_return: f64,
    /// Seconds the evaluation took (0 when not evaluated).
    pub time_evaluation: f64,
    /// Fraction of evaluation episodes that ran the full length (NaN when not evaluated).
    pub eval_full_length_fraction: f64,
    /// Mean pelvis height error of the evaluation episodes, m (NaN when not evaluated or not
    /// Cassie).
    pub eval_height_error: f64,
    /// Whether the evaluated policy stands ([`crate::evaluation::EvalSummary::stands`]).
    pub eval_stands: bool,
}

/// How a run is set up.
#[derive(Clone, Debug)]
pub struct RunSpec {
    /// Algorithm.
    pub algorithm: Algorithm,
    /// Env.
    pub env: EnvName,
    /// Seed.
    pub seed: u64,
    /// Env-step budget.
    pub total_env_steps: usize,
    /// Evaluate every this many iterations (and at the end).
    pub eval_every: usize,
    /// Evaluation episodes.
    pub eval_episodes: usize,
    /// The config file's settings over the env's defaults.
    pub config: RunConfig,
    /// The Cassie variant (for `cassie-stand`).
    pub cassie: CassieOptions,
    /// Sampler threads (any number gives the same run, bit for bit).
    pub threads: usize,
    /// Checkpoint every this many iterations (0: only at the end and when stopped).
    pub checkpoint_every: usize,
}

/// The sampler threads to use when neither the command line nor the config says: one per
/// core the process may use.
pub fn default_threads() -> usize {
    std::thread::available_parallelism().map_or(1, usize::from)
}

/// Builds the agent of `spec` with the env's tuned settings.
///
/// # Errors
/// On an invalid configuration.
pub fn make_agent(spec: &RunSpec) -> Result<DynAgent> {
    spec.env.entry().agent(spec)
}

/// An env's own settings, before any config file: its TRPO, REINFORCE and PPO presets and
/// baseline.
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

/// The defaults of `env` ([`crate::env_catalog`]): tuned presets for the sanity envs, the
/// study's settings (and rllab's linear baseline) for Cassie.
pub fn env_defaults(env: EnvName) -> EnvDefaults {
    env.entry().defaults()
}

/// Runs `spec`, calling `on_point` after every iteration and `on_checkpoint` with the
/// agent's training state every `spec.checkpoint_every` iterations, after the last one and
/// when stopped; returns the new points of the curve and the agent. With `resume`, the
/// agent continues from that state (saved by a run of the same spec).
///
/// A stop requested through [`crate::interrupt`] ends the run after the current iteration
/// (evaluated and checkpointed, as the last one is): check [`crate::interrupt::requested`]
/// afterwards.
///
/// # Errors
/// As the agent's, or `on_checkpoint`'s; a state that does not fit the spec's agent.
pub fn run(
    spec: &RunSpec,
    resume: Option<&TrainingState>,
    mut on_point: impl FnMut(&CurvePoint),
    mut on_checkpoint: impl FnMut(&TrainingState) -> Result<()>,
) -> Result<(Vec<CurvePoint>, DynAgent)> {
    if spec.eval_episodes == 0 {
        return Err(rl_core::RlError::InvalidConfig(
            "the number of evaluation episodes must be positive".into(),
        ));
    }
    let mut agent = make_agent(spec)?;
    if let Some(state) = resume {
        agent.restore(state)?;
    }
    let mut evaluator = Evaluator::new(spec.env, &spec.cassie, &Perturbation::default())?;
    let mut curve = Vec::new();
    let total = spec.total_env_steps;
    let mut interrupted = false;
    while !interrupted && agent.total_env_steps() < total {
        // Iterations until the next checkpoint is due.
        agent.learn_with(total, &mut |stats, policy| {
            // A requested stop (Ctrl-C, SIGTERM) ends the run here, evaluated as at the end.
            interrupted = crate::interrupt::requested();
            let last = stats.total_env_steps >= total || interrupted;
            let number = stats.iteration + 1;
            let eval_start = Instant::now();
            let eval = if last || (spec.eval_every > 0 && number % spec.eval_every == 0) {
                Some(evaluator.evaluate(
                    policy,
                    spec.eval_episodes,
                    1_000_000 + spec.seed * 1000,
                )?)
            } else {
                None
            };
            let point = CurvePoint {
                algorithm: spec.algorithm,
                env: spec.env,
                seed: spec.seed,
                stats: stats.clone(),
                eval_return: eval.as_ref().map_or(f64::NAN, EvalSummary::mean_return),
                time_evaluation: eval_start.elapsed().as_secs_f64(),
                eval_full_length_fraction: eval
                    .as_ref()
                    .map_or(f64::NAN, EvalSummary::full_length_fraction),
                eval_height_error: eval
                    .as_ref()
                    .and_then(EvalSummary::mean_height_error)
                    .unwrap_or(f64::NAN),
                eval_stands: eval.as_ref().is_some_and(EvalSummary::stands),
            };
            on_point(&point);
            curve.push(point);
            let checkpoint_due = spec.checkpoint_every > 0 && number % spec.checkpoint_every == 0;
            Ok(if last || checkpoint_due {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            })
        })?;
        on_checkpoint(&agent.training_state()?)?;
    }
    Ok((curve, agent))
}

/// The model (with its standing pose) and the action space of `options`.
#[cfg(feature = "mujoco")]
pub(crate) fn standing_cassie(
    options: &CassieOptions,
) -> Result<(
    rl_envs::cassie::StandingCassie,
    rl_envs::cassie::CassieActionSpace,
)> {
    use rl_envs::cassie::{CassieActionSpace, StandingCassie};
    let cassie = match &options.model {
        Some(path) => StandingCassie::from_file(path)?,
        None => StandingCassie::builtin()?,
    };
    let kind = match options.action_space {
        ActionSpace::Torque => CassieActionSpace::Torque,
        ActionSpace::OperationalSpace => CassieActionSpace::OperationalSpace,
    };
    Ok((cassie, kind))
}

/// The agent of `spec` on `factory`: the env's defaults with the spec's config merged in,
/// and the spec's seed.
pub(crate) fn agent_with<E: Env + Send + 'static>(
    factory: impl Fn() -> E + Send + Sync + 'static,
    spec: &RunSpec,
    defaults: &EnvDefaults,
) -> Result<DynAgent> {
    let od = factory().observation_space().dim();
    match spec.config.baseline(defaults.baseline.clone())? {
        BaselineConfig::Linear => {
            algorithm_with(factory, LinearFeatureBaseline::new(od), spec, defaults)
        }
        BaselineConfig::Mlp(c) => {
            algorithm_with(factory, MlpBaseline::new(od, c, spec.seed), spec, defaults)
        }
        BaselineConfig::Zero => algorithm_with(factory, ZeroBaseline, spec, defaults),
    }
}

fn algorithm_with<
    E: Env + Send + 'static,
    B: rl_core::Baseline + rl_core::resume::Resumable + 'static,
>(
    factory: impl Fn() -> E + Send + Sync + 'static,
    baseline: B,
    spec: &RunSpec,
    defaults: &EnvDefaults,
) -> Result<DynAgent> {
    let seed = spec.seed;
    let sampler =
        |max_path_length| crate::sampling::sampler(&factory, spec.threads, max_path_length, seed);
    Ok(match spec.algorithm {
        Algorithm::Trpo => {
            let mut config = spec.config.trpo(defaults.trpo.clone())?;
            config.common.seed = seed;
            config.validate()?;
            let sampler = sampler(config.common.max_path_length)?;
            Box::new(Trpo::with_sampler(factory, baseline, sampler, config)?)
        }
        Algorithm::Reinforce => {
            let mut config = spec.config.reinforce(defaults.reinforce.clone())?;
            config.common.seed = seed;
            config.validate()?;
            let sampler = sampler(config.common.max_path_length)?;
            Box::new(Reinforce::with_sampler(factory, baseline, sampler, config)?)
        }
        Algorithm::Ppo => {
            let mut config = spec.config.ppo(defaults.ppo.clone())?;
            config.common.seed = seed;
            config.validate()?;
            let sampler = sampler(config.common.max_path_length)?;
            Box::new(Ppo::with_sampler(factory, baseline, sampler, config)?)
        }
    })
}
