//! An MLP value function trained by Adam on the value targets.

use burn::prelude::*;
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::Baseline;
use crate::optimizer::{HostAdam, HostAdamExt};
use crate::policy::{HostMlp, Mlp, MlpPasses};
use crate::sampler::{Batch, Path};
use crate::tensor::{autodiff_device, matrix, to_vec_f64, vector_f64};
use crate::{FirstOrderOptimizer, Result, error::ensure_finite};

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
/// Minibatches are shuffled with the baseline's own seeded generator (deterministic). On
/// burn-ndarray in `f32` (the default device) the epochs run on the host ([`HostMlp`],
/// [`HostAdam`]): the steps tensor operations would take, bit for bit, without a tensor per
/// operation; on any other device, in tensor operations there.
///
/// ```
/// use rl_core::{MlpBaseline, MlpBaselineConfig};
/// let b = MlpBaseline::new(3, MlpBaselineConfig::default(), 0);
/// ```
pub struct MlpBaseline {
    network: Mlp,
    optimizer: Training,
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
            optimizer: Training::for_network(&network, config.learning_rate),
            network,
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
        let data = FitData {
            observations: &obs,
            observation_dim: od,
            targets: &y,
            epochs: self.config.epochs,
            minibatch_size: self.config.minibatch_size.max(1),
        };
        self.network = match &mut self.optimizer {
            Training::Host(adam) => data.fit_on_host(self.network.clone(), adam, &mut self.rng),
            Training::Tensors(adam) => {
                data.fit_with_tensors(self.network.clone(), adam, &mut self.rng)
            }
        };
        Ok(())
    }
}

/// How an [`MlpBaseline`]'s Adam steps are taken: on the host where that is burn-ndarray's
/// `f32` arithmetic (the same steps, bit for bit, without a tensor per operation), else in
/// tensor operations on the network's device (another backend, `f64`). Both keep Adam's state
/// in burn's record format, so a saved state restores into either.
#[derive(Clone)]
enum Training {
    Host(HostAdam),
    Tensors(FirstOrderOptimizer),
}

impl Training {
    fn for_network(network: &Mlp, learning_rate: f64) -> Self {
        let weight = network.layers[0].weight.val();
        if rl_kernels::is_ndarray_f32(&weight) {
            Self::Host(HostAdam::new(learning_rate, 2 * network.layers.len()))
        } else {
            Self::Tensors(FirstOrderOptimizer::adam(learning_rate))
        }
    }

    fn state(&self, network: &Mlp) -> Result<serde_json::Value> {
        match self {
            Self::Host(adam) => adam.state(&network.recorded_parameters()),
            Self::Tensors(adam) => crate::resume::Resumable::state(adam),
        }
    }

    fn restore(&mut self, state: &serde_json::Value, network: &Mlp) -> Result<()> {
        match self {
            Self::Host(adam) => adam.restore(state, &network.recorded_parameters()),
            Self::Tensors(adam) => crate::resume::Resumable::restore(adam, state),
        }
    }
}

/// One fit's minibatch Adam epochs on the squared error to the targets.
struct FitData<'a> {
    /// Row-major network inputs.
    observations: &'a [f32],
    observation_dim: usize,
    targets: &'a [f64],
    epochs: usize,
    minibatch_size: usize,
}

impl FitData<'_> {
    /// The inputs of the minibatch `rows`, row-major, into `x`.
    fn gather(&self, rows: &[usize], x: &mut Vec<f32>) {
        let d = self.observation_dim;
        x.clear();
        x.extend(
            rows.iter()
                .flat_map(|&i| &self.observations[i * d..(i + 1) * d]),
        );
    }

    /// The epochs on the host ([`HostMlp`], [`HostAdam`]).
    fn fit_on_host(&self, mut network: Mlp, adam: &mut HostAdam, rng: &mut ChaCha8Rng) -> Mlp {
        let mut host = HostMlp::of(&network.layers);
        let mut passes = MlpPasses::default();
        let mut gradients = host.gradient_buffers();
        let (mut x, mut output_gradient) = (Vec::new(), Vec::new());
        let mut order: Vec<usize> = (0..self.targets.len()).collect();
        for _ in 0..self.epochs {
            order.shuffle(rng);
            for chunk in order.chunks(self.minibatch_size) {
                self.gather(chunk, &mut x);
                let values = host.forward(&x, chunk.len(), &mut passes);
                // The gradient of mean((V(x) - t)^2) as burn's autodiff forms it: the residual
                // times 1/n (the mean), twice (the square x * x: two equal products).
                let scale = (1.0 / chunk.len() as f64) as f32;
                output_gradient.clear();
                output_gradient.extend(values.iter().zip(chunk).map(|(&v, &i)| {
                    let half = (v - self.targets[i] as f32) * scale;
                    half + half
                }));
                host.parameter_gradients(&mut passes, &output_gradient, &mut gradients);
                for (index, (values, gradient)) in host.parameters_mut().zip(&gradients).enumerate()
                {
                    adam.step(index, values, gradient);
                }
            }
        }
        host.write_into(&mut network.layers);
        network
    }

    /// The same epochs in tensor operations on the network's device.
    fn fit_with_tensors(
        &self,
        mut network: Mlp,
        adam: &mut FirstOrderOptimizer,
        rng: &mut ChaCha8Rng,
    ) -> Mlp {
        let plain = network.layers[0].weight.val().device().without_autodiff();
        let mut x = Vec::new();
        let mut order: Vec<usize> = (0..self.targets.len()).collect();
        for _ in 0..self.epochs {
            order.shuffle(rng);
            for chunk in order.chunks(self.minibatch_size) {
                self.gather(chunk, &mut x);
                let t: Vec<f64> = chunk.iter().map(|&i| self.targets[i]).collect();
                let x = matrix(&x, chunk.len(), self.observation_dim, &plain);
                let t = vector_f64(&t, &plain).reshape([chunk.len(), 1]);
                // The gradient of mean((V(x) - t)^2), by hand with the operations and in the
                // order burn's autodiff uses (mean: 1/n; the square x * x: the sum of two equal
                // products; then the network's reverse pass), so the steps are the ones
                // autodiff would take, bit for bit, at a fraction of the cost.
                let inputs = network.layer_inputs(x);
                let residual = network.output_at(&inputs) - t;
                let half = residual.mul_scalar(1.0 / chunk.len() as f64);
                let gradients = network.parameter_gradients_at(&inputs, half.clone() + half);
                let gradients = network.gradients_params(gradients);
                network = adam.step_with_gradients(network, gradients);
            }
        }
        network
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
                optimizer: self.optimizer.state(&self.network)?,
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
        optimizer.restore(&state.optimizer, &network)?;
        (self.network, self.optimizer, self.rng) = (network, optimizer, rng);
        (self.input_shift, self.input_scale) = (state.input_shift, state.input_scale);
        (self.output_mean, self.output_std) = (state.output_mean, state.output_std);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flat::flat_params;
    use crate::resume::Resumable;
    use rand::Rng;

    /// Two paths of pendulum-like observations and targets.
    fn batch_and_targets(seed: u64) -> (Batch, Vec<Vec<f64>>) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let path = |len: usize, rng: &mut ChaCha8Rng| Path {
            observations: (0..3 * len).map(|_| rng.random_range(-8.0..8.0)).collect(),
            actions: vec![0.0; len],
            rewards: vec![0.0; len],
            final_observation: vec![0.0; 3],
            terminated: false,
            truncated: true,
        };
        let paths = vec![path(200, &mut rng), path(137, &mut rng)];
        let targets = paths
            .iter()
            .map(|p| {
                (0..p.len())
                    .map(|_| rng.random_range(-300.0..0.0))
                    .collect()
            })
            .collect();
        (
            Batch {
                paths,
                observation_dim: 3,
                action_dim: 1,
            },
            targets,
        )
    }

    #[test]
    fn host_and_tensor_fits_take_the_same_steps_bit_for_bit() {
        for normalize in [false, true] {
            let config = MlpBaselineConfig {
                epochs: 3,
                minibatch_size: 64,
                normalize_inputs: normalize,
                normalize_outputs: normalize,
                ..MlpBaselineConfig::default()
            };
            let mut host = MlpBaseline::new(3, config.clone(), 9);
            assert!(matches!(host.optimizer, Training::Host(_)));
            let mut tensors = MlpBaseline::new(3, config, 9);
            tensors.optimizer = Training::Tensors(FirstOrderOptimizer::adam(1e-3));
            for seed in 0..2 {
                let (batch, targets) = batch_and_targets(seed);
                host.fit(&batch, &targets).unwrap();
                tensors.fit(&batch, &targets).unwrap();
            }
            let bits = |b: &MlpBaseline| -> Vec<u64> {
                flat_params(&b.network)
                    .iter()
                    .map(|v| v.to_bits())
                    .collect()
            };
            assert_eq!(bits(&host), bits(&tensors), "normalize {normalize}");
            // Either one's saved Adam state restores into the other's kind.
            let mut restored = MlpBaseline::new(3, host.config.clone(), 0);
            restored.restore(&tensors.state().unwrap()).unwrap();
            let (Training::Host(a), Training::Host(b)) = (&restored.optimizer, &host.optimizer)
            else {
                panic!("ndarray f32 baselines train on the host")
            };
            assert_eq!(a, b);
        }
    }
}
