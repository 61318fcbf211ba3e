//! Discounted returns and generalized advantage estimation.

use crate::baseline::Baseline;
use crate::sampler::Batch;

/// `y_t = sum_{k >= t} gamma^(k - t) x_k`, computed backwards.
///
/// ```
/// let y = rl_core::advantages::discount_cumsum(&[1.0, 1.0, 1.0], 0.5);
/// assert_eq!(y, vec![1.75, 1.5, 1.0]);
/// ```
pub fn discount_cumsum(x: &[f64], gamma: f64) -> Vec<f64> {
    let mut out = vec![0.0; x.len()];
    let mut acc = 0.0;
    for t in (0..x.len()).rev() {
        acc = x[t] + gamma * acc;
        out[t] = acc;
    }
    out
}

/// GAE(lambda) advantages of one path (Schulman et al. 2016).
///
/// `values` has `rewards.len() + 1` entries: `V(s_0) .. V(s_T)`, where `V(s_T)` is the
/// bootstrap value of the state after the last step (zero at termination). With
/// `lambda = 1` this is the discounted return minus the baseline (rllab's default).
///
/// ```
/// use rl_core::advantages::gae;
/// // One step, no baseline: the advantage is the reward plus the discounted bootstrap.
/// assert_eq!(gae(&[1.0], &[0.0, 2.0], 0.5, 1.0), vec![2.0]);
/// ```
pub fn gae(rewards: &[f64], values: &[f64], gamma: f64, lambda: f64) -> Vec<f64> {
    assert_eq!(values.len(), rewards.len() + 1, "gae needs V(s_0..s_T)");
    let deltas: Vec<f64> = (0..rewards.len())
        .map(|t| rewards[t] + gamma * values[t + 1] - values[t])
        .collect();
    discount_cumsum(&deltas, gamma * lambda)
}

/// How advantages are estimated from a batch.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AdvantageConfig {
    /// Discount factor gamma.
    pub discount: f64,
    /// GAE lambda (1 = Monte-Carlo returns minus baseline, rllab's default).
    pub gae_lambda: f64,
    /// Shift and scale advantages to mean 0, std 1 over the batch.
    pub normalize: bool,
}

impl AdvantageConfig {
    /// Checks the values.
    ///
    /// # Errors
    /// [`crate::RlError::InvalidConfig`] naming the bad field.
    pub fn validate(&self) -> crate::Result<()> {
        use crate::error::require;
        require(
            (0.0..=1.0).contains(&self.discount),
            "discount must lie in [0, 1]",
        )?;
        require(
            (0.0..=1.0).contains(&self.gae_lambda),
            "gae_lambda must lie in [0, 1]",
        )
    }
}

impl Default for AdvantageConfig {
    fn default() -> Self {
        Self {
            discount: 0.99,
            gae_lambda: 1.0,
            normalize: true,
        }
    }
}

/// A batch's advantages and value targets, flattened in path order.
#[derive(Clone, Debug, PartialEq)]
pub struct ProcessedSamples {
    /// Advantage of each transition (normalised if asked).
    pub advantages: Vec<f64>,
    /// Value target of each transition, per path: the lambda-return `A + V`, which with
    /// `lambda = 1` is the discounted return bootstrapped at truncation.
    pub value_targets: Vec<Vec<f64>>,
    /// The baseline's prediction for each transition (flattened), before refitting.
    pub baseline_predictions: Vec<f64>,
    /// Mean over paths of the discounted return from the first step.
    pub average_discounted_return: f64,
    /// Standard deviation of the advantages before any normalisation: how much is at stake
    /// between the batch's actions, in reward units.
    pub advantage_std: f64,
}

impl ProcessedSamples {
    /// Explained variance of the baseline's predictions for the value targets:
    /// `1 - Var(target - prediction) / Var(target)`; 1 is perfect, 0 no better than a constant.
    pub fn explained_variance(&self) -> f64 {
        let targets: Vec<f64> = self.value_targets.iter().flatten().copied().collect();
        let residual: Vec<f64> = targets
            .iter()
            .zip(&self.baseline_predictions)
            .map(|(y, p)| y - p)
            .collect();
        let var_y = variance(&targets);
        if var_y < 1e-12 {
            f64::NAN
        } else {
            1.0 - variance(&residual) / var_y
        }
    }
}

impl ProcessedSamples {
    /// Mean squared error of the baseline's predictions for the value targets: the value
    /// function's loss on this batch, before it is refit.
    pub fn value_loss(&self) -> f64 {
        let targets = self.value_targets.iter().flatten();
        let n = self.baseline_predictions.len().max(1) as f64;
        targets
            .zip(&self.baseline_predictions)
            .map(|(y, p)| (y - p).powi(2))
            .sum::<f64>()
            / n
    }
}

/// Advantages for every transition of `batch` under `baseline`: the value at the end of a path
/// is bootstrapped from the baseline when the path was truncated and zero when it terminated.
pub fn process_samples<B: Baseline + ?Sized>(
    batch: &Batch,
    baseline: &B,
    config: &AdvantageConfig,
) -> ProcessedSamples {
    let mut advantages = Vec::with_capacity(batch.num_steps());
    let mut value_targets = Vec::with_capacity(batch.paths.len());
    let mut baseline_predictions = Vec::with_capacity(batch.num_steps());
    let mut discounted = 0.0;
    for path in &batch.paths {
        let mut values = baseline.predict(path);
        if path.terminated {
            *values.last_mut().expect("T + 1 values") = 0.0;
        }
        let adv = gae(&path.rewards, &values, config.discount, config.gae_lambda);
        value_targets.push(adv.iter().zip(&values).map(|(a, v)| a + v).collect());
        baseline_predictions.extend_from_slice(&values[..path.len()]);
        advantages.extend(adv);
        discounted += discount_cumsum(&path.rewards, config.discount)
            .first()
            .copied()
            .unwrap_or(0.0);
    }
    let advantage_std = variance(&advantages).sqrt();
    if config.normalize && advantages.len() > 1 {
        let mean = advantages.iter().sum::<f64>() / advantages.len() as f64;
        for a in &mut advantages {
            *a = (*a - mean) / (advantage_std + 1e-8);
        }
    }
    ProcessedSamples {
        advantages,
        value_targets,
        baseline_predictions,
        average_discounted_return: discounted / batch.paths.len().max(1) as f64,
        advantage_std,
    }
}

/// Population variance.
pub fn variance(x: &[f64]) -> f64 {
    if x.is_empty() {
        return 0.0;
    }
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / x.len() as f64
}
