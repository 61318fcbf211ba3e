//! What tells one policy-gradient algorithm from another: its update rule.
//!
//! Sampling, advantage estimation, the baseline's refit, the statistics, checkpoints and the
//! stopping rule are written once, in [`PolicyGradient`](crate::PolicyGradient). An algorithm
//! is the step it takes from the old policy given a batch and its advantages (as in garage,
//! where VPG, TRPO and PPO are one loop with different optimizers):
//!
//! | algorithm | rule | step |
//! |---|---|---|
//! | [`Reinforce`](crate::Reinforce) | [`ReinforceUpdate`](crate::ReinforceUpdate) | one Adam step on `-mean(log pi(a|s) A)` |
//! | [`Trpo`](crate::Trpo) | [`TrpoUpdate`](crate::TrpoUpdate) | natural gradient and line search inside the KL ball |
//! | [`Ppo`](crate::Ppo) | [`PpoUpdate`](crate::PpoUpdate) | minibatch Adam epochs on the clipped surrogate |

use rl_core::resume::Resumable;
use rl_core::{Batch, Policy, PolicyGradientConfig, ProcessedSamples, Result};
use serde::Serialize;

use crate::stats::UpdateSummary;

/// An algorithm's settings: the shared [`PolicyGradientConfig`] and its own.
pub trait AlgorithmConfig: Clone + Serialize {
    /// Batches, advantages, the policy network and the seed.
    fn common(&self) -> &PolicyGradientConfig;

    /// Checks the values.
    ///
    /// # Errors
    /// [`rl_core::RlError::InvalidConfig`] naming the bad field.
    fn validate(&self) -> Result<()>;
}

/// One policy update from a batch: what an algorithm is, given the shared loop of
/// [`PolicyGradient`](crate::PolicyGradient).
pub trait UpdateRule<P: Policy> {
    /// The algorithm's name in checkpoints, logs and configs (`"trpo"`).
    const NAME: &'static str;
    /// Its settings.
    type Config: AlgorithmConfig;
    /// The optimizer it steps with (a type parameter of the agent, so that any optimizer of
    /// the right kind can stand in).
    type Optimizer;

    /// The rule with `config` (already validated) and `optimizer`.
    fn new(config: Self::Config, optimizer: Self::Optimizer) -> Self;

    /// The settings it updates with.
    fn config(&self) -> &Self::Config;

    /// Sets what the rule's schedules give after `env_steps` env steps of training (PPO's
    /// learning rate); called before each iteration's update. A function of the steps alone,
    /// which checkpoints keep, so that a resumed run updates as the unbroken one. Nothing by
    /// default.
    fn apply_schedules(&mut self, env_steps: usize) {
        let _ = env_steps;
    }

    /// The policy after one update from `policy` on `batch`, whose advantages and value
    /// targets are `samples`, and what the update reports.
    ///
    /// # Errors
    /// On a non-finite loss, gradient or step; the caller keeps the old policy.
    fn update(
        &mut self,
        policy: &P,
        batch: &Batch,
        samples: &ProcessedSamples,
    ) -> Result<(P, UpdateSummary)>;
}

/// An [`UpdateRule`] that its config alone describes: the rule with the optimizer the config
/// names, for the constructors that build every part ([`PolicyGradient::new`](crate::PolicyGradient::new)).
pub trait UpdateFromConfig<P: Policy>: UpdateRule<P> + Sized {
    /// The rule with the optimizer `config` describes.
    ///
    /// # Errors
    /// If the config is invalid.
    fn from_config(config: Self::Config) -> Result<Self>;
}

/// An [`UpdateRule`] whose state (its optimizer's, its random generator's) can be saved and
/// restored: what a [`ResumableAgent`](crate::ResumableAgent) needs of its rule.
pub trait ResumableUpdate<P: Policy>: UpdateRule<P> {
    /// The optimizer's state (Adam's moments; `null` for a stateless optimizer) and the
    /// rule's own random generator, if it has one (TRPO's Fisher subsample, PPO's minibatch
    /// shuffles).
    fn resumable_parts(&self) -> (&dyn Resumable, Option<&dyn Resumable>);
    /// The same, to restore into.
    fn resumable_parts_mut(&mut self) -> (&mut dyn Resumable, Option<&mut dyn Resumable>);
}
