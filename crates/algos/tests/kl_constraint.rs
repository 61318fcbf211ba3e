//! TRPO's guarantee: every update either leaves the parameters exactly unchanged, or ends with
//! mean KL(old || new) <= delta and a surrogate no worse than before. Checked on random
//! policies, batches, advantages and radii, recomputing KL and surrogate independently.

use burn::prelude::*;
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rl_algos::SurrogateProblem;
use rl_core::tensor::{cpu_device, matrix, scalar, vector_f64};
use rl_core::{
    Batch, ConjugateGradientConfig, ConjugateGradientOptimizer, GaussianMlpConfig,
    GaussianMlpPolicy, Path, Policy,
};

fn random_case(seed: u64, od: usize, ad: usize, n: usize) -> (GaussianMlpPolicy, Batch, Vec<f64>) {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let config = GaussianMlpConfig {
        hidden_sizes: vec![8, 8],
        output_scale: 1.0,
        ..Default::default()
    };
    let policy =
        GaussianMlpPolicy::new(od, ad, &config, seed, &rl_core::tensor::autodiff_device()).unwrap();
    let mut params = policy.flat_params();
    let n_mean = params.len() - ad;
    for p in &mut params[n_mean..] {
        *p = rng.random_range(-2.0..1.0);
    }
    let policy = policy.with_flat_params(&params).unwrap();
    let path = Path {
        observations: (0..n * od).map(|_| rng.random_range(-3.0..3.0)).collect(),
        actions: (0..n * ad).map(|_| rng.random_range(-3.0..3.0)).collect(),
        rewards: vec![0.0; n],
        final_observation: vec![0.0; od],
        terminated: false,
        truncated: true,
    };
    let scale = 10f64.powf(rng.random_range(-2.0..2.0));
    let advantages = (0..n)
        .map(|_| scale * rng.random_range(-1.0..1.0))
        .collect();
    (
        policy,
        Batch {
            paths: vec![path],
            observation_dim: od,
            action_dim: ad,
        },
        advantages,
    )
}

/// Surrogate mean(pi/pi_old A) and KL(old || new), recomputed from scratch on the plain device.
fn surrogate_and_kl(
    old: &GaussianMlpPolicy,
    new: &GaussianMlpPolicy,
    batch: &Batch,
    adv: &[f64],
) -> (f64, f64) {
    let d = cpu_device();
    let p = &batch.paths[0];
    let obs = matrix(&p.observations, p.len(), batch.observation_dim, &d);
    let act = matrix(&p.actions, p.len(), batch.action_dim, &d);
    let (old_d, new_d) = (
        old.valid().distribution(obs.clone()),
        new.valid().distribution(obs),
    );
    let ratio = (new_d.log_likelihood(act.clone()) - old_d.log_likelihood(act)).exp();
    (
        scalar((ratio * vector_f64(adv, &d)).mean()),
        scalar(old_d.kl(&new_d).mean()),
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn every_update_keeps_the_trust_region_or_changes_nothing(
        seed in 0u64..100_000, od in 1usize..6, ad in 1usize..4, n in 4usize..64,
        log_delta in -4.0f64..-0.5, damping in prop::sample::select(vec![1e-5, 1e-2, 0.1]),
        subsample_every in prop::sample::select(vec![1usize, 2, 10]),
    ) {
        let delta = 10f64.powf(log_delta);
        let (policy, batch, adv) = random_case(seed, od, ad, n);
        // Fisher products on every row, half of them, or a tenth (the study's fisher_subsample).
        let rows: Vec<usize> = (0..n).filter(|i| i % subsample_every == 0).collect();
        let mut problem = SurrogateProblem::new(policy.clone(), &batch, &adv, &rows);
        let optimizer = ConjugateGradientOptimizer::new(ConjugateGradientConfig { damping, ..Default::default() });
        let report = optimizer.optimize(&mut problem, delta).unwrap();
        let new = problem.into_policy();
        let (before, _) = surrogate_and_kl(&policy, &policy, &batch, &adv);
        let (after, kl) = surrogate_and_kl(&policy, &new, &batch, &adv);
        eprintln!("measure kl-over-delta {:e} accepted {} surrogate-gain {:e}", kl / delta, report.accepted, after - before);
        if report.accepted {
            prop_assert!(kl <= delta * (1.0 + 1e-4), "KL {kl} above delta {delta}");
            prop_assert!(after >= before - 1e-6 * before.abs().max(1.0), "surrogate fell from {before} to {after}");
        } else {
            prop_assert_eq!(new.flat_params(), policy.flat_params(), "rejected step changed the parameters");
        }
    }
}
