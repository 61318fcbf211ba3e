//! What every policy-gradient agent here keeps besides its algorithm's own parts: the env
//! factory, the policy, and the progress counters; and what it does with them alone
//! (evaluate, save, close an iteration's statistics).

use std::time::Instant;

use burn::module::Module;

use rl_core::sampler::{Batch, evaluate};
use rl_core::tensor::autodiff_device;
use rl_core::{
    AdvantageConfig, Baseline, Env, EnvFactory, GaussianMlpConfig, GaussianMlpPolicy,
    ProcessedSamples, Result, Sampler, process_samples,
};

use crate::stats::{IterationStats, IterationTimes, UpdateSummary};

/// The shared state of [`Trpo`](crate::Trpo) and [`Reinforce`](crate::Reinforce).
pub(crate) struct AgentCore<F> {
    pub factory: F,
    pub policy: GaussianMlpPolicy,
    pub iteration: usize,
    pub total_env_steps: usize,
    pub wall_time: f64,
    /// The current iteration's timings so far (sampling and baseline).
    times: IterationTimes,
}

impl<F: EnvFactory> AgentCore<F> {
    /// A fresh policy sized for the factory's env, on the autodiff device.
    pub fn new(factory: F, policy: &GaussianMlpConfig, seed: u64) -> Result<Self> {
        let env = factory.make();
        let policy = GaussianMlpPolicy::new(
            env.observation_space().dim(),
            env.action_space().dim(),
            policy,
            seed,
            &autodiff_device(),
        )?;
        Ok(Self {
            factory,
            policy,
            iteration: 0,
            total_env_steps: 0,
            wall_time: 0.0,
            times: IterationTimes::default(),
        })
    }

    /// The first half of every iteration: a batch of at least `batch_size` steps from the
    /// current policy (rolled out on a plain-device copy, which is faster), its advantages
    /// under the current baseline, then the baseline refit to this batch's targets.
    ///
    /// Non-finite rewards, observations or advantages are errors, before anything changes.
    /// A policy that normalises its observations adds this batch to its filter (in path
    /// order, so the same for any sampler), before the update uses it: the old and the new
    /// policy of the update both see the updated filter, as in OpenAI baselines' TRPO.
    pub fn sample_and_estimate<S: Sampler, B: Baseline>(
        &mut self,
        sampler: &mut S,
        baseline: &mut B,
        batch_size: usize,
        advantage: &AdvantageConfig,
    ) -> Result<(Batch, ProcessedSamples)> {
        let start = Instant::now();
        let batch = sampler.obtain_samples(&self.policy, batch_size)?;
        self.times.time_sampling = start.elapsed().as_secs_f64();
        batch.ensure_finite()?;
        let start = Instant::now();
        let samples = process_samples(&batch, baseline, advantage);
        rl_core::error::ensure_finite(samples.advantages.iter().copied(), "advantages")?;
        baseline.fit(&batch, &samples.value_targets)?;
        self.times.time_baseline = start.elapsed().as_secs_f64();
        if self.policy.normalizer().is_some() {
            let observations: Vec<f32> = batch
                .paths
                .iter()
                .flat_map(|p| p.observations.iter().copied())
                .collect();
            self.policy.update_normalizer(&observations);
        }
        Ok((batch, samples))
    }

    /// Mean-action returns of `episodes` fresh episodes (resets seeded `seed, seed + 1, ...`).
    pub fn evaluate(&self, episodes: usize, seed: u64) -> Result<Vec<f64>> {
        evaluate(
            &mut self.factory.make(),
            &self.policy.valid(),
            episodes,
            seed,
        )
    }

    /// Saves the policy to a JSON checkpoint, atomically (see [`rl_core::checkpoint`]).
    pub fn save(&self, algorithm: &str, path: &std::path::Path) -> Result<()> {
        rl_core::checkpoint::PolicyCheckpoint::new(
            algorithm,
            &self.policy,
            self.iteration,
            self.total_env_steps,
        )
        .save(path)
    }

    /// Counts the iteration begun at `start` and returns its statistics.
    pub fn finish_iteration(
        &mut self,
        start: Instant,
        batch: &Batch,
        samples: &ProcessedSamples,
        update: UpdateSummary,
    ) -> IterationStats {
        self.total_env_steps += batch.num_steps();
        let elapsed = start.elapsed().as_secs_f64();
        self.wall_time += elapsed;
        let times = IterationTimes {
            time_update: (elapsed - self.times.time_sampling - self.times.time_baseline).max(0.0),
            itr_time: elapsed,
            ..std::mem::take(&mut self.times)
        };
        let stats = IterationStats::new(
            self.iteration,
            batch,
            samples,
            &self.policy,
            update,
            self.total_env_steps,
            self.wall_time,
            times,
        );
        self.iteration += 1;
        stats
    }
}
