//! Trust Region Policy Optimization (Schulman et al., 2015), as in rllab.
//!
//! Each iteration:
//! 1. sample at least `batch_size` steps with the current policy;
//! 2. estimate advantages with the baseline (GAE), then refit the baseline;
//! 3. maximise the surrogate `mean(pi/pi_old * A)` subject to `mean KL(pi_old || pi) <= delta`
//!    with [`ConjugateGradientOptimizer`]: natural-gradient direction by conjugate gradient on
//!    exact Fisher-vector products, step scaled to the KL radius, backtracking line search that
//!    accepts only an improving step inside the radius, else keeps the old policy.

use std::collections::BTreeMap;
use std::time::Instant;

use rand::SeedableRng;
use rand::seq::index::sample as sample_indices;
use rand_chacha::ChaCha8Rng;
use rl_core::{
    Baseline, ConjugateGradientConfig, ConjugateGradientOptimizer, Env, EnvFactory,
    FisherVectorProduct, GaussianMlpPolicy, LinearFeatureBaseline, PolicyGradientConfig, Result,
    Sampler, SerialSampler, TrustRegionOptimizer,
};
use serde::{Deserialize, Serialize};

use crate::core::{AgentCore, gaussian_mlp_for};
use crate::stats::{IterationStats, UpdateSummary};
use crate::surrogate::SurrogateProblem;
use rl_core::error::require;
use rl_core::policy_gradient::{deserialize_flattened, reject_unknown_fields};

/// TRPO's settings: the shared [`PolicyGradientConfig`] (batches, advantages, policy, seed)
/// and TRPO's own. [`TrpoConfig::default`] is the Cassie study's; [`TrpoConfig::for_env`]
/// puts rllab's small-task TRPO settings on an env's preset.
///
/// In a config file all fields sit in one flat `trpo` section.
///
/// ```
/// let config = rl_algos::TrpoConfig::for_env(rl_envs::Pendulum::preset());
/// assert_eq!((config.common.batch_size, config.step_size), (1000, 0.01));
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "TrpoConfigFields")]
pub struct TrpoConfig {
    /// Batches, advantage estimation, the policy network and the seed (which also seeds the
    /// Fisher subsample).
    #[serde(flatten)]
    pub common: PolicyGradientConfig,
    /// KL radius delta (the study: 0.005).
    pub step_size: f64,
    /// Conjugate gradient and line search.
    pub optimizer: ConjugateGradientConfig,
    /// Fraction of the batch on which Fisher-vector products are computed: rllab's
    /// `subsample_factor`, 0.1 by default there and so in the study. The conjugate gradient's
    /// ten products dominate an update at batch 15000 (about 67 ms each on the whole batch).
    pub fisher_subsample: f64,
}

/// How a [`TrpoConfig`] is read: its fields plus whatever no field took, which is rejected.
#[derive(Deserialize)]
struct TrpoConfigFields {
    #[serde(flatten, deserialize_with = "deserialize_flattened")]
    common: PolicyGradientConfig,
    step_size: f64,
    optimizer: ConjugateGradientConfig,
    fisher_subsample: f64,
    #[serde(flatten)]
    left_over: BTreeMap<String, serde_json::Value>,
}

impl TryFrom<TrpoConfigFields> for TrpoConfig {
    type Error = String;

    fn try_from(fields: TrpoConfigFields) -> std::result::Result<Self, String> {
        reject_unknown_fields(
            &fields.left_over,
            &["step_size", "optimizer", "fisher_subsample"],
        )?;
        Ok(Self {
            common: fields.common,
            step_size: fields.step_size,
            optimizer: fields.optimizer,
            fisher_subsample: fields.fisher_subsample,
        })
    }
}

impl Default for TrpoConfig {
    fn default() -> Self {
        Self {
            common: PolicyGradientConfig::default(),
            step_size: 0.005,
            optimizer: ConjugateGradientConfig::default(),
            fisher_subsample: 0.1,
        }
    }
}

impl TrpoConfig {
    /// TRPO on an env's preset (`rl_envs::Pendulum::preset()`, ...): KL radius 0.01 (rllab's
    /// default), conjugate-gradient damping 0.1, Fisher-vector products on the whole batch.
    /// Meant with [`rl_core::MlpBaseline`] on small tasks.
    pub fn for_env(common: PolicyGradientConfig) -> Self {
        Self {
            common,
            step_size: 0.01,
            optimizer: ConjugateGradientConfig {
                damping: 0.1,
                ..ConjugateGradientConfig::default()
            },
            fisher_subsample: 1.0,
        }
    }

    /// Checks the values.
    ///
    /// # Errors
    /// [`rl_core::RlError::InvalidConfig`] naming the bad field.
    pub fn validate(&self) -> Result<()> {
        self.common.validate()?;
        require(
            self.step_size > 0.0 && self.step_size.is_finite(),
            "step_size (KL radius) must be positive",
        )?;
        require(
            self.fisher_subsample > 0.0 && self.fisher_subsample <= 1.0,
            "fisher_subsample must lie in (0, 1]",
        )?;
        require(
            self.optimizer.cg_iterations > 0,
            "cg_iterations must be positive",
        )?;
        require(
            self.optimizer.damping >= 0.0,
            "damping must be non-negative",
        )?;
        require(
            self.optimizer.backtrack_ratio > 0.0 && self.optimizer.backtrack_ratio < 1.0,
            "backtrack_ratio must lie in (0, 1)",
        )?;
        require(
            self.optimizer.max_backtracks > 0,
            "max_backtracks must be positive",
        )
    }
}

/// A TRPO agent: policy, baseline, sampler and optimizer, each a type parameter with the
/// study's choice as its default.
///
/// ```no_run
/// use rl_algos::{Agent, Trpo, TrpoConfig};
/// let mut agent = Trpo::new(rl_envs::Pendulum::new, TrpoConfig::for_env(rl_envs::Pendulum::preset())).unwrap();
/// agent.learn(100_000, |stats| println!("{stats}")).unwrap();
/// agent.save("pendulum-trpo.json").unwrap();
/// ```
pub struct Trpo<
    F: EnvFactory,
    B: Baseline = LinearFeatureBaseline,
    S: Sampler = SerialSampler<<F as EnvFactory>::Env>,
    P: FisherVectorProduct = GaussianMlpPolicy,
    O: TrustRegionOptimizer = ConjugateGradientOptimizer,
> {
    pub(crate) core: AgentCore<F, P>,
    pub(crate) baseline: B,
    pub(crate) sampler: S,
    pub(crate) optimizer: O,
    pub(crate) config: TrpoConfig,
    pub(crate) rng: ChaCha8Rng,
}

impl<F: EnvFactory> Trpo<F> {
    /// An agent with a fresh [`GaussianMlpPolicy`], rllab's linear feature baseline and a
    /// serial sampler.
    ///
    /// # Errors
    /// If the config is invalid.
    pub fn new(factory: F, config: TrpoConfig) -> Result<Self> {
        let env = factory.make();
        let baseline = LinearFeatureBaseline::new(env.observation_space().dim());
        Self::with_baseline(factory, baseline, config)
    }
}

impl<F: EnvFactory, B: Baseline> Trpo<F, B> {
    /// An agent with the given baseline (e.g. [`rl_core::MlpBaseline`]).
    ///
    /// # Errors
    /// If the config is invalid.
    pub fn with_baseline(factory: F, baseline: B, config: TrpoConfig) -> Result<Self> {
        config.validate()?;
        let sampler =
            SerialSampler::new(&factory, config.common.max_path_length, config.common.seed)?;
        Self::with_sampler(factory, baseline, sampler, config)
    }
}

impl<F: EnvFactory, B: Baseline, S: Sampler> Trpo<F, B, S> {
    /// An agent with the given baseline and sampler, e.g. a
    /// [`ParallelSampler`](rl_core::ParallelSampler) on every core. Seed the sampler with
    /// `config.common.seed` for a run that the seed alone reproduces.
    ///
    /// ```
    /// use rl_algos::{Trpo, TrpoConfig};
    /// use rl_core::{LinearFeatureBaseline, ParallelSampler, PolicyGradientConfig};
    /// let common = PolicyGradientConfig { batch_size: 400, ..rl_envs::Pendulum::preset() };
    /// let sampler = ParallelSampler::new(&rl_envs::Pendulum::new, 2, common.max_path_length, common.seed).unwrap();
    /// let config = TrpoConfig::for_env(common);
    /// let mut agent = Trpo::with_sampler(rl_envs::Pendulum::new, LinearFeatureBaseline::new(3), sampler, config).unwrap();
    /// assert_eq!(agent.train_iteration().unwrap().num_trajs, 2);
    /// ```
    ///
    /// # Errors
    /// If the config is invalid, or the sampler's longest path differs from the config's.
    pub fn with_sampler(factory: F, baseline: B, sampler: S, config: TrpoConfig) -> Result<Self> {
        config.validate()?;
        let policy = gaussian_mlp_for(&factory, &config.common.policy, config.common.seed)?;
        let optimizer = ConjugateGradientOptimizer::new(config.optimizer.clone());
        Self::with_parts(factory, policy, baseline, sampler, optimizer, config)
    }
}

impl<F: EnvFactory, B: Baseline, S: Sampler, P: FisherVectorProduct, O: TrustRegionOptimizer>
    Trpo<F, B, S, P, O>
{
    /// An agent from all its parts: any policy with a Fisher-vector product, baseline,
    /// sampler and trust-region optimizer. `config.common.policy` and `config.optimizer` describe
    /// the default parts and are not used here; the rest of the config is.
    ///
    /// # Errors
    /// If the config is invalid, the policy does not fit the env, or the sampler's longest
    /// path differs from the config's.
    pub fn with_parts(
        factory: F,
        policy: P,
        baseline: B,
        sampler: S,
        optimizer: O,
        config: TrpoConfig,
    ) -> Result<Self> {
        config.validate()?;
        Ok(Self {
            core: AgentCore::new(
                factory,
                policy,
                sampler.max_path_length(),
                config.common.max_path_length,
            )?,
            baseline,
            sampler,
            optimizer,
            rng: ChaCha8Rng::seed_from_u64(config.common.seed ^ 0x7472_706f),
            config,
        })
    }

    /// The settings it trains with.
    pub fn config(&self) -> &TrpoConfig {
        &self.config
    }

    /// One iteration: sample, estimate advantages, refit the baseline, take the trust-region step.
    ///
    /// # Errors
    /// If the batch holds non-finite rewards or observations (the policy is left unchanged),
    /// or the env rejects an action.
    pub fn train_iteration(&mut self) -> Result<IterationStats> {
        let start = Instant::now();

        // 1-2. Sample with the current policy; advantages under the current baseline, which
        // is then refit to this batch.
        let (batch, samples) = self.core.sample_and_estimate(
            &mut self.sampler,
            &mut self.baseline,
            self.config.common.batch_size,
            &self.config.common.advantage,
        )?;

        // 3. The trust-region step on the surrogate.
        let n = batch.num_steps();
        let fisher_count = ((n as f64 * self.config.fisher_subsample).ceil() as usize).clamp(1, n);
        let mut fisher_rows = if fisher_count == n {
            (0..n).collect()
        } else {
            sample_indices(&mut self.rng, n, fisher_count).into_vec()
        };
        fisher_rows.sort_unstable();
        let mut problem = SurrogateProblem::new(
            self.core.policy.clone(),
            &batch,
            &samples.advantages,
            &fisher_rows,
        );
        let report = self
            .optimizer
            .optimize(&mut problem, self.config.step_size)?;
        self.core.policy = problem.into_policy();

        // 4. Statistics.
        let update = UpdateSummary {
            mean_kl: report.constraint_after,
            line_search_steps: report.steps_tried,
            step_accepted: report.accepted,
        };
        Ok(self.core.finish_iteration(start, &batch, &samples, update))
    }
}
