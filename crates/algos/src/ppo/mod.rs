//! Proximal Policy Optimization (Schulman et al., 2017), the clipped-surrogate variant, as in
//! Stable-Baselines3.
//!
//! Each iteration:
//! 1. sample at least `batch_size` steps with the current policy;
//! 2. estimate advantages with the baseline (GAE), then refit the baseline (PPO's value
//!    function is the agent's baseline, trained on the same lambda-returns);
//! 3. for `epochs` passes over the batch in shuffled minibatches of `minibatch_size`, take an
//!    Adam step on the clipped surrogate
//!    `-mean min(r A, clip(r, 1 - eps, 1 + eps) A) - c_H H`, `r = pi / pi_old`, its gradient
//!    clipped to the global norm `max_grad_norm`; with a `target_kl`, stop as soon as a
//!    minibatch's approximate KL `mean((r - 1) - ln r)` exceeds 1.5 times it (before its step);
//!    with a `learning_rate_schedule`, Adam's rate is the schedule's at the env steps trained.
//!
//! Where the defaults come from: clip range 0.2, 10 epochs, minibatches of 64, Adam at 3e-4,
//! GAE lambda 0.95 and gamma 0.99 are the PPO paper's MuJoCo settings (Table 3), which
//! Stable-Baselines3 keeps as its defaults; the gradient clip at 0.5, no entropy bonus and no
//! KL target are Stable-Baselines3's.

use std::any::Any;
use std::collections::BTreeMap;

use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use rl_core::resume::Resumable;
use rl_core::tensor::{scalar, to_vec_f64};
use rl_core::{
    AdvantageConfig, Batch, FirstOrderOptimizer, GaussianMlpPolicy, GradientOptimizer,
    LearningRateSchedule, LinearFeatureBaseline, Policy, PolicyGradientConfig, ProcessedSamples,
    Result, SerialSampler,
};
use serde::{Deserialize, Serialize};

use crate::policy_gradient::PolicyGradient;
use crate::stats::UpdateSummary;
use crate::update_rule::{AlgorithmConfig, ResumableUpdate, UpdateFromConfig, UpdateRule};
use rl_core::error::require;
use rl_core::policy_gradient::{deserialize_flattened, reject_unknown_fields};

mod host_step;
mod tensor_step;

/// PPO's settings: the shared [`PolicyGradientConfig`] (batches, advantages, policy, seed)
/// and PPO's own. [`PpoConfig::default`] is the Cassie study's batches with the PPO paper's
/// update; [`PpoConfig::for_env`] puts the same update on an env's preset.
///
/// In a config file all fields sit in one flat `ppo` section.
///
/// ```
/// let config = rl_algos::PpoConfig::for_env(rl_envs::Pendulum::preset());
/// assert_eq!((config.clip_range, config.epochs, config.minibatch_size), (0.2, 10, 64));
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "PpoConfigFields")]
pub struct PpoConfig {
    /// Batches, advantage estimation, the policy network and the seed (which also seeds the
    /// minibatch shuffles).
    #[serde(flatten)]
    pub common: PolicyGradientConfig,
    /// Adam's learning rate (PPO paper: 3e-4).
    pub learning_rate: f64,
    /// The clip range epsilon of the probability ratio (PPO paper: 0.2).
    pub clip_range: f64,
    /// Passes over each batch (PPO paper: 10).
    pub epochs: usize,
    /// Steps per minibatch (PPO paper: 64); the batch's last minibatch may be smaller.
    pub minibatch_size: usize,
    /// The global gradient norm a step's gradient is clipped to (Stable-Baselines3: 0.5).
    pub max_grad_norm: f64,
    /// Weight of the entropy bonus (Stable-Baselines3: 0).
    pub entropy_coefficient: f64,
    /// Stop the epochs once a minibatch's approximate KL exceeds 1.5 times this (none by
    /// default, as in Stable-Baselines3).
    pub target_kl: Option<f64>,
    /// A learning rate that falls with the env steps trained, from `learning_rate` (see
    /// [`LearningRateSchedule`]); none by default (the rate is fixed, as in the PPO paper's
    /// MuJoCo runs). Its rates are relative to `learning_rate`: an agent given its own
    /// optimizer (`with_parts`) has its steps scaled by `schedule / learning_rate`.
    // Left out when absent, so that a config without one writes the bytes it wrote before
    // the field existed (run directories' config.json and their fingerprints).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub learning_rate_schedule: Option<LearningRateSchedule>,
}

/// How a [`PpoConfig`] is read: its fields plus whatever no field took, which is rejected.
#[derive(Deserialize)]
struct PpoConfigFields {
    #[serde(flatten, deserialize_with = "deserialize_flattened")]
    common: PolicyGradientConfig,
    learning_rate: f64,
    clip_range: f64,
    epochs: usize,
    minibatch_size: usize,
    max_grad_norm: f64,
    entropy_coefficient: f64,
    #[serde(default)]
    target_kl: Option<f64>,
    #[serde(default)]
    learning_rate_schedule: Option<LearningRateSchedule>,
    #[serde(flatten)]
    left_over: BTreeMap<String, serde_json::Value>,
}

impl TryFrom<PpoConfigFields> for PpoConfig {
    type Error = String;

    fn try_from(fields: PpoConfigFields) -> std::result::Result<Self, String> {
        reject_unknown_fields(
            &fields.left_over,
            &[
                "learning_rate",
                "clip_range",
                "epochs",
                "minibatch_size",
                "max_grad_norm",
                "entropy_coefficient",
                "target_kl",
                "learning_rate_schedule",
            ],
        )?;
        Ok(Self {
            common: fields.common,
            learning_rate: fields.learning_rate,
            clip_range: fields.clip_range,
            epochs: fields.epochs,
            minibatch_size: fields.minibatch_size,
            max_grad_norm: fields.max_grad_norm,
            entropy_coefficient: fields.entropy_coefficient,
            target_kl: fields.target_kl,
            learning_rate_schedule: fields.learning_rate_schedule,
        })
    }
}

/// The study's batches (15000 steps, paths of 1000, gamma 0.99, initial std 2.0) with GAE
/// lambda 0.95 and the PPO paper's update.
impl Default for PpoConfig {
    fn default() -> Self {
        let common = PolicyGradientConfig::default();
        Self::for_env(PolicyGradientConfig {
            advantage: AdvantageConfig {
                gae_lambda: 0.95,
                ..common.advantage
            },
            ..common
        })
    }
}

impl PpoConfig {
    /// PPO on an env's preset (`rl_envs::Pendulum::preset()`, ...): the PPO paper's update
    /// (clip 0.2, 10 epochs of minibatches of 64, Adam at 3e-4) with Stable-Baselines3's
    /// gradient clip (0.5). Meant with [`rl_core::MlpBaseline`].
    pub fn for_env(common: PolicyGradientConfig) -> Self {
        Self {
            common,
            learning_rate: 3e-4,
            clip_range: 0.2,
            epochs: 10,
            minibatch_size: 64,
            max_grad_norm: 0.5,
            entropy_coefficient: 0.0,
            target_kl: None,
            learning_rate_schedule: None,
        }
    }

    /// Checks the values.
    ///
    /// # Errors
    /// [`rl_core::RlError::InvalidConfig`] naming the bad field.
    pub fn validate(&self) -> Result<()> {
        self.common.validate()?;
        require(
            self.learning_rate > 0.0 && self.learning_rate.is_finite(),
            "learning_rate must be positive",
        )?;
        require(
            self.clip_range > 0.0,
            "clip_range must be positive (infinity: no clipping)",
        )?;
        require(self.epochs > 0, "epochs must be positive")?;
        require(self.minibatch_size > 0, "minibatch_size must be positive")?;
        require(
            self.max_grad_norm > 0.0,
            "max_grad_norm must be positive (infinity: no clipping)",
        )?;
        require(
            self.entropy_coefficient.is_finite(),
            "entropy_coefficient must be finite",
        )?;
        require(
            self.target_kl.is_none_or(|kl| kl > 0.0 && kl.is_finite()),
            "target_kl must be positive (or null for none)",
        )?;
        match &self.learning_rate_schedule {
            Some(schedule) => schedule.validate(self.learning_rate),
            None => Ok(()),
        }
    }
}

impl AlgorithmConfig for PpoConfig {
    fn common(&self) -> &PolicyGradientConfig {
        &self.common
    }
    fn validate(&self) -> Result<()> {
        PpoConfig::validate(self)
    }
}

/// A PPO agent: the shared [`PolicyGradient`] loop with [`PpoUpdate`]. Policy, baseline,
/// sampler and first-order optimizer are type parameters with defaults; on small tasks give
/// it an [`rl_core::MlpBaseline`] (its value function).
///
/// ```no_run
/// use rl_algos::{Agent, Ppo, PpoConfig};
/// use rl_core::{MlpBaseline, MlpBaselineConfig};
/// let config = PpoConfig::for_env(rl_envs::Pendulum::preset());
/// let critic = MlpBaseline::new(3, MlpBaselineConfig::default(), 0);
/// let mut agent = Ppo::with_baseline(rl_envs::Pendulum::new, critic, config).unwrap();
/// agent.learn(100_000, |stats| println!("{stats}")).unwrap();
/// agent.save("pendulum-ppo.json").unwrap();
/// ```
pub type Ppo<
    F,
    B = LinearFeatureBaseline,
    S = SerialSampler<<F as rl_core::EnvFactory>::Env>,
    P = GaussianMlpPolicy,
    O = FirstOrderOptimizer,
> = PolicyGradient<F, B, S, P, PpoUpdate<O>>;

/// PPO's step: minibatch epochs of the clipped surrogate (see the [module](self)).
pub struct PpoUpdate<O = FirstOrderOptimizer> {
    config: PpoConfig,
    optimizer: O,
    /// Shuffles the batch before each epoch.
    rng: ChaCha8Rng,
}

/// One minibatch's rows of the batch, gathered on the host.
struct Minibatch {
    observations: Vec<f32>,
    actions: Vec<f32>,
    advantages: Vec<f64>,
    old_log_likelihood: Vec<f64>,
    rows: usize,
}

impl Minibatch {
    fn gather(
        rows: &[usize],
        batch_obs: &[f32],
        batch_actions: &[f32],
        advantages: &[f64],
        old_log_likelihood: &[f64],
        (od, ad): (usize, usize),
    ) -> Self {
        let mut m = Self {
            observations: Vec::with_capacity(rows.len() * od),
            actions: Vec::with_capacity(rows.len() * ad),
            advantages: Vec::with_capacity(rows.len()),
            old_log_likelihood: Vec::with_capacity(rows.len()),
            rows: rows.len(),
        };
        for &r in rows {
            m.observations
                .extend_from_slice(&batch_obs[r * od..(r + 1) * od]);
            m.actions
                .extend_from_slice(&batch_actions[r * ad..(r + 1) * ad]);
            m.advantages.push(advantages[r]);
            m.old_log_likelihood.push(old_log_likelihood[r]);
        }
        m
    }
}

impl<P: Policy + 'static, O: GradientOptimizer + 'static> UpdateRule<P> for PpoUpdate<O> {
    const NAME: &'static str = "ppo";
    type Config = PpoConfig;
    type Optimizer = O;

    fn new(config: PpoConfig, optimizer: O) -> Self {
        Self {
            rng: ChaCha8Rng::seed_from_u64(config.common.seed ^ 0x7070_6f00),
            config,
            optimizer,
        }
    }

    fn config(&self) -> &PpoConfig {
        &self.config
    }

    fn apply_schedules(&mut self, env_steps: usize) {
        if let Some(schedule) = &self.config.learning_rate_schedule {
            let factor = schedule.factor(self.config.learning_rate, env_steps);
            self.optimizer.set_learning_rate_factor(factor);
        }
    }

    fn update(
        &mut self,
        policy: &P,
        batch: &Batch,
        samples: &ProcessedSamples,
    ) -> Result<(P, UpdateSummary)> {
        // The old policy's log-likelihoods: constants of the whole update.
        let plain = policy.device().without_autodiff();
        let observations = batch.observations(&plain);
        let old = policy.valid().distribution(observations.clone());
        let old_log_likelihood = to_vec_f64(old.log_likelihood(batch.actions(&plain)));

        // burn-ndarray f32 with the default policy and Adam: the same steps (up to f32
        // rounding) on the host, without a tensor per operation.
        let host = (policy as &dyn Any)
            .downcast_ref::<GaussianMlpPolicy>()
            .filter(|p| rl_kernels::is_ndarray_f32(&p.log_std.val()));
        let adam = (&mut self.optimizer as &mut dyn Any).downcast_mut::<FirstOrderOptimizer>();
        let epochs = Epochs {
            config: &self.config,
            batch,
            samples,
            old_log_likelihood: &old_log_likelihood,
        };
        let (policy, epochs, ratios) = match (host, adam) {
            (Some(gaussian), Some(adam)) => {
                let step = host_step::HostStep::new(gaussian.clone(), adam, &self.config)?;
                let (new, epochs, ratios) = epochs.run(step, &mut self.rng)?;
                let new: Box<dyn Any> = Box::new(new);
                let new = *new.downcast::<P>().expect("P is GaussianMlpPolicy");
                (new, epochs, ratios)
            }
            _ => {
                let step =
                    tensor_step::TensorStep::new(policy.clone(), &mut self.optimizer, &self.config);
                epochs.run(step, &mut self.rng)?
            }
        };

        // The exact mean KL of the whole update, as the other algorithms report it.
        let new = policy.valid().distribution(observations);
        let summary = UpdateSummary {
            mean_kl: scalar(old.kl(&new).mean()),
            line_search_steps: 0,
            step_accepted: true,
            // None when the KL target stopped the first minibatch.
            clip_fraction: (ratios.seen > 0).then(|| ratios.clipped as f64 / ratios.seen as f64),
            approx_kl: (ratios.seen > 0).then(|| ratios.kl_sum / ratios.seen as f64),
            epochs,
            gradient_signal: None,
        };
        Ok((policy, summary))
    }
}

/// How the epochs step the policy on one minibatch: burn's autodiff
/// ([`tensor_step::TensorStep`]) or the host passes ([`host_step::HostStep`]).
trait MinibatchStep {
    type Policy;
    /// The probability ratios `pi / pi_old` of the minibatch at the current parameters (the
    /// forward pass of the step to come).
    fn ratios(&mut self, minibatch: &Minibatch) -> Vec<f64>;
    /// The clipped-gradient Adam step on the last minibatch given to `ratios`.
    fn step(&mut self) -> Result<()>;
    /// The policy at the final parameters.
    fn finish(self) -> Result<Self::Policy>;
}

/// What PPO's epochs run on: the settings, the batch, its advantages and the old policy's
/// log-likelihoods.
struct Epochs<'a> {
    config: &'a PpoConfig,
    batch: &'a Batch,
    samples: &'a ProcessedSamples,
    old_log_likelihood: &'a [f64],
}

impl Epochs<'_> {
    /// Shuffle, then a step on each minibatch, stopping before a step whose minibatch's
    /// approximate KL exceeds 1.5 times the target. Returns the policy, the epochs run and what
    /// the last epoch that stepped saw of the ratios.
    fn run<S: MinibatchStep>(
        &self,
        mut step: S,
        rng: &mut ChaCha8Rng,
    ) -> Result<(S::Policy, usize, EpochRatios)> {
        let Self {
            config,
            batch,
            samples,
            old_log_likelihood,
        } = *self;
        let dims = (batch.observation_dim, batch.action_dim);
        let observations: Vec<f32> = batch
            .paths
            .iter()
            .flat_map(|p| p.observations.iter().copied())
            .collect();
        let actions: Vec<f32> = batch
            .paths
            .iter()
            .flat_map(|p| p.actions.iter().copied())
            .collect();
        let mut order: Vec<usize> = (0..batch.num_steps()).collect();
        let mut epochs = 0;
        let mut reported = EpochRatios::default();
        'epochs: for _ in 0..config.epochs {
            order.shuffle(rng);
            let mut epoch = EpochRatios::default();
            for rows in order.chunks(config.minibatch_size) {
                let m = Minibatch::gather(
                    rows,
                    &observations,
                    &actions,
                    &samples.advantages,
                    old_log_likelihood,
                    dims,
                );
                let ratio = step.ratios(&m);
                // Schulman's estimator of KL(old || new): unbiased and never negative.
                let kl = ratio.iter().map(|r| (r - 1.0) - r.ln()).sum::<f64>();
                if let Some(target) = config.target_kl
                    && kl / m.rows as f64 > 1.5 * target
                {
                    reported = reported.or(epoch);
                    break 'epochs;
                }
                epoch.kl_sum += kl;
                epoch.seen += m.rows;
                epoch.clipped += ratio
                    .iter()
                    .filter(|r| (*r - 1.0).abs() > config.clip_range)
                    .count();
                // A non-finite step (an overflowing gradient) is an error; the caller keeps the
                // policy it had before the update.
                step.step()?;
            }
            epochs += 1;
            reported = reported.or(epoch);
        }
        Ok((step.finish()?, epochs, reported))
    }
}

/// What one epoch's minibatches saw of the probability ratios before their steps.
#[derive(Clone, Copy, Default)]
struct EpochRatios {
    clipped: usize,
    seen: usize,
    kl_sum: f64,
}

impl EpochRatios {
    /// `next` if it saw any sample, else `self`.
    fn or(self, next: Self) -> Self {
        if next.seen > 0 { next } else { self }
    }
}

impl<P: Policy + 'static> UpdateFromConfig<P> for PpoUpdate {
    fn from_config(config: PpoConfig) -> Result<Self> {
        let optimizer = FirstOrderOptimizer::adam(config.learning_rate);
        Ok(<Self as UpdateRule<P>>::new(config, optimizer))
    }
}

impl<P: Policy + 'static, O: GradientOptimizer + Resumable + 'static> ResumableUpdate<P>
    for PpoUpdate<O>
{
    fn resumable_parts(&self) -> (&dyn Resumable, Option<&dyn Resumable>) {
        (&self.optimizer, Some(&self.rng))
    }
    fn resumable_parts_mut(&mut self) -> (&mut dyn Resumable, Option<&mut dyn Resumable>) {
        (&mut self.optimizer, Some(&mut self.rng))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use burn::prelude::*;
    use rl_core::{Env, LinearFeatureBaseline, Sampler, process_samples};

    /// The host passes take the tensor path's steps: the same shuffles, ratios and clipping,
    /// the parameters equal up to `f32` rounding; with gSDE's state-dependent std too, and
    /// with a scheduled learning rate.
    #[test]
    fn host_steps_match_tensor_steps() {
        let gsde = rl_core::policy::Exploration::StateDependent { resample_every: 4 };
        let independent = rl_core::policy::Exploration::Independent;
        for (normalize, entropy_coefficient, exploration) in [
            (false, 0.0, independent),
            (true, 0.01, independent),
            (false, 0.0, gsde),
            (true, 0.01, gsde),
        ] {
            let mut config = PpoConfig {
                epochs: 3,
                minibatch_size: 64,
                learning_rate: 3e-3,
                max_grad_norm: 0.5,
                entropy_coefficient,
                ..PpoConfig::for_env(PolicyGradientConfig {
                    batch_size: 400,
                    ..rl_envs::Pendulum::preset()
                })
            };
            config.common.policy.normalize_observations = normalize;
            config.common.policy.exploration = exploration;
            if !exploration.is_independent() {
                config.common.policy.init_std = 0.3;
            }
            let factory = rl_envs::Pendulum::new;
            let mut policy =
                crate::core::gaussian_mlp_for(&factory, &config.common.policy, 3).unwrap();
            let mut sampler = SerialSampler::new(&factory, 200, 3).unwrap();
            let batch = sampler.obtain_samples(&policy, 400).unwrap();
            policy.observe_batch(&batch);
            let baseline = LinearFeatureBaseline::new(factory().observation_space().dim());
            let samples = process_samples(&batch, &baseline, &config.common.advantage);
            let plain = policy.device().without_autodiff();
            let old_logp = to_vec_f64(
                policy
                    .valid()
                    .distribution(batch.observations(&plain))
                    .log_likelihood(batch.actions(&plain)),
            );
            let rng = ChaCha8Rng::seed_from_u64(1);
            let (mut adam_host, mut adam_tensor) = (
                FirstOrderOptimizer::adam(config.learning_rate),
                FirstOrderOptimizer::adam(config.learning_rate),
            );
            // A learning-rate schedule's factor reaches both paths' steps.
            let factor = if entropy_coefficient > 0.0 { 0.5 } else { 1.0 };
            adam_host.set_learning_rate_factor(factor);
            adam_tensor.set_learning_rate_factor(factor);
            let host = host_step::HostStep::new(policy.clone(), &mut adam_host, &config).unwrap();
            let epochs = Epochs {
                config: &config,
                batch: &batch,
                samples: &samples,
                old_log_likelihood: &old_logp,
            };
            let (a, epochs_a, ra) = epochs.run(host, &mut rng.clone()).unwrap();
            let tensor = tensor_step::TensorStep::new(policy.clone(), &mut adam_tensor, &config);
            let (b, epochs_b, rb) = epochs.run(tensor, &mut rng.clone()).unwrap();
            if factor != 1.0 {
                // The factor does reach the tensor path's steps.
                let mut unscaled = FirstOrderOptimizer::adam(config.learning_rate);
                let tensor = tensor_step::TensorStep::new(policy.clone(), &mut unscaled, &config);
                let (c, ..) = epochs.run(tensor, &mut rng.clone()).unwrap();
                assert_ne!(c.flat_params(), b.flat_params());
            }
            assert_eq!(
                (epochs_a, ra.seen, ra.clipped),
                (epochs_b, rb.seen, rb.clipped)
            );
            assert!((ra.kl_sum - rb.kl_sum).abs() < 1e-4 * rb.kl_sum.abs().max(1e-3));
            let (pa, pb, p0) = (a.flat_params(), b.flat_params(), policy.flat_params());
            let moved = p0
                .iter()
                .zip(&pb)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max);
            let worst = pa
                .iter()
                .zip(&pb)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max);
            assert!(moved > 1e-2, "the epochs moved the parameters by {moved}");
            assert!(
                worst < 1e-4,
                "host and tensor parameters differ by {worst} (normalize {normalize}, {exploration:?})"
            );
            // The host path leaves burn's Adam with moments of the same steps.
            let mut resumed = FirstOrderOptimizer::adam(config.learning_rate);
            resumed.restore(&adam_host.state().unwrap()).unwrap();
            assert!(
                adam_host.state().unwrap()
                    != FirstOrderOptimizer::adam(config.learning_rate)
                        .state()
                        .unwrap()
            );
        }
    }
}
