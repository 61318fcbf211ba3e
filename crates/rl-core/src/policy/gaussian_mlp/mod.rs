//! rllab's `GaussianMLPPolicy`: an MLP mean and a state-independent learnable log-std; or,
//! as an option, Stable-Baselines3's gSDE std ([`Exploration::StateDependent`]).

use burn::module::{Module, Param};
use burn::prelude::*;
use rand::SeedableRng;
use serde::{Deserialize, Serialize};

use super::exploration::VARIANCE_EPSILON;
use super::{DiagGaussian, Exploration, Mlp, Policy, StdSchedule};
use crate::normalizer::{CLIP, ObservationNormalizer};
use crate::tensor::{to_vec_f32, to_vec_f64, vector_f64};
use crate::{Result, RlError};

mod fisher;

/// How to build a [`GaussianMlpPolicy`].
///
/// ```
/// let config = rl_core::GaussianMlpConfig::default();
/// assert_eq!(config.hidden_sizes, vec![32, 32]); // as in the Cassie study
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GaussianMlpConfig {
    /// Widths of the tanh hidden layers.
    pub hidden_sizes: Vec<usize>,
    /// The initial standard deviation of every action dimension (the study used 2.0); with
    /// gSDE the initial `sigma[i][j]` of every feature and dimension (RL Zoo's TRPO Pendulum:
    /// `log_std_init = -2`, i.e. 0.135).
    pub init_std: f64,
    /// The smallest std the policy can reach: log-std is kept at or above `ln(min_std)`, so the
    /// std cannot underflow to zero (and log-likelihoods cannot blow up).
    pub min_std: f64,
    /// The largest std the policy can reach: log-std is kept at or below `ln(max_std)`, so the
    /// std cannot overflow.
    pub max_std: f64,
    /// Scale of the output layer's initial weights: small values start the mean near zero.
    pub output_scale: f32,
    /// Feed the network running-normalised observations (see [`crate::normalizer`]); the
    /// algorithm updates the filter from every batch. Off by default (rllab's default).
    #[serde(default)]
    pub normalize_observations: bool,
    /// With `normalize_observations`: each filter update also rescales the first layer (its
    /// weights by `std_old / std_new`, its bias by the shifted mean) so that the policy's
    /// actions stay what they were, as PopArt does for value targets (van Hasselt et al.,
    /// 2016). Then only the algorithm's step changes the policy, inside its trust region or
    /// clip range: a plain filter update after a batch of falls moved the operational-space
    /// Cassie policy by a KL of 0.10, five times TRPO's radius (docs/findings/collapse.md,
    /// "Collapse after success"). The first batch's update, from the identity filter, is not
    /// undone.
    /// Exact up to f32 rounding and the filter's clip at +-10 std. Off by default.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub keep_actions_on_filter_update: bool,
    /// Independent noise per step (the default), or gSDE (see [`Exploration`]).
    #[serde(default, skip_serializing_if = "Exploration::is_independent")]
    pub exploration: Exploration,
    /// A ceiling on the std that falls with the env steps trained (see [`StdSchedule`]);
    /// none by default (the std is learned, bounded by `min_std` and `max_std` alone).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub std_schedule: Option<StdSchedule>,
}

impl Default for GaussianMlpConfig {
    fn default() -> Self {
        Self {
            hidden_sizes: vec![32, 32],
            init_std: 1.0,
            min_std: 1e-3,
            max_std: 100.0,
            output_scale: 0.1,
            normalize_observations: false,
            keep_actions_on_filter_update: false,
            exploration: Exploration::Independent,
            std_schedule: None,
        }
    }
}

impl GaussianMlpConfig {
    /// Checks the values.
    ///
    /// # Errors
    /// [`RlError::InvalidConfig`] naming the bad field.
    pub fn validate(&self) -> Result<()> {
        let ok = |c: bool, msg: &str| {
            if c {
                Ok(())
            } else {
                Err(RlError::InvalidConfig(msg.into()))
            }
        };
        ok(
            self.hidden_sizes.iter().all(|&h| h > 0),
            "hidden_sizes must be positive",
        )?;
        ok(
            self.min_std > 0.0 && self.min_std.is_finite(),
            "min_std must be positive and finite",
        )?;
        ok(
            self.max_std.is_finite() && self.max_std > self.min_std,
            "max_std must be finite and above min_std",
        )?;
        ok(
            self.init_std >= self.min_std && self.init_std <= self.max_std,
            "init_std must lie in [min_std, max_std]",
        )?;
        ok(self.output_scale.is_finite(), "output_scale must be finite")?;
        ok(
            !self.keep_actions_on_filter_update || self.normalize_observations,
            "keep_actions_on_filter_update needs normalize_observations (there is no filter to update)",
        )?;
        if let Some(schedule) = &self.std_schedule {
            schedule.validate(self.init_std, self.min_std)?;
        }
        if let Exploration::StateDependent { resample_every } = self.exploration {
            ok(
                resample_every >= 1,
                "exploration.resample_every must be at least 1",
            )?;
            ok(
                !self.hidden_sizes.is_empty(),
                "state-dependent exploration needs a hidden layer (its features)",
            )?;
        }
        Ok(())
    }

    /// How many log-std parameters a policy with this config has for `action_dim` actions:
    /// one per dimension, or with gSDE one per last-hidden feature and dimension.
    pub fn log_std_len(&self, action_dim: usize) -> usize {
        match self.exploration {
            Exploration::Independent => action_dim,
            Exploration::StateDependent { .. } => {
                self.hidden_sizes.last().copied().unwrap_or(0) * action_dim
            }
        }
    }
}

/// A Gaussian policy `a ~ N(mlp(s), diag(exp(log_std))^2)`; with gSDE
/// ([`Exploration::StateDependent`]) the std depends on the state through the network's last
/// hidden features.
///
/// ```
/// use rl_core::{GaussianMlpConfig, GaussianMlpPolicy, Policy};
/// let policy = GaussianMlpPolicy::new(3, 1, &GaussianMlpConfig::default(), 42, &rl_core::tensor::cpu_device()).unwrap();
/// assert_eq!(policy.flat_params().len(), 3 * 32 + 32 + 32 * 32 + 32 + 32 + 1 + 1);
/// let a = policy.deterministic_action(&[0.1, 0.2, 0.3]);
/// assert_eq!(a.len(), 1);
/// ```
#[derive(Module, Debug)]
pub struct GaussianMlpPolicy {
    /// The mean network.
    pub mean_network: Mlp,
    /// Log standard deviations, one per action dimension; with gSDE the `[latent, action]`
    /// matrix `ln sigma`, row-major.
    pub log_std: Param<Tensor<1>>,
    #[module(skip)]
    config: GaussianMlpConfig,
    #[module(skip)]
    normalizer: Option<ObservationNormalizer>,
}

impl GaussianMlpPolicy {
    /// A new policy with weights drawn from `seed`.
    ///
    /// # Errors
    /// If the config is invalid or a dimension is zero.
    pub fn new(
        observation_dim: usize,
        action_dim: usize,
        config: &GaussianMlpConfig,
        seed: u64,
        device: &Device,
    ) -> Result<Self> {
        config.validate()?;
        if observation_dim == 0 || action_dim == 0 {
            return Err(RlError::InvalidConfig(
                "observation and action dims must be positive".into(),
            ));
        }
        let mut sizes = vec![observation_dim];
        sizes.extend(&config.hidden_sizes);
        sizes.push(action_dim);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let mean_network = Mlp::new(&sizes, config.output_scale, &mut rng, device);
        let log_std = vector_f64(
            &vec![config.init_std.ln(); config.log_std_len(action_dim)],
            device,
        );
        Ok(Self {
            mean_network,
            log_std: Param::from_tensor(log_std),
            config: config.clone(),
            normalizer: config
                .normalize_observations
                .then(|| ObservationNormalizer::new(observation_dim)),
        })
    }

    /// The config this policy was built from.
    pub fn config(&self) -> &GaussianMlpConfig {
        &self.config
    }

    /// The current standard deviations (with gSDE the `sigma[i][j]`, not a state's std).
    pub fn std(&self) -> Vec<f64> {
        to_vec_f64(self.log_std.val())
            .into_iter()
            .map(f64::exp)
            .collect()
    }

    /// The observation filter, when the config asks for one.
    pub fn normalizer(&self) -> Option<&ObservationNormalizer> {
        self.normalizer.as_ref()
    }

    /// Adds `observations` (row-major) to the observation filter; nothing without one. With
    /// [`GaussianMlpConfig::keep_actions_on_filter_update`] (and a filter that has seen a batch
    /// before) the first layer is rescaled so that every action stays the same.
    pub fn update_normalizer(&mut self, observations: &[f32]) {
        let Some(n) = &mut self.normalizer else {
            return;
        };
        let before = (self.config.keep_actions_on_filter_update && n.count() > 0.0)
            .then(|| n.shift_and_scale());
        n.update(observations);
        if let Some(before) = before {
            let after = n.shift_and_scale();
            self.keep_first_layer_output(before, after);
        }
    }

    /// Rescales the first layer so that it gives the same output on the inputs filtered by
    /// `after` (shift, scale) as before on the inputs filtered by `before`:
    /// `W' = W s / s'`, `b' = b + W s (m' - m)` per input coordinate.
    fn keep_first_layer_output(
        &mut self,
        before: (Vec<f32>, Vec<f32>),
        after: (Vec<f32>, Vec<f32>),
    ) {
        let ((m, s), (m_new, s_new)) = (before, after);
        let inputs = m.len();
        let outputs = self.mean_network.layers[0].weight.val().dims()[1];
        let mut params = crate::flat::flat_params(&self.mean_network);
        // The first layer's weight [inputs, outputs] (row-major), then its bias.
        let (weight, rest) = params.split_at_mut(inputs * outputs);
        let bias = &mut rest[..outputs];
        for i in 0..inputs {
            let (s_old, s_new) = (s[i] as f64, s_new[i] as f64);
            let shift = m_new[i] as f64 - m[i] as f64;
            for (j, b) in bias.iter_mut().enumerate() {
                let w = &mut weight[i * outputs + j];
                *b += *w * s_old * shift;
                *w *= s_old / s_new;
            }
        }
        self.mean_network = crate::flat::with_flat_params(self.mean_network.clone(), &params)
            .expect("a finite rescaling of finite weights, of the network's own size");
    }

    /// Replaces the observation filter (e.g. with one read from a checkpoint).
    ///
    /// # Errors
    /// If the policy has no filter (its config does not normalise), or the filter does not
    /// fit the observation length or holds non-finite values.
    pub fn set_normalizer(&mut self, normalizer: ObservationNormalizer) -> Result<()> {
        if self.normalizer.is_none() {
            return Err(RlError::InvalidConfig(
                "an observation normalizer for a policy whose config has normalize_observations = false".into(),
            ));
        }
        normalizer.validate(self.observation_dim())?;
        self.normalizer = Some(normalizer);
        Ok(())
    }

    /// What the mean network sees: the observations through the filter (if any).
    fn network_input(&self, observations: Tensor<2>) -> Tensor<2> {
        match &self.normalizer {
            None => observations,
            Some(n) => {
                let device = observations.device();
                let d = n.dim();
                let (shift, scale) = n.shift_and_scale();
                let shift = crate::tensor::matrix(&shift, 1, d, &device);
                let scale = crate::tensor::matrix(&scale, 1, d, &device);
                ((observations - shift) * scale).clamp(-CLIP, CLIP)
            }
        }
    }

    /// The documented log-std range `[ln(min_std), ln(max_std)]`.
    pub fn log_std_range(&self) -> (f64, f64) {
        (self.config.min_std.ln(), self.config.max_std.ln())
    }
}

impl Policy for GaussianMlpPolicy {
    type Actor = super::GaussianMlpActor;

    fn actor(&self) -> Self::Actor {
        super::GaussianMlpActor::new(
            super::MlpActor::new(&self.mean_network),
            crate::tensor::to_vec_f32(self.log_std.val()),
            self.normalizer.as_ref(),
            self.config.exploration,
        )
    }

    fn observation_dim(&self) -> usize {
        self.mean_network.input_size()
    }

    fn action_dim(&self) -> usize {
        self.mean_network.output_size()
    }

    fn device(&self) -> Device {
        self.log_std.val().device()
    }

    fn distribution(&self, observations: Tensor<2>) -> DiagGaussian {
        let a = self.action_dim();
        let input = self.network_input(observations);
        match self.config.exploration {
            Exploration::Independent => DiagGaussian {
                mean: self.mean_network.forward(input),
                log_std: self.log_std.val().reshape([1, a]),
            },
            Exploration::StateDependent { .. } => {
                let (mean, features) = self.mean_network.forward_with_features(input);
                let latent = features.dims()[1];
                // sigma_j(s)^2 = sum_i phi_i(s)^2 sigma_ij^2 + eps, the features constants.
                let sigma_squared = self
                    .log_std
                    .val()
                    .reshape([latent, a])
                    .mul_scalar(2.0)
                    .exp();
                let variance = features
                    .detach()
                    .powi_scalar(2)
                    .matmul(sigma_squared)
                    .add_scalar(VARIANCE_EPSILON);
                DiagGaussian {
                    mean,
                    log_std: variance.log().mul_scalar(0.5),
                }
            }
        }
    }

    fn mean_and_log_std(&self, observation: &[f32]) -> (Vec<f32>, Vec<f32>) {
        if !self.config.exploration.is_independent() {
            let obs = crate::tensor::matrix(observation, 1, observation.len(), &self.device());
            let d = self.distribution(obs);
            return (to_vec_f32(d.mean), to_vec_f32(d.log_std));
        }
        // The rollout loop's call: filter on the host (the same f32 operations as
        // `network_input`), sparing three tensor operations per step.
        let input = match &self.normalizer {
            None => crate::tensor::matrix(observation, 1, observation.len(), &self.device()),
            Some(n) => {
                let x = n.normalize(observation);
                crate::tensor::matrix(&x, 1, x.len(), &self.device())
            }
        };
        let mean = self.mean_network.forward(input);
        let log_std = self.log_std.val();
        (
            crate::tensor::to_vec_f32(mean),
            crate::tensor::to_vec_f32(log_std),
        )
    }

    fn has_state_dependent_std(&self) -> bool {
        !self.config.exploration.is_independent()
    }

    fn has_observation_filter(&self) -> bool {
        self.normalizer.is_some()
    }

    fn apply_std_schedule(&mut self, env_steps: usize) -> Result<()> {
        let Some(ceiling) = self
            .config
            .std_schedule
            .and_then(|s| s.ceiling(self.config.init_std, env_steps))
        else {
            return Ok(());
        };
        let ceiling = ceiling.ln();
        let mut params = self.flat_params();
        let n_mean = self.mean_network.num_params();
        if params[n_mean..].iter().all(|&l| l <= ceiling) {
            return Ok(());
        }
        for l in &mut params[n_mean..] {
            *l = l.min(ceiling);
        }
        // Through the flat parameters, which keep the parameter ids (a first-order
        // optimizer's moments are keyed by them).
        *self = self.clone().with_flat_params(&params)?;
        Ok(())
    }

    fn observe_batch(&mut self, batch: &crate::Batch) {
        if self.normalizer.is_some() {
            let observations: Vec<f32> = batch
                .paths
                .iter()
                .flat_map(|p| p.observations.iter().copied())
                .collect();
            self.update_normalizer(&observations);
        }
    }

    fn with_flat_params(self, params: &[f64]) -> Result<Self> {
        let (lo, hi) = self.log_std_range();
        let n_mean = self.mean_network.num_params();
        let mut params = params.to_vec();
        if params.len() == self.num_params() {
            for x in &mut params[n_mean..] {
                *x = x.clamp(lo, hi);
            }
        }
        let config = self.config.clone();
        let normalizer = self.normalizer.clone();
        let mut policy = crate::flat::with_flat_params(self, &params)?;
        policy.config = config;
        policy.normalizer = normalizer;
        Ok(policy)
    }
}

/// The trained state of a [`GaussianMlpPolicy`]: parameters with their ids (which a
/// first-order optimizer's saved moments refer to) and the observation filter.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct GaussianMlpState {
    module: crate::flat::ModuleState,
    normalizer: Option<ObservationNormalizer>,
}

impl crate::resume::Resumable for GaussianMlpPolicy {
    fn state(&self) -> Result<serde_json::Value> {
        crate::resume::encode(
            &GaussianMlpState {
                module: crate::flat::ModuleState::of(self),
                normalizer: self.normalizer.clone(),
            },
            "policy",
        )
    }

    fn restore(&mut self, state: &serde_json::Value) -> Result<()> {
        let state: GaussianMlpState = crate::resume::decode(state, "policy")?;
        crate::resume::ensure(
            state.normalizer.is_some() == self.normalizer.is_some(),
            || "policy: the saved and this policy differ in normalising observations".into(),
        )?;
        if let Some(n) = &state.normalizer {
            n.validate(self.observation_dim())?;
        }
        let config = self.config.clone();
        let mut policy = self
            .clone()
            .with_flat_params(&state.module.parameters)
            .map_err(|e| RlError::State(format!("policy: {e}")))?;
        policy = crate::flat::with_param_ids(policy, &state.module.param_ids)?;
        policy.config = config;
        policy.normalizer = state.normalizer;
        *self = policy;
        Ok(())
    }
}
