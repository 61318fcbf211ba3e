//! The TRPO surrogate's gradient (and so REINFORCE's policy gradient: at the old parameters the
//! two coincide) against central finite differences, in f64.

use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rl_algos::SurrogateProblem;
use rl_core::tensor::autodiff_device;
use rl_core::{Batch, ConstrainedProblem, GaussianMlpConfig, GaussianMlpPolicy, Path, Policy};

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn surrogate_gradient_matches_finite_differences(seed in 0u64..10_000, od in 1usize..5, ad in 1usize..3, n in 3usize..16) {
        rl_core::tensor::configure_f64();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let config = GaussianMlpConfig { hidden_sizes: vec![6, 6], output_scale: 1.0, ..Default::default() };
        let policy = GaussianMlpPolicy::new(od, ad, &config, seed, &autodiff_device()).unwrap();
        let path = Path {
            observations: (0..n * od).map(|_| rng.random_range(-2.0..2.0)).collect(),
            actions: (0..n * ad).map(|_| rng.random_range(-2.0..2.0)).collect(),
            rewards: vec![0.0; n],
            final_observation: vec![0.0; od],
            terminated: false,
            truncated: true,
        };
        let batch = Batch { paths: vec![path], observation_dim: od, action_dim: ad };
        let advantages: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
        let rows: Vec<usize> = (0..n).collect();
        let mut problem = SurrogateProblem::new(policy.clone(), &batch, &advantages, &rows);
        // Evaluate the gradient away from the old parameters too, where the ratio is not 1.
        let theta: Vec<f64> = policy.flat_params().iter().enumerate().map(|(i, p)| p + 0.02 * ((i % 5) as f64 - 2.0)).collect();
        problem.set_parameters(&theta).unwrap();
        let (_, analytic) = problem.loss_and_gradient();
        let eps = 1e-6;
        let mut x = theta.clone();
        let mut worst: f64 = 0.0;
        let mut diff2 = 0.0;
        let mut norm2 = 0.0;
        for i in 0..theta.len() {
            x[i] = theta[i] + eps;
            problem.set_parameters(&x).unwrap();
            let up = problem.loss_and_constraint().0;
            x[i] = theta[i] - eps;
            problem.set_parameters(&x).unwrap();
            let down = problem.loss_and_constraint().0;
            x[i] = theta[i];
            let numeric = (up - down) / (2.0 * eps);
            diff2 += (numeric - analytic[i]).powi(2);
            norm2 += numeric * numeric;
            worst = worst.max((numeric - analytic[i]).abs());
        }
        let err = diff2.sqrt() / norm2.sqrt().max(1e-12);
        eprintln!("measure surrogate-gradient {err:e}");
        prop_assert!(err < 1e-6, "relative error {err} (worst coordinate {worst})");
    }
}
