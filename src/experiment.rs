//! Training runs with periodic evaluation: the learning curves of the CLI.

use std::time::Instant;

use rl_algos::{Agent, IterationStats, Reinforce, ReinforceConfig, Trpo, TrpoConfig};
use rl_core::{Env, MlpBaseline, MlpBaselineConfig, Result};
use rl_envs::{Pendulum, PointMass};
use serde::Serialize;

/// The algorithms the runner knows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Algorithm {
    /// Trust Region Policy Optimization.
    Trpo,
    /// Vanilla policy gradient.
    Reinforce,
}

/// The envs the runner knows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, Serialize)]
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
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ActionSpace {
    /// 6 motor torques.
    #[default]
    Torque,
    /// 7 task-space accelerations through the operational-space controller.
    OperationalSpace,
}

/// Which `cassie-stand` a run uses (ignored by the other envs).
#[derive(Clone, Debug, Default, clap::Args)]
pub struct CassieOptions {
    /// Action space of cassie-stand.
    #[arg(long, value_enum, default_value = "torque")]
    pub action_space: ActionSpace,
    /// A Cassie MJCF file for cassie-stand (free-floating, like MuJoCo Menagerie's
    /// cassie.xml, or planar) instead of the built-in model.
    #[arg(long)]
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
}

/// Hyperparameters that replace an env's tuned defaults, read from a JSON file such as
/// `{"trpo": {...TrpoConfig...}, "reinforce": {...ReinforceConfig...}}` (each part optional;
/// each given part must be complete).
#[derive(Clone, Debug, Default, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Overrides {
    /// TRPO's settings.
    pub trpo: Option<TrpoConfig>,
    /// REINFORCE's settings.
    pub reinforce: Option<ReinforceConfig>,
}

impl Overrides {
    /// Reads overrides from a JSON file if one is given, else none.
    ///
    /// # Errors
    /// [`rl_core::RlError::Io`] if unreadable, [`rl_core::RlError::InvalidConfig`] naming the
    /// file and the problem if malformed.
    pub fn load_optional(path: Option<&std::path::Path>) -> Result<Self> {
        path.map(Self::load)
            .transpose()
            .map(Option::unwrap_or_default)
    }

    /// Reads overrides from a JSON file.
    ///
    /// # Errors
    /// As [`Overrides::load_optional`].
    pub fn load(path: &std::path::Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|source| rl_core::RlError::Io {
            path: path.display().to_string(),
            source,
        })?;
        serde_json::from_str(&text)
            .map_err(|e| rl_core::RlError::InvalidConfig(format!("{}: {e}", path.display())))
    }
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
    /// Hyperparameters replacing the env's defaults.
    pub overrides: Overrides,
    /// The Cassie variant (for `cassie-stand`).
    pub cassie: CassieOptions,
}

/// Builds the agent of `spec` with the env's tuned settings.
///
/// # Errors
/// On an invalid configuration.
pub fn make_agent(spec: &RunSpec) -> Result<Box<dyn Agent>> {
    fn build<E: Env + 'static>(
        factory: fn() -> E,
        spec: &RunSpec,
        trpo: TrpoConfig,
        reinforce: ReinforceConfig,
    ) -> Result<Box<dyn Agent>> {
        let od = factory().observation_space().dim();
        let baseline = MlpBaseline::new(od, MlpBaselineConfig::default(), spec.seed);
        agent_with(factory, baseline, spec, trpo, reinforce)
    }
    match spec.env {
        EnvName::Pendulum => build(
            Pendulum::new,
            spec,
            TrpoConfig::pendulum(),
            ReinforceConfig::pendulum(),
        ),
        EnvName::PointMass => build(
            PointMass::new,
            spec,
            TrpoConfig::point_mass(),
            ReinforceConfig::point_mass(),
        ),
        EnvName::CassieStand => cassie_agent(spec),
    }
}

/// Runs `spec`, calling `on_point` after every iteration; returns the curve and the agent.
///
/// # Errors
/// As the agent's.
pub fn run(
    spec: &RunSpec,
    mut on_point: impl FnMut(&CurvePoint),
) -> Result<(Vec<CurvePoint>, Box<dyn Agent>)> {
    let mut agent = make_agent(spec)?;
    let mut curve = Vec::new();
    let started = Instant::now();
    let mut iteration = 0;
    while agent.total_env_steps() < spec.total_env_steps {
        let mut stats = agent.train_iteration()?;
        stats.wall_time = started.elapsed().as_secs_f64();
        iteration += 1;
        let last = agent.total_env_steps() >= spec.total_env_steps;
        let eval_return = if last || (spec.eval_every > 0 && iteration % spec.eval_every == 0) {
            let r = agent.evaluate(spec.eval_episodes, 1_000_000 + spec.seed * 1000)?;
            r.iter().sum::<f64>() / r.len().max(1) as f64
        } else {
            f64::NAN
        };
        let point = CurvePoint {
            algorithm: spec.algorithm,
            env: spec.env,
            seed: spec.seed,
            stats,
            eval_return,
        };
        on_point(&point);
        curve.push(point);
    }
    Ok((curve, agent))
}

/// Cassie with the study's settings (batch 15000, paths of 1000, gamma 0.99, KL 0.005,
/// initial std 2.0) and rllab's linear baseline, unless overridden.
#[cfg(feature = "mujoco")]
fn cassie_agent(spec: &RunSpec) -> Result<Box<dyn Agent>> {
    let (cassie, kind) = standing_cassie(&spec.cassie)?;
    // Build one env first so that a failure is an error here, not a panic in the factory.
    cassie.env(kind)?;
    let factory = move || cassie.env(kind).expect("built once already");
    let baseline = rl_core::LinearFeatureBaseline::new(18);
    agent_with(
        factory,
        baseline,
        spec,
        TrpoConfig::default(),
        ReinforceConfig::default(),
    )
}

/// The model (with its standing pose) and the action space of `options`.
#[cfg(feature = "mujoco")]
fn standing_cassie(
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

#[cfg(not(feature = "mujoco"))]
fn cassie_agent(_spec: &RunSpec) -> Result<Box<dyn Agent>> {
    Err(rl_core::RlError::InvalidConfig(
        "cassie-stand needs MuJoCo: build with --features mujoco (cargo xtask train does)".into(),
    ))
}

/// Mean-action returns of `policy` over `episodes` episodes of `env` (resets seeded
/// `seed, seed + 1, ...`).
///
/// # Errors
/// If the env cannot be built or rejects an action.
pub fn evaluate_policy(
    env: EnvName,
    cassie: &CassieOptions,
    policy: &rl_core::GaussianMlpPolicy,
    episodes: usize,
    seed: u64,
) -> Result<Vec<f64>> {
    // A policy trained on another env (or Cassie action space) is an error, not a
    // mid-episode failure.
    fn evaluate<E: Env>(
        env: &mut E,
        policy: &rl_core::GaussianMlpPolicy,
        episodes: usize,
        seed: u64,
    ) -> Result<Vec<f64>> {
        use rl_core::Policy;
        let (obs, act) = (env.observation_space().dim(), env.action_space().dim());
        if (policy.observation_dim(), policy.action_dim()) != (obs, act) {
            return Err(rl_core::RlError::InvalidConfig(format!(
                "the policy maps {} observations to {} actions, the env has {obs} and {act} \
                 (a cassie-stand policy needs the --action-space it was trained with)",
                policy.observation_dim(),
                policy.action_dim()
            )));
        }
        rl_core::sampler::evaluate(env, policy, episodes, seed)
    }
    match env {
        EnvName::Pendulum => evaluate(&mut Pendulum::new(), policy, episodes, seed),
        EnvName::PointMass => evaluate(&mut PointMass::new(), policy, episodes, seed),
        #[cfg(feature = "mujoco")]
        EnvName::CassieStand => {
            let (model, kind) = standing_cassie(cassie)?;
            evaluate(&mut model.env(kind)?, policy, episodes, seed)
        }
        #[cfg(not(feature = "mujoco"))]
        EnvName::CassieStand => {
            let _ = cassie;
            Err(rl_core::RlError::InvalidConfig(
                "cassie-stand needs MuJoCo: build with --features mujoco (cargo xtask evaluate does)"
                    .into(),
            ))
        }
    }
}

/// The agent of `spec` on `factory` with `baseline`: the given settings unless the spec
/// overrides them, with the spec's seed.
fn agent_with<E: Env + 'static, B: rl_core::Baseline + 'static>(
    factory: impl Fn() -> E + Send + Sync + 'static,
    baseline: B,
    spec: &RunSpec,
    trpo: TrpoConfig,
    reinforce: ReinforceConfig,
) -> Result<Box<dyn Agent>> {
    let seed = spec.seed;
    Ok(match spec.algorithm {
        Algorithm::Trpo => {
            let config = TrpoConfig {
                seed,
                ..spec.overrides.trpo.clone().unwrap_or(trpo)
            };
            Box::new(Trpo::with_baseline(factory, baseline, config)?)
        }
        Algorithm::Reinforce => {
            let config = ReinforceConfig {
                seed,
                ..spec.overrides.reinforce.clone().unwrap_or(reinforce)
            };
            Box::new(Reinforce::with_baseline(factory, baseline, config)?)
        }
    })
}
