//! Deterministic evaluation of a policy: per-episode return and length, and for Cassie how
//! well it stands, optionally from harder starts (more reset noise, a push).

use burn::module::Module;
use rl_core::{Env, GaussianMlpPolicy, Policy, Result, RlError};
use serde::Serialize;

use crate::env_catalog::EvaluationEnv;
use crate::experiment::{CassieOptions, EnvName};

/// A policy stands when it holds on for the full episode in at least this fraction of the
/// episodes ...
pub const STANDING_FRACTION: f64 = 0.9;
/// ... with a mean pelvis height error of at most this (m).
pub const STANDING_HEIGHT_ERROR: f64 = 0.05;

/// Harder starts for robustness tests (Cassie only; the sanity envs ignore them).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Perturbation {
    /// The reset noise as a multiple of the task's default (1 = the task as trained).
    pub reset_noise_scale: f64,
    /// A horizontal push on the pelvis: (control step, impulse in N s along +x).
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

/// One mean-action episode.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EpisodeReport {
    /// Undiscounted return.
    #[serde(rename = "return")]
    pub episode_return: f64,
    /// Steps until termination or the time limit.
    pub length: usize,
    /// Cassie: mean |pelvis height - target height| over the episode's steps (m).
    pub mean_height_error: Option<f64>,
}

/// The episodes of one evaluation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EvalSummary {
    /// Every episode, in seed order.
    pub episodes: Vec<EpisodeReport>,
    /// The env's time limit: an episode of this length was not cut short by a fall.
    pub max_episode_steps: usize,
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

    /// Mean over episodes of the per-episode mean height error (Cassie only).
    pub fn mean_height_error(&self) -> Option<f64> {
        let errors: Option<Vec<f64>> = self.episodes.iter().map(|e| e.mean_height_error).collect();
        errors.map(|e| mean(e.into_iter()))
    }

    /// The acceptance test of standing: at least [`STANDING_FRACTION`] of the episodes full
    /// length, with a mean height error of at most [`STANDING_HEIGHT_ERROR`].
    pub fn stands(&self) -> bool {
        self.full_length_fraction() >= STANDING_FRACTION
            && self
                .mean_height_error()
                .is_some_and(|e| e <= STANDING_HEIGHT_ERROR)
    }
}

fn mean(values: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    if n == 0 { f64::NAN } else { sum / n as f64 }
}

/// An env kept for repeated evaluations (so Cassie's stance search runs once).
pub struct Evaluator {
    env: Box<dyn EvaluationEnv>,
}

impl Evaluator {
    /// An evaluator on `env` (for `cassie-stand`: the variant `cassie`, perturbed by
    /// `perturbation`).
    ///
    /// # Errors
    /// If the env cannot be built, or a perturbation is invalid.
    pub fn new(env: EnvName, cassie: &CassieOptions, perturbation: &Perturbation) -> Result<Self> {
        Ok(Self {
            env: env.entry().evaluation_env(cassie, perturbation)?,
        })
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
        if episodes == 0 {
            return Err(RlError::InvalidConfig(
                "the number of evaluation episodes must be positive".into(),
            ));
        }
        run_episodes(self.env.as_mut(), &policy.valid(), episodes, seed)
    }
}

/// A `cassie-stand` env of the variant `cassie`, with `perturbation`'s reset noise and push.
///
/// # Errors
/// If the model cannot be loaded or the perturbation is invalid.
#[cfg(feature = "mujoco")]
pub(crate) fn perturbed_cassie(
    cassie: &CassieOptions,
    perturbation: &Perturbation,
) -> Result<rl_envs::cassie::CassieStand> {
    let (model, kind) = crate::experiment::standing_cassie(cassie)?;
    let mut env = model.env(kind)?;
    if !(perturbation.reset_noise_scale.is_finite() && perturbation.reset_noise_scale >= 0.0) {
        return Err(RlError::InvalidConfig(format!(
            "the reset noise scale must be a non-negative number, not {}",
            perturbation.reset_noise_scale
        )));
    }
    env.set_reset_noise(rl_envs::cassie::RESET_NOISE * perturbation.reset_noise_scale)?;
    env.set_push(
        perturbation
            .push
            .map(|(at_step, impulse)| rl_envs::cassie::Push { at_step, impulse }),
    )?;
    Ok(env)
}

/// A policy trained on another env (or Cassie action space) is an error naming both sizes,
/// not a failure in the middle of an episode.
///
/// # Errors
/// If the observation or action lengths differ.
pub(crate) fn ensure_policy_fits<E: Env + ?Sized>(
    env: &E,
    policy: &GaussianMlpPolicy,
) -> Result<()> {
    let (obs, act) = (env.observation_space().dim(), env.action_space().dim());
    if (policy.observation_dim(), policy.action_dim()) != (obs, act) {
        return Err(RlError::InvalidConfig(format!(
            "the policy maps {} observations to {} actions, the env has {obs} and {act} \
             (a cassie-stand policy needs the --action-space it was trained with)",
            policy.observation_dim(),
            policy.action_dim()
        )));
    }
    Ok(())
}

/// Runs the episodes, measuring the env's height error after every step when it has one.
fn run_episodes<E: EvaluationEnv + ?Sized>(
    env: &mut E,
    policy: &GaussianMlpPolicy,
    episodes: usize,
    seed: u64,
) -> Result<EvalSummary> {
    ensure_policy_fits(env, policy)?;
    let episodes = (0..episodes as u64)
        .map(|i| {
            let mut observation = env.reset(Some(seed.wrapping_add(i)));
            let (mut total, mut length, mut error_sum, mut measured) = (0.0, 0, 0.0, false);
            loop {
                let step = env.step(&policy.deterministic_action(&observation))?;
                total += step.reward;
                length += 1;
                if let Some(e) = env.height_error() {
                    error_sum += e;
                    measured = true;
                }
                observation = step.observation;
                if step.terminated || step.truncated {
                    break;
                }
            }
            Ok(EpisodeReport {
                episode_return: total,
                length,
                mean_height_error: measured.then(|| error_sum / length as f64),
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(EvalSummary {
        episodes,
        max_episode_steps: env.max_episode_steps(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn summary(lengths: &[usize], error: Option<f64>) -> EvalSummary {
        EvalSummary {
            episodes: lengths
                .iter()
                .map(|&length| EpisodeReport {
                    episode_return: length as f64,
                    length,
                    mean_height_error: error,
                })
                .collect(),
            max_episode_steps: 1000,
        }
    }

    #[test]
    fn standing_needs_nine_of_ten_full_episodes_and_a_small_height_error() {
        let nine = [1000, 1000, 1000, 1000, 1000, 1000, 1000, 1000, 1000, 300];
        assert!(summary(&nine, Some(0.05)).stands());
        assert!(!summary(&nine, Some(0.051)).stands());
        let eight = [1000, 1000, 1000, 1000, 1000, 1000, 1000, 1000, 300, 300];
        assert!(!summary(&eight, Some(0.01)).stands());
        assert_eq!(summary(&eight, Some(0.01)).full_length_fraction(), 0.8);
        // Without a height measurement (the sanity envs) nothing "stands".
        assert!(!summary(&[1000; 10], None).stands());
        assert_eq!(summary(&[1000, 500], None).mean_return(), 750.0);
    }
}
