//! Running observation normalisation: a mean/std filter updated from the samples.
//!
//! Policies on raw observations see inputs whose scales differ by orders of magnitude (on
//! Cassie: a pelvis height near 0.96 m that varies by millimetres beside velocities of metres
//! per second), so a freshly initialised network barely responds to the values that matter.
//! The usual cure (rllab's `NormalizedEnv`, Stable-Baselines3's `VecNormalize`, OpenAI
//! baselines' `RunningMeanStd`) is to feed the network `(o - mean) / std`, with the statistics
//! accumulated over every observation sampled so far.
//!
//! Here the filter is part of the policy, so it is saved in checkpoints and applied identically
//! at evaluation, and it is updated once per batch, in path order, so the result does not
//! depend on how many threads collected the batch.

use serde::{Deserialize, Serialize};

use crate::{Result, RlError};

/// Normalised observations are clipped to `[-CLIP, CLIP]` (Stable-Baselines3's default), so a
/// state far outside everything seen so far cannot saturate the network.
pub const CLIP: f64 = 10.0;
/// Added to the variance before the square root: a coordinate that never varied (std 0) is
/// passed through shifted, not divided by zero.
pub const EPSILON: f64 = 1e-8;

/// Per-coordinate running mean and variance of every observation it was shown (Chan et al.'s
/// parallel update, in `f64`).
///
/// ```
/// use rl_core::normalizer::ObservationNormalizer;
/// let mut n = ObservationNormalizer::new(2);
/// n.update(&[1.0, 10.0, 3.0, 30.0]); // two observations of two values
/// assert_eq!(n.mean(), &[2.0, 20.0]);
/// let z = n.normalize(&[3.0, 20.0]);
/// assert!((z[0] - 1.0).abs() < 1e-6 && z[1].abs() < 1e-6);
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObservationNormalizer {
    count: f64,
    mean: Vec<f64>,
    var: Vec<f64>,
}

impl ObservationNormalizer {
    /// The identity filter (mean 0, std 1, nothing seen yet) for observations of length `dim`.
    pub fn new(dim: usize) -> Self {
        Self {
            count: 0.0,
            mean: vec![0.0; dim],
            var: vec![1.0; dim],
        }
    }

    /// Observation length.
    pub fn dim(&self) -> usize {
        self.mean.len()
    }

    /// Number of observations seen.
    pub fn count(&self) -> f64 {
        self.count
    }

    /// The running mean.
    pub fn mean(&self) -> &[f64] {
        &self.mean
    }

    /// The running standard deviation (with [`EPSILON`] added to the variance).
    pub fn std(&self) -> Vec<f64> {
        self.var.iter().map(|v| (v + EPSILON).sqrt()).collect()
    }

    /// Adds the row-major observations `rows` (a multiple of [`dim`](Self::dim) values).
    /// Non-finite values are skipped whole rows at a time, so they cannot poison the filter.
    pub fn update(&mut self, rows: &[f32]) {
        let d = self.dim();
        if d == 0 {
            return;
        }
        let finite: Vec<&[f32]> = rows
            .chunks_exact(d)
            .filter(|r| r.iter().all(|x| x.is_finite()))
            .collect();
        let n = finite.len() as f64;
        if n == 0.0 {
            return;
        }
        for i in 0..d {
            let batch_mean = finite.iter().map(|r| r[i] as f64).sum::<f64>() / n;
            let batch_var = finite
                .iter()
                .map(|r| (r[i] as f64 - batch_mean).powi(2))
                .sum::<f64>()
                / n;
            let total = self.count + n;
            let delta = batch_mean - self.mean[i];
            let m2 = if self.count == 0.0 {
                batch_var * n
            } else {
                self.var[i] * self.count + batch_var * n + delta * delta * self.count * n / total
            };
            self.mean[i] += delta * n / total;
            self.var[i] = m2 / total;
        }
        self.count += n;
    }

    /// `clip((o - mean) / std, -CLIP, CLIP)` for one observation (or several, row-major).
    pub fn normalize(&self, observation: &[f32]) -> Vec<f32> {
        let (shift, scale) = self.shift_and_scale();
        observation
            .iter()
            .zip(shift.iter().zip(&scale).cycle())
            .map(|(&o, (&s, &k))| ((o - s) * k).clamp(-CLIP as f32, CLIP as f32))
            .collect()
    }

    /// The filter as an affine map in `f32`: `normalized = (o - shift) * scale`, before the clip.
    pub fn shift_and_scale(&self) -> (Vec<f32>, Vec<f32>) {
        (
            self.mean.iter().map(|&m| m as f32).collect(),
            self.std().iter().map(|&s| (1.0 / s) as f32).collect(),
        )
    }

    /// Checks a filter read from a file: matching length, finite values, non-negative variance.
    ///
    /// # Errors
    /// [`RlError::InvalidConfig`] saying what is wrong.
    pub fn validate(&self, dim: usize) -> Result<()> {
        if self.mean.len() != dim || self.var.len() != dim {
            return Err(RlError::InvalidConfig(format!(
                "observation normalizer has {} means and {} variances for {dim} observations",
                self.mean.len(),
                self.var.len()
            )));
        }
        let finite = self.count.is_finite()
            && self.count >= 0.0
            && self.mean.iter().chain(&self.var).all(|x| x.is_finite())
            && self.var.iter().all(|&v| v >= 0.0);
        if finite {
            Ok(())
        } else {
            Err(RlError::InvalidConfig(
                "observation normalizer holds NaN, infinity or a negative variance".into(),
            ))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn batched_updates_equal_one_update_over_everything() {
        let rows: Vec<f32> = (0..60)
            .map(|i| ((i * 37) % 11) as f32 * 0.3 - 1.0)
            .collect();
        let mut whole = ObservationNormalizer::new(3);
        whole.update(&rows);
        let mut parts = ObservationNormalizer::new(3);
        for chunk in rows.chunks(9) {
            parts.update(chunk);
        }
        for i in 0..3 {
            let column: Vec<f64> = rows.iter().skip(i).step_by(3).map(|&x| x as f64).collect();
            let mean = column.iter().sum::<f64>() / 20.0;
            let var = column.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / 20.0;
            assert!((whole.mean()[i] - mean).abs() < 1e-12);
            assert!((parts.mean()[i] - mean).abs() < 1e-12);
            assert!((whole.var[i] - var).abs() < 1e-12);
            assert!((parts.var[i] - var).abs() < 1e-12);
        }
        assert_eq!(parts.count(), 20.0);
    }

    #[test]
    fn non_finite_rows_are_skipped_and_outliers_clipped() {
        let mut n = ObservationNormalizer::new(1);
        n.update(&[1.0, f32::NAN, 3.0]);
        assert_eq!(n.count(), 2.0);
        assert_eq!(n.mean(), &[2.0]);
        assert_eq!(n.normalize(&[1e9]), vec![CLIP as f32]);
        assert!(n.validate(1).is_ok());
        assert!(n.validate(2).is_err());
    }

    #[test]
    fn a_constant_coordinate_is_shifted_not_divided_by_zero() {
        let mut n = ObservationNormalizer::new(1);
        n.update(&[5.0, 5.0, 5.0]);
        assert_eq!(n.normalize(&[5.0]), vec![0.0]);
        assert!(n.normalize(&[5.0 + 1e-6])[0].is_finite());
    }
}
