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

use super::Exploration;
use super::exploration::{state_dependent_noise, state_dependent_variances};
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

    /// Samples the action at `step` of a path, `noise` being the path's exploration state
    /// (empty at its start, kept by the sampler from step to step): what a policy whose noise
    /// is correlated in time (gSDE, [`super::Exploration`]) needs. By default independent
    /// noise, [`Actor::sample_action`].
    fn sample_action_in_path<R: Rng + ?Sized>(
        &self,
        observation: &[f32],
        step: usize,
        noise: &mut Vec<f32>,
        rng: &mut R,
    ) -> Vec<f32> {
        let _ = (step, noise);
        self.sample_action(observation, rng)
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
        self.forward_with_features(x).0
    }

    /// The network's output at one input, and the last layer's input (the last hidden
    /// layer's tanh output, or `x` itself without hidden layers).
    pub fn forward_with_features(&self, x: &[f32]) -> (Vec<f32>, Vec<f32>) {
        let (last, hidden) = self.layers.split_last().expect("at least one layer");
        let mut h = x.to_vec();
        for layer in hidden {
            h = layer.forward(&h);
            h.iter_mut().for_each(|v| *v = v.tanh());
        }
        (last.forward(&h), h)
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
/// (frozen), mean network, log-std and exploration.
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
    /// One per action dimension, or with gSDE the `[latent, action]` matrix `ln sigma`.
    log_std: Vec<f32>,
    /// `(shift, scale)` of the observation filter: `clip((o - shift) * scale)`.
    filter: Option<(Vec<f32>, Vec<f32>)>,
    #[serde(default, skip_serializing_if = "Exploration::is_independent")]
    exploration: Exploration,
}

impl GaussianMlpActor {
    pub(crate) fn new(
        mean_network: MlpActor,
        log_std: Vec<f32>,
        normalizer: Option<&ObservationNormalizer>,
        exploration: Exploration,
    ) -> Self {
        Self {
            mean_network,
            log_std,
            filter: normalizer.map(ObservationNormalizer::shift_and_scale),
            exploration,
        }
    }

    /// The mean and the last hidden features at one observation (through the filter).
    fn mean_and_features(&self, observation: &[f32]) -> (Vec<f32>, Vec<f32>) {
        match &self.filter {
            None => self.mean_network.forward_with_features(observation),
            Some((shift, scale)) => {
                // The same f32 operations as `ObservationNormalizer::normalize`.
                let x: Vec<f32> = observation
                    .iter()
                    .zip(shift.iter().zip(scale))
                    .map(|(&o, (&s, &k))| ((o - s) * k).clamp(-CLIP as f32, CLIP as f32))
                    .collect();
                self.mean_network.forward_with_features(&x)
            }
        }
    }
}

impl Actor for GaussianMlpActor {
    fn observation_dim(&self) -> usize {
        self.mean_network.input_size()
    }

    fn action_dim(&self) -> usize {
        self.mean_network.output_size()
    }

    fn mean_and_log_std(&self, observation: &[f32]) -> (Vec<f32>, Vec<f32>) {
        let (mean, features) = self.mean_and_features(observation);
        let log_std = match self.exploration {
            Exploration::Independent => self.log_std.clone(),
            Exploration::StateDependent { .. } => {
                state_dependent_variances(&features, 1, &self.log_std, mean.len())
                    .iter()
                    .map(|v| (0.5 * v.ln()) as f32)
                    .collect()
            }
        };
        (mean, log_std)
    }

    fn sample_action_in_path<R: Rng + ?Sized>(
        &self,
        observation: &[f32],
        step: usize,
        noise: &mut Vec<f32>,
        rng: &mut R,
    ) -> Vec<f32> {
        let Exploration::StateDependent { resample_every } = self.exploration else {
            return self.sample_action(observation, rng);
        };
        let (mut action, features) = self.mean_and_features(observation);
        let e = state_dependent_noise(
            &features,
            &self.log_std,
            action.len(),
            resample_every,
            step,
            noise,
            rng,
        );
        action.iter_mut().zip(e).for_each(|(a, e)| *a += e);
        action
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{GaussianMlpConfig, GaussianMlpPolicy, Policy};
    use rand::SeedableRng;

    #[test]
    fn a_gsde_actor_is_its_policy_and_holds_its_noise() {
        let config = GaussianMlpConfig {
            hidden_sizes: vec![8, 8],
            init_std: 0.4,
            exploration: Exploration::StateDependent { resample_every: 3 },
            ..GaussianMlpConfig::default()
        };
        let device = crate::tensor::cpu_device();
        let policy = GaussianMlpPolicy::new(3, 2, &config, 4, &device).unwrap();
        let actor = policy.actor();
        let (o1, o2) = ([0.3f32, -0.2, 0.9], [-1.0f32, 0.5, 0.1]);
        for o in [o1, o2] {
            let (pm, ps) = policy.mean_and_log_std(&o);
            let (am, ls) = actor.mean_and_log_std(&o);
            let close = |a: &[f32], b: &[f32]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-5);
            assert!(close(&pm, &am) && close(&ps, &ls), "{ps:?} against {ls:?}");
        }
        // Same state, same held noise: the same action until the matrix is drawn again.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let mut noise = Vec::new();
        let a0 = actor.sample_action_in_path(&o1, 0, &mut noise, &mut rng);
        assert_eq!(
            actor.sample_action_in_path(&o1, 1, &mut noise, &mut rng),
            a0
        );
        assert_eq!(
            actor.sample_action_in_path(&o1, 2, &mut noise, &mut rng),
            a0
        );
        assert_ne!(
            actor.sample_action_in_path(&o1, 3, &mut noise, &mut rng),
            a0
        );
        // The held matrix gives another state its own noise, phi(s)^T E.
        let mut other = noise.clone();
        let b = actor.sample_action_in_path(&o2, 4, &mut other, &mut rng);
        let (mean, features) = actor.mean_and_features(&o2);
        for j in 0..2 {
            let e: f32 = features
                .iter()
                .enumerate()
                .map(|(i, p)| p * noise[i * 2 + j])
                .sum();
            assert!((b[j] - mean[j] - e).abs() < 1e-5);
        }
    }
}
