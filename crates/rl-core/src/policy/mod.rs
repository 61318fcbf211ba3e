//! Policies: distributions over actions given observations.

mod actor;
mod distribution;
pub mod exploration;
mod gaussian_mlp;
mod mlp;
mod std_schedule;

pub use actor::{Actor, GaussianMlpActor, MlpActor};
pub use distribution::DiagGaussian;
pub use exploration::Exploration;
pub use gaussian_mlp::{GaussianMlpConfig, GaussianMlpPolicy};
pub use mlp::Mlp;
pub use std_schedule::StdSchedule;
// An `Mlp`'s passes on the host (`HostMlp::of(&mlp.layers)`), in `rl-kernels`.
pub use rl_kernels::{HostMlp, MlpPasses};

use burn::module::Module;
use burn::prelude::*;
use rand::Rng;

use crate::Result;
use crate::tensor::{matrix, to_vec_f32};

/// A stochastic policy with a diagonal-Gaussian action distribution (the family used for
/// continuous control by REINFORCE and TRPO), as a burn [`Module`] whose float parameters are
/// the policy's parameters.
///
/// Algorithms use it through tensors: [`distribution`](Policy::distribution) is differentiable
/// on an autodiff device. Samplers roll out its [`actor`](Policy::actor), a host-side,
/// thread-safe snapshot of the same function, several times faster per action.
pub trait Policy: Module + Clone {
    /// The host-side copy samplers roll out. Serialisable (serde), so that a sampler can ship
    /// it to other processes (the MPI sampler of `rl-mpi` sends it to its ranks as JSON, which
    /// must give back the same actor, bit for bit: `#[derive(Serialize, Deserialize)]` on
    /// plain `f32` fields does).
    type Actor: Actor + serde::Serialize + serde::de::DeserializeOwned;

    /// A snapshot of the current parameters (and observation filter) as an [`Actor`].
    fn actor(&self) -> Self::Actor;

    /// Length of an observation.
    fn observation_dim(&self) -> usize;

    /// Length of an action.
    fn action_dim(&self) -> usize;

    /// The device the parameters live on.
    fn device(&self) -> Device;

    /// The action distribution for a `[N, observation_dim]` batch of observations.
    fn distribution(&self, observations: Tensor<2>) -> DiagGaussian;

    /// Whether the std depends on the observation (gSDE), so that statistics of the std
    /// must be taken over states. False by default.
    fn has_state_dependent_std(&self) -> bool {
        false
    }

    /// Sees each new batch once, before the update: where a policy adapts to its data
    /// outside its parameters, e.g. the running observation filter of [`GaussianMlpPolicy`].
    /// Nothing by default.
    fn observe_batch(&mut self, batch: &crate::Batch) {
        let _ = batch;
    }

    /// Called by the algorithms before each iteration's sampling with the env steps trained so
    /// far: a policy whose std follows a schedule ([`StdSchedule`]) lowers it here. Nothing by
    /// default.
    ///
    /// # Errors
    /// If the lowered parameters are not a valid policy (non-finite ones).
    fn apply_std_schedule(&mut self, env_steps: usize) -> crate::Result<()> {
        let _ = env_steps;
        Ok(())
    }

    /// Whether [`observe_batch`](Policy::observe_batch) can change the policy's actions (a
    /// running observation filter): then the training loop measures by how much. False by
    /// default.
    fn has_observation_filter(&self) -> bool {
        false
    }

    /// The parameters, flattened (see [`crate::flat`]).
    fn flat_params(&self) -> Vec<f64> {
        crate::flat::flat_params(self)
    }

    /// The policy with parameters `params`, projected onto the policy's valid set (for
    /// Gaussian policies: the log-std range).
    ///
    /// # Errors
    /// On a length mismatch or non-finite values.
    fn with_flat_params(self, params: &[f64]) -> Result<Self>;

    /// Restores the policy's invariants after a raw update (e.g. an Adam step).
    ///
    /// # Errors
    /// [`RlError::NonFinite`](crate::RlError::NonFinite) if the update left a NaN or infinite
    /// parameter (e.g. from an overflowing gradient); the caller still holds the old policy.
    fn project(self) -> Result<Self> {
        let params = self.flat_params();
        crate::error::ensure_finite(
            params.iter().copied(),
            "the policy's parameters after the update",
        )?;
        self.with_flat_params(&params)
    }

    /// Samples one action for one observation.
    fn sample_action<R: Rng + ?Sized>(&self, observation: &[f32], rng: &mut R) -> Vec<f32> {
        let (mean, log_std) = self.mean_and_log_std(observation);
        actor::gaussian_sample(&mean, &log_std, rng)
    }

    /// The distribution's mean for one observation: the action used for evaluation.
    fn deterministic_action(&self, observation: &[f32]) -> Vec<f32> {
        self.mean_and_log_std(observation).0
    }

    /// Mean and log-std for one observation, on the host.
    fn mean_and_log_std(&self, observation: &[f32]) -> (Vec<f32>, Vec<f32>) {
        let obs = matrix(observation, 1, observation.len(), &self.device());
        let d = self.distribution(obs);
        (to_vec_f32(d.mean), to_vec_f32(d.log_std))
    }
}

/// The exact Fisher-vector product of a policy: what a trust-region update (TRPO's
/// [`ConjugateGradientOptimizer`](crate::ConjugateGradientOptimizer) on the surrogate) needs
/// beyond a [`Policy`]. First-order algorithms do not ask for it.
pub trait FisherVectorProduct: Policy + 'static {
    /// `F v`, with `F` the Hessian of the mean `KL(pi_old(.|s) || pi(.|s))` over
    /// `observations` at the current parameters (= the Fisher information of the policy).
    /// `v` and the result are laid out as [`flat_params`](Policy::flat_params).
    fn fisher_vector_product(&self, observations: Tensor<2>, v: &[f64]) -> Vec<f64>;

    /// `v -> F v` at the current parameters and `observations`, for the many products of one
    /// conjugate-gradient solve. By default each product is a fresh
    /// [`fisher_vector_product`](FisherVectorProduct::fisher_vector_product); a policy may
    /// compute what does not depend on `v` once ([`crate::GaussianMlpPolicy`] keeps its
    /// network's activations). The products must equal `fisher_vector_product`'s.
    fn fisher_operator(&self, observations: Tensor<2>) -> FisherOperator {
        let policy = self.clone();
        Box::new(move |v| policy.fisher_vector_product(observations.clone(), v))
    }
}

/// `v -> F v` at fixed parameters and observations ([`FisherVectorProduct::fisher_operator`]).
pub type FisherOperator = Box<dyn Fn(&[f64]) -> Vec<f64>>;
