//! The policy updates at the Cassie study's scale, without MuJoCo: one TRPO and one REINFORCE
//! iteration at batch 15000 with Cassie's dimensions (18 observations, 7 actions, paths of
//! 1000) on a free env whose step costs next to nothing, so the iteration's time is the
//! update's (the run's own `TimeUpdate` says the same); and a full Pendulum-v1 TRPO iteration.
//! `cargo bench` at the repository root.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rl_algos::{Reinforce, ReinforceConfig, Trpo, TrpoConfig};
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
}

criterion_group!(benches, updates);
criterion_main!(benches);
