//! Properties of the numerical building blocks: conjugate gradient, returns, GAE, the linear
//! feature baseline.
#![allow(clippy::needless_range_loop)] // the brute-force definitions read best with indices

use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;
use rl_core::advantages::{discount_cumsum, gae};
use rl_core::optimizer::conjugate_gradient;
use rl_core::sampler::{Batch, Path};
use rl_core::{Baseline, LinearFeatureBaseline};

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// CG solves a random SPD system to tolerance within n iterations.
    #[test]
    fn conjugate_gradient_solves_spd_systems(n in 1usize..12, entries in prop::collection::vec(-1.0f64..1.0, 144), b in prop::collection::vec(-1.0f64..1.0, 12)) {
        let m = DMatrix::from_iterator(n, n, entries.into_iter().take(n * n));
        let a = &m * m.transpose() + DMatrix::identity(n, n) * 0.5; // SPD, condition number bounded
        let b = DVector::from_iterator(n, b.into_iter().take(n));
        let x = conjugate_gradient(|v| &a * v, &b, n, 1e-20);
        let residual = (&a * &x - &b).norm();
        eprintln!("measure cg-residual {:e}", residual / b.norm().max(1.0));
        prop_assert!(residual <= 1e-8 * b.norm().max(1.0), "residual {residual}");
    }

    /// Discounted returns equal their definition sum_k gamma^k r_{t+k}.
    #[test]
    fn discounted_returns_match_definition(r in prop::collection::vec(-10.0f64..10.0, 1..40), gamma in 0.0f64..1.0) {
        let fast = discount_cumsum(&r, gamma);
        for t in 0..r.len() {
            let brute: f64 = (t..r.len()).map(|k| gamma.powi((k - t) as i32) * r[k]).sum();
            eprintln!("measure discount-error {:e}", (fast[t] - brute).abs() / brute.abs().max(1.0));
            prop_assert!((fast[t] - brute).abs() <= 1e-9 * brute.abs().max(1.0));
        }
    }

    /// GAE equals sum_l (gamma lambda)^l delta_{t+l} with delta_t = r_t + gamma V_{t+1} - V_t.
    #[test]
    fn gae_matches_brute_force(r in prop::collection::vec(-5.0f64..5.0, 1..30), v in prop::collection::vec(-5.0f64..5.0, 31), gamma in 0.0f64..1.0, lambda in 0.0f64..1.0) {
        let values = &v[..r.len() + 1];
        let adv = gae(&r, values, gamma, lambda);
        for t in 0..r.len() {
            let brute: f64 = (t..r.len())
                .map(|l| (gamma * lambda).powi((l - t) as i32) * (r[l] + gamma * values[l + 1] - values[l]))
                .sum();
            eprintln!("measure gae-error {:e}", (adv[t] - brute).abs() / brute.abs().max(1.0));
            prop_assert!((adv[t] - brute).abs() <= 1e-9 * brute.abs().max(1.0));
        }
        // lambda = 1: discounted return (bootstrapped with V_T) minus V_t.
        let mc = gae(&r, values, gamma, 1.0);
        let mut bootstrapped = r.clone();
        *bootstrapped.last_mut().unwrap() += gamma * values[r.len()];
        let ret = discount_cumsum(&bootstrapped, gamma);
        for t in 0..r.len() {
            prop_assert!((mc[t] - (ret[t] - values[t])).abs() <= 1e-9 * ret[t].abs().max(1.0));
        }
    }

    /// The linear baseline's fit is the ridge least-squares solution, computed independently by SVD.
    #[test]
    fn linear_baseline_equals_closed_form(seed in 0u64..500, paths in 1usize..4, len in 5usize..30) {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let od = 2;
        let batch = Batch {
            paths: (0..paths).map(|_| Path {
                observations: (0..len * od).map(|_| rng.random_range(-3.0..3.0)).collect(),
                actions: vec![0.0; len],
                rewards: vec![0.0; len],
                final_observation: vec![0.0; od],
                terminated: false,
                truncated: true,
            }).collect(),
            observation_dim: od,
            action_dim: 1,
        };
        let targets: Vec<Vec<f64>> = (0..paths).map(|_| (0..len).map(|_| rng.random_range(-10.0..10.0)).collect()).collect();
        let mut baseline = LinearFeatureBaseline::new(od);
        baseline.fit(&batch, &targets).unwrap();
        let w = baseline.coefficients().unwrap().clone();

        let x = baseline.design_matrix(&batch.paths);
        let y = DVector::from_iterator(x.nrows(), targets.iter().flatten().copied());
        // Ridge = least squares on [X; sqrt(reg) I] and [y; 0], solved by SVD.
        let k = x.ncols();
        let mut augmented = DMatrix::zeros(x.nrows() + k, k);
        augmented.rows_mut(0, x.nrows()).copy_from(&x);
        augmented.rows_mut(x.nrows(), k).copy_from(&(DMatrix::identity(k, k) * 1e-5f64.sqrt()));
        let mut rhs = DVector::zeros(x.nrows() + k);
        rhs.rows_mut(0, x.nrows()).copy_from(&y);
        let reference = augmented.svd(true, true).solve(&rhs, 1e-14).unwrap();
        // Compare predictions (well conditioned even where coefficients are not).
        let (p1, p2) = (&x * &w, &x * &reference);
        let err = (&p1 - &p2).norm() / p2.norm().max(1e-9);
        eprintln!("measure linear-baseline-error {err:e}");
        prop_assert!(err < 1e-6, "prediction mismatch {err}");
    }
}

/// The MLP's tanh saturates without NaN: an input far into both tails gives finite
/// gradients. (A tanh written as `1 - 2 / (exp(2z) + 1)`, tried for speed, overflowed there
/// and its backward pass turned `0 * inf` into NaN, which sank a critic's Adam step.)
#[test]
fn saturated_tanh_layers_have_finite_gradients() {
    use burn::module::Module;
    use rand::SeedableRng;
    let device = rl_core::tensor::autodiff_device();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
    let mlp = rl_core::policy::Mlp::new(&[2, 4, 1], 1.0, &mut rng, &device);
    let x = rl_core::tensor::matrix(&[1e4, -1e4, -3e4, 2e4], 2, 2, &device);
    let y = mlp.forward(x);
    let grads = y.sum().backward();
    let flat = rl_core::flat::flat_gradient(&mlp, &grads);
    assert!(flat.iter().all(|g| g.is_finite()), "{flat:?}");
    let _ = mlp.valid();
}
