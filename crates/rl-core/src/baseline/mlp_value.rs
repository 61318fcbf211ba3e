//! An MLP value function trained by Adam on the value targets.

use burn::prelude::*;
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::Baseline;
use crate::policy::Mlp;
use crate::sampler::{Batch, Path};
use crate::tensor::{autodiff_device, matrix, to_vec_f64, vector_f64};
use crate::{FirstOrderOptimizer, Result, error::ensure_finite};

/// Settings of [`MlpBaseline`] (defaults close to Stable-Baselines3's TRPO critic).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MlpBaselineConfig {
    /// Widths of the tanh hidden layers.
    pub hidden_sizes: Vec<usize>,
    /// Adam's learning rate.
    pub learning_rate: f64,
    /// Passes over the batch per fit.
    pub epochs: usize,
    /// Minibatch size.
    pub minibatch_size: usize,
}

impl Default for MlpBaselineConfig {
    fn default() -> Self {
        Self {
            hidden_sizes: vec![64, 64],
            learning_rate: 1e-3,
            epochs: 20,
            minibatch_size: 128,
        }
    }
}

/// `V(s) = mlp(s)`, fitted by minibatch Adam on the squared error to the value targets.
/// Minibatches are shuffled with the baseline's own seeded generator (deterministic).
///
/// ```
/// use rl_core::{MlpBaseline, MlpBaselineConfig};
/// let b = MlpBaseline::new(3, MlpBaselineConfig::default(), 0);
/// ```
pub struct MlpBaseline {
    network: Mlp,
    optimizer: FirstOrderOptimizer,
    config: MlpBaselineConfig,
    rng: ChaCha8Rng,
    device: Device,
}

impl MlpBaseline {
    /// An untrained value network for observations of length `observation_dim`.
    pub fn new(observation_dim: usize, config: MlpBaselineConfig, seed: u64) -> Self {
        let device = autodiff_device();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut sizes = vec![observation_dim];
        sizes.extend(&config.hidden_sizes);
        sizes.push(1);
        let network = Mlp::new(&sizes, 1.0, &mut rng, &device);
        Self {
            network,
            optimizer: FirstOrderOptimizer::adam(config.learning_rate),
            config,
            rng,
            device,
        }
    }

    /// `V` for a `[N, observation_dim]` row-major batch.
    pub fn values(&self, observations: &[f32], rows: usize) -> Vec<f64> {
        let net = self.network.valid();
        let obs = matrix(
            observations,
            rows,
            observations.len() / rows.max(1),
            &crate::tensor::cpu_device(),
        );
        to_vec_f64(net.forward(obs))
    }
}

impl Baseline for MlpBaseline {
    fn predict(&self, path: &Path) -> Vec<f64> {
        let mut obs = path.observations.clone();
        obs.extend_from_slice(&path.final_observation);
        self.values(&obs, path.len() + 1)
    }

    fn fit(&mut self, batch: &Batch, targets: &[Vec<f64>]) -> Result<()> {
        ensure_finite(targets.iter().flatten().copied(), "baseline targets")?;
        let od = batch.observation_dim;
        let obs: Vec<f32> = batch
            .paths
            .iter()
            .flat_map(|p| p.observations.iter().copied())
            .collect();
        let y: Vec<f64> = targets.iter().flatten().copied().collect();
        let mut order: Vec<usize> = (0..y.len()).collect();
        let mb = self.config.minibatch_size.max(1);
        for _ in 0..self.config.epochs {
            order.shuffle(&mut self.rng);
            for chunk in order.chunks(mb) {
                let x: Vec<f32> = chunk
                    .iter()
                    .flat_map(|&i| obs[i * od..(i + 1) * od].iter().copied())
                    .collect();
                let t: Vec<f64> = chunk.iter().map(|&i| y[i]).collect();
                let x = matrix(&x, chunk.len(), od, &self.device);
                let t = vector_f64(&t, &self.device).reshape([chunk.len(), 1]);
                let loss = (self.network.forward(x) - t).powi_scalar(2).mean();
                let network = self.network.clone();
                self.network = self.optimizer.step(network, loss);
            }
        }
        Ok(())
    }
}
