//! Trust Region Policy Optimization (Schulman et al., 2015), as in rllab.
//!
//! Each iteration:
//! 1. sample at least `batch_size` steps with the current policy;
//! 2. estimate advantages with the baseline (GAE), then refit the baseline;
//! 3. maximise the surrogate `mean(pi/pi_old * A)` subject to `mean KL(pi_old || pi) <= delta`
//!    with [`ConjugateGradientOptimizer`]: natural-gradient direction by conjugate gradient on
//!    exact Fisher-vector products, step scaled to the KL radius, backtracking line search that
//!    accepts only an improving step inside the radius, else keeps the old policy.
//!
//! With `noise_scaled_step`, the step of 3. is first shortened to the part of the gradient that
//! is signal (a split-half estimate, [`crate::gradient_signal`]): the radius becomes
//! `delta * clamp(s, 0, 1)^2` for the signal fraction `s`, and no step is taken at `s <= 0`.

use std::collections::BTreeMap;

use rand::SeedableRng;
use rand::seq::index::sample as sample_indices;
use rand_chacha::ChaCha8Rng;
use rl_core::resume::Resumable;
use rl_core::{
    Batch, ConjugateGradientConfig, ConjugateGradientOptimizer, FisherVectorProduct,
    GaussianMlpPolicy, LinearFeatureBaseline, PolicyGradientConfig, ProcessedSamples, Result,
    SerialSampler, TrustRegionOptimizer,
};
use serde::{Deserialize, Serialize};

use crate::gradient_signal::signal_fraction;
use crate::policy_gradient::PolicyGradient;
use crate::stats::UpdateSummary;
use crate::surrogate::SurrogateProblem;
use crate::update_rule::{AlgorithmConfig, ResumableUpdate, UpdateFromConfig, UpdateRule};
use rl_core::error::require;
use rl_core::policy_gradient::{deserialize_flattened, reject_unknown_fields};

/// TRPO's settings: the shared [`PolicyGradientConfig`] (batches, advantages, policy, seed)
/// and TRPO's own. [`TrpoConfig::default`] is the Cassie study's; [`TrpoConfig::for_env`]
/// puts rllab's small-task TRPO settings on an env's preset.
///
/// In a config file all fields sit in one flat `trpo` section.
///
/// ```
/// let config = rl_algos::TrpoConfig::for_env(rl_envs::Pendulum::preset());
/// assert_eq!((config.common.batch_size, config.step_size), (1000, 0.01));
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "TrpoConfigFields")]
pub struct TrpoConfig {
    /// Batches, advantage estimation, the policy network and the seed (which also seeds the
    /// Fisher subsample).
    #[serde(flatten)]
    pub common: PolicyGradientConfig,
    /// KL radius delta (the study: 0.005).
    pub step_size: f64,
    /// Conjugate gradient and line search.
    pub optimizer: ConjugateGradientConfig,
    /// Fraction of the batch on which Fisher-vector products are computed: rllab's
    /// `subsample_factor`, 0.1 by default there and so in the study. The conjugate gradient's
    /// ten products dominate an update at batch 15000 (about 67 ms each on the whole batch).
    pub fisher_subsample: f64,
    /// Shorten each step to the fraction of the natural gradient that is signal (a split-half
    /// estimate over the batch's paths; docs/algorithms.md): full steps while the batches
    /// agree on a direction, short or none once the gradient is mostly sampling noise, as
    /// near an optimum. Off by default (the paper's TRPO).
    pub noise_scaled_step: bool,
}

/// How a [`TrpoConfig`] is read: its fields plus whatever no field took, which is rejected.
#[derive(Deserialize)]
struct TrpoConfigFields {
    #[serde(flatten, deserialize_with = "deserialize_flattened")]
    common: PolicyGradientConfig,
    step_size: f64,
    optimizer: ConjugateGradientConfig,
    fisher_subsample: f64,
    #[serde(default)]
    noise_scaled_step: bool,
    #[serde(flatten)]
    left_over: BTreeMap<String, serde_json::Value>,
}

impl TryFrom<TrpoConfigFields> for TrpoConfig {
    type Error = String;

    fn try_from(fields: TrpoConfigFields) -> std::result::Result<Self, String> {
        reject_unknown_fields(
            &fields.left_over,
            &[
                "step_size",
                "optimizer",
                "fisher_subsample",
                "noise_scaled_step",
            ],
        )?;
        Ok(Self {
            common: fields.common,
            step_size: fields.step_size,
            optimizer: fields.optimizer,
            fisher_subsample: fields.fisher_subsample,
            noise_scaled_step: fields.noise_scaled_step,
        })
    }
}

impl Default for TrpoConfig {
    fn default() -> Self {
        Self {
            common: PolicyGradientConfig::default(),
            step_size: 0.005,
            optimizer: ConjugateGradientConfig::default(),
            fisher_subsample: 0.1,
            noise_scaled_step: false,
        }
    }
}

impl TrpoConfig {
    /// TRPO on an env's preset (`rl_envs::Pendulum::preset()`, ...): KL radius 0.01 (rllab's
    /// default), conjugate-gradient damping 0.1, Fisher-vector products on the whole batch.
    /// Meant with [`rl_core::MlpBaseline`] on small tasks.
    pub fn for_env(common: PolicyGradientConfig) -> Self {
        Self {
            common,
            step_size: 0.01,
            optimizer: ConjugateGradientConfig {
                damping: 0.1,
                ..ConjugateGradientConfig::default()
            },
            fisher_subsample: 1.0,
            noise_scaled_step: false,
        }
    }

    /// Checks the values.
    ///
    /// # Errors
    /// [`rl_core::RlError::InvalidConfig`] naming the bad field.
    pub fn validate(&self) -> Result<()> {
        self.common.validate()?;
        require(
            self.step_size > 0.0 && self.step_size.is_finite(),
            "step_size (KL radius) must be positive",
        )?;
        require(
            self.fisher_subsample > 0.0 && self.fisher_subsample <= 1.0,
            "fisher_subsample must lie in (0, 1]",
        )?;
        require(
            self.optimizer.cg_iterations > 0,
            "cg_iterations must be positive",
        )?;
        require(
            self.optimizer.damping >= 0.0,
            "damping must be non-negative",
        )?;
        require(
            self.optimizer.backtrack_ratio > 0.0 && self.optimizer.backtrack_ratio < 1.0,
            "backtrack_ratio must lie in (0, 1)",
        )?;
        require(
            self.optimizer.max_backtracks > 0,
            "max_backtracks must be positive",
        )
    }
}

impl AlgorithmConfig for TrpoConfig {
    fn common(&self) -> &PolicyGradientConfig {
        &self.common
    }
    fn validate(&self) -> Result<()> {
        TrpoConfig::validate(self)
    }
}

/// A TRPO agent: the shared [`PolicyGradient`] loop with [`TrpoUpdate`]. Policy, baseline,
/// sampler and optimizer are type parameters with the study's choices as defaults.
///
/// ```no_run
/// use rl_algos::{Agent, Trpo, TrpoConfig};
/// let mut agent = Trpo::new(rl_envs::Pendulum::new, TrpoConfig::for_env(rl_envs::Pendulum::preset())).unwrap();
/// agent.learn(100_000, |stats| println!("{stats}")).unwrap();
/// agent.save("pendulum-trpo.json").unwrap();
/// ```
pub type Trpo<
    F,
    B = LinearFeatureBaseline,
    S = SerialSampler<<F as rl_core::EnvFactory>::Env>,
    P = GaussianMlpPolicy,
    O = ConjugateGradientOptimizer,
> = PolicyGradient<F, B, S, P, TrpoUpdate<O>>;

/// TRPO's step: maximise the surrogate `mean(pi/pi_old * A)` subject to
/// `mean KL(pi_old || pi) <= step_size` with a trust-region optimizer (the conjugate
/// gradient's natural-gradient direction on exact Fisher-vector products over a subsample
/// of the batch, scaled to the radius, then a backtracking line search that accepts only
/// an improving step inside the radius, else keeps the old policy).
pub struct TrpoUpdate<O = ConjugateGradientOptimizer> {
    config: TrpoConfig,
    optimizer: O,
    /// Draws the Fisher subsample.
    rng: ChaCha8Rng,
}

impl<P: FisherVectorProduct, O: TrustRegionOptimizer> UpdateRule<P> for TrpoUpdate<O> {
    const NAME: &'static str = "trpo";
    type Config = TrpoConfig;
    type Optimizer = O;

    fn new(config: TrpoConfig, optimizer: O) -> Self {
        Self {
            rng: ChaCha8Rng::seed_from_u64(config.common.seed ^ 0x7472_706f),
            config,
            optimizer,
        }
    }

    fn config(&self) -> &TrpoConfig {
        &self.config
    }

    fn update(
        &mut self,
        policy: &P,
        batch: &Batch,
        samples: &ProcessedSamples,
    ) -> Result<(P, UpdateSummary)> {
        // The rows on which the Fisher matrix is estimated.
        let n = batch.num_steps();
        let fisher_count = ((n as f64 * self.config.fisher_subsample).ceil() as usize).clamp(1, n);
        let mut fisher_rows = if fisher_count == n {
            (0..n).collect()
        } else {
            sample_indices(&mut self.rng, n, fisher_count).into_vec()
        };
        fisher_rows.sort_unstable();

        // The trust-region step on the surrogate.
        let mut problem =
            SurrogateProblem::new(policy.clone(), batch, &samples.advantages, &fisher_rows);
        let (radius, gradient_signal) = if self.config.noise_scaled_step {
            let signal = signal_fraction(
                policy,
                batch,
                &samples.advantages,
                &mut problem,
                &self.config.optimizer,
            );
            let length = signal.map_or(1.0, |s| s.clamp(0.0, 1.0));
            (self.config.step_size * length * length, signal)
        } else {
            (self.config.step_size, None)
        };
        if radius <= 0.0 {
            // No direction the batch's halves agree on: keep the policy.
            let summary = UpdateSummary {
                gradient_signal,
                ..UpdateSummary::default()
            };
            return Ok((problem.into_policy(), summary));
        }
        let report = self.optimizer.optimize(&mut problem, radius)?;
        let summary = UpdateSummary {
            mean_kl: report.constraint_after,
            line_search_steps: report.steps_tried,
            step_accepted: report.accepted,
            gradient_signal,
            ..UpdateSummary::default()
        };
        Ok((problem.into_policy(), summary))
    }
}

impl<P: FisherVectorProduct> UpdateFromConfig<P> for TrpoUpdate {
    fn from_config(config: TrpoConfig) -> Result<Self> {
        let optimizer = ConjugateGradientOptimizer::new(config.optimizer.clone());
        Ok(<Self as UpdateRule<P>>::new(config, optimizer))
    }
}

impl<P: FisherVectorProduct, O: TrustRegionOptimizer + Resumable> ResumableUpdate<P>
    for TrpoUpdate<O>
{
    fn resumable_parts(&self) -> (&dyn Resumable, Option<&dyn Resumable>) {
        (&self.optimizer, Some(&self.rng))
    }
    fn resumable_parts_mut(&mut self) -> (&mut dyn Resumable, Option<&mut dyn Resumable>) {
        (&mut self.optimizer, Some(&mut self.rng))
    }
}
