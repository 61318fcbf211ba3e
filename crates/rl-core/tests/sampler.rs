//! Sampler semantics: path boundaries, batch sizes, termination versus truncation, and value
//! bootstrapping at truncation only.

use rl_core::tensor::cpu_device;
use rl_core::{
    AdvantageConfig, Baseline, BoxSpace, Env, GaussianMlpConfig, GaussianMlpPolicy,
    ParallelSampler, Path, Result, Sampler, SerialSampler, Step, process_samples,
};

/// Terminates after `terminate_at` steps if set, truncates at `limit`; reward 1 per step.
struct Scripted {
    t: usize,
    limit: usize,
    terminate_at: Option<usize>,
    space: BoxSpace,
}

impl Env for Scripted {
    fn observation_space(&self) -> &BoxSpace {
        &self.space
    }
    fn action_space(&self) -> &BoxSpace {
        &self.space
    }
    fn max_episode_steps(&self) -> usize {
        self.limit
    }
    fn reset(&mut self, _seed: Option<u64>) -> Vec<f32> {
        self.t = 0;
        vec![0.0]
    }
    fn step(&mut self, action: &[f32]) -> Result<Step> {
        rl_core::env::check_action(&self.space, action)?;
        self.t += 1;
        let terminated = self.terminate_at == Some(self.t);
        Ok(Step {
            observation: vec![self.t as f32],
            reward: 1.0,
            terminated,
            truncated: !terminated && self.t >= self.limit,
        })
    }
}

fn policy() -> GaussianMlpPolicy {
    GaussianMlpPolicy::new(1, 1, &GaussianMlpConfig::default(), 0, &cpu_device()).unwrap()
}

fn sampler(
    limit: usize,
    terminate_at: Option<usize>,
    max_path_length: usize,
) -> SerialSampler<Scripted> {
    SerialSampler::new(
        &move || Scripted {
            t: 0,
            limit,
            terminate_at,
            space: BoxSpace::symmetric(1, 1.0),
        },
        max_path_length,
        3,
    )
    .unwrap()
}

#[test]
fn batches_hold_at_least_batch_size_steps_in_whole_paths() {
    for (limit, max_len, batch_size) in [(10, 4, 9), (10, 20, 25), (7, 7, 7), (5, 3, 1)] {
        let batch = sampler(limit, None, max_len)
            .obtain_samples(&policy(), batch_size)
            .unwrap();
        let expected_len = limit.min(max_len);
        assert!(batch.num_steps() >= batch_size);
        assert!(
            batch.num_steps() - batch_size < expected_len,
            "only the last path may overshoot"
        );
        for p in &batch.paths {
            assert_eq!(p.len(), expected_len);
            assert!(p.truncated && !p.terminated);
            assert_eq!(p.observations.len(), p.len());
            assert_eq!(p.final_observation, vec![p.len() as f32]);
        }
    }
}

#[test]
fn termination_ends_a_path_with_the_terminated_flag() {
    let batch = sampler(10, Some(3), 100)
        .obtain_samples(&policy(), 6)
        .unwrap();
    assert_eq!(batch.paths.len(), 2);
    assert!(
        batch
            .paths
            .iter()
            .all(|p| p.len() == 3 && p.terminated && !p.truncated)
    );
}

/// A constant baseline V = c.
struct Constant(f64);
impl Baseline for Constant {
    fn predict(&self, path: &Path) -> Vec<f64> {
        vec![self.0; path.len() + 1]
    }
    fn fit(&mut self, _: &rl_core::Batch, _: &[Vec<f64>]) -> Result<()> {
        Ok(())
    }
}

#[test]
fn values_are_bootstrapped_at_truncation_and_not_at_termination() {
    let config = AdvantageConfig {
        discount: 0.5,
        gae_lambda: 1.0,
        normalize: false,
    };
    let c = 10.0;
    // Truncated: last advantage = r + gamma c - c.
    let truncated = sampler(4, None, 4).obtain_samples(&policy(), 4).unwrap();
    let s = process_samples(&truncated, &Constant(c), &config);
    assert_eq!(*s.advantages.last().unwrap(), 1.0 + 0.5 * c - c);
    // Terminated: last advantage = r - c (the terminal state's value is zero).
    let terminated = sampler(10, Some(4), 100)
        .obtain_samples(&policy(), 4)
        .unwrap();
    let s = process_samples(&terminated, &Constant(c), &config);
    assert_eq!(*s.advantages.last().unwrap(), 1.0 - c);
}

#[test]
fn same_seed_gives_the_same_batch_and_paths_differ_within_it() {
    let a = sampler(10, None, 10).obtain_samples(&policy(), 30).unwrap();
    let b = sampler(10, None, 10).obtain_samples(&policy(), 30).unwrap();
    assert_eq!(a, b);
    assert_ne!(a.paths[0].actions, a.paths[1].actions);
}

#[test]
fn a_zero_max_path_length_is_an_error() {
    assert!(
        SerialSampler::new(
            &|| Scripted {
                t: 0,
                limit: 1,
                terminate_at: None,
                space: BoxSpace::symmetric(1, 1.0)
            },
            0,
            0
        )
        .is_err()
    );
}

/// A random walk whose episodes end at different times (|x| > 3 terminates), so that the
/// paths of a batch differ in length and a worker's paths finish out of order.
struct Walk {
    x: f32,
    t: usize,
    space: BoxSpace,
    /// The reset seed of the path whose 2nd step is rejected.
    fail_seed: Option<u64>,
    seed: u64,
}

impl Env for Walk {
    fn observation_space(&self) -> &BoxSpace {
        &self.space
    }
    fn action_space(&self) -> &BoxSpace {
        &self.space
    }
    fn max_episode_steps(&self) -> usize {
        40
    }
    fn reset(&mut self, seed: Option<u64>) -> Vec<f32> {
        self.t = 0;
        self.seed = seed.unwrap_or(0);
        self.x = (self.seed % 7) as f32 * 0.1;
        vec![self.x]
    }
    fn step(&mut self, action: &[f32]) -> Result<Step> {
        rl_core::env::check_action(&self.space, action)?;
        self.x += self.space.clip(action)[0];
        self.t += 1;
        if self.fail_seed == Some(self.seed) && self.t == 2 {
            return Err(rl_core::RlError::InvalidConfig(format!(
                "path with seed {} failed",
                self.seed
            )));
        }
        let terminated = self.x.abs() > 3.0;
        Ok(Step {
            observation: vec![self.x],
            reward: -f64::from(self.x.abs()),
            terminated,
            truncated: !terminated && self.t >= 40,
        })
    }
}

fn walk() -> Walk {
    Walk {
        x: 0.0,
        t: 0,
        space: BoxSpace::symmetric(1, 1.0),
        fail_seed: None,
        seed: 0,
    }
}

#[test]
fn the_parallel_sampler_returns_the_serial_batches_for_any_thread_count() {
    for exploration in [
        rl_core::policy::Exploration::Independent,
        rl_core::policy::Exploration::StateDependent { resample_every: 3 },
    ] {
        parallel_batches_are_the_serial_ones(exploration);
    }
}

fn parallel_batches_are_the_serial_ones(exploration: rl_core::policy::Exploration) {
    let wide = GaussianMlpPolicy::new(
        1,
        1,
        &GaussianMlpConfig {
            init_std: 1.5,
            exploration,
            ..GaussianMlpConfig::default()
        },
        5,
        &cpu_device(),
    )
    .unwrap();
    let mut serial = SerialSampler::new(&walk, 40, 9).unwrap();
    let expected: Vec<_> = [300, 1, 555, 40]
        .iter()
        .map(|&n| serial.obtain_samples(&wide, n).unwrap())
        .collect();
    let lengths: Vec<usize> = expected[0].paths.iter().map(|p| p.len()).collect();
    assert!(
        lengths.iter().any(|&l| l != lengths[0]),
        "the walk gives paths of different lengths: {lengths:?}"
    );
    for threads in [1, 2, 3, 4] {
        let mut parallel = ParallelSampler::new(&walk, threads, 40, 9).unwrap();
        for (i, (want, n)) in expected.iter().zip([300, 1, 555, 40]).enumerate() {
            let got = parallel.obtain_samples(&wide, n).unwrap();
            assert_eq!(&got, want, "{threads} threads, batch {i}, {exploration:?}");
        }
        assert_eq!(parallel.paths_started(), serial.paths_started());
    }
}

#[test]
fn a_failing_path_fails_the_parallel_batch_as_it_fails_the_serial_one() {
    use rl_core::sampler::path_seed;
    // The env rejects the 2nd step of the path whose reset seed is `fail_seed`.
    let failing = |fail_seed: u64| {
        move || Walk {
            fail_seed: Some(fail_seed),
            ..walk()
        }
    };
    let wide = policy();
    let batch_size = 100;
    let first = SerialSampler::new(&walk, 40, 1)
        .unwrap()
        .obtain_samples(&wide, batch_size)
        .unwrap();
    let k_end = first.paths.len() as u64;
    // Path 1 fails: inside the batch. Path k_end fails: the first path of the next batch,
    // which parallel workers may start speculatively; this batch must not see it.
    for (k, should_fail) in [(1, true), (k_end, false)] {
        let fail_seed = path_seed(1, k);
        let serial = SerialSampler::new(&failing(fail_seed), 40, 1)
            .unwrap()
            .obtain_samples(&wide, batch_size);
        assert_eq!(serial.is_err(), should_fail, "path {k}");
        for threads in [2, 3, 4] {
            let parallel = ParallelSampler::new(&failing(fail_seed), threads, 40, 1)
                .unwrap()
                .obtain_samples(&wide, batch_size);
            assert_eq!(
                format!("{serial:?}"),
                format!("{parallel:?}"),
                "path {k}, {threads} threads"
            );
        }
    }
}

#[test]
fn zero_threads_is_an_error() {
    let err = ParallelSampler::new(&walk, 0, 40, 0).err().unwrap();
    assert!(err.to_string().contains("thread"), "{err}");
}
