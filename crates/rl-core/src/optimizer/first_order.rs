//! Gradient descent with burn's Adam.

use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer, OptimizerRecord};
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
    /// What the steps scale `learning_rate` by (a schedule's; not part of the saved state).
    learning_rate_factor: f64,
}

impl FirstOrderOptimizer {
    /// Adam's own first-moment decay (Kingma and Ba's default), the one [`adam`](Self::adam)
    /// uses.
    pub const ADAM_BETA1: f64 = 0.9;

    /// Adam (beta 0.9 / 0.999, epsilon 1e-8) with the given learning rate.
    pub fn adam(learning_rate: f64) -> Self {
        Self::adam_with_beta1(learning_rate, Self::ADAM_BETA1)
    }

    /// Adam with its first-moment decay `beta1` (the momentum; 0.9 in [`adam`](Self::adam)),
    /// beta2 0.999 and epsilon 1e-8. With `beta1 = 0` each step follows the current gradient
    /// alone, scaled per parameter by the running RMS of the earlier ones (RMSprop with
    /// Adam's bias correction).
    ///
    /// ```
    /// use burn::module::Param;
    /// use burn::prelude::*;
    /// use rl_core::FirstOrderOptimizer;
    /// let device = rl_core::tensor::autodiff_device();
    /// let x0: Param<Tensor<1>> = Param::from_tensor(Tensor::from_floats([1.0], &device));
    /// // Down the slope of `x`, then of `-x`: without momentum the second step undoes the first.
    /// let mut adam = FirstOrderOptimizer::adam_with_beta1(0.1, 0.0);
    /// let x1 = adam.step(x0.clone(), x0.val().sum());
    /// let x2 = adam.step(x1.clone(), x1.val().sum().neg());
    /// assert!((rl_core::tensor::scalar(x2.val()) - 1.0).abs() < 1e-6);
    /// ```
    pub fn adam_with_beta1(learning_rate: f64, beta1: f64) -> Self {
        Self {
            inner: AdamConfig::new()
                .with_epsilon(1e-8)
                .with_beta_1(beta1 as f32)
                .init(),
            learning_rate,
            learning_rate_factor: 1.0,
        }
    }

    /// The learning rate (its own, which its saved state records).
    pub fn learning_rate(&self) -> f64 {
        self.learning_rate
    }

    /// What the steps scale the learning rate by: 1 unless a schedule set it.
    pub fn learning_rate_factor(&self) -> f64 {
        self.learning_rate_factor
    }

    /// Scales the steps that follow by `factor` (see
    /// [`GradientOptimizer::set_learning_rate_factor`](super::GradientOptimizer::set_learning_rate_factor)).
    ///
    /// ```
    /// let mut adam = rl_core::FirstOrderOptimizer::adam(1e-3);
    /// adam.set_learning_rate_factor(0.5);
    /// assert_eq!((adam.learning_rate(), adam.learning_rate_factor()), (1e-3, 0.5));
    /// ```
    pub fn set_learning_rate_factor(&mut self, factor: f64) {
        debug_assert!(factor > 0.0 && factor.is_finite(), "factor {factor}");
        self.learning_rate_factor = factor;
    }

    /// One step on `loss`, a scalar computed from `module`'s parameters on an autodiff device.
    pub fn step<M: Module>(&mut self, module: M, loss: Tensor<1>) -> M {
        let grads = GradientsParams::from_grads(loss.backward(), &module);
        self.step_with_gradients(module, grads)
    }

    /// One step with gradients computed elsewhere (e.g. by hand, [`crate::policy::Mlp::gradients_params`]),
    /// keyed by the ids of `module`'s parameters.
    pub fn step_with_gradients<M: Module>(&mut self, module: M, grads: GradientsParams) -> M {
        // A factor of 1 leaves the rate as it is, bit for bit.
        self.inner.step(
            self.learning_rate * self.learning_rate_factor,
            module,
            grads,
        )
    }
}

/// Adam's moments and step counts, keyed by the ids of the parameters they belong to (burn's
/// record, as base64): restore the module with the same ids
/// ([`ModuleState`](crate::flat::ModuleState)) for the moments to attach.
///
/// ```
/// use burn::module::Param;
/// use burn::prelude::*;
/// use rl_core::FirstOrderOptimizer;
/// use rl_core::flat::ModuleState;
/// use rl_core::resume::Resumable;
/// let device = rl_core::tensor::autodiff_device();
/// let loss = |x: &Param<Tensor<1>>| x.val().powi_scalar(2).sum();
/// let mut x: Param<Tensor<1>> = Param::from_tensor(Tensor::from_floats([3.0], &device));
/// let mut adam = FirstOrderOptimizer::adam(0.1);
/// for _ in 0..5 { x = adam.step(x.clone(), loss(&x)); }
/// // Save, restore into fresh parts, and continue: the same steps as without the break.
/// let (saved_x, saved_adam) = (ModuleState::of(&x), adam.state().unwrap());
/// let mut y: Param<Tensor<1>> = Param::from_tensor(Tensor::from_floats([0.0], &device));
/// y = saved_x.apply(y).unwrap();
/// let mut resumed = FirstOrderOptimizer::adam(0.1);
/// resumed.restore(&saved_adam).unwrap();
/// for _ in 0..5 {
///     x = adam.step(x.clone(), loss(&x));
///     y = resumed.step(y.clone(), loss(&y));
/// }
/// assert_eq!(rl_core::flat::flat_params(&x), rl_core::flat::flat_params(&y));
/// ```
impl crate::resume::Resumable for FirstOrderOptimizer {
    fn state(&self) -> crate::Result<serde_json::Value> {
        let bytes = self
            .inner
            .to_record()
            .into_bytes()
            .map_err(|e| crate::RlError::State(format!("Adam's record: {e:?}")))?;
        Ok(super::adam_state::saved_state(self.learning_rate, &bytes))
    }

    fn restore(&mut self, state: &serde_json::Value) -> crate::Result<()> {
        let bytes = super::adam_state::saved_record(state, self.learning_rate)?;
        let record = OptimizerRecord::from_bytes(burn::tensor::Bytes::from_bytes_vec(bytes))
            .map_err(|e| crate::RlError::State(format!("Adam's record: {e:?}")))?;
        self.inner = self.inner.clone().load_record(record);
        Ok(())
    }
}
