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
