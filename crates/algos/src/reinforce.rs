//! REINFORCE (Williams, 1992): the vanilla policy gradient of the study's Figure 3.
//!
//! Each iteration:
//! 1. sample paths with the current policy;
//! 2. weigh each `grad log pi(a_t|s_t)` by its advantage (return-to-go minus an optional
//!    baseline; with `ZeroBaseline` and `gae_lambda = 1` exactly the return-to-go);
//! 3. take one Adam step on `-mean(log pi(a|s) * A)`.

use std::collections::BTreeMap;

use rl_core::resume::Resumable;
use rl_core::tensor::{scalar, vector_f64};
use rl_core::{
    Batch, FirstOrderOptimizer, GaussianMlpPolicy, GradientOptimizer, LinearFeatureBaseline,
    Policy, PolicyGradientConfig, ProcessedSamples, Result, SerialSampler,
};
use serde::{Deserialize, Serialize};

use crate::policy_gradient::PolicyGradient;
use crate::stats::UpdateSummary;
use crate::update_rule::{AlgorithmConfig, ResumableUpdate, UpdateFromConfig, UpdateRule};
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

impl AlgorithmConfig for ReinforceConfig {
    fn common(&self) -> &PolicyGradientConfig {
        &self.common
    }
    fn validate(&self) -> Result<()> {
        ReinforceConfig::validate(self)
    }
}

/// A REINFORCE agent: the shared [`PolicyGradient`] loop with [`ReinforceUpdate`]. Policy,
/// baseline, sampler and first-order optimizer are type parameters with defaults.
///
/// ```no_run
/// use rl_algos::{Agent, Reinforce, ReinforceConfig};
/// let mut agent = Reinforce::new(rl_envs::Pendulum::new, ReinforceConfig::for_env(rl_envs::Pendulum::preset())).unwrap();
/// agent.learn(100_000, |stats| println!("{stats}")).unwrap();
/// ```
pub type Reinforce<
    F,
    B = LinearFeatureBaseline,
    S = SerialSampler<<F as rl_core::EnvFactory>::Env>,
    P = GaussianMlpPolicy,
    O = FirstOrderOptimizer,
> = PolicyGradient<F, B, S, P, ReinforceUpdate<O>>;

/// REINFORCE's step: one step of a first-order optimizer (Adam) on `-mean(log pi(a|s) A)`.
pub struct ReinforceUpdate<O = FirstOrderOptimizer> {
    config: ReinforceConfig,
    optimizer: O,
}

impl<P: Policy, O: GradientOptimizer> UpdateRule<P> for ReinforceUpdate<O> {
    const NAME: &'static str = "reinforce";
    type Config = ReinforceConfig;
    type Optimizer = O;

    fn new(config: ReinforceConfig, optimizer: O) -> Self {
        Self { config, optimizer }
    }

    fn config(&self) -> &ReinforceConfig {
        &self.config
    }

    fn update(
        &mut self,
        policy: &P,
        batch: &Batch,
        samples: &ProcessedSamples,
    ) -> Result<(P, UpdateSummary)> {
        // The policy gradient step: minimise -mean(log pi(a|s) A).
        let device = policy.device(); // the policy's (autodiff) device
        let observations = batch.observations(&device);
        let old = policy
            .valid()
            .distribution(observations.clone().without_autodiff());
        let log_likelihood = policy
            .distribution(observations.clone())
            .log_likelihood(batch.actions(&device));
        let loss = (log_likelihood * vector_f64(&samples.advantages, &device))
            .mean()
            .neg();
        // A non-finite step (an overflowing gradient) is an error; the policy stays as it was.
        let new_policy = self.optimizer.step(policy.clone(), loss).project()?;

        let new = new_policy
            .valid()
            .distribution(observations.without_autodiff());
        let summary = UpdateSummary {
            mean_kl: scalar(old.kl(&new).mean()),
            line_search_steps: 0,
            step_accepted: true,
            ..UpdateSummary::default()
        };
        Ok((new_policy, summary))
    }
}

impl<P: Policy> UpdateFromConfig<P> for ReinforceUpdate {
    fn from_config(config: ReinforceConfig) -> Result<Self> {
        let optimizer = FirstOrderOptimizer::adam(config.learning_rate);
        Ok(<Self as UpdateRule<P>>::new(config, optimizer))
    }
}

impl<P: Policy, O: GradientOptimizer + Resumable> ResumableUpdate<P> for ReinforceUpdate<O> {
    fn resumable_parts(&self) -> (&dyn Resumable, Option<&dyn Resumable>) {
        (&self.optimizer, None)
    }
    fn resumable_parts_mut(&mut self) -> (&mut dyn Resumable, Option<&mut dyn Resumable>) {
        (&mut self.optimizer, None)
    }
}
