//! How much of a batch's policy gradient is signal: a split-half estimate in the natural
//! metric, for TRPO's noise-scaled step ([`crate::TrpoConfig::noise_scaled_step`]).
//!
//! A batch's surrogate gradient `g^ = g + e` is the true gradient plus sampling noise. In the
//! metric of the Fisher matrix `F`, `E[g^' F^-1 g^] = g' F^-1 g + E[e' F^-1 e]`, and TRPO
//! scales every step to the KL radius, whatever that split is: once a policy is near a
//! (local) optimum, `g` is small, and each iteration still moves the policy by the whole
//! radius, mostly in the direction of the noise. Gradients `g_A`, `g_B` of two halves of the
//! batch's paths have independent noise, so `g_A' F^-1 g_B` estimates `g' F^-1 g` without the
//! noise term; its ratio to the whole batch's `g^' F^-1 g^` is the signal fraction.
//!
//! The fraction is also the step length, as a fraction of the natural step `F^-1 g^`, that
//! maximises the expected improvement of a quadratic model whose curvature is `F`:
//! `E[g' a F^-1 g^] - a^2/2 E[g^' F^-1 g^]` peaks at `a = g' F^-1 g / E[g^' F^-1 g^]`.

use nalgebra::DVector;
use rl_core::optimizer::conjugate_gradient;
use rl_core::{Batch, ConjugateGradientConfig, ConstrainedProblem, FisherVectorProduct};

use crate::surrogate::SurrogateProblem;

/// The split-half signal fraction of the surrogate gradient of `policy` on `batch` (paths
/// alternately in two halves), with natural gradients solved by conjugate gradient on
/// `fisher` (the whole problem's Fisher products) with `cg`'s iterations and damping.
/// At most 1, negative when the halves' gradients disagree; `None` for a batch of one path.
///
/// ```
/// use rl_algos::{SurrogateProblem, gradient_signal::signal_fraction};
/// use rl_core::{GaussianMlpConfig, GaussianMlpPolicy, ConjugateGradientConfig, Sampler, SerialSampler};
/// let device = rl_core::tensor::cpu_device().autodiff();
/// let policy = GaussianMlpPolicy::new(3, 1, &GaussianMlpConfig::default(), 0, &device).unwrap();
/// let mut sampler = SerialSampler::new(&rl_envs::Pendulum::new, 200, 0).unwrap();
/// let batch = sampler.obtain_samples(&policy, 2000).unwrap();
/// // Advantages that reward positive torques: a direction every path agrees on.
/// let advantages: Vec<f64> = batch.paths.iter().flat_map(|p| p.actions.iter().map(|&a| f64::from(a))).collect();
/// let rows: Vec<usize> = (0..batch.num_steps()).collect();
/// let mut problem = SurrogateProblem::new(policy.clone(), &batch, &advantages, &rows);
/// let signal = signal_fraction(&policy, &batch, &advantages, &mut problem, &ConjugateGradientConfig::default());
/// assert!(signal.unwrap() > 0.5);
/// ```
pub fn signal_fraction<P: FisherVectorProduct>(
    policy: &P,
    batch: &Batch,
    advantages: &[f64],
    fisher: &mut SurrogateProblem<P>,
    cg: &ConjugateGradientConfig,
) -> Option<f64> {
    if batch.paths.len() < 2 {
        return None;
    }
    let half_gradient = |parity: usize| {
        let mut half = Batch {
            paths: Vec::new(),
            observation_dim: batch.observation_dim,
            action_dim: batch.action_dim,
        };
        let mut half_advantages = Vec::new();
        let mut offset = 0;
        for (k, path) in batch.paths.iter().enumerate() {
            if k % 2 == parity {
                half.paths.push(path.clone());
                half_advantages.extend_from_slice(&advantages[offset..offset + path.len()]);
            }
            offset += path.len();
        }
        let steps = half.num_steps();
        let mut problem = SurrogateProblem::new(policy.clone(), &half, &half_advantages, &[0]);
        (
            DVector::from_vec(problem.loss_and_gradient().1),
            steps as f64,
        )
    };
    let (g_a, n_a) = half_gradient(0);
    let (g_b, n_b) = half_gradient(1);
    let mut damped = |v: &DVector<f64>| {
        DVector::from_vec(fisher.constraint_hessian_product(v.as_slice())) + v * cg.damping
    };
    let x_a = conjugate_gradient(&mut damped, &g_a, cg.cg_iterations, 1e-10);
    let x_b = conjugate_gradient(&mut damped, &g_b, cg.cg_iterations, 1e-10);
    let (aa, bb) = (g_a.dot(&x_a), g_b.dot(&x_b));
    // Symmetrised: conjugate gradient solves only approximately.
    let ab = 0.5 * (g_a.dot(&x_b) + g_b.dot(&x_a));
    let n = n_a + n_b;
    // The whole batch's mean gradient is (n_a g_a + n_b g_b) / n.
    let whole = (n_a * n_a * aa + 2.0 * n_a * n_b * ab + n_b * n_b * bb) / (n * n);
    let fraction = ab / whole;
    fraction.is_finite().then_some(fraction.min(1.0))
}
