//! Shared helpers of the rl-core integration tests.
#![allow(dead_code)]

use burn::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rl_core::{GaussianMlpConfig, GaussianMlpPolicy, Policy};

/// A random policy (weights from `seed`, log-std uniform in [-1, 0.5]) and a random batch of
/// `n` observations and actions, on `device`.
pub fn random_problem(
    seed: u64,
    obs_dim: usize,
    act_dim: usize,
    hidden: usize,
    n: usize,
    device: &Device,
) -> (GaussianMlpPolicy, Tensor<2>, Tensor<2>) {
    let config = GaussianMlpConfig {
        hidden_sizes: vec![hidden, hidden],
        output_scale: 1.0,
        ..Default::default()
    };
    let policy = GaussianMlpPolicy::new(obs_dim, act_dim, &config, seed, device).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0xABCD);
    let mut params = policy.flat_params();
    let n_mean = params.len() - act_dim;
    for p in &mut params[..n_mean] {
        *p += rng.random_range(-0.3..0.3); // non-zero biases too
    }
    for p in &mut params[n_mean..] {
        *p = rng.random_range(-1.0..0.5);
    }
    let policy = policy.with_flat_params(&params).unwrap();
    let obs: Vec<f32> = (0..n * obs_dim)
        .map(|_| rng.random_range(-2.0..2.0))
        .collect();
    let act: Vec<f32> = (0..n * act_dim)
        .map(|_| rng.random_range(-2.0..2.0))
        .collect();
    (
        policy,
        rl_core::tensor::matrix(&obs, n, obs_dim, device),
        rl_core::tensor::matrix(&act, n, act_dim, device),
    )
}

/// Central finite-difference gradient of `f` at `x`.
pub fn finite_difference(mut f: impl FnMut(&[f64]) -> f64, x: &[f64], eps: f64) -> Vec<f64> {
    let mut xp = x.to_vec();
    (0..x.len())
        .map(|i| {
            xp[i] = x[i] + eps;
            let up = f(&xp);
            xp[i] = x[i] - eps;
            let down = f(&xp);
            xp[i] = x[i];
            (up - down) / (2.0 * eps)
        })
        .collect()
}

/// `|a - b| / max(|b|, floor)`, the worst over coordinates, with norms.
pub fn relative_error(a: &[f64], b: &[f64]) -> f64 {
    let diff: f64 = a
        .iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt();
    let norm: f64 = b.iter().map(|y| y * y).sum::<f64>().sqrt();
    diff / norm.max(1e-12)
}
