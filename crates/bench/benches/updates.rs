//! The policy updates at the Cassie study's scale, without MuJoCo: one TRPO, one REINFORCE and
//! one PPO (10 epochs of minibatches of 64) iteration at batch 15000 with Cassie's dimensions (18 observations, 7 actions, paths of
//! 1000) on a free env whose step costs next to nothing, so the iteration's time is the
//! update's (the run's own `TimeUpdate` says the same); a full Pendulum-v1 TRPO iteration; and
//! the hidden layers' tanh (burn's against `rl_kernels::tanh`, the same values).
//! `cargo bench` at the repository root.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rl_algos::{Ppo, PpoConfig, Reinforce, ReinforceConfig, Trpo, TrpoConfig};
use rl_core::{BoxSpace, Env, LinearFeatureBaseline, MlpBaseline, MlpBaselineConfig, Result, Step};
use rl_envs::Pendulum;

/// Cassie's spaces with trivial dynamics: `x' = 0.99 x + 0.01 a` on the first 7 coordinates.
struct FreeEnv {
    x: Vec<f32>,
    t: usize,
    observation_space: BoxSpace,
    action_space: BoxSpace,
}

impl FreeEnv {
    fn new() -> Self {
        Self {
            x: vec![0.0; 18],
            t: 0,
            observation_space: BoxSpace::unbounded(18),
            action_space: BoxSpace::symmetric(7, 1.0),
        }
    }
}

impl Env for FreeEnv {
    fn observation_space(&self) -> &BoxSpace {
        &self.observation_space
    }
    fn action_space(&self) -> &BoxSpace {
        &self.action_space
    }
    fn max_episode_steps(&self) -> usize {
        1000
    }
    fn reset(&mut self, seed: Option<u64>) -> Vec<f32> {
        self.t = 0;
        let s = seed.unwrap_or(0);
        self.x = (0..18).map(|i| ((s >> i) & 1) as f32 * 0.1).collect();
        self.x.clone()
    }
    fn step(&mut self, action: &[f32]) -> Result<Step> {
        rl_core::env::check_action(&self.action_space, action)?;
        let a = self.action_space.clip(action);
        for (x, a) in self.x.iter_mut().zip(&a) {
            *x = 0.99 * *x + 0.01 * a;
        }
        self.t += 1;
        let reward = -self.x.iter().map(|x| f64::from(x * x)).sum::<f64>();
        Ok(Step {
            observation: self.x.clone(),
            reward,
            terminated: false,
            truncated: self.t >= 1000,
        })
    }
}

fn updates(c: &mut Criterion) {
    let mut group = c.benchmark_group("update_batch_15000_cassie_dims");
    group.sample_size(10);
    group.throughput(Throughput::Elements(15_000));
    for (name, fisher_subsample) in [("trpo_fisher_0.1", 0.1), ("trpo_fisher_1.0", 1.0)] {
        group.bench_function(name, |b| {
            let config = TrpoConfig {
                fisher_subsample,
                ..TrpoConfig::default()
            };
            let mut agent =
                Trpo::with_baseline(FreeEnv::new, LinearFeatureBaseline::new(18), config).unwrap();
            b.iter(|| std::hint::black_box(agent.train_iteration().unwrap()))
        });
    }
    group.bench_function("reinforce", |b| {
        let mut agent = Reinforce::with_baseline(
            FreeEnv::new,
            LinearFeatureBaseline::new(18),
            ReinforceConfig::default(),
        )
        .unwrap();
        b.iter(|| std::hint::black_box(agent.train_iteration().unwrap()))
    });
    group.bench_function("ppo", |b| {
        let mut agent = Ppo::with_baseline(
            FreeEnv::new,
            LinearFeatureBaseline::new(18),
            PpoConfig::default(),
        )
        .unwrap();
        b.iter(|| std::hint::black_box(agent.train_iteration().unwrap()))
    });
    group.finish();

    let mut group = c.benchmark_group("trpo");
    group.sample_size(10);
    group.throughput(Throughput::Elements(1000));
    group.bench_function("pendulum_iteration_batch_1000", |b| {
        let baseline = MlpBaseline::new(3, MlpBaselineConfig::default(), 0);
        let mut agent = Trpo::with_baseline(
            Pendulum::new,
            baseline,
            TrpoConfig::for_env(rl_envs::Pendulum::preset()),
        )
        .unwrap();
        b.iter(|| std::hint::black_box(agent.train_iteration().unwrap()))
    });
    group.finish();
}

/// The same updates on burn's ndarray and flex CPU backends: the policy and the baseline
/// built on each device, the algorithm unchanged (it computes on its policy's device).
#[cfg(feature = "flex")]
fn backends(c: &mut Criterion) {
    use rl_core::tensor::{flex_device, ndarray_device};
    let devices = [("ndarray", ndarray_device()), ("flex", flex_device())];

    let mut group = c.benchmark_group("backend_trpo_update_batch_15000_cassie_dims");
    group.sample_size(10);
    group.throughput(Throughput::Elements(15_000));
    for (name, device) in &devices {
        group.bench_function(*name, |b| {
            let baseline = LinearFeatureBaseline::new(18);
            let mut agent = trpo_on(
                FreeEnv::new as fn() -> FreeEnv,
                (18, 7),
                TrpoConfig::default(),
                baseline,
                device,
            );
            b.iter(|| std::hint::black_box(agent.train_iteration().unwrap()))
        });
    }
    group.finish();

    let mut group = c.benchmark_group("backend_pendulum_trpo_iteration_batch_1000");
    group.sample_size(10);
    group.throughput(Throughput::Elements(1000));
    for (name, device) in &devices {
        group.bench_function(*name, |b| {
            let baseline = MlpBaseline::on_device(
                3,
                MlpBaselineConfig::default(),
                0,
                &device.clone().autodiff(),
            );
            let mut agent = trpo_on(
                Pendulum::new as fn() -> Pendulum,
                (3, 1),
                TrpoConfig::for_env(rl_envs::Pendulum::preset()),
                baseline,
                device,
            );
            b.iter(|| std::hint::black_box(agent.train_iteration().unwrap()))
        });
    }
    group.finish();
}

#[cfg(not(feature = "flex"))]
fn backends(_: &mut Criterion) {}

/// TRPO with a fresh policy on `device` (plain; the policy lives on its autodiff twin).
#[cfg(feature = "flex")]
fn trpo_on<E: Env, B: rl_core::Baseline>(
    factory: fn() -> E,
    (od, ad): (usize, usize),
    config: TrpoConfig,
    baseline: B,
    device: &burn::prelude::Device,
) -> Trpo<fn() -> E, B> {
    use rl_core::{ConjugateGradientOptimizer, GaussianMlpPolicy, SerialSampler};
    let autodiff = device.clone().autodiff();
    let policy =
        GaussianMlpPolicy::new(od, ad, &config.common.policy, config.common.seed, &autodiff)
            .unwrap();
    let sampler =
        SerialSampler::new(&factory, config.common.max_path_length, config.common.seed).unwrap();
    let optimizer = ConjugateGradientOptimizer::new(config.optimizer.clone());
    Trpo::with_parts(factory, policy, baseline, sampler, optimizer, config).unwrap()
}

/// A hidden layer's tanh at Pendulum's TRPO batch (1000 x 64), forward and forward plus
/// backward, burn's own against the project's (bit-identical results).
fn tanh(c: &mut Criterion) {
    use burn::prelude::Tensor;
    let device = rl_core::tensor::cpu_device();
    let values: Vec<f32> = (0..64_000)
        .map(|i| ((i % 997) as f32 - 498.0) * 0.01)
        .collect();
    let x = rl_core::tensor::matrix(&values, 1000, 64, &device);
    let mut group = c.benchmark_group("tanh_1000x64");
    group.throughput(Throughput::Elements(64_000));
    group.bench_function("burn_forward", |b| b.iter(|| x.clone().tanh()));
    group.bench_function("rl_core_forward", |b| {
        b.iter(|| rl_kernels::tanh(x.clone()))
    });
    let autodiff = device.autodiff();
    let xa = rl_core::tensor::matrix(&values, 1000, 64, &autodiff);
    let backward = |f: fn(Tensor<2>) -> Tensor<2>| {
        let x = xa.clone().require_grad();
        let grads = f(x.clone()).sum().backward();
        x.grad(&grads)
    };
    group.bench_function("burn_forward_backward", |b| {
        b.iter(|| backward(|x| x.tanh()))
    });
    group.bench_function("rl_core_forward_backward", |b| {
        b.iter(|| backward(rl_kernels::tanh))
    });
    group.finish();
}

criterion_group!(benches, updates, backends, tanh);
criterion_main!(benches);
