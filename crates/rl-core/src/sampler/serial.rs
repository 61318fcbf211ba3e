//! The single-threaded sampler.

use super::{Batch, Sampler, path_seed, rollout};
use crate::{Env, EnvFactory, Policy, Result, RlError};

/// Runs paths one after another in one env.
///
/// ```
/// # use rl_core::{BoxSpace, Env, Result, Step};
/// # struct Counter(usize, BoxSpace);
/// # impl Env for Counter {
/// #   fn observation_space(&self) -> &BoxSpace { &self.1 }
/// #   fn action_space(&self) -> &BoxSpace { &self.1 }
/// #   fn max_episode_steps(&self) -> usize { 10 }
/// #   fn reset(&mut self, _: Option<u64>) -> Vec<f32> { self.0 = 0; vec![0.0] }
/// #   fn step(&mut self, _: &[f32]) -> Result<Step> {
/// #     self.0 += 1;
/// #     Ok(Step { observation: vec![0.0], reward: 1.0, terminated: false, truncated: self.0 == 10 })
/// #   }
/// # }
/// use rl_core::{GaussianMlpConfig, GaussianMlpPolicy, Sampler, SerialSampler};
/// let mut sampler = SerialSampler::new(&|| Counter(0, BoxSpace::symmetric(1, 1.0)), 4, 0).unwrap();
/// let policy = GaussianMlpPolicy::new(1, 1, &GaussianMlpConfig::default(), 0, &rl_core::tensor::cpu_device()).unwrap();
/// let batch = sampler.obtain_samples(&policy, 10).unwrap();
/// assert_eq!(batch.paths.len(), 3); // 4 + 4 + 4 >= 10
/// assert!(batch.paths.iter().all(|p| p.len() == 4 && p.truncated));
/// ```
pub struct SerialSampler<E: Env> {
    env: E,
    max_path_length: usize,
    seed: u64,
    paths_started: u64,
}

impl<E: Env> SerialSampler<E> {
    /// A sampler over an env made by `factory`, with paths of at most `max_path_length` steps
    /// (and at most the env's own time limit).
    ///
    /// # Errors
    /// If `max_path_length` is zero.
    pub fn new<F: EnvFactory<Env = E>>(
        factory: &F,
        max_path_length: usize,
        seed: u64,
    ) -> Result<Self> {
        if max_path_length == 0 {
            return Err(RlError::InvalidConfig(
                "max_path_length must be positive".into(),
            ));
        }
        Ok(Self {
            env: factory.make(),
            max_path_length,
            seed,
            paths_started: 0,
        })
    }

    /// The env, e.g. to read its spaces.
    pub fn env(&self) -> &E {
        &self.env
    }
}

impl<E: Env> Sampler for SerialSampler<E> {
    fn obtain_samples<P: Policy>(&mut self, policy: &P, batch_size: usize) -> Result<Batch> {
        let actor = policy.actor();
        let mut paths = Vec::new();
        let mut steps = 0;
        while steps < batch_size.max(1) {
            let seed = path_seed(self.seed, self.paths_started);
            self.paths_started += 1;
            let path = rollout(&mut self.env, &actor, self.max_path_length, seed)?;
            steps += path.len();
            paths.push(path);
        }
        Ok(Batch {
            paths,
            observation_dim: self.env.observation_space().dim(),
            action_dim: self.env.action_space().dim(),
        })
    }

    fn max_path_length(&self) -> usize {
        self.max_path_length
    }

    fn paths_started(&self) -> u64 {
        self.paths_started
    }

    fn set_training_env_steps(&mut self, env_steps: usize) {
        self.env.set_training_env_steps(env_steps);
    }
}

impl<E: Env> crate::resume::Resumable for SerialSampler<E> {
    fn state(&self) -> Result<serde_json::Value> {
        super::SamplerState::of(self, self.seed).encode()
    }

    fn restore(&mut self, state: &serde_json::Value) -> Result<()> {
        self.paths_started =
            super::SamplerState::paths_started(state, self.seed, self.max_path_length)?;
        Ok(())
    }
}
