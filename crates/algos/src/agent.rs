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
