//! The split-half signal fraction behind TRPO's `noise_scaled_step`: near 1 for a gradient
//! every path agrees on, near 0 for advantages that are pure noise.

use rand::{Rng, SeedableRng};
use rl_algos::SurrogateProblem;
use rl_algos::gradient_signal::signal_fraction;
use rl_core::{
    Batch, ConjugateGradientConfig, GaussianMlpConfig, GaussianMlpPolicy, Sampler, SerialSampler,
};

fn problem(seed: u64) -> (GaussianMlpPolicy, Batch) {
    let device = rl_core::tensor::cpu_device().autodiff();
    let policy =
        GaussianMlpPolicy::new(3, 1, &GaussianMlpConfig::default(), seed, &device).unwrap();
    let mut sampler = SerialSampler::new(&rl_envs::Pendulum::new, 100, seed).unwrap();
    let batch = sampler.obtain_samples(&policy, 4000).unwrap();
    (policy, batch)
}

fn fraction(policy: &GaussianMlpPolicy, batch: &Batch, advantages: &[f64]) -> f64 {
    let rows: Vec<usize> = (0..batch.num_steps()).collect();
    let mut whole = SurrogateProblem::new(policy.clone(), batch, advantages, &rows);
    let config = ConjugateGradientConfig {
        damping: 0.1,
        ..ConjugateGradientConfig::default()
    };
    signal_fraction(policy, batch, advantages, &mut whole, &config).unwrap()
}

#[test]
fn the_fraction_tells_a_shared_direction_from_noise() {
    let mut noise_fractions = Vec::new();
    for seed in 0..8 {
        let (policy, batch) = problem(seed);
        // Reward the action itself: every path's gradient points the same way.
        let signal: Vec<f64> = batch
            .paths
            .iter()
            .flat_map(|p| p.actions.iter().map(|&a| f64::from(a)))
            .collect();
        let s = fraction(&policy, &batch, &signal);
        assert!(s > 0.8, "seed {seed}: a shared direction scored {s}");

        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed + 100);
        let noise: Vec<f64> = (0..batch.num_steps())
            .map(|_| rng.random_range(-1.0..1.0))
            .collect();
        let n = fraction(&policy, &batch, &noise);
        assert!(n < 0.8, "seed {seed}: noise scored {n}");
        noise_fractions.push(n);
    }
    // With no shared direction the estimate scatters around 0 (a ratio with a zero-mean
    // numerator); the step length TRPO takes from it, clamp(s, 0, 1), stays short.
    let length = noise_fractions
        .iter()
        .map(|s| s.clamp(0.0, 1.0))
        .sum::<f64>()
        / noise_fractions.len() as f64;
    assert!(
        length < 0.25,
        "noise advantages: mean step length {length} ({noise_fractions:?})"
    );
}

#[test]
fn one_path_gives_no_estimate() {
    let (policy, mut batch) = problem(0);
    batch.paths.truncate(1);
    let advantages = vec![1.0; batch.num_steps()];
    let rows: Vec<usize> = (0..batch.num_steps()).collect();
    let mut whole = SurrogateProblem::new(policy.clone(), &batch, &advantages, &rows);
    let config = ConjugateGradientConfig::default();
    assert_eq!(
        signal_fraction(&policy, &batch, &advantages, &mut whole, &config),
        None
    );
}
