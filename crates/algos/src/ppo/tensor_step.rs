//! PPO's minibatch step on burn tensors: any policy, any device, any first-order optimizer.

use burn::optim::GradientsParams;
use burn::prelude::*;
use rl_core::optimizer::clip_gradient_norm;
use rl_core::tensor::{matrix, to_vec_f64, vector_f64};
use rl_core::{GradientOptimizer, Policy, Result};

use super::{Minibatch, MinibatchStep, PpoConfig};
use crate::clipped_surrogate::clipped_surrogate_loss;

/// The policy and its optimizer, stepped through burn's autodiff.
pub(super) struct TensorStep<'a, P, O> {
    pub policy: P,
    pub optimizer: &'a mut O,
    pub config: &'a PpoConfig,
    /// The loss of the last minibatch's forward pass, to differentiate in `step`.
    loss: Option<Tensor<1>>,
}

impl<'a, P: Policy, O: GradientOptimizer> TensorStep<'a, P, O> {
    pub fn new(policy: P, optimizer: &'a mut O, config: &'a PpoConfig) -> Self {
        Self {
            policy,
            optimizer,
            config,
            loss: None,
        }
    }
}

impl<P: Policy, O: GradientOptimizer> MinibatchStep for TensorStep<'_, P, O> {
    type Policy = P;

    fn ratios(&mut self, m: &Minibatch) -> Vec<f64> {
        let device = self.policy.device();
        let (od, ad) = (m.observations.len() / m.rows, m.actions.len() / m.rows);
        let distribution = self
            .policy
            .distribution(matrix(&m.observations, m.rows, od, &device));
        let (loss, ratio) = clipped_surrogate_loss(
            &distribution,
            matrix(&m.actions, m.rows, ad, &device),
            vector_f64(&m.old_log_likelihood, &device),
            vector_f64(&m.advantages, &device),
            self.config.clip_range,
            self.config.entropy_coefficient,
        );
        self.loss = Some(loss);
        to_vec_f64(ratio.without_autodiff())
    }

    fn step(&mut self) -> Result<()> {
        let loss = self.loss.take().expect("ratios before step");
        let mut grads = GradientsParams::from_grads(loss.backward(), &self.policy);
        clip_gradient_norm(&self.policy, &mut grads, self.config.max_grad_norm);
        let policy = self
            .optimizer
            .step_with_gradients(self.policy.clone(), grads);
        self.policy = policy.project()?;
        Ok(())
    }

    fn finish(self) -> Result<P> {
        Ok(self.policy)
    }
}
