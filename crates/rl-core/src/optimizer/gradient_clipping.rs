//! Gradient clipping by the global norm, as PyTorch's `clip_grad_norm_` (Stable-Baselines3's
//! PPO clips at 0.5): every gradient of the module scaled by one factor, so the direction is
//! kept. burn's own `GradientClipping::Norm` clips each tensor alone, which turns it.

use burn::module::{Module, ModuleVisitor, Param};
use burn::optim::GradientsParams;
use burn::prelude::*;

use crate::tensor::to_vec_f64;

/// Scales the gradients of `module`'s float parameters in `grads` by
/// `max_norm / (norm + 1e-6)` when their joint Euclidean norm exceeds `max_norm`; returns the
/// norm before clipping. A non-finite `max_norm` clips nothing.
///
/// ```
/// use burn::module::Param;
/// use burn::optim::GradientsParams;
/// use burn::prelude::*;
/// let device = rl_core::tensor::autodiff_device();
/// let x: Param<Tensor<1>> = Param::from_tensor(Tensor::from_floats([3.0, 4.0], &device));
/// let loss = (x.val() * Tensor::from_floats([3.0, 4.0], &device)).sum(); // gradient (3, 4)
/// let mut grads = GradientsParams::from_grads(loss.backward(), &x);
/// let norm = rl_core::optimizer::clip_gradient_norm(&x, &mut grads, 1.0);
/// assert!((norm - 5.0).abs() < 1e-6);
/// let g = rl_core::tensor::to_vec_f64(grads.get::<1>(x.id).unwrap());
/// assert!((g[0] - 0.6).abs() < 1e-5 && (g[1] - 0.8).abs() < 1e-5);
/// ```
pub fn clip_gradient_norm<M: Module>(
    module: &M,
    grads: &mut GradientsParams,
    max_norm: f64,
) -> f64 {
    struct SquaredNorm<'a>(f64, &'a GradientsParams);
    impl ModuleVisitor for SquaredNorm<'_> {
        fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
            if let Some(g) = self.1.get::<D>(param.id) {
                self.0 += to_vec_f64(g).iter().map(|x| x * x).sum::<f64>();
            }
        }
    }
    struct Scale<'a>(f64, &'a mut GradientsParams);
    impl ModuleVisitor for Scale<'_> {
        fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
            if let Some(g) = self.1.remove::<D>(param.id) {
                self.1.register(param.id, g.mul_scalar(self.0));
            }
        }
    }
    let mut squared = SquaredNorm(0.0, grads);
    module.visit(&mut squared);
    let norm = squared.0.sqrt();
    let coefficient = max_norm / (norm + 1e-6);
    if max_norm.is_finite() && coefficient < 1.0 {
        module.visit(&mut Scale(coefficient, grads));
    }
    norm
}
