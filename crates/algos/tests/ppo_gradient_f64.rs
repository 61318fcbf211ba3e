//! PPO's clipped objective in f64: its gradient against central finite differences, and, with
//! the clip range at infinity, one epoch and one minibatch, PPO's first step is the vanilla
//! policy gradient's (REINFORCE's) at the same parameters.

use burn::prelude::*;
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rl_algos::clipped_surrogate::clipped_surrogate_loss;
use rl_algos::{Ppo, PpoConfig, Reinforce, ReinforceConfig};
use rl_core::tensor::{autodiff_device, matrix, scalar, to_vec_f64, vector_f64};
use rl_core::{GaussianMlpConfig, GaussianMlpPolicy, Policy, PolicyGradientConfig, ZeroBaseline};

/// A random batch: observations `[n, od]`, actions `[n, ad]`, advantages `[n]`.
fn random_batch(
    rng: &mut impl Rng,
    n: usize,
    od: usize,
    ad: usize,
) -> (Vec<f32>, Vec<f32>, Vec<f64>) {
    (
        (0..n * od).map(|_| rng.random_range(-2.0..2.0)).collect(),
        (0..n * ad).map(|_| rng.random_range(-2.0..2.0)).collect(),
        (0..n).map(|_| rng.random_range(-1.0..1.0)).collect(),
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn clipped_surrogate_gradient_matches_finite_differences(
        seed in 0u64..10_000, od in 1usize..5, ad in 1usize..3, n in 3usize..16,
        entropy_coefficient in prop_oneof![Just(0.0), 0.0f64..0.1],
    ) {
        rl_core::tensor::configure_f64();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let config = GaussianMlpConfig { hidden_sizes: vec![6, 6], output_scale: 1.0, ..Default::default() };
        let old = GaussianMlpPolicy::new(od, ad, &config, seed, &autodiff_device()).unwrap();
        let (obs, actions, advantages) = random_batch(&mut rng, n, od, ad);
        let plain = autodiff_device().without_autodiff();
        let old_logp = to_vec_f64(old.valid().distribution(matrix(&obs, n, od, &plain)).log_likelihood(matrix(&actions, n, ad, &plain)));
        let clip_range = 0.1;
        // Away from the old parameters, so that some ratios leave the clip range.
        let theta: Vec<f64> = old.flat_params().iter().enumerate().map(|(i, p)| p + 0.05 * ((i % 5) as f64 - 2.0)).collect();
        let loss_at = |params: &[f64], autodiff: bool| {
            let policy = old.clone().with_flat_params(params).unwrap();
            let (policy, device) = if autodiff { (policy, autodiff_device()) } else { (policy.valid(), plain.clone()) };
            let d = policy.distribution(matrix(&obs, n, od, &device));
            let (loss, ratio) = clipped_surrogate_loss(&d, matrix(&actions, n, ad, &device), vector_f64(&old_logp, &device), vector_f64(&advantages, &device), clip_range, entropy_coefficient);
            (policy, loss, ratio)
        };
        let (policy, loss, ratio) = loss_at(&theta, true);
        let ratio = to_vec_f64(ratio.without_autodiff());
        // The objective has kinks where a ratio meets the clip range: keep the differences off them.
        prop_assume!(ratio.iter().all(|r| ((r - 1.0).abs() - clip_range).abs() > 1e-4));
        let analytic = rl_core::flat::flat_gradient(&policy, &loss.backward());
        let eps = 1e-6;
        let mut x = theta.clone();
        let (mut diff2, mut norm2) = (0.0, 0.0);
        for i in 0..theta.len() {
            x[i] = theta[i] + eps;
            let up = scalar(loss_at(&x, false).1);
            x[i] = theta[i] - eps;
            let down = scalar(loss_at(&x, false).1);
            x[i] = theta[i];
            let numeric = (up - down) / (2.0 * eps);
            diff2 += (numeric - analytic[i]).powi(2);
            norm2 += numeric * numeric;
        }
        let err = diff2.sqrt() / norm2.sqrt().max(1e-12);
        eprintln!("measure clipped-surrogate-gradient {err:e} ({} of {n} ratios clipped)",
            ratio.iter().filter(|r| (*r - 1.0).abs() > clip_range).count());
        prop_assert!(err < 1e-6, "relative error {err}");
    }
}

#[test]
fn unclipped_single_minibatch_ppo_takes_the_vanilla_policy_gradient_step() {
    rl_core::tensor::configure_f64();
    let common = PolicyGradientConfig {
        batch_size: 400,
        seed: 11,
        ..rl_envs::Pendulum::preset()
    };
    let learning_rate = 0.01;
    let ppo_config = PpoConfig {
        learning_rate,
        clip_range: f64::INFINITY,
        epochs: 1,
        minibatch_size: 1_000_000,
        max_grad_norm: f64::INFINITY,
        entropy_coefficient: 0.0,
        target_kl: None,
        ..PpoConfig::for_env(common.clone())
    };
    let reinforce_config = ReinforceConfig {
        learning_rate,
        ..ReinforceConfig::for_env(common)
    };
    let mut ppo = Ppo::with_baseline(rl_envs::Pendulum::new, ZeroBaseline, ppo_config).unwrap();
    let mut reinforce =
        Reinforce::with_baseline(rl_envs::Pendulum::new, ZeroBaseline, reinforce_config).unwrap();
    assert_eq!(ppo.policy().flat_params(), reinforce.policy().flat_params());
    let before = ppo.policy().flat_params();
    let (a, b) = (
        ppo.train_iteration().unwrap(),
        reinforce.train_iteration().unwrap(),
    );
    assert_eq!(a.average_return, b.average_return, "the same batch");
    let (pa, pb) = (ppo.policy().flat_params(), reinforce.policy().flat_params());
    let moved: f64 = pa
        .iter()
        .zip(&before)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    let worst: f64 = pa
        .iter()
        .zip(&pb)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    eprintln!("measure ppo-vs-vpg-step largest difference {worst:e} (step {moved:e})");
    assert!(moved > 1e-3, "the step moved the parameters by {moved}");
    // The batch is shuffled inside PPO's minibatch: the same sum in another order.
    assert!(
        worst < 1e-9,
        "PPO's step differs from REINFORCE's by {worst}"
    );
    assert!((a.mean_kl - b.mean_kl).abs() < 1e-9);
}
