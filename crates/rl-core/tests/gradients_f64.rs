//! Gradient correctness in f64: every gradient the algorithms use against central finite
//! differences, and the Fisher-vector product against a finite-difference Hessian-vector
//! product of the mean KL. This test binary configures burn's CPU device for f64 before any
//! tensor exists, so the checks measure the math, not f32 round-off.

mod common;

use burn::prelude::*;
use common::{finite_difference, random_problem, relative_error};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rl_core::policy::Exploration;
use rl_core::policy::exploration::VARIANCE_EPSILON;
use rl_core::tensor::{cpu_device, scalar};
use rl_core::{DiagGaussian, FisherVectorProduct, GaussianMlpConfig, GaussianMlpPolicy, Policy};

fn f64_device() -> Device {
    rl_core::tensor::configure_f64();
    cpu_device()
}

fn mean_log_likelihood(policy: &GaussianMlpPolicy, obs: &Tensor<2>, act: &Tensor<2>) -> Tensor<1> {
    policy
        .distribution(obs.clone())
        .log_likelihood(act.clone())
        .mean()
}

fn autodiff_gradient(
    policy: &GaussianMlpPolicy,
    loss: impl Fn(&GaussianMlpPolicy) -> Tensor<1>,
) -> Vec<f64> {
    let grads = loss(policy).backward();
    rl_core::flat::flat_gradient(policy, &grads)
}

fn mean_kl(old: &DiagGaussian, policy: &GaussianMlpPolicy, obs: &Tensor<2>) -> Tensor<1> {
    old.kl(&policy.distribution(obs.clone())).mean()
}

/// A gSDE policy with the network of [`random_problem`]'s and a `[latent, action]` log-std
/// matrix drawn from `seed`, with that problem's batch.
fn gsde_problem(
    seed: u64,
    od: usize,
    ad: usize,
    n: usize,
    device: &Device,
) -> (GaussianMlpPolicy, Tensor<2>, Tensor<2>) {
    let (raw, obs, act) = random_problem(seed, od, ad, 5, n, device);
    let config = GaussianMlpConfig {
        exploration: Exploration::StateDependent { resample_every: 4 },
        ..raw.config().clone()
    };
    let policy = GaussianMlpPolicy::new(od, ad, &config, seed, device).unwrap();
    let mut params = raw.flat_params();
    params.truncate(params.len() - ad);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ 0x5DE);
    params.extend((0..5 * ad).map(|_| rng.random_range(-1.0..0.5)));
    (policy.with_flat_params(&params).unwrap(), obs, act)
}

/// gSDE's distribution written out, `policy`'s parameters with the std's features taken from
/// `held` (the features are constants of the gradient and of the Fisher product, as in
/// Stable-Baselines3: finite differences must hold them too).
fn held_features_distribution(
    policy: &GaussianMlpPolicy,
    held: &GaussianMlpPolicy,
    obs: &Tensor<2>,
) -> DiagGaussian {
    let inputs = held.mean_network.layer_inputs(obs.clone());
    let features = inputs.last().unwrap().clone().into_data();
    let features = Tensor::<2>::from_data(features, &obs.device());
    let [latent, ad] = [features.dims()[1], policy.action_dim()];
    let sigma_squared = policy
        .log_std
        .val()
        .reshape([latent, ad])
        .mul_scalar(2.0)
        .exp();
    let variance = features
        .powi_scalar(2)
        .matmul(sigma_squared)
        .add_scalar(VARIANCE_EPSILON);
    DiagGaussian {
        mean: policy.mean_network.forward(obs.clone()),
        log_std: variance.log().mul_scalar(0.5),
    }
}

/// Relative error of the autodiff gradient of the mean log-likelihood against central
/// finite differences.
fn log_likelihood_gradient_error(
    policy: &GaussianMlpPolicy,
    obs: &Tensor<2>,
    act: &Tensor<2>,
) -> f64 {
    let analytic = autodiff_gradient(policy, |p| mean_log_likelihood(p, obs, act));
    let base = policy.valid();
    let (obs_p, act_p) = (
        obs.clone().without_autodiff(),
        act.clone().without_autodiff(),
    );
    let numeric = finite_difference(
        |x| {
            scalar(mean_log_likelihood(
                &base.clone().with_flat_params(x).unwrap(),
                &obs_p,
                &act_p,
            ))
        },
        &policy.flat_params(),
        1e-6,
    );
    relative_error(&analytic, &numeric)
}

/// Relative error of the exact Fisher-vector product against a central finite-difference
/// Hessian-vector product of the mean KL, in a direction drawn from `seed`.
fn fisher_product_error(policy: &GaussianMlpPolicy, obs: &Tensor<2>, seed: u64) -> f64 {
    fisher_product_error_of(policy, obs, seed, |p, o| p.distribution(o.clone()))
}

/// [`fisher_product_error`] with the KL of the distributions `distribution` gives.
fn fisher_product_error_of(
    policy: &GaussianMlpPolicy,
    obs: &Tensor<2>,
    seed: u64,
    distribution: impl Fn(&GaussianMlpPolicy, &Tensor<2>) -> DiagGaussian,
) -> f64 {
    let old = policy
        .valid()
        .distribution(obs.clone().without_autodiff())
        .detach();
    let theta = policy.flat_params();
    let v: Vec<f64> = (0..theta.len())
        .map(|i| ((i * 37 + seed as usize) % 11) as f64 / 5.0 - 1.0)
        .collect();
    let fv = policy.fisher_vector_product(obs.clone(), &v);
    let eps = 1e-5;
    let grad_at = |sign: f64| {
        let x: Vec<f64> = theta
            .iter()
            .zip(&v)
            .map(|(t, d)| t + sign * eps * d)
            .collect();
        let p = policy.clone().with_flat_params(&x).unwrap();
        autodiff_gradient(&p, |p| old.kl(&distribution(p, obs)).mean())
    };
    let (up, down) = (grad_at(1.0), grad_at(-1.0));
    let hv: Vec<f64> = up
        .iter()
        .zip(&down)
        .map(|(u, d)| (u - d) / (2.0 * eps))
        .collect();
    relative_error(&fv, &hv)
}

/// Worst errors seen, printed at the end of each property for the record.
fn report(name: &str, worst: f64) {
    eprintln!("{name}: worst relative error {worst:.3e}");
}

#[test]
fn tensors_are_f64_here() {
    let d = f64_device();
    let t = Tensor::<1>::from_floats([1.0], &d.clone().autodiff());
    assert_eq!(t.dtype(), burn::tensor::DType::F64);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn log_likelihood_gradient_matches_finite_differences(seed in 0u64..1000, od in 1usize..5, ad in 1usize..4, n in 2usize..12) {
        let plain = f64_device();
        let ad_dev = plain.clone().autodiff();
        let (policy, obs, act) = random_problem(seed, od, ad, 5, n, &ad_dev);
        let err = log_likelihood_gradient_error(&policy, &obs, &act);
        report("log-likelihood gradient", err);
        prop_assert!(err < 1e-6, "relative error {err}");
    }

    #[test]
    fn kl_gradient_is_zero_at_the_old_parameters_and_matches_fd_elsewhere(seed in 0u64..1000, od in 1usize..5, ad in 1usize..4, n in 2usize..12) {
        let ad_dev = f64_device().autodiff();
        let (policy, obs, _) = random_problem(seed, od, ad, 5, n, &ad_dev);
        let old = policy.valid().distribution(obs.clone().without_autodiff()).detach();
        let at_old = autodiff_gradient(&policy, |p| mean_kl(&old, p, &obs));
        let norm = at_old.iter().map(|g| g * g).sum::<f64>().sqrt();
        prop_assert!(norm < 1e-12, "gradient of KL at old params has norm {norm}");

        // Away from the old parameters the KL gradient is non-zero and still exact.
        let moved: Vec<f64> = policy.flat_params().iter().enumerate().map(|(i, p)| p + 0.05 * ((i % 7) as f64 - 3.0) / 3.0).collect();
        let moved_policy = policy.clone().with_flat_params(&moved).unwrap();
        let analytic = autodiff_gradient(&moved_policy, |p| mean_kl(&old, p, &obs));
        let plain_obs = obs.clone().without_autodiff();
        let base = policy.valid();
        let numeric = finite_difference(|x| scalar(mean_kl(&old, &base.clone().with_flat_params(x).unwrap(), &plain_obs)), &moved, 1e-6);
        let err = relative_error(&analytic, &numeric);
        report("KL gradient", err);
        prop_assert!(err < 1e-6, "relative error {err}");
    }

    #[test]
    fn fisher_vector_product_matches_finite_difference_hessian_of_kl(seed in 0u64..1000, od in 1usize..5, ad in 1usize..4, n in 2usize..12) {
        let ad_dev = f64_device().autodiff();
        let (policy, obs, _) = random_problem(seed, od, ad, 5, n, &ad_dev);
        let err = fisher_product_error(&policy, &obs, seed);
        report("Fisher-vector product", err);
        prop_assert!(err < 1e-6, "relative error {err}");
    }

    #[test]
    fn fisher_matrix_is_symmetric_and_positive_definite(seed in 0u64..1000, od in 1usize..5, ad in 1usize..4, n in 2usize..12) {
        let ad_dev = f64_device().autodiff();
        let (policy, obs, _) = random_problem(seed, od, ad, 5, n, &ad_dev);
        let dim = policy.flat_params().len();
        let u: Vec<f64> = (0..dim).map(|i| ((i * 13 + 5) % 9) as f64 - 4.0).collect();
        let v: Vec<f64> = (0..dim).map(|i| ((i * 29 + seed as usize) % 7) as f64 - 3.0).collect();
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        let (fu, fv) = (policy.fisher_vector_product(obs.clone(), &u), policy.fisher_vector_product(obs.clone(), &v));
        let (ufv, vfu) = (dot(&u, &fv), dot(&v, &fu));
        prop_assert!((ufv - vfu).abs() <= 1e-9 * ufv.abs().max(1.0), "u.Fv {ufv} != v.Fu {vfu}");
        prop_assert!(dot(&v, &fv) > 0.0, "v.Fv = {} is not positive", dot(&v, &fv));
    }

    #[test]
    fn with_state_dependent_exploration_the_gradient_and_fisher_product_are_exact(seed in 0u64..1000, od in 1usize..5, ad in 1usize..4, n in 2usize..12) {
        let ad_dev = f64_device().autodiff();
        let (policy, obs, act) = gsde_problem(seed, od, ad, n, &ad_dev);
        let plain_obs = obs.clone().without_autodiff();
        let base = policy.valid();
        // The policy's distribution is the one written out here...
        let (a, b) = (base.distribution(plain_obs.clone()), held_features_distribution(&base, &base, &plain_obs));
        let gap = relative_error(&rl_core::tensor::to_vec_f64(a.log_std), &rl_core::tensor::to_vec_f64(b.log_std));
        prop_assert!(gap < 1e-12, "log-std {gap}");
        prop_assert!(base.has_state_dependent_std());

        // ...its log-likelihood gradient is exact with the features held...
        let analytic = autodiff_gradient(&policy, |p| mean_log_likelihood(p, &obs, &act));
        let plain_act = act.clone().without_autodiff();
        let numeric = finite_difference(
            |x| {
                let p = base.clone().with_flat_params(x).unwrap();
                scalar(held_features_distribution(&p, &base, &plain_obs).log_likelihood(plain_act.clone()).mean())
            },
            &policy.flat_params(),
            1e-6,
        );
        let err = relative_error(&analytic, &numeric);
        report("gSDE log-likelihood gradient", err);
        prop_assert!(err < 1e-6, "gradient: relative error {err}");

        // ...and so is the Fisher product, the Hessian of the KL with the features held.
        let err = fisher_product_error_of(&policy, &obs, seed, |p, o| held_features_distribution(p, &policy, o));
        report("gSDE Fisher-vector product", err);
        prop_assert!(err < 1e-6, "Fisher product: relative error {err}");
    }

    #[test]
    fn with_observation_normalisation_the_gradient_and_fisher_product_stay_exact(seed in 0u64..1000, od in 1usize..5, ad in 1usize..4, n in 2usize..12) {
        let ad_dev = f64_device().autodiff();
        let (raw, obs, act) = random_problem(seed, od, ad, 5, n, &ad_dev);
        // The same network behind a filter fitted to observations of another scale and offset.
        let config = rl_core::GaussianMlpConfig { normalize_observations: true, ..raw.config().clone() };
        let mut policy = GaussianMlpPolicy::new(od, ad, &config, seed, &ad_dev).unwrap()
            .with_flat_params(&raw.flat_params()).unwrap();
        let seen: Vec<f32> = (0..40 * od).map(|i| 0.5 + 0.25 * (((i * 7 + seed as usize) % 13) as f32 - 6.0)).collect();
        policy.update_normalizer(&seen);
        prop_assert!(policy.normalizer().unwrap().count() == 40.0);

        prop_assert!(log_likelihood_gradient_error(&policy, &obs, &act) < 1e-6);
        let err = fisher_product_error(&policy, &obs, seed);
        report("Fisher-vector product with normalisation", err);
        prop_assert!(err < 1e-6, "relative error {err}");
    }
}
