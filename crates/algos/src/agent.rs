//! The common face of every algorithm, for runners that pick one at run time.

use crate::IterationStats;
use rl_core::Result;

/// What a runner needs from a training algorithm: iterate, evaluate, save.
pub trait Agent {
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
    /// Saves the policy to a JSON checkpoint, atomically (see [`rl_core::checkpoint`]): an
    /// existing file is left as it was on an I/O error.
    ///
    /// # Errors
    /// On I/O errors.
    fn save(&self, path: &std::path::Path) -> Result<()>;
    /// The current policy.
    fn policy(&self) -> &rl_core::GaussianMlpPolicy;

    /// Trains until at least `total_env_steps` env steps have been taken (counting earlier
    /// calls), calling `on_iteration` after each iteration; returns every iteration's stats.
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
        let mut all = Vec::new();
        while self.total_env_steps() < total_env_steps {
            let stats = self.train_iteration()?;
            on_iteration(&stats);
            all.push(stats);
        }
        Ok(all)
    }
}

/// The methods every algorithm has through its [`AgentCore`](crate::core::AgentCore), once
/// for all: inherent (so `agent.save("policy.json")` needs no import) and as [`Agent`].
macro_rules! impl_agent {
    ($ty:ident, $name:literal) => {
        impl<F: rl_core::EnvFactory, B: rl_core::Baseline, S: rl_core::Sampler>
            crate::$ty<F, B, S>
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
            pub fn policy(&self) -> &rl_core::GaussianMlpPolicy {
                &self.core.policy
            }

            /// Env steps taken so far.
            pub fn total_env_steps(&self) -> usize {
                self.core.total_env_steps
            }

            /// Saves the policy to a JSON checkpoint, atomically (see
            /// [`rl_core::checkpoint`]).
            ///
            /// # Errors
            /// On I/O errors; an existing file is then left as it was.
            pub fn save(&self, path: impl AsRef<std::path::Path>) -> Result<()> {
                self.core.save($name, path.as_ref())
            }
        }

        impl<F: rl_core::EnvFactory, B: rl_core::Baseline, S: rl_core::Sampler> Agent
            for crate::$ty<F, B, S>
        {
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
            fn policy(&self) -> &rl_core::GaussianMlpPolicy {
                crate::$ty::policy(self)
            }
        }
    };
}
impl_agent!(Trpo, "trpo");
impl_agent!(Reinforce, "reinforce");
