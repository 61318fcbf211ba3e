//! REINFORCE (Williams, 1992): the vanilla policy gradient of the study's Figure 3.
//!
//! Each iteration:
//! 1. sample paths with the current policy;
//! 2. weigh each `grad log pi(a_t|s_t)` by its advantage (return-to-go minus an optional
//!    baseline; with `ZeroBaseline` and `gae_lambda = 1` exactly the return-to-go);
//! 3. take one Adam step on `-mean(log pi(a|s) * A)`.

use std::collections::BTreeMap;
use std::time::Instant;

use rl_core::tensor::{scalar, vector_f64};
use rl_core::{
    Baseline, Env, EnvFactory, FirstOrderOptimizer, GaussianMlpPolicy, GradientOptimizer,
    LinearFeatureBaseline, Policy, PolicyGradientConfig, Result, Sampler, SerialSampler,
};
use serde::{Deserialize, Serialize};

use crate::core::{AgentCore, gaussian_mlp_for};
use crate::stats::{IterationStats, UpdateSummary};
use rl_core::error::require;
use rl_core::policy_gradient::{deserialize_flattened, reject_unknown_fields};

/// REINFORCE's settings: the shared [`PolicyGradientConfig`] (batches, advantages, policy,
/// seed) and Adam's learning rate. [`ReinforceConfig::default`] is the Cassie study's
/// batches with rllab's learning rate; [`ReinforceConfig::for_env`] is for an env's preset.
///
/// ```
/// let config = rl_algos::ReinforceConfig::for_env(rl_envs::Pendulum::preset());
/// assert_eq!((config.common.max_path_length, config.learning_rate), (200, 0.01));
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "ReinforceConfigFields")]
pub struct ReinforceConfig {
    /// Batches, advantage estimation, the policy network and the seed.
    #[serde(flatten)]
    pub common: PolicyGradientConfig,
    /// Adam's learning rate.
    pub learning_rate: f64,
}

/// How a [`ReinforceConfig`] is read: its fields plus whatever no field took, which is
/// rejected.
#[derive(Deserialize)]
struct ReinforceConfigFields {
    #[serde(flatten, deserialize_with = "deserialize_flattened")]
    common: PolicyGradientConfig,
    learning_rate: f64,
    #[serde(flatten)]
    left_over: BTreeMap<String, serde_json::Value>,
}

impl TryFrom<ReinforceConfigFields> for ReinforceConfig {
    type Error = String;

    fn try_from(fields: ReinforceConfigFields) -> std::result::Result<Self, String> {
        reject_unknown_fields(&fields.left_over, &["learning_rate"])?;
        Ok(Self {
            common: fields.common,
            learning_rate: fields.learning_rate,
        })
    }
}

impl Default for ReinforceConfig {
    fn default() -> Self {
        Self {
            common: PolicyGradientConfig::default(),
            learning_rate: 1e-3,
        }
    }
}

impl ReinforceConfig {
    /// REINFORCE on an env's preset (`rl_envs::Pendulum::preset()`, ...): Adam at 0.01.
    pub fn for_env(common: PolicyGradientConfig) -> Self {
        Self {
            common,
            learning_rate: 1e-2,
        }
    }

    /// Checks the values.
    ///
    /// # Errors
    /// [`rl_core::RlError::InvalidConfig`] naming the bad field.
    pub fn validate(&self) -> Result<()> {
        self.common.validate()?;
        require(
            self.learning_rate > 0.0 && self.learning_rate.is_finite(),
            "learning_rate must be positive",
        )
    }
}

/// A REINFORCE agent: policy, baseline, sampler and first-order optimizer, each a type
/// parameter with a default.
///
/// ```no_run
/// use rl_algos::{Agent, Reinforce, ReinforceConfig};
/// let mut agent = Reinforce::new(rl_envs::Pendulum::new, ReinforceConfig::for_env(rl_envs::Pendulum::preset())).unwrap();
/// agent.learn(100_000, |stats| println!("{stats}")).unwrap();
/// ```
pub struct Reinforce<
    F: EnvFactory,
    B: Baseline = LinearFeatureBaseline,
    S: Sampler = SerialSampler<<F as EnvFactory>::Env>,
    P: Policy = GaussianMlpPolicy,
    O: GradientOptimizer = FirstOrderOptimizer,
> {
    pub(crate) core: AgentCore<F, P>,
    pub(crate) baseline: B,
    pub(crate) sampler: S,
    pub(crate) optimizer: O,
    pub(crate) config: ReinforceConfig,
}

impl<F: EnvFactory> Reinforce<F> {
    /// An agent with a fresh policy, the linear feature baseline and a serial sampler.
    ///
    /// # Errors
    /// If the config is invalid.
    pub fn new(factory: F, config: ReinforceConfig) -> Result<Self> {
        let baseline = LinearFeatureBaseline::new(factory.make().observation_space().dim());
        Self::with_baseline(factory, baseline, config)
    }
}

impl<F: EnvFactory, B: Baseline> Reinforce<F, B> {
    /// An agent with the given baseline ([`rl_core::ZeroBaseline`] for none).
    ///
    /// # Errors
    /// If the config is invalid.
    pub fn with_baseline(factory: F, baseline: B, config: ReinforceConfig) -> Result<Self> {
        config.validate()?;
        let sampler =
            SerialSampler::new(&factory, config.common.max_path_length, config.common.seed)?;
        Self::with_sampler(factory, baseline, sampler, config)
    }
}

impl<F: EnvFactory, B: Baseline, S: Sampler> Reinforce<F, B, S> {
    /// An agent with the given baseline and sampler (see
    /// [`Trpo::with_sampler`](crate::Trpo::with_sampler)).
    ///
    /// # Errors
    /// If the config is invalid, or the sampler's longest path differs from the config's.
    pub fn with_sampler(
        factory: F,
        baseline: B,
        sampler: S,
        config: ReinforceConfig,
    ) -> Result<Self> {
        config.validate()?;
        let policy = gaussian_mlp_for(&factory, &config.common.policy, config.common.seed)?;
        let optimizer = FirstOrderOptimizer::adam(config.learning_rate);
        Self::with_parts(factory, policy, baseline, sampler, optimizer, config)
    }
}

impl<F: EnvFactory, B: Baseline, S: Sampler, P: Policy, O: GradientOptimizer>
    Reinforce<F, B, S, P, O>
{
    /// An agent from all its parts. `config.common.policy` and `config.learning_rate` describe the
    /// default policy and optimizer and are not used here; the rest of the config is.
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
        config: ReinforceConfig,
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
            config,
        })
    }

    /// The settings it trains with.
    pub fn config(&self) -> &ReinforceConfig {
        &self.config
    }

    /// One iteration: sample, estimate advantages, refit the baseline, one Adam step.
    ///
    /// # Errors
    /// If the batch or the update is non-finite (the policy is then left unchanged), or the
    /// env rejects an action.
    pub fn train_iteration(&mut self) -> Result<IterationStats> {
        let start = Instant::now();

        // 1-2. Sample; advantages; refit the baseline.
        let (batch, samples) = self.core.sample_and_estimate(
            &mut self.sampler,
            &mut self.baseline,
            self.config.common.batch_size,
            &self.config.common.advantage,
        )?;

        // 3. Policy gradient step: minimise -mean(log pi(a|s) A).
        let device = self.core.policy.device(); // the policy's (autodiff) device
        let observations = batch.observations(&device);
        let old = self
            .core
            .policy
            .valid()
            .distribution(observations.clone().without_autodiff());
        let log_likelihood = self
            .core
            .policy
            .distribution(observations.clone())
            .log_likelihood(batch.actions(&device));
        let loss = (log_likelihood * vector_f64(&samples.advantages, &device))
            .mean()
            .neg();
        // A non-finite step (an overflowing gradient) is an error; the policy stays as it was.
        self.core.policy = self
            .optimizer
            .step(self.core.policy.clone(), loss)
            .project()?;

        // 4. Statistics.
        let plain = self.core.policy.valid();
        let observations = observations.without_autodiff();
        let new = plain.distribution(observations);
        let update = UpdateSummary {
            mean_kl: scalar(old.kl(&new).mean()),
            line_search_steps: 0,
            step_accepted: true,
        };
        Ok(self.core.finish_iteration(start, &batch, &samples, update))
    }
}
