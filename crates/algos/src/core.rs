//! What every policy-gradient agent here keeps besides its algorithm's own parts: the env
//! factory, the policy, and the progress counters; and what it does with them alone
//! (evaluate, save, close an iteration's statistics).

use std::time::Instant;

use rl_core::checkpoint::SavePolicy;
use rl_core::sampler::{Batch, evaluate};
use rl_core::tensor::autodiff_device;
use rl_core::{
    AdvantageConfig, Baseline, Env, EnvFactory, GaussianMlpConfig, GaussianMlpPolicy, Policy,
    ProcessedSamples, Result, RlError, Sampler, process_samples,
};

use crate::stats::{IterationStats, IterationTimes, UpdateSummary};
use crate::training_state::TrainingState;
use rl_core::resume::{Resumable, encode};

/// The state every [`PolicyGradient`](crate::PolicyGradient) agent keeps besides its parts.
pub(crate) struct AgentCore<F, P> {
    pub factory: F,
    pub policy: P,
    pub iteration: usize,
    pub total_env_steps: usize,
    pub wall_time: f64,
    /// Seconds trained before this process (by the run this one resumes).
    wall_time_before: f64,
    /// When the first iteration began: the run's one clock (wall time includes whatever the
    /// caller does between iterations, such as evaluations).
    clock: Option<Instant>,
    /// The current iteration's timings so far (sampling and baseline).
    times: IterationTimes,
    /// The KL its observation filter's update caused this iteration, if it has a filter.
    filter_kl: Option<f64>,
}

/// A fresh [`GaussianMlpPolicy`] sized for the factory's env, on the autodiff CPU device:
/// the one place the default agents pick a device. The algorithms compute on whatever
/// device their policy lives on (`Policy::device`), so a policy built on another burn device
/// and passed to `with_parts` moves the whole update there.
pub(crate) fn gaussian_mlp_for<F: EnvFactory>(
    factory: &F,
    config: &GaussianMlpConfig,
    seed: u64,
) -> Result<GaussianMlpPolicy> {
    let env = factory.make();
    GaussianMlpPolicy::new(
        env.observation_space().dim(),
        env.action_space().dim(),
        config,
        seed,
        &autodiff_device(),
    )
}

impl<F: EnvFactory, P: Policy> AgentCore<F, P> {
    /// The core of an agent training `policy` on the factory's env, with a sampler whose
    /// paths are at most `sampler_max_path_length` long where the config says
    /// `max_path_length`.
    ///
    /// # Errors
    /// If the policy does not fit the env's spaces, or the two path lengths differ.
    pub fn new(
        factory: F,
        policy: P,
        sampler_max_path_length: usize,
        max_path_length: usize,
    ) -> Result<Self> {
        rl_core::error::require(
            sampler_max_path_length == max_path_length,
            "the sampler's max_path_length differs from the config's",
        )?;
        let env = factory.make();
        let (od, ad) = (env.observation_space().dim(), env.action_space().dim());
        if policy.observation_dim() != od || policy.action_dim() != ad {
            return Err(RlError::Dimension(format!(
                "the policy maps {} observations to {} actions; the env has {od} and {ad}",
                policy.observation_dim(),
                policy.action_dim()
            )));
        }
        Ok(Self {
            factory,
            policy,
            iteration: 0,
            total_env_steps: 0,
            wall_time: 0.0,
            wall_time_before: 0.0,
            clock: None,
            times: IterationTimes::default(),
            filter_kl: None,
        })
    }

    /// The first half of every iteration: the policy's std schedule (if any) applied and the
    /// sampler's envs told the env steps so far (the clock of a curriculum), a
    /// batch of at least `batch_size` steps from the current policy (rolled out on a
    /// plain-device copy, which is faster), its advantages under the current baseline, then
    /// the baseline refit to this batch's targets.
    ///
    /// Non-finite rewards, observations or advantages are errors, before anything changes.
    /// A policy that normalises its observations adds this batch to its filter (in path
    /// order, so the same for any sampler), before the update uses it: the old and the new
    /// policy of the update both see the updated filter, as in OpenAI baselines' TRPO. The KL
    /// between the policy before and after that filter update, on the batch, goes into the
    /// iteration's statistics (`FilterKL`): a change of the policy that no trust region bounds
    /// unless the filter keeps the actions (`keep_actions_on_filter_update`).
    pub fn sample_and_estimate<S: Sampler, B: Baseline>(
        &mut self,
        sampler: &mut S,
        baseline: &mut B,
        batch_size: usize,
        advantage: &AdvantageConfig,
    ) -> Result<(Batch, ProcessedSamples)> {
        self.policy.apply_std_schedule(self.total_env_steps)?;
        sampler.set_training_env_steps(self.total_env_steps);
        let start = Instant::now();
        let batch = sampler.obtain_samples(&self.policy, batch_size)?;
        self.times.time_sampling = start.elapsed().as_secs_f64();
        batch.ensure_finite()?;
        let start = Instant::now();
        let samples = process_samples(&batch, baseline, advantage);
        rl_core::error::ensure_finite(samples.advantages.iter().copied(), "advantages")?;
        baseline.fit(&batch, &samples.value_targets)?;
        self.times.time_baseline = start.elapsed().as_secs_f64();
        // What the filter update alone does to the policy: KL(before || after) on the batch.
        let before = self
            .policy
            .has_observation_filter()
            .then(|| self.policy.valid());
        self.policy.observe_batch(&batch);
        self.filter_kl = before.map(|before| {
            let observations = batch.observations(&self.policy.device().without_autodiff());
            let after = self.policy.valid().distribution(observations.clone());
            rl_core::tensor::scalar(before.distribution(observations).kl(&after).mean())
        });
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

    /// Saves the policy (see [`rl_core::checkpoint`]).
    pub fn save(&self, algorithm: &str, path: &std::path::Path) -> Result<()>
    where
        P: SavePolicy,
    {
        self.policy
            .save_checkpoint(algorithm, self.iteration, self.total_env_steps, path)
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
        self.wall_time =
            self.wall_time_before + self.clock.get_or_insert(start).elapsed().as_secs_f64();
        let times = IterationTimes {
            time_update: (elapsed - self.times.time_sampling - self.times.time_baseline).max(0.0),
            itr_time: elapsed,
            ..std::mem::take(&mut self.times)
        };
        let mut stats = IterationStats::new(
            self.iteration,
            batch,
            samples,
            &self.policy,
            update,
            self.total_env_steps,
            self.wall_time,
        );
        stats.times = times;
        stats.filter_kl = self.filter_kl.take();
        self.iteration += 1;
        stats
    }
}

impl<F: EnvFactory, P: Policy + Resumable> AgentCore<F, P> {
    /// The agent's [`TrainingState`], from its parts.
    pub fn training_state<C: serde::Serialize>(
        &self,
        algorithm: &str,
        config: &C,
        parts: Parts<'_>,
    ) -> Result<TrainingState> {
        Ok(TrainingState {
            algorithm: algorithm.into(),
            config: encode(config, "config")?,
            iteration: self.iteration,
            total_env_steps: self.total_env_steps,
            wall_time: self.wall_time,
            policy: self.policy.state()?,
            baseline: parts.baseline.state()?,
            sampler: parts.sampler.state()?,
            optimizer: parts.optimizer.state()?,
            rng: parts
                .rng
                .map_or(Ok(serde_json::Value::Null), Resumable::state)?,
        })
    }

    /// Restores `state` (saved by `algorithm` with `config`) into the core and `parts`.
    pub fn restore<C: serde::Serialize>(
        &mut self,
        state: &TrainingState,
        algorithm: &str,
        config: &C,
        parts: PartsMut<'_>,
    ) -> Result<()> {
        state.ensure_matches(algorithm, &encode(config, "config")?)?;
        rl_core::resume::ensure(
            state.wall_time.is_finite() && state.wall_time >= 0.0,
            || format!("wall time {} is not a duration", state.wall_time),
        )?;
        let mut policy = self.policy.clone();
        policy.restore(&state.policy)?;
        parts.sampler.restore(&state.sampler)?;
        parts.baseline.restore(&state.baseline)?;
        parts.optimizer.restore(&state.optimizer)?;
        match parts.rng {
            Some(rng) => rng.restore(&state.rng)?,
            None => rl_core::resume::ensure(state.rng.is_null(), || {
                format!("{algorithm} keeps no random generator, the state has one")
            })?,
        }
        self.policy = policy;
        self.iteration = state.iteration;
        self.total_env_steps = state.total_env_steps;
        self.wall_time = state.wall_time;
        self.wall_time_before = state.wall_time;
        self.clock = None;
        Ok(())
    }
}

/// An algorithm's parts besides the policy, for [`AgentCore::training_state`].
pub(crate) struct Parts<'a> {
    pub baseline: &'a dyn Resumable,
    pub sampler: &'a dyn Resumable,
    pub optimizer: &'a dyn Resumable,
    pub rng: Option<&'a dyn Resumable>,
}

/// An algorithm's parts besides the policy, for [`AgentCore::restore`].
pub(crate) struct PartsMut<'a> {
    pub baseline: &'a mut dyn Resumable,
    pub sampler: &'a mut dyn Resumable,
    pub optimizer: &'a mut dyn Resumable,
    pub rng: Option<&'a mut dyn Resumable>,
}
