//! Deterministic evaluation of a policy: per-episode return, length and the env's own
//! metrics ([`crate::catalog::CatalogEnv::metrics`]), optionally from harder starts, and
//! optionally with the exploring policy's sampled actions instead of its mean.

use burn::module::Module;
use rl_core::{Env, GaussianMlpPolicy, Policy, Result, RlError};
use serde::Serialize;

mod episodes;

pub(crate) use episodes::run_episodes;

/// Which actions an evaluation takes.
///
/// ```
/// use rl_runner::evaluation::EvalActions;
/// assert_eq!(EvalActions::default(), EvalActions::Mean);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum EvalActions {
    /// The distribution's mean: the policy as it would be deployed, and every evaluation the
    /// project reports.
    #[default]
    Mean,
    /// Sampled as in training (the policy's own noise, gSDE included), the noise of each
    /// episode seeded from its reset seed: the exploring policy, to tell whether what the
    /// mean does is what training saw (e.g. a torque stance whose mean falls while its
    /// noisy actions stand).
    Sampled,
}

/// A named value measured in evaluation episodes: per episode its mean over the steps (or
/// its value at the last step), then averaged over the episodes; progress.csv has it as the
/// column `Eval<name>`.
///
/// ```
/// use rl_runner::catalog::Metric;
/// const SPEED: Metric = Metric::mean("ForwardSpeed", "forward speed (m/s)");
/// const DISTANCE: Metric = Metric::at_end("Distance", "distance (m)");
/// assert_ne!(SPEED.aggregate, DISTANCE.aggregate);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Metric {
    /// The column name after `Eval`, e.g. `HeightError`.
    pub name: &'static str,
    /// How the console says it, e.g. `height error (m)`.
    pub label: &'static str,
    /// What one episode's value is.
    pub aggregate: Aggregate,
}

/// How a [`Metric`]'s values over an episode's steps make the episode's value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Aggregate {
    /// Their mean (an error, a speed).
    StepMean,
    /// The last one (a count or a distance since the reset).
    AtEnd,
}

impl Metric {
    /// A metric averaged over each episode's steps.
    pub const fn mean(name: &'static str, label: &'static str) -> Self {
        Self {
            name,
            label,
            aggregate: Aggregate::StepMean,
        }
    }

    /// A metric taken at each episode's last step.
    pub const fn at_end(name: &'static str, label: &'static str) -> Self {
        Self {
            name,
            label,
            aggregate: Aggregate::AtEnd,
        }
    }
}

/// An env's success criterion on an evaluation.
#[derive(Clone, Copy, Debug)]
pub struct Success {
    /// What a success is called (`stands`).
    pub label: &'static str,
    /// What it takes, for the docs and the console (`>= 90% full length, error <= 5 cm`).
    pub criterion: &'static str,
    /// Whether an evaluation succeeded.
    pub test: fn(&EvalSummary) -> bool,
}

/// The policy fits the env (observation and action lengths), or an error naming both sizes.
///
/// # Errors
/// If the lengths differ.
pub fn ensure_policy_fits(env: &(impl Env + ?Sized), policy: &GaussianMlpPolicy) -> Result<()> {
    let (obs, act) = (env.observation_space().dim(), env.action_space().dim());
    if (policy.observation_dim(), policy.action_dim()) != (obs, act) {
        return Err(RlError::InvalidConfig(format!(
            "the policy maps {} observations to {} actions, the env has {obs} and {act} \
             (was it trained on another env, or with other env options?)",
            policy.observation_dim(),
            policy.action_dim()
        )));
    }
    Ok(())
}

/// Harder starts for robustness tests, for envs that have them
/// ([`crate::catalog::CatalogEnv::perturbed`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Perturbation {
    /// The reset noise as a multiple of the task's default (1 = the task as trained).
    pub reset_noise_scale: f64,
    /// A horizontal push: (control step, impulse in N s along +x).
    pub push: Option<(usize, f64)>,
}

impl Default for Perturbation {
    fn default() -> Self {
        Self {
            reset_noise_scale: 1.0,
            push: None,
        }
    }
}

impl Perturbation {
    /// Whether it is the task as trained.
    pub fn is_none(&self) -> bool {
        *self == Self::default()
    }
}

/// One mean-action episode.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EpisodeReport {
    /// Undiscounted return.
    #[serde(rename = "return")]
    pub episode_return: f64,
    /// Steps until termination or the time limit.
    pub length: usize,
    /// Each of the env's metrics, averaged over the episode's steps.
    pub metrics: Vec<f64>,
}

/// The episodes of one evaluation.
#[derive(Clone, Debug, Serialize)]
pub struct EvalSummary {
    /// Every episode, in seed order.
    pub episodes: Vec<EpisodeReport>,
    /// The env's time limit: an episode of this length was not cut short by a fall.
    pub max_episode_steps: usize,
    /// What [`EpisodeReport::metrics`] are.
    #[serde(skip)]
    pub metrics: &'static [Metric],
    /// The env's success criterion.
    #[serde(skip)]
    pub success: Option<Success>,
}

impl EvalSummary {
    /// Mean return.
    pub fn mean_return(&self) -> f64 {
        mean(self.episodes.iter().map(|e| e.episode_return))
    }

    /// Fraction of episodes that ran to the time limit.
    pub fn full_length_fraction(&self) -> f64 {
        mean(
            self.episodes
                .iter()
                .map(|e| f64::from(u8::from(e.length >= self.max_episode_steps))),
        )
    }

    /// Each episode's value of the metric `name`, in episode order, if the env measures it.
    pub fn metric_values(&self, name: &str) -> Option<Vec<f64>> {
        let i = self.metrics.iter().position(|m| m.name == name)?;
        Some(self.episodes.iter().map(|e| e.metrics[i]).collect())
    }

    /// The mean over episodes of the metric `name`, if the env measures it.
    pub fn mean_metric(&self, name: &str) -> Option<f64> {
        self.metric_values(name).map(|v| mean(v.into_iter()))
    }

    /// Every metric's mean over episodes, named.
    pub fn mean_metrics(&self) -> Vec<(String, f64)> {
        self.metrics
            .iter()
            .enumerate()
            .map(|(i, m)| {
                (
                    m.name.to_string(),
                    mean(self.episodes.iter().map(|e| e.metrics[i])),
                )
            })
            .collect()
    }

    /// Whether it meets the env's success criterion (`None`: the env has none).
    pub fn succeeded(&self) -> Option<bool> {
        self.success.map(|s| (s.test)(self))
    }
}

fn mean(values: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    if n == 0 { f64::NAN } else { sum / n as f64 }
}

/// The episodes of an evaluation: policy, count, first seed, which actions, threads.
type Episodes =
    dyn FnMut(&GaussianMlpPolicy, usize, u64, EvalActions, usize) -> Result<EvalSummary> + Send;

/// An env kept for repeated evaluations (so that work done once, such as Cassie's stance
/// search, is done once); made by [`crate::catalog::EnvEntry::evaluator`].
pub struct Evaluator {
    metrics: &'static [Metric],
    success: Option<Success>,
    episodes: Box<Episodes>,
    threads: usize,
}

impl Evaluator {
    pub(crate) fn new(
        metrics: &'static [Metric],
        success: Option<Success>,
        episodes: Box<Episodes>,
    ) -> Self {
        Self {
            metrics,
            success,
            episodes,
            threads: 1,
        }
    }

    /// Runs each evaluation's episodes on `threads` envs side by side (made on the first
    /// evaluation that needs them, kept for the next): one by default. Every episode depends
    /// on its reset seed alone and the summary keeps episode order, so any number of threads
    /// gives the same summary, bit for bit.
    ///
    /// # Errors
    /// If `threads` is zero.
    pub fn with_threads(mut self, threads: usize) -> Result<Self> {
        if threads == 0 {
            return Err(RlError::InvalidConfig(
                "the number of evaluation threads must be positive".into(),
            ));
        }
        self.threads = threads;
        Ok(self)
    }

    /// What the evaluations measure.
    pub fn metrics(&self) -> &'static [Metric] {
        self.metrics
    }

    /// The env's success criterion.
    pub fn success(&self) -> Option<Success> {
        self.success
    }

    /// `episodes` mean-action episodes from resets seeded `seed, seed + 1, ...`.
    ///
    /// # Errors
    /// If `episodes` is zero, the policy does not fit the env, or the env rejects an action.
    pub fn evaluate(
        &mut self,
        policy: &GaussianMlpPolicy,
        episodes: usize,
        seed: u64,
    ) -> Result<EvalSummary> {
        self.evaluate_with(policy, episodes, seed, EvalActions::Mean)
    }

    /// [`Evaluator::evaluate`] taking `actions`: with [`EvalActions::Sampled`] the
    /// exploring policy's episodes from the same resets.
    ///
    /// # Errors
    /// As [`Evaluator::evaluate`].
    pub fn evaluate_with(
        &mut self,
        policy: &GaussianMlpPolicy,
        episodes: usize,
        seed: u64,
        actions: EvalActions,
    ) -> Result<EvalSummary> {
        if episodes == 0 {
            return Err(RlError::InvalidConfig(
                "the number of evaluation episodes must be positive".into(),
            ));
        }
        (self.episodes)(&policy.valid(), episodes, seed, actions, self.threads)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::catalog::{CassieStandEnv, CatalogEnv};

    fn summary(lengths: &[usize], error: f64) -> EvalSummary {
        EvalSummary {
            episodes: lengths
                .iter()
                .map(|&length| EpisodeReport {
                    episode_return: length as f64,
                    length,
                    metrics: vec![error],
                })
                .collect(),
            max_episode_steps: 1000,
            metrics: CassieStandEnv.metrics(),
            success: CassieStandEnv.success(),
        }
    }

    #[test]
    fn standing_needs_nine_of_ten_full_episodes_and_a_small_height_error() {
        let nine = [1000, 1000, 1000, 1000, 1000, 1000, 1000, 1000, 1000, 300];
        assert_eq!(summary(&nine, 0.05).succeeded(), Some(true));
        assert_eq!(summary(&nine, 0.051).succeeded(), Some(false));
        let eight = [1000, 1000, 1000, 1000, 1000, 1000, 1000, 1000, 300, 300];
        assert_eq!(summary(&eight, 0.01).succeeded(), Some(false));
        assert_eq!(summary(&eight, 0.01).full_length_fraction(), 0.8);
        assert_eq!(summary(&[1000, 500], 0.0).mean_return(), 750.0);
        // An env without a criterion has no success at all.
        let mut plain = summary(&[1000; 10], 0.0);
        plain.success = None;
        assert_eq!(plain.succeeded(), None);
    }
}
