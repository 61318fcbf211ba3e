//! Optimizers in rllab's sense: what turns a batch and a loss into new parameters.
//!
//! Two families, one trait each, so an algorithm names the kind of step it takes and any
//! optimizer of that kind can stand in (as garage's VPG, TRPO and PPO share one
//! policy-gradient core and differ in the optimizer):
//!
//! | trait | takes | implementations | used by |
//! |---|---|---|---|
//! | [`GradientOptimizer`] | a burn module and a differentiable loss (or its gradients, e.g. clipped by [`clip_gradient_norm`]) | [`FirstOrderOptimizer`] (Adam) | REINFORCE, PPO, [`MlpBaseline`](crate::MlpBaseline) off burn-ndarray `f32` |
//! | [`TrustRegionOptimizer`] | a [`ConstrainedProblem`] and a radius | [`ConjugateGradientOptimizer`] | TRPO |
//!
//! Beside them, [`HostAdam`] (from `rl-kernels`) is burn's Adam on plain `f32` slices (the
//! same steps and saved record), for networks trained on the host
//! ([`MlpBaseline`](crate::MlpBaseline)'s on burn-ndarray `f32`, PPO's epochs there);
//! [`HostAdamExt`] saves and restores its state in [`FirstOrderOptimizer`]'s form.

use burn::module::Module;
use burn::optim::GradientsParams;
use burn::prelude::Tensor;

use crate::Result;

mod adam_state;
mod conjugate_gradient;
mod first_order;
mod gradient_clipping;
mod learning_rate_schedule;

pub use adam_state::HostAdamExt;
pub use conjugate_gradient::{
    ConjugateGradientConfig, ConjugateGradientOptimizer, ConstrainedProblem, LineSearchReport,
    conjugate_gradient,
};
pub use first_order::FirstOrderOptimizer;
pub use gradient_clipping::clip_gradient_norm;
pub use learning_rate_schedule::LearningRateSchedule;
// burn's Adam on host slices, in `rl-kernels`.
pub use rl_kernels::{AdamMoments, HostAdam, RecordedParameter};

/// A first-order optimizer: one step on a scalar loss computed from a module's parameters
/// (on an autodiff device), returning the module with new parameters.
pub trait GradientOptimizer {
    /// One step on `loss`.
    fn step<M: Module>(&mut self, module: M, loss: Tensor<1>) -> M;

    /// One step with gradients computed (and perhaps clipped) elsewhere, keyed by the ids
    /// of `module`'s parameters.
    fn step_with_gradients<M: Module>(&mut self, module: M, grads: GradientsParams) -> M;

    /// Scales the steps that follow: they take `factor` times the optimizer's own learning
    /// rate (1 until set). What a [`LearningRateSchedule`] sets; the saved state keeps the
    /// optimizer's own rate, so a schedule computed from training progress resumes exactly.
    fn set_learning_rate_factor(&mut self, factor: f64);
}

/// An optimizer of a problem with a constraint: minimise the problem's loss while keeping
/// its constraint (for TRPO, the mean KL) within `max_constraint`, or leave the parameters
/// unchanged.
pub trait TrustRegionOptimizer {
    /// Optimises `problem` in place.
    ///
    /// # Errors
    /// On a non-finite loss or gradient.
    fn optimize<P: ConstrainedProblem>(
        &self,
        problem: &mut P,
        max_constraint: f64,
    ) -> Result<LineSearchReport>;
}

impl GradientOptimizer for FirstOrderOptimizer {
    fn step<M: Module>(&mut self, module: M, loss: Tensor<1>) -> M {
        FirstOrderOptimizer::step(self, module, loss)
    }
    fn step_with_gradients<M: Module>(&mut self, module: M, grads: GradientsParams) -> M {
        FirstOrderOptimizer::step_with_gradients(self, module, grads)
    }
    fn set_learning_rate_factor(&mut self, factor: f64) {
        FirstOrderOptimizer::set_learning_rate_factor(self, factor);
    }
}

impl TrustRegionOptimizer for ConjugateGradientOptimizer {
    fn optimize<P: ConstrainedProblem>(
        &self,
        problem: &mut P,
        max_constraint: f64,
    ) -> Result<LineSearchReport> {
        ConjugateGradientOptimizer::optimize(self, problem, max_constraint)
    }
}
