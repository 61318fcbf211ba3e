//! The diagonal Gaussian action distribution.

use burn::prelude::*;
use std::f64::consts::PI;

/// A batch of diagonal Gaussians: per-sample means `[N, A]` and a shared log-std `[1, A]`
/// (state-independent, as in rllab's `GaussianMLPPolicy`) or per-sample log-stds `[N, A]`
/// (gSDE, [`super::Exploration::StateDependent`]). All methods are differentiable.
///
/// ```
/// use burn::prelude::*;
/// use rl_core::policy::DiagGaussian;
/// let device = rl_core::tensor::cpu_device();
/// let d = DiagGaussian { mean: Tensor::zeros([4, 2], &device), log_std: Tensor::zeros([1, 2], &device) };
/// // KL of a distribution with itself is zero.
/// assert_eq!(rl_core::tensor::scalar(d.kl(&d).mean()), 0.0);
/// ```
#[derive(Clone, Debug)]
pub struct DiagGaussian {
    /// Means, `[N, A]`.
    pub mean: Tensor<2>,
    /// Log standard deviations, `[1, A]` broadcast over the batch, or `[N, A]`.
    pub log_std: Tensor<2>,
}

impl DiagGaussian {
    /// Number of action dimensions.
    pub fn action_dim(&self) -> usize {
        self.mean.dims()[1]
    }

    /// `log p(a)` per sample, `[N]`.
    pub fn log_likelihood(&self, actions: Tensor<2>) -> Tensor<1> {
        let n = self.mean.dims()[0];
        let z = (actions - self.mean.clone()) / self.log_std.clone().exp();
        let per_dim = z.powi_scalar(2).mul_scalar(-0.5) - self.log_std.clone();
        let constant = -0.5 * (2.0 * PI).ln() * self.action_dim() as f64;
        per_dim.sum_dim(1).reshape([n]).add_scalar(constant)
    }

    /// Entropy per sample, `[N]` (equal for all samples when the std is state-independent).
    pub fn entropy(&self) -> Tensor<1> {
        let n = self.mean.dims()[0];
        let rows = self.log_std.dims()[0];
        let h = self
            .log_std
            .clone()
            .add_scalar(0.5 * (2.0 * PI * std::f64::consts::E).ln())
            .sum_dim(1)
            .reshape([rows]);
        if rows == n { h } else { h.repeat_dim(0, n) }
    }

    /// `KL(self || other)` per sample, `[N]`.
    pub fn kl(&self, other: &DiagGaussian) -> Tensor<1> {
        let n = self.mean.dims()[0];
        let var_self = self.log_std.clone().mul_scalar(2.0).exp();
        let var_other = other.log_std.clone().mul_scalar(2.0).exp();
        let diff = (self.mean.clone() - other.mean.clone()).powi_scalar(2);
        let per_dim = (other.log_std.clone() - self.log_std.clone())
            + (diff + var_self) / var_other.mul_scalar(2.0)
            - 0.5;
        per_dim.sum_dim(1).reshape([n])
    }

    /// The same distribution cut from the autodiff graph: a constant "old policy".
    pub fn detach(self) -> Self {
        Self {
            mean: self.mean.detach(),
            log_std: self.log_std.detach(),
        }
    }
}
