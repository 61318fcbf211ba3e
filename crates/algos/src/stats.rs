//! Per-iteration statistics under rllab's names.

use burn::prelude::Tensor;
use rl_core::tensor::{scalar, to_vec_f64};
use rl_core::{Batch, Policy, ProcessedSamples};
use serde::{Deserialize, Serialize};
use std::fmt;

/// What one training iteration reports. Serialised with rllab's column names
/// (`AverageReturn`, `MeanKL`, ...), so logs line up with rllab/garage plots.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "PascalCase")]
pub struct IterationStats {
    /// Iteration index, from 0.
    pub iteration: usize,
    /// Mean undiscounted return of the batch's paths (exploration policy).
    pub average_return: f64,
    /// Standard deviation of those returns.
    pub std_return: f64,
    /// Largest path return.
    pub max_return: f64,
    /// Smallest path return.
    pub min_return: f64,
    /// Mean discounted return from the first step.
    pub average_discounted_return: f64,
    /// Number of paths in the batch.
    pub num_trajs: usize,
    /// Mean std of the policy after the update.
    pub average_policy_std: f64,
    /// Mean entropy of the policy after the update.
    pub entropy: f64,
    /// Mean KL(old || new) of the update.
    #[serde(rename = "MeanKL")]
    pub mean_kl: f64,
    /// Explained variance of the baseline (before refitting) for the value targets.
    pub explained_variance: f64,
    /// Step sizes the line search tried (0 for first-order algorithms).
    pub line_search_steps: usize,
    /// Whether the update was applied (TRPO rejects steps that break the trust region).
    pub step_accepted: bool,
    /// PPO: the fraction of the last epoch's samples whose probability ratio left the clip
    /// range (none for the other algorithms).
    pub clip_fraction: Option<f64>,
    /// PPO: the estimate `mean((r - 1) - ln r)` of KL(old || new) over the last epoch, the
    /// one its early stop watches (none for the other algorithms).
    #[serde(rename = "ApproxKL")]
    pub approx_kl: Option<f64>,
    /// PPO: epochs over the batch it ran (fewer than asked when the KL target stopped it;
    /// 0 for the other algorithms).
    pub epochs: usize,
    /// TRPO with `noise_scaled_step`: the split-half estimate of the fraction of the natural
    /// gradient that is signal, which scaled the step (none otherwise).
    #[serde(default)]
    pub gradient_signal: Option<f64>,
    /// Mean squared error of the baseline's predictions (before refitting) for the value
    /// targets: the value function's loss on this batch.
    pub value_loss: f64,
    /// Standard deviation of the batch's advantages before normalisation (reward units): how
    /// much the batch's actions differ in what they earn.
    #[serde(default)]
    pub advantage_std: f64,
    /// The mean KL(before || after) on the batch of the policy's observation-filter update
    /// this iteration (none without a filter): how far the filter alone moved the policy.
    #[serde(default, rename = "FilterKL")]
    pub filter_kl: Option<f64>,
    /// Env steps since training started.
    pub total_env_steps: usize,
    /// Wall-clock seconds since training started.
    pub wall_time: f64,
    /// Where this iteration's time went.
    #[serde(flatten)]
    pub times: IterationTimes,
}

/// Where one iteration's wall time went, in seconds (rllab/garage log such columns), so a
/// slowdown can be located from a run's own log.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "PascalCase")]
pub struct IterationTimes {
    /// Collecting the batch (the sampler, env and policy rollouts).
    pub time_sampling: f64,
    /// Advantages under the baseline and the baseline's refit.
    pub time_baseline: f64,
    /// The policy update (for TRPO: gradient, conjugate gradient, line search).
    pub time_update: f64,
    /// The whole iteration.
    pub itr_time: f64,
}

impl IterationStats {
    /// These statistics with every timing zeroed: what two runs with the same seed agree on,
    /// bit for bit.
    ///
    /// ```
    /// # use rl_algos::IterationStats;
    /// fn same_run(a: &IterationStats, b: &IterationStats) -> bool {
    ///     a.without_times() == b.without_times()
    /// }
    /// ```
    pub fn without_times(&self) -> Self {
        Self {
            wall_time: 0.0,
            times: IterationTimes::default(),
            ..self.clone()
        }
    }
}

/// What the policy update itself reports, for [`IterationStats::new`]. [`Default`]: no KL, no
/// step, nothing of PPO's.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct UpdateSummary {
    /// Mean KL(old || new).
    pub mean_kl: f64,
    /// Step sizes the line search tried (0 for first-order updates).
    pub line_search_steps: usize,
    /// Whether the update was applied.
    pub step_accepted: bool,
    /// PPO's clip fraction (none for the other rules).
    pub clip_fraction: Option<f64>,
    /// PPO's approximate KL (none for the other rules).
    pub approx_kl: Option<f64>,
    /// Epochs over the batch (0 for rules that take one step).
    pub epochs: usize,
    /// TRPO's gradient signal fraction, when it scaled the step.
    pub gradient_signal: Option<f64>,
}

impl IterationStats {
    /// The statistics of one iteration: returns from `batch`, baseline quality from
    /// `samples`, std and entropy of the updated `policy`; `times` left for the caller.
    pub fn new<P: Policy>(
        iteration: usize,
        batch: &Batch,
        samples: &ProcessedSamples,
        policy: &P,
        update: UpdateSummary,
        total_env_steps: usize,
        wall_time: f64,
    ) -> Self {
        let (average_return, std_return, max_return, min_return) = return_summary(batch);
        // A state-independent std: one (any) observation gives the std and entropy. A
        // state-dependent one (gSDE): their means over the batch's states.
        let plain = policy.device().without_autodiff();
        let states = if policy.has_state_dependent_std() {
            batch.observations(&plain)
        } else {
            Tensor::<2>::zeros([1, policy.observation_dim()], &plain)
        };
        let distribution = policy.valid().distribution(states);
        let stds: Vec<f64> = to_vec_f64(distribution.log_std.clone())
            .into_iter()
            .map(f64::exp)
            .collect();
        let entropy = distribution.entropy().mean();
        Self {
            iteration,
            average_return,
            std_return,
            max_return,
            min_return,
            average_discounted_return: samples.average_discounted_return,
            num_trajs: batch.paths.len(),
            average_policy_std: stds.iter().sum::<f64>() / stds.len() as f64,
            entropy: scalar(entropy),
            mean_kl: update.mean_kl,
            explained_variance: samples.explained_variance(),
            line_search_steps: update.line_search_steps,
            step_accepted: update.step_accepted,
            clip_fraction: update.clip_fraction,
            approx_kl: update.approx_kl,
            epochs: update.epochs,
            gradient_signal: update.gradient_signal,
            value_loss: samples.value_loss(),
            advantage_std: samples.advantage_std,
            filter_kl: None,
            total_env_steps,
            wall_time,
            times: IterationTimes::default(),
        }
    }
}

/// Summary of a batch's path returns: (mean, std, max, min).
pub fn return_summary(batch: &Batch) -> (f64, f64, f64, f64) {
    let r = batch.returns();
    let n = r.len().max(1) as f64;
    let mean = r.iter().sum::<f64>() / n;
    let std = (r.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n).sqrt();
    let max = r.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let min = r.iter().copied().fold(f64::INFINITY, f64::min);
    (mean, std, max, min)
}

impl fmt::Display for IterationStats {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "iter {:>4} | steps {:>8} | {:>7.1}s | AverageReturn {:>9.2} | StdReturn {:>8.2} | \
             NumTrajs {:>4} | AveragePolicyStd {:.3} | MeanKL {:.5} | ExplainedVariance {:>6.3} | ",
            self.iteration,
            self.total_env_steps,
            self.wall_time,
            self.average_return,
            self.std_return,
            self.num_trajs,
            self.average_policy_std,
            self.mean_kl,
            self.explained_variance,
        )?;
        if self.epochs > 0 {
            // PPO's minibatch epochs.
            write!(
                f,
                "Epochs {:>2} | ClipFraction {:.3} | ApproxKL {:.5}",
                self.epochs,
                self.clip_fraction.unwrap_or(f64::NAN),
                self.approx_kl.unwrap_or(f64::NAN)
            )?;
        } else {
            write!(
                f,
                "LineSearchSteps {:>2} | StepAccepted {}",
                self.line_search_steps, self.step_accepted
            )?;
            if let Some(signal) = self.gradient_signal {
                write!(f, " | GradientSignal {signal:.3}")?;
            }
        }
        write!(
            f,
            " | time sample/baseline/update {:.3}/{:.3}/{:.3}s",
            self.times.time_sampling, self.times.time_baseline, self.times.time_update,
        )
    }
}
