//! The policy-gradient loop every algorithm here shares, written once: sample, estimate
//! advantages, refit the baseline, update the policy by the algorithm's rule, report.
//!
//! [`Reinforce`](crate::Reinforce), [`Trpo`](crate::Trpo) and [`Ppo`](crate::Ppo) are this
//! agent with their [`UpdateRule`]; the constructors, the [`Agent`] and [`ResumableAgent`]
//! impls and the checkpoint format are the same for all three.

use std::time::Instant;

use rl_core::checkpoint::SavePolicy;
use rl_core::resume::Resumable;
use rl_core::{
    Baseline, Env, EnvFactory, GaussianMlpPolicy, LinearFeatureBaseline, Policy, Result, Sampler,
    SerialSampler,
};

use crate::core::{AgentCore, Parts, PartsMut, gaussian_mlp_for};
use crate::update_rule::{AlgorithmConfig, ResumableUpdate, UpdateFromConfig, UpdateRule};
use crate::{Agent, IterationStats, ResumableAgent, TrainingState};

/// A policy-gradient agent: env factory `F`, baseline `B`, sampler `S`, policy `P` and the
/// algorithm's update rule `U`. Use it through its algorithms' names ([`Trpo`](crate::Trpo),
/// [`Reinforce`](crate::Reinforce), [`Ppo`](crate::Ppo)), whose type parameters default to
/// the study's parts.
///
/// The constructors go from everything built for you to everything given:
/// [`new`](Self::new) (a fresh [`GaussianMlpPolicy`], rllab's linear feature baseline, a
/// serial sampler), [`with_baseline`](Self::with_baseline), [`with_sampler`](Self::with_sampler)
/// and [`with_parts`](Self::with_parts).
///
/// ```
/// use rl_algos::{Agent, Ppo, PpoConfig};
/// use rl_core::PolicyGradientConfig;
/// let config = PpoConfig::for_env(PolicyGradientConfig { batch_size: 400, ..rl_envs::Pendulum::preset() });
/// let mut agent = Ppo::new(rl_envs::Pendulum::new, config).unwrap();
/// agent.learn(800, |stats| println!("{stats}")).unwrap();
/// assert_eq!(agent.total_env_steps(), 800);
/// ```
pub struct PolicyGradient<F: EnvFactory, B, S, P: Policy, U> {
    core: AgentCore<F, P>,
    baseline: B,
    sampler: S,
    update: U,
}

impl<F: EnvFactory, U: UpdateFromConfig<GaussianMlpPolicy>>
    PolicyGradient<F, LinearFeatureBaseline, SerialSampler<F::Env>, GaussianMlpPolicy, U>
{
    /// An agent with a fresh [`GaussianMlpPolicy`], rllab's linear feature baseline and a
    /// serial sampler.
    ///
    /// # Errors
    /// If the config is invalid.
    pub fn new(factory: F, config: U::Config) -> Result<Self> {
        let env = factory.make();
        let baseline = LinearFeatureBaseline::new(env.observation_space().dim());
        Self::with_baseline(factory, baseline, config)
    }
}

impl<F: EnvFactory, B: Baseline, U: UpdateFromConfig<GaussianMlpPolicy>>
    PolicyGradient<F, B, SerialSampler<F::Env>, GaussianMlpPolicy, U>
{
    /// An agent with the given baseline (e.g. [`rl_core::MlpBaseline`], or
    /// [`rl_core::ZeroBaseline`] for none).
    ///
    /// # Errors
    /// If the config is invalid.
    pub fn with_baseline(factory: F, baseline: B, config: U::Config) -> Result<Self> {
        config.validate()?;
        let common = config.common();
        let sampler = SerialSampler::new(&factory, common.max_path_length, common.seed)?;
        Self::with_sampler(factory, baseline, sampler, config)
    }
}

impl<F: EnvFactory, B: Baseline, S: Sampler, U: UpdateFromConfig<GaussianMlpPolicy>>
    PolicyGradient<F, B, S, GaussianMlpPolicy, U>
{
    /// An agent with the given baseline and sampler, e.g. a
    /// [`ParallelSampler`](rl_core::ParallelSampler) on every core. Seed the sampler with
    /// `config.common.seed` for a run that the seed alone reproduces.
    ///
    /// ```
    /// use rl_algos::{Trpo, TrpoConfig};
    /// use rl_core::{LinearFeatureBaseline, ParallelSampler, PolicyGradientConfig};
    /// let common = PolicyGradientConfig { batch_size: 400, ..rl_envs::Pendulum::preset() };
    /// let sampler = ParallelSampler::new(&rl_envs::Pendulum::new, 2, common.max_path_length, common.seed).unwrap();
    /// let config = TrpoConfig::for_env(common);
    /// let mut agent = Trpo::with_sampler(rl_envs::Pendulum::new, LinearFeatureBaseline::new(3), sampler, config).unwrap();
    /// assert_eq!(agent.train_iteration().unwrap().num_trajs, 2);
    /// ```
    ///
    /// # Errors
    /// If the config is invalid, or the sampler's longest path differs from the config's.
    pub fn with_sampler(factory: F, baseline: B, sampler: S, config: U::Config) -> Result<Self> {
        config.validate()?;
        let common = config.common();
        let policy = gaussian_mlp_for(&factory, &common.policy, common.seed)?;
        let update = U::from_config(config)?;
        Self::from_rule(factory, policy, baseline, sampler, update)
    }
}

impl<F: EnvFactory, B: Baseline, S: Sampler, P: Policy, U: UpdateRule<P>>
    PolicyGradient<F, B, S, P, U>
{
    /// An agent from all its parts: any policy, baseline, sampler and optimizer the rule
    /// accepts (TRPO: a policy with a Fisher-vector product and a trust-region optimizer;
    /// REINFORCE and PPO: any policy and a first-order optimizer). `config.common.policy` and
    /// the config's optimizer settings describe the default parts and are not used here; the
    /// rest of the config is.
    ///
    /// # Errors
    /// If the config is invalid, the policy does not fit the env, or the sampler's longest
    /// path differs from the config's.
    pub fn with_parts(
        factory: F,
        policy: P,
        baseline: B,
        sampler: S,
        optimizer: U::Optimizer,
        config: U::Config,
    ) -> Result<Self> {
        config.validate()?;
        let update = U::new(config, optimizer);
        Self::from_rule(factory, policy, baseline, sampler, update)
    }

    fn from_rule(factory: F, policy: P, baseline: B, sampler: S, update: U) -> Result<Self> {
        let max_path_length = update.config().common().max_path_length;
        Ok(Self {
            core: AgentCore::new(factory, policy, sampler.max_path_length(), max_path_length)?,
            baseline,
            sampler,
            update,
        })
    }

    /// The settings it trains with.
    pub fn config(&self) -> &U::Config {
        self.update.config()
    }

    /// One iteration: sample with the current policy, estimate advantages under the
    /// current baseline, refit the baseline to this batch, update the policy by the rule.
    ///
    /// # Errors
    /// If the batch holds non-finite rewards or observations or the update is non-finite
    /// (the policy is then left unchanged), or the env rejects an action.
    pub fn train_iteration(&mut self) -> Result<IterationStats> {
        let start = Instant::now();
        let common = self.update.config().common();
        let (batch_size, advantage) = (common.batch_size, common.advantage);
        let (batch, samples) = self.core.sample_and_estimate(
            &mut self.sampler,
            &mut self.baseline,
            batch_size,
            &advantage,
        )?;
        self.update.apply_schedules(self.core.total_env_steps);
        let (policy, update) = self.update.update(&self.core.policy, &batch, &samples)?;
        self.core.policy = policy;
        Ok(self.core.finish_iteration(start, &batch, &samples, update))
    }

    /// Mean-action returns of `episodes` fresh episodes (resets seeded
    /// `seed, seed + 1, ...`).
    ///
    /// # Errors
    /// If the env rejects an action.
    pub fn evaluate(&self, episodes: usize, seed: u64) -> Result<Vec<f64>> {
        self.core.evaluate(episodes, seed)
    }

    /// The current policy.
    pub fn policy(&self) -> &P {
        &self.core.policy
    }

    /// Env steps taken so far.
    pub fn total_env_steps(&self) -> usize {
        self.core.total_env_steps
    }

    /// Saves the policy (see [`rl_core::checkpoint`]), atomically for the shipped policies.
    ///
    /// # Errors
    /// On I/O errors; an existing file is then left as it was.
    pub fn save(&self, path: impl AsRef<std::path::Path>) -> Result<()>
    where
        P: SavePolicy,
    {
        self.core.save(U::NAME, path.as_ref())
    }
}

impl<F, B, S, P, U> Agent for PolicyGradient<F, B, S, P, U>
where
    F: EnvFactory,
    B: Baseline,
    S: Sampler,
    P: Policy + SavePolicy,
    U: UpdateRule<P>,
{
    type Policy = P;

    fn train_iteration(&mut self) -> Result<IterationStats> {
        PolicyGradient::train_iteration(self)
    }
    fn evaluate(&self, episodes: usize, seed: u64) -> Result<Vec<f64>> {
        PolicyGradient::evaluate(self, episodes, seed)
    }
    fn total_env_steps(&self) -> usize {
        PolicyGradient::total_env_steps(self)
    }
    fn save(&self, path: &std::path::Path) -> Result<()> {
        PolicyGradient::save(self, path)
    }
    fn policy(&self) -> &P {
        PolicyGradient::policy(self)
    }
}

impl<F, B, S, P, U> ResumableAgent for PolicyGradient<F, B, S, P, U>
where
    F: EnvFactory,
    B: Baseline + Resumable,
    S: Sampler + Resumable,
    P: Policy + SavePolicy + Resumable,
    U: ResumableUpdate<P>,
{
    fn training_state(&self) -> Result<TrainingState> {
        let (optimizer, rng) = self.update.resumable_parts();
        let parts = Parts {
            baseline: &self.baseline,
            sampler: &self.sampler,
            optimizer,
            rng,
        };
        self.core
            .training_state(U::NAME, self.update.config(), parts)
    }

    fn restore(&mut self, state: &TrainingState) -> Result<()> {
        let config = self.update.config().clone();
        let (optimizer, rng) = self.update.resumable_parts_mut();
        let parts = PartsMut {
            baseline: &mut self.baseline,
            sampler: &mut self.sampler,
            optimizer,
            rng,
        };
        self.core.restore(state, U::NAME, &config, parts)
    }
}
