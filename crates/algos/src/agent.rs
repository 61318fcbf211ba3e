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
    /// Saves the policy atomically.
    ///
    /// # Errors
    /// On I/O errors.
    fn save(&self, path: &std::path::Path) -> Result<()>;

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

macro_rules! impl_agent {
    ($ty:ident) => {
        impl<F: rl_core::EnvFactory, B: rl_core::Baseline> Agent for crate::$ty<F, B> {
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
        }
    };
}
impl_agent!(Trpo);
impl_agent!(Reinforce);
