//! An MLP value function trained by Adam on the value targets.

use burn::prelude::*;
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::Baseline;
use crate::optimizer::HostAdam;
use crate::policy::{HostMlp, Mlp, MlpPasses};
use crate::sampler::{Batch, Path};
use crate::tensor::{autodiff_device, matrix, to_vec_f64};
use crate::{Result, error::ensure_finite};

/// Settings of [`MlpBaseline`] (defaults close to Stable-Baselines3's TRPO critic).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MlpBaselineConfig {
    /// Widths of the tanh hidden layers.
    pub hidden_sizes: Vec<usize>,
    /// Adam's learning rate.
    pub learning_rate: f64,
    /// Passes over the batch per fit.
    pub epochs: usize,
    /// Minibatch size.
    pub minibatch_size: usize,
    /// Standardise the inputs by each fitted batch's mean and std (garage's
    /// `normalize_inputs`), so raw observations of very different scales train alike.
    #[serde(default)]
    pub normalize_inputs: bool,
    /// Fit standardised targets and scale predictions back (garage's `normalize_outputs`), so
    /// returns in the hundreds train as fast as returns near one.
    #[serde(default)]
    pub normalize_outputs: bool,
}

impl Default for MlpBaselineConfig {
    fn default() -> Self {
        Self {
            hidden_sizes: vec![64, 64],
            learning_rate: 1e-3,
            epochs: 20,
            minibatch_size: 128,
            normalize_inputs: false,
            normalize_outputs: false,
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
    optimizer: HostAdam,
    config: MlpBaselineConfig,
    rng: ChaCha8Rng,
    device: Device,
    /// `x -> (x - shift) * scale` on the inputs (identity until fitted with normalisation).
    input_shift: Vec<f32>,
    input_scale: Vec<f32>,
    /// `y = mean + std * network output`.
    output_mean: f64,
    output_std: f64,
}

impl MlpBaseline {
    /// An untrained value network for observations of length `observation_dim`, on the
    /// default CPU device.
    pub fn new(observation_dim: usize, config: MlpBaselineConfig, seed: u64) -> Self {
        Self::on_device(observation_dim, config, seed, &autodiff_device())
    }

    /// [`MlpBaseline::new`] on `device` (an autodiff device: it is trained), e.g. another
    /// burn backend's.
    pub fn on_device(
        observation_dim: usize,
        config: MlpBaselineConfig,
        seed: u64,
        device: &Device,
    ) -> Self {
        let device = device.clone();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut sizes = vec![observation_dim];
        sizes.extend(&config.hidden_sizes);
        sizes.push(1);
        let network = Mlp::new(&sizes, 1.0, &mut rng, &device);
        Self {
            network,
            optimizer: HostAdam::new(config.learning_rate, 2 * (sizes.len() - 1)),
            config,
            rng,
            device,
            input_shift: vec![0.0; observation_dim],
            input_scale: vec![1.0; observation_dim],
            output_mean: 0.0,
            output_std: 1.0,
        }
    }

    /// The network's input for row-major observations.
    fn inputs(&self, observations: &[f32]) -> Vec<f32> {
        if !self.config.normalize_inputs {
            return observations.to_vec();
        }
        let d = self.input_shift.len();
        observations
            .chunks_exact(d)
            .flat_map(|row| {
                row.iter()
                    .zip(self.input_shift.iter().zip(&self.input_scale))
                    .map(|(&x, (&s, &k))| (x - s) * k)
            })
            .collect()
    }

    /// `V` for a `[N, observation_dim]` row-major batch.
    pub fn values(&self, observations: &[f32], rows: usize) -> Vec<f64> {
        let net = self.network.valid();
        let obs = matrix(
            &self.inputs(observations),
            rows,
            observations.len() / rows.max(1),
            &self.device.clone().without_autodiff(),
        );
        to_vec_f64(net.forward(obs))
            .into_iter()
            .map(|v| self.output_mean + self.output_std * v)
            .collect()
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
        let mut y: Vec<f64> = targets.iter().flatten().copied().collect();
        if self.config.normalize_inputs {
            let (mean, std) = column_mean_std(&obs, od);
            self.input_shift = mean.iter().map(|&m| m as f32).collect();
            self.input_scale = std.iter().map(|&s| (1.0 / s) as f32).collect();
        }
        let obs = self.inputs(&obs);
        if self.config.normalize_outputs {
            let (mean, std) = mean_std(&y);
            (self.output_mean, self.output_std) = (mean, std);
            for v in &mut y {
                *v = (*v - mean) / std;
            }
        }
        let mut order: Vec<usize> = (0..y.len()).collect();
        let mb = self.config.minibatch_size.max(1);
        // On the host: the same f32 steps as burn's autodiff and Adam on ndarray, without a
        // tensor per operation (see `HostMlp`).
        let mut network = HostMlp::of(&self.network);
        let mut passes = MlpPasses::default();
        let mut gradients = network.gradient_buffers();
        let (mut x, mut output_gradient) = (Vec::new(), Vec::new());
        for _ in 0..self.config.epochs {
            order.shuffle(&mut self.rng);
            for chunk in order.chunks(mb) {
                x.clear();
                x.extend(chunk.iter().flat_map(|&i| &obs[i * od..(i + 1) * od]));
                let values = network.forward(&x, chunk.len(), &mut passes);
                // The gradient of mean((V(x) - t)^2) as burn's autodiff forms it: the residual
                // times 1/n (the mean), twice (the square x * x: two equal products).
                let scale = (1.0 / chunk.len() as f64) as f32;
                output_gradient.clear();
                output_gradient.extend(values.iter().zip(chunk).map(|(&v, &i)| {
                    let half = (v - y[i] as f32) * scale;
                    half + half
                }));
                network.parameter_gradients(&mut passes, &output_gradient, &mut gradients);
                for (index, (values, gradient)) in
                    network.parameters_mut().zip(&gradients).enumerate()
                {
                    self.optimizer.step(index, values, gradient);
                }
            }
        }
        self.network = network.write_into(self.network.clone());
        Ok(())
    }
}

/// Per-column mean and std (floored at 1e-6) of row-major `rows` of width `d`.
fn column_mean_std(rows: &[f32], d: usize) -> (Vec<f64>, Vec<f64>) {
    let n = (rows.len() / d.max(1)).max(1) as f64;
    let mut mean = vec![0.0; d];
    for row in rows.chunks_exact(d) {
        for (m, &x) in mean.iter_mut().zip(row) {
            *m += x as f64 / n;
        }
    }
    let mut var = vec![0.0; d];
    for row in rows.chunks_exact(d) {
        for ((v, &x), m) in var.iter_mut().zip(row).zip(&mean) {
            *v += (x as f64 - m).powi(2) / n;
        }
    }
    (mean, var.into_iter().map(|v| v.sqrt().max(1e-6)).collect())
}

/// Mean and std (floored at 1e-6) of `values`.
fn mean_std(values: &[f64]) -> (f64, f64) {
    let n = values.len().max(1) as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
    (mean, var.sqrt().max(1e-6))
}

/// What an [`MlpBaseline`] carries between fits: the network (with the parameter ids Adam's
/// moments refer to), Adam, the minibatch shuffler and the input and output scalings.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct MlpBaselineState {
    network: crate::flat::ModuleState,
    optimizer: serde_json::Value,
    rng: crate::resume::RngState,
    input_shift: Vec<f32>,
    input_scale: Vec<f32>,
    output_mean: f64,
    output_std: f64,
}

impl crate::resume::Resumable for MlpBaseline {
    fn state(&self) -> Result<serde_json::Value> {
        crate::resume::encode(
            &MlpBaselineState {
                network: crate::flat::ModuleState::of(&self.network),
                optimizer: self.optimizer.state(&self.network.recorded_parameters())?,
                rng: crate::resume::RngState::of(&self.rng),
                input_shift: self.input_shift.clone(),
                input_scale: self.input_scale.clone(),
                output_mean: self.output_mean,
                output_std: self.output_std,
            },
            "MLP baseline",
        )
    }

    fn restore(&mut self, state: &serde_json::Value) -> Result<()> {
        let state: MlpBaselineState = crate::resume::decode(state, "MLP baseline")?;
        let d = self.input_shift.len();
        crate::resume::ensure(
            state.input_shift.len() == d && state.input_scale.len() == d,
            || {
                format!(
                    "MLP baseline: saved for {} observations, this one has {d}",
                    state.input_shift.len()
                )
            },
        )?;
        ensure_finite(
            state
                .input_shift
                .iter()
                .chain(&state.input_scale)
                .map(|&x| f64::from(x))
                .chain([state.output_mean, state.output_std]),
            "the saved MLP baseline's scalings",
        )?;
        let network = state
            .network
            .apply(self.network.clone())
            .map_err(|e| crate::RlError::State(format!("MLP baseline: {e}")))?;
        let rng = state.rng.try_generator()?;
        let mut optimizer = self.optimizer.clone();
        optimizer.restore(&state.optimizer, &network.recorded_parameters())?;
        (self.network, self.optimizer, self.rng) = (network, optimizer, rng);
        (self.input_shift, self.input_scale) = (state.input_shift, state.input_scale);
        (self.output_mean, self.output_std) = (state.output_mean, state.output_std);
        Ok(())
    }
}
