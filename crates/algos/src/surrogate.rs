//! TRPO's constrained problem: the importance-sampled surrogate and the mean KL.

use burn::prelude::*;
use rl_core::tensor::{scalar, vector_f64};
use rl_core::{Batch, ConstrainedProblem, DiagGaussian, FisherVectorProduct, Policy, Result};

/// `maximize_theta mean_n [pi_theta(a_n|s_n) / pi_old(a_n|s_n) A_n]  s.t.  mean KL(pi_old || pi_theta) <= delta`,
/// posed as the minimisation of the negated surrogate for
/// [`rl_core::ConjugateGradientOptimizer`].
pub struct SurrogateProblem<P: Policy> {
    policy: P,
    observations: Tensor<2>,
    actions: Tensor<2>,
    advantages: Tensor<1>,
    old_distribution: DiagGaussian,
    old_log_likelihood: Tensor<1>,
    fisher_observations: Tensor<2>,
    /// The Fisher-vector products at the current parameters, made on the first product.
    fisher: Option<rl_core::policy::FisherOperator>,
}

impl<P: Policy> SurrogateProblem<P> {
    /// The problem at `policy` (the old policy) for `batch` and its `advantages`; the Fisher
    /// matrix is estimated on the rows `fisher_rows` of the batch.
    pub fn new(policy: P, batch: &Batch, advantages: &[f64], fisher_rows: &[usize]) -> Self {
        let device = policy.device(); // the policy's (autodiff) device
        let observations = batch.observations(&device);
        let actions = batch.actions(&device);
        // The old policy is a constant: detached, so KL(old || old) has a zero gradient but a
        // non-zero Hessian (an FVP through a live old policy would be identically zero).
        let old_distribution = policy
            .valid()
            .distribution(observations.clone().without_autodiff())
            .detach();
        let old_log_likelihood =
            old_distribution.log_likelihood(actions.clone().without_autodiff());
        let rows = Tensor::<1, Int>::from_data(
            burn::tensor::TensorData::new(
                fisher_rows.iter().map(|&r| r as i64).collect::<Vec<_>>(),
                [fisher_rows.len()],
            ),
            &observations.device(),
        );
        let fisher_observations = observations
            .clone()
            .without_autodiff()
            .select(0, rows.without_autodiff());
        Self {
            policy,
            observations,
            actions,
            advantages: vector_f64(advantages, &device),
            old_distribution,
            old_log_likelihood,
            fisher_observations,
            fisher: None,
        }
    }

    /// The policy at the current parameters.
    pub fn into_policy(self) -> P {
        self.policy
    }

    /// The current policy.
    pub fn policy(&self) -> &P {
        &self.policy
    }

    fn surrogate_loss(
        policy: &P,
        obs: Tensor<2>,
        actions: Tensor<2>,
        old_logp: Tensor<1>,
        adv: Tensor<1>,
    ) -> Tensor<1> {
        let log_likelihood = policy.distribution(obs).log_likelihood(actions);
        let ratio = (log_likelihood - old_logp).exp();
        (ratio * adv).mean().neg()
    }
}

impl<P: FisherVectorProduct> ConstrainedProblem for SurrogateProblem<P> {
    fn parameters(&self) -> Vec<f64> {
        self.policy.flat_params()
    }

    fn set_parameters(&mut self, params: &[f64]) -> Result<()> {
        self.policy = self.policy.clone().with_flat_params(params)?;
        self.fisher = None;
        Ok(())
    }

    fn loss_and_gradient(&mut self) -> (f64, Vec<f64>) {
        let loss = Self::surrogate_loss(
            &self.policy,
            self.observations.clone(),
            self.actions.clone(),
            self.old_log_likelihood.clone().autodiff(),
            self.advantages.clone(),
        );
        let value = scalar(loss.clone());
        let grads = loss.backward();
        (value, rl_core::flat::flat_gradient(&self.policy, &grads))
    }

    fn loss_and_constraint(&mut self) -> (f64, f64) {
        let policy = self.policy.valid();
        let obs = self.observations.clone().without_autodiff();
        let loss = Self::surrogate_loss(
            &policy,
            obs.clone(),
            self.actions.clone().without_autodiff(),
            self.old_log_likelihood.clone(),
            self.advantages.clone().without_autodiff(),
        );
        let kl = self.old_distribution.kl(&policy.distribution(obs)).mean();
        (scalar(loss), scalar(kl))
    }

    fn constraint_hessian_product(&mut self, v: &[f64]) -> Vec<f64> {
        let (policy, observations) = (&self.policy, &self.fisher_observations);
        let fisher = self
            .fisher
            .get_or_insert_with(|| policy.fisher_operator(observations.clone()));
        fisher(v)
    }
}
