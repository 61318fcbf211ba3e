//! Rollout throughput: the raw env, the env driven by the Gaussian MLP policy, the sampler, and
//! one full TRPO iteration. `cargo bench -p rl-bench`.

use burn::module::Module;
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rl_algos::{Trpo, TrpoConfig};
use rl_core::tensor::cpu_device;
use rl_core::{
    Env, GaussianMlpConfig, GaussianMlpPolicy, MlpBaseline, MlpBaselineConfig, Policy, Sampler,
    SerialSampler,
};
use rl_envs::Pendulum;

fn pendulum(c: &mut Criterion) {
    let mut group = c.benchmark_group("pendulum");
    group.throughput(Throughput::Elements(Pendulum::MAX_EPISODE_STEPS as u64));
    group.bench_function("env_only_episode", |b| {
        let mut env = Pendulum::new();
        b.iter(|| {
            env.reset(Some(0));
            for _ in 0..Pendulum::MAX_EPISODE_STEPS {
                std::hint::black_box(env.step(&[0.5]).unwrap());
            }
        })
    });
    let policy =
        GaussianMlpPolicy::new(3, 1, &GaussianMlpConfig::default(), 0, &cpu_device()).unwrap();
    group.bench_function("policy_rollout_episode", |b| {
        let mut env = Pendulum::new();
        let actor = policy.actor();
        let mut k = 0;
        b.iter(|| {
            k += 1;
            std::hint::black_box(rl_core::sampler::rollout(&mut env, &actor, 200, k).unwrap())
        })
    });
    group.throughput(Throughput::Elements(1000));
    group.bench_function("serial_sampler_1000_steps", |b| {
        let mut sampler = SerialSampler::new(&Pendulum::new, 200, 0).unwrap();
        b.iter(|| std::hint::black_box(sampler.obtain_samples(&policy, 1000).unwrap()))
    });
    group.finish();

    let mut group = c.benchmark_group("trpo");
    group.sample_size(10);
    group.throughput(Throughput::Elements(1000));
    group.bench_function("pendulum_iteration_batch_1000", |b| {
        let baseline = MlpBaseline::new(3, MlpBaselineConfig::default(), 0);
        let mut agent =
            Trpo::with_baseline(Pendulum::new, baseline, TrpoConfig::pendulum()).unwrap();
        b.iter(|| std::hint::black_box(agent.train_iteration().unwrap()))
    });
    group.finish();

    let _ = policy.valid().flat_params();
}

criterion_group!(benches, pendulum);
criterion_main!(benches);
