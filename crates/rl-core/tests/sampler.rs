//! Sampler semantics: path boundaries, batch sizes, termination versus truncation, and value
//! bootstrapping at truncation only.

use rl_core::tensor::cpu_device;
use rl_core::{
    AdvantageConfig, Baseline, BoxSpace, Env, GaussianMlpConfig, GaussianMlpPolicy, Path, Result,
    Sampler, SerialSampler, Step, process_samples,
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
