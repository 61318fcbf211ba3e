//! Baselines: state-value estimates that reduce the variance of policy gradients.

mod linear_feature;
mod mlp_value;

pub use linear_feature::LinearFeatureBaseline;
pub use mlp_value::{MlpBaseline, MlpBaselineConfig};

use crate::Result;
use crate::sampler::{Batch, Path};

/// A value function `V(s_t)` fitted to the value targets of each batch.
pub trait Baseline {
    /// `V` at every state of `path` including the final one: `path.len() + 1` values.
    fn predict(&self, path: &Path) -> Vec<f64>;

    /// Refits to `targets` (one vector per path of `batch`, as long as the path).
    ///
    /// # Errors
    /// On non-finite targets or a singular fit that no regularisation repairs.
    fn fit(&mut self, batch: &Batch, targets: &[Vec<f64>]) -> Result<()>;
}

/// No baseline: `V = 0` (REINFORCE in its plainest form).
///
/// ```
/// use rl_core::{Baseline, ZeroBaseline};
/// # let path = rl_core::sampler::Path { observations: vec![0.0], actions: vec![0.0], rewards: vec![1.0],
/// #     final_observation: vec![0.0], terminated: false, truncated: true };
/// assert_eq!(ZeroBaseline.predict(&path), vec![0.0, 0.0]);
/// ```
#[derive(Clone, Copy, Debug, Default)]
pub struct ZeroBaseline;

impl Baseline for ZeroBaseline {
    fn predict(&self, path: &Path) -> Vec<f64> {
        vec![0.0; path.len() + 1]
    }

    fn fit(&mut self, _batch: &Batch, _targets: &[Vec<f64>]) -> Result<()> {
        Ok(())
    }
}

impl crate::resume::Resumable for ZeroBaseline {
    fn state(&self) -> Result<serde_json::Value> {
        Ok(serde_json::Value::Null)
    }

    fn restore(&mut self, state: &serde_json::Value) -> Result<()> {
        crate::resume::restore_stateless(state, "the zero baseline")
    }
}
