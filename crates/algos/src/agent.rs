//! The common face of every algorithm, for runners that pick one at run time.

use std::ops::ControlFlow;

use crate::IterationStats;
use rl_core::{Policy, Result};

/// What a runner sees after each iteration of [`Agent::learn_with`]: the iteration's
/// statistics and the updated policy (to evaluate or save). It returns whether to go on.
pub type IterationCallback<'a, P> = dyn FnMut(&IterationStats, &P) -> Result<ControlFlow<()>> + 'a;

/// What a runner needs from a training algorithm: iterate, evaluate, save.
pub trait Agent {
    /// The policy it trains.
    type Policy: Policy;

    /// One training iteration.
    ///
    /// # Errors
    /// On non-finite batches or env errors.
    fn train_iteration(&mut self) -> Result<IterationStats>;
    /// Mean-action returns of `episodes` episodes from resets seeded `seed, seed + 1, ...`.
    ///
    /// # Errors
    /// On env errors.
    fn evaluate(&self, episodes: usize, seed: u64) -> Result<Vec<f64>>;
    /// Env steps so far.
    fn total_env_steps(&self) -> usize;
    /// Saves the policy to a checkpoint, atomically (see [`rl_core::checkpoint`]): an
    /// existing file is left as it was on an I/O error.
    ///
    /// # Errors
    /// On I/O errors.
    fn save(&self, path: &std::path::Path) -> Result<()>;
    /// The current policy.
    fn policy(&self) -> &Self::Policy;

    /// Trains until at least `total_env_steps` env steps have been taken (counting earlier
    /// calls) or `callback` returns `ControlFlow::Break`, calling it after every iteration
    /// with the statistics and the updated policy; returns every iteration's statistics.
    ///
    /// ```
    /// use std::ops::ControlFlow;
    /// use rl_algos::{Agent, Trpo, TrpoConfig};
    /// use rl_core::PolicyGradientConfig;
    /// use rl_envs::Pendulum;
    /// let config = TrpoConfig::for_env(PolicyGradientConfig { batch_size: 200, ..Pendulum::preset() });
    /// let mut agent = Trpo::new(rl_envs::Pendulum::new, config).unwrap();
    /// // Stop as soon as an iteration's mean KL is below 1e-3, or after 1000 steps.
    /// let stats = agent
    ///     .learn_with(1000, &mut |s, _policy| {
    ///         Ok(if s.mean_kl < 1e-3 { ControlFlow::Break(()) } else { ControlFlow::Continue(()) })
    ///     })
    ///     .unwrap();
    /// assert!(!stats.is_empty() && stats.len() <= 5);
    /// ```
    ///
    /// # Errors
    /// As [`train_iteration`](Agent::train_iteration), or the callback's; iterations already
    /// done are kept.
    fn learn_with(
        &mut self,
        total_env_steps: usize,
        callback: &mut IterationCallback<'_, Self::Policy>,
    ) -> Result<Vec<IterationStats>> {
        let mut all = Vec::new();
        while self.total_env_steps() < total_env_steps {
            let stats = self.train_iteration()?;
            let flow = callback(&stats, self.policy())?;
            all.push(stats);
            if flow.is_break() {
                break;
            }
        }
        Ok(all)
    }

    /// [`learn_with`](Agent::learn_with) that never stops early: trains until at least
    /// `total_env_steps` env steps, calling `on_iteration` after each iteration.
    ///
    /// # Errors
    /// As [`train_iteration`](Agent::train_iteration); iterations already done are kept.
    fn learn(
        &mut self,
        total_env_steps: usize,
        mut on_iteration: impl FnMut(&IterationStats),
    ) -> Result<Vec<IterationStats>>
    where
        Self: Sized,
    {
        self.learn_with(total_env_steps, &mut |stats, _| {
            on_iteration(stats);
            Ok(ControlFlow::Continue(()))
        })
    }
}

/// The methods every algorithm has through its [`AgentCore`](crate::core::AgentCore), once
/// for all: inherent (so `agent.save("policy.json")` needs no import) and as [`Agent`].
macro_rules! impl_agent {
    ($ty:ident, $name:literal, $policy:path, $optimizer:path $(, rng: $rng:ident)?) => {
        impl<F, B, S, P, O> crate::$ty<F, B, S, P, O>
        where
            F: rl_core::EnvFactory,
            B: rl_core::Baseline,
            S: rl_core::Sampler,
            P: $policy,
            O: $optimizer,
        {
            /// Mean-action returns of `episodes` fresh episodes (resets seeded
            /// `seed, seed + 1, ...`).
            ///
            /// # Errors
            /// If the env rejects an action.
            pub fn evaluate(&self, episodes: usize, seed: u64) -> Result<Vec<f64>> {
                self.core.evaluate(episodes, seed)
            }

            /// The current policy.
            pub fn policy(&self) -> &P {
                &self.core.policy
            }

            /// Env steps taken so far.
            pub fn total_env_steps(&self) -> usize {
                self.core.total_env_steps
            }

            /// Saves the policy (see [`rl_core::checkpoint`]), atomically for the shipped
            /// policies.
            ///
            /// # Errors
            /// On I/O errors; an existing file is then left as it was.
            pub fn save(&self, path: impl AsRef<std::path::Path>) -> Result<()>
            where
                P: rl_core::checkpoint::SavePolicy,
            {
                self.core.save($name, path.as_ref())
            }
        }

        impl<F, B, S, P, O> crate::ResumableAgent for crate::$ty<F, B, S, P, O>
        where
            F: rl_core::EnvFactory,
            B: rl_core::Baseline + rl_core::resume::Resumable,
            S: rl_core::Sampler + rl_core::resume::Resumable,
            P: $policy + rl_core::checkpoint::SavePolicy + rl_core::resume::Resumable,
            O: $optimizer + rl_core::resume::Resumable,
        {
            fn training_state(&self) -> Result<crate::TrainingState> {
                let parts = crate::core::Parts {
                    baseline: &self.baseline,
                    sampler: &self.sampler,
                    optimizer: &self.optimizer,
                    // The algorithm's own generator, if it has one (`rng: field`).
                    rng: None $(.or(Some(&self.$rng as &dyn rl_core::resume::Resumable)))?,
                };
                self.core.training_state($name, &self.config, parts)
            }

            fn restore(&mut self, state: &crate::TrainingState) -> Result<()> {
                let parts = crate::core::PartsMut {
                    baseline: &mut self.baseline,
                    sampler: &mut self.sampler,
                    optimizer: &mut self.optimizer,
                    rng: None $(.or(Some(&mut self.$rng as &mut dyn rl_core::resume::Resumable)))?,
                };
                self.core.restore(state, $name, &self.config, parts)
            }
        }

        impl<F, B, S, P, O> Agent for crate::$ty<F, B, S, P, O>
        where
            F: rl_core::EnvFactory,
            B: rl_core::Baseline,
            S: rl_core::Sampler,
            P: $policy + rl_core::checkpoint::SavePolicy,
            O: $optimizer,
        {
            type Policy = P;

            fn train_iteration(&mut self) -> Result<IterationStats> {
                crate::$ty::train_iteration(self)
            }
            fn evaluate(&self, episodes: usize, seed: u64) -> Result<Vec<f64>> {
                crate::$ty::evaluate(self, episodes, seed)
            }
            fn total_env_steps(&self) -> usize {
                crate::$ty::total_env_steps(self)
            }
            fn save(&self, path: &std::path::Path) -> Result<()> {
                crate::$ty::save(self, path)
            }
            fn policy(&self) -> &P {
                crate::$ty::policy(self)
            }
        }
    };
}
impl_agent!(
    Trpo,
    "trpo",
    rl_core::FisherVectorProduct,
    rl_core::TrustRegionOptimizer,
    rng: rng
);
impl_agent!(
    Reinforce,
    "reinforce",
    rl_core::Policy,
    rl_core::GradientOptimizer
);
