//! PPO's clipped surrogate objective (Schulman et al. 2017, eq. 7), on one minibatch.

use burn::prelude::*;
use rl_core::DiagGaussian;

/// `L = -mean_n min(r_n A_n, clip(r_n, 1 - eps, 1 + eps) A_n) - c_H mean_n H(pi(.|s_n))`
/// with `r_n = pi(a_n|s_n) / pi_old(a_n|s_n)`: the loss PPO minimises (the negated clipped
/// surrogate, minus the entropy bonus), differentiable through `distribution`. Also returns
/// the ratios, for the clip fraction and the approximate KL.
///
/// With `clip_range` infinite and `entropy_coefficient` zero this is the importance-sampled
/// surrogate of TRPO, whose gradient at the old parameters is the vanilla policy gradient.
///
/// ```
/// use burn::prelude::*;
/// use rl_core::DiagGaussian;
/// use rl_algos::clipped_surrogate::clipped_surrogate_loss;
/// let device = rl_core::tensor::cpu_device();
/// let d = DiagGaussian { mean: Tensor::zeros([2, 1], &device), log_std: Tensor::zeros([1, 1], &device) };
/// let actions = Tensor::<2>::zeros([2, 1], &device);
/// let old = d.log_likelihood(actions.clone());
/// let advantages = Tensor::<1>::from_floats([1.0, -1.0], &device);
/// // At the old policy every ratio is 1: the loss is -mean(A) = 0.
/// let (loss, ratio) = clipped_surrogate_loss(&d, actions, old, advantages, 0.2, 0.0);
/// assert_eq!(rl_core::tensor::scalar(loss), 0.0);
/// assert_eq!(rl_core::tensor::to_vec_f64(ratio), vec![1.0, 1.0]);
/// ```
pub fn clipped_surrogate_loss(
    distribution: &DiagGaussian,
    actions: Tensor<2>,
    old_log_likelihood: Tensor<1>,
    advantages: Tensor<1>,
    clip_range: f64,
    entropy_coefficient: f64,
) -> (Tensor<1>, Tensor<1>) {
    let log_likelihood = distribution.log_likelihood(actions);
    let ratio = (log_likelihood - old_log_likelihood).exp();
    let unclipped = ratio.clone() * advantages.clone();
    let clipped = ratio.clone().clamp(1.0 - clip_range, 1.0 + clip_range) * advantages;
    let surrogate = unclipped.min_pair(clipped).mean();
    let loss = if entropy_coefficient == 0.0 {
        surrogate.neg()
    } else {
        let entropy = distribution.entropy().mean();
        surrogate.neg() - entropy.mul_scalar(entropy_coefficient)
    };
    (loss, ratio)
}
