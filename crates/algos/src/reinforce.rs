//! REINFORCE (Williams, 1992): the vanilla policy gradient of the study's Figure 3.
//!
//! Each iteration:
//! 1. sample paths with the current policy;
//! 2. weigh each `grad log pi(a_t|s_t)` by its advantage (return-to-go minus an optional
//!    baseline; with `ZeroBaseline` and `gae_lambda = 1` exactly the return-to-go);
//! 3. take one Adam step on `-mean(log pi(a|s) * A)` (with `adam_beta1 = 0`: no momentum,
//!    the step follows this batch's gradient alone); with `max_kl`, shorten it along the
//!    same direction until its mean KL on the batch is at most `max_kl`.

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
    /// The largest mean KL (on the batch) a step may take: a longer Adam step is shortened
    /// along its own direction to this. `None` (the default): Adam's step as it comes.
    /// Adam's step grows once the batches' gradients agree (its momentum builds while its
    /// second moment, averaged over the whole run, stays): on the operational-space stand
    /// from KL 0.005 while learning to 0.025 on the plateau, where it overshoots and the
    /// stance falls (docs/findings/collapse.md, "REINFORCE without momentum").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_kl: Option<f64>,
    /// Adam's first-moment decay, in [0, 1): 0.9 (Adam's own, the default) carries about ten
    /// batches' gradients into each step; 0 steps on this batch's gradient alone. On the
    /// operational-space stand the momentum keeps pushing the way the last rise went after
    /// the stance is reached, and the stance falls (docs/findings/collapse.md, "REINFORCE
    /// without momentum").
    #[serde(
        default = "default_adam_beta1",
        skip_serializing_if = "is_default_adam_beta1"
    )]
    pub adam_beta1: f64,
}

fn default_adam_beta1() -> f64 {
    FirstOrderOptimizer::ADAM_BETA1
}

// Left out of config.json at the default (as `max_kl` is when absent), so the resolved
// settings of every preset that does not set it read as before. serde's
// `skip_serializing_if` passes a reference.
#[allow(clippy::trivially_copy_pass_by_ref)]
fn is_default_adam_beta1(beta1: &f64) -> bool {
    *beta1 == FirstOrderOptimizer::ADAM_BETA1
}

/// How a [`ReinforceConfig`] is read: its fields plus whatever no field took, which is
/// rejected.
#[derive(Deserialize)]
struct ReinforceConfigFields {
    #[serde(flatten, deserialize_with = "deserialize_flattened")]
    common: PolicyGradientConfig,
    learning_rate: f64,
    #[serde(default)]
    max_kl: Option<f64>,
    #[serde(default = "default_adam_beta1")]
    adam_beta1: f64,
    #[serde(flatten)]
    left_over: BTreeMap<String, serde_json::Value>,
}

impl TryFrom<ReinforceConfigFields> for ReinforceConfig {
    type Error = String;

    fn try_from(fields: ReinforceConfigFields) -> std::result::Result<Self, String> {
        reject_unknown_fields(
            &fields.left_over,
            &["learning_rate", "max_kl", "adam_beta1"],
        )?;
        Ok(Self {
            common: fields.common,
            learning_rate: fields.learning_rate,
            max_kl: fields.max_kl,
            adam_beta1: fields.adam_beta1,
        })
    }
}

impl Default for ReinforceConfig {
    fn default() -> Self {
        Self {
            common: PolicyGradientConfig::default(),
            learning_rate: 1e-3,
            max_kl: None,
            adam_beta1: FirstOrderOptimizer::ADAM_BETA1,
        }
    }
}

impl ReinforceConfig {
    /// REINFORCE on an env's preset (`rl_envs::Pendulum::preset()`, ...): Adam at 0.01.
    pub fn for_env(common: PolicyGradientConfig) -> Self {
        Self {
            common,
            learning_rate: 1e-2,
            max_kl: None,
            adam_beta1: FirstOrderOptimizer::ADAM_BETA1,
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
        )?;
        require(
            self.max_kl.is_none_or(|k| k > 0.0 && k.is_finite()),
            "max_kl must be positive (or absent)",
        )?;
        require(
            (0.0..1.0).contains(&self.adam_beta1),
            "adam_beta1 must be in [0, 1)",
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

/// How often a step over `max_kl` is shortened before the policy is kept as it was.
const MAX_SHORTENINGS: usize = 10;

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

        let observations = observations.without_autodiff();
        let kl_of = |p: &P| scalar(old.kl(&p.valid().distribution(observations.clone())).mean());
        let mut kl = kl_of(&new_policy);
        let (mut new_policy, mut shortenings, mut accepted) = (new_policy, 0, true);
        if let Some(limit) = self.config.max_kl
            && kl > limit
        {
            // KL grows with the square of the step's length: start at sqrt(limit / kl), then
            // back off by 0.8 until within (rounding and the clamped log-std can leave it over).
            let (from, to) = (policy.flat_params(), new_policy.flat_params());
            let mut fraction = (limit / kl).sqrt();
            accepted = false;
            for _ in 0..MAX_SHORTENINGS {
                shortenings += 1;
                let params: Vec<f64> = from
                    .iter()
                    .zip(&to)
                    .map(|(a, b)| a + fraction * (b - a))
                    .collect();
                let candidate = policy.clone().with_flat_params(&params)?;
                let candidate_kl = kl_of(&candidate);
                if candidate_kl <= limit {
                    (new_policy, kl, accepted) = (candidate, candidate_kl, true);
                    break;
                }
                fraction *= 0.8;
            }
            if !accepted {
                // Never inside the limit: keep the policy as it was.
                (new_policy, kl) = (policy.clone(), 0.0);
            }
        }
        let summary = UpdateSummary {
            mean_kl: kl,
            line_search_steps: shortenings,
            step_accepted: accepted,
            ..UpdateSummary::default()
        };
        Ok((new_policy, summary))
    }
}

impl<P: Policy> UpdateFromConfig<P> for ReinforceUpdate {
    fn from_config(config: ReinforceConfig) -> Result<Self> {
        let optimizer =
            FirstOrderOptimizer::adam_with_beta1(config.learning_rate, config.adam_beta1);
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
