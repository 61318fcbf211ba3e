//! Rollout throughput without MuJoCo: Pendulum-v1's raw env step, policy inference at batch
//! 1, 64 and 1024 (the burn tensor forward and the host-side actor samplers use), the serial
//! and the parallel sampler (1 and 2 threads). `cargo bench` at the repository root.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use rl_core::tensor::{cpu_device, matrix};
use rl_core::{
    Actor, Env, GaussianMlpConfig, GaussianMlpPolicy, ParallelSampler, Policy, Sampler,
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
    group.throughput(Throughput::Elements(4000));
    group.bench_function("serial_sampler_4000_steps", |b| {
        let mut sampler = SerialSampler::new(&Pendulum::new, 200, 0).unwrap();
        b.iter(|| std::hint::black_box(sampler.obtain_samples(&policy, 4000).unwrap()))
    });
    for threads in [1, 2] {
        group.bench_with_input(
            BenchmarkId::new("parallel_sampler_4000_steps", threads),
            &threads,
            |b, &threads| {
                let mut sampler = ParallelSampler::new(&Pendulum::new, threads, 200, 0).unwrap();
                b.iter(|| std::hint::black_box(sampler.obtain_samples(&policy, 4000).unwrap()))
            },
        );
    }
    group.finish();
}

/// The Cassie study's policy (18 observations, 32 x 32 tanh, 7 actions) on `n` observations.
fn inference(c: &mut Criterion) {
    let config = GaussianMlpConfig::default();
    let policy = GaussianMlpPolicy::new(18, 7, &config, 0, &cpu_device()).unwrap();
    let actor = policy.actor();
    let mut group = c.benchmark_group("inference_18_32_32_7");
    for n in [1usize, 64, 1024] {
        let observations: Vec<f32> = (0..n * 18).map(|i| (i % 17) as f32 * 0.05).collect();
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::new("tensor_forward", n), &n, |b, &n| {
            b.iter(|| {
                let obs = matrix(&observations, n, 18, &cpu_device());
                std::hint::black_box(rl_core::tensor::to_vec_f32(policy.distribution(obs).mean))
            })
        });
        group.bench_with_input(BenchmarkId::new("actor", n), &n, |b, _| {
            b.iter(|| {
                for o in observations.chunks_exact(18) {
                    std::hint::black_box(actor.mean_and_log_std(o));
                }
            })
        });
    }
    group.finish();
}

criterion_group!(benches, pendulum, inference);
criterion_main!(benches);
