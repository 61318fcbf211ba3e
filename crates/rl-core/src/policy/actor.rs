//! Actors: host-side, thread-safe copies of a policy that samplers roll out.
//!
//! A [`Policy`](super::Policy) is a burn module, built for batched and differentiable
//! computation; a rollout asks it for one action at a time, where a tensor's bookkeeping costs
//! more than the arithmetic (about 7.6 us per forward at batch 1 against about 1 us by hand,
//! `../shared/reference/NOTES.md`). An [`Actor`] is the same function as plain `f32` vectors:
//! cheap to call, `Send + Sync` (every sampler worker shares one), and frozen: it is a snapshot
//! taken once per batch with [`Policy::actor`](super::Policy::actor).

use rand::Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

use rl_kernels::HostLayer;

use crate::normalizer::{CLIP, ObservationNormalizer};

/// A stochastic policy's action distribution, evaluated on the host: a diagonal Gaussian with
/// mean and log-std given per observation.
///
/// ```
/// use rl_core::{Actor, GaussianMlpConfig, GaussianMlpPolicy, Policy};
/// use rand::SeedableRng;
/// let policy = GaussianMlpPolicy::new(3, 2, &GaussianMlpConfig::default(), 0, &rl_core::tensor::cpu_device()).unwrap();
/// let actor = policy.actor();
/// let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
/// assert_eq!(actor.sample_action(&[0.1, 0.2, 0.3], &mut rng).len(), 2);
/// // The same function as the policy's tensors compute, up to rounding.
/// let (tensor_mean, _) = policy.mean_and_log_std(&[0.1, 0.2, 0.3]);
/// let (host_mean, _) = actor.mean_and_log_std(&[0.1, 0.2, 0.3]);
/// assert!(tensor_mean.iter().zip(&host_mean).all(|(a, b)| (a - b).abs() < 1e-5));
/// ```
pub trait Actor: Send + Sync {
    /// Length of an observation.
    fn observation_dim(&self) -> usize;

    /// Length of an action.
    fn action_dim(&self) -> usize;

    /// The distribution's mean and log-std at one observation.
    fn mean_and_log_std(&self, observation: &[f32]) -> (Vec<f32>, Vec<f32>);

    /// Samples one action: `mean + exp(log_std) * noise`, noise standard normal from `rng`.
    fn sample_action<R: Rng + ?Sized>(&self, observation: &[f32], rng: &mut R) -> Vec<f32> {
        let (mean, log_std) = self.mean_and_log_std(observation);
        gaussian_sample(&mean, &log_std, rng)
    }

    /// The distribution's mean: the action used for evaluation.
    fn deterministic_action(&self, observation: &[f32]) -> Vec<f32> {
        self.mean_and_log_std(observation).0
    }
}

/// `mean + exp(log_std) * noise`, one standard-normal draw from `rng` per dimension: the
/// sampling rule of [`Actor::sample_action`] and [`Policy::sample_action`](super::Policy::sample_action).
pub(crate) fn gaussian_sample<R: Rng + ?Sized>(
    mean: &[f32],
    log_std: &[f32],
    rng: &mut R,
) -> Vec<f32> {
    mean.iter()
        .zip(log_std)
        .map(|(m, s)| m + s.exp() * rng.sample::<f32, _>(StandardNormal))
        .collect()
}

/// An [`Mlp`](super::Mlp) copied to the host: tanh hidden layers, linear output.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MlpActor {
    layers: Vec<HostLayer>,
    input_size: usize,
}

impl MlpActor {
    /// A host copy of `mlp`'s current weights.
    pub fn new(mlp: &super::Mlp) -> Self {
        Self {
            layers: mlp.layers.iter().map(HostLayer::of).collect(),
            input_size: mlp.input_size(),
        }
    }

    /// The network's output at one input.
    pub fn forward(&self, x: &[f32]) -> Vec<f32> {
        let last = self.layers.len() - 1;
        let mut h = x.to_vec();
        for (i, layer) in self.layers.iter().enumerate() {
            h = layer.forward(&h);
            if i < last {
                h.iter_mut().for_each(|v| *v = v.tanh());
            }
        }
        h
    }

    /// The input width.
    pub fn input_size(&self) -> usize {
        self.input_size
    }

    /// The output width.
    pub fn output_size(&self) -> usize {
        self.layers.last().map_or(0, HostLayer::fan_out)
    }
}

/// A [`GaussianMlpPolicy`](super::GaussianMlpPolicy) on the host: its observation filter
/// (frozen), mean network and log-std.
///
/// Serialisable (serde), so that a distributed sampler can ship the snapshot to other
/// processes; JSON round-trips it exactly (every `f32` is written in its shortest exact form).
///
/// ```
/// use rl_core::{GaussianMlpActor, GaussianMlpConfig, GaussianMlpPolicy, Policy};
/// let policy = GaussianMlpPolicy::new(3, 2, &GaussianMlpConfig::default(), 0, &rl_core::tensor::cpu_device()).unwrap();
/// let actor = policy.actor();
/// let bytes = serde_json::to_vec(&actor).unwrap();
/// assert_eq!(serde_json::from_slice::<GaussianMlpActor>(&bytes).unwrap(), actor);
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GaussianMlpActor {
    mean_network: MlpActor,
    log_std: Vec<f32>,
    /// `(shift, scale)` of the observation filter: `clip((o - shift) * scale)`.
    filter: Option<(Vec<f32>, Vec<f32>)>,
}

impl GaussianMlpActor {
    pub(crate) fn new(
        mean_network: MlpActor,
        log_std: Vec<f32>,
        normalizer: Option<&ObservationNormalizer>,
    ) -> Self {
        Self {
            mean_network,
            log_std,
            filter: normalizer.map(ObservationNormalizer::shift_and_scale),
        }
    }
}

impl Actor for GaussianMlpActor {
    fn observation_dim(&self) -> usize {
        self.mean_network.input_size()
    }

    fn action_dim(&self) -> usize {
        self.log_std.len()
    }

    fn mean_and_log_std(&self, observation: &[f32]) -> (Vec<f32>, Vec<f32>) {
        let mean = match &self.filter {
            None => self.mean_network.forward(observation),
            Some((shift, scale)) => {
                // The same f32 operations as `ObservationNormalizer::normalize`.
                let x: Vec<f32> = observation
                    .iter()
                    .zip(shift.iter().zip(scale))
                    .map(|(&o, (&s, &k))| ((o - s) * k).clamp(-CLIP as f32, CLIP as f32))
                    .collect();
                self.mean_network.forward(&x)
            }
        };
        (mean, self.log_std.clone())
    }
}
