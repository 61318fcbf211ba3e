//! Gradient descent with burn's Adam.

use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::prelude::*;

/// Minimises a loss by Adam steps on a burn module (REINFORCE's policy, value networks).
///
/// ```
/// use burn::module::Param;
/// use burn::prelude::*;
/// use rl_core::FirstOrderOptimizer;
/// let device = rl_core::tensor::autodiff_device();
/// let mut x: Param<Tensor<1>> = Param::from_tensor(Tensor::from_floats([3.0], &device));
/// let mut adam = FirstOrderOptimizer::adam(0.1);
/// for _ in 0..200 {
///     let loss = x.val().powi_scalar(2).sum(); // minimise x^2
///     x = adam.step(x, loss);
/// }
/// assert!(rl_core::tensor::scalar(x.val()).abs() < 0.05);
/// ```
#[derive(Clone)]
pub struct FirstOrderOptimizer {
    inner: ModuleOptimizer,
    learning_rate: f64,
}

impl FirstOrderOptimizer {
    /// Adam (beta 0.9 / 0.999, epsilon 1e-8) with the given learning rate.
    pub fn adam(learning_rate: f64) -> Self {
        Self {
            inner: AdamConfig::new().with_epsilon(1e-8).init(),
            learning_rate,
        }
    }

    /// The learning rate.
    pub fn learning_rate(&self) -> f64 {
        self.learning_rate
    }

    /// One step on `loss`, a scalar computed from `module`'s parameters on an autodiff device.
    pub fn step<M: Module>(&mut self, module: M, loss: Tensor<1>) -> M {
        let grads = GradientsParams::from_grads(loss.backward(), &module);
        self.inner.step(self.learning_rate, module, grads)
    }
}
