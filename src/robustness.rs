//! Robustness beyond the study: how a standing policy copes with harder starts and pushes.

use std::fmt;

use rl_core::{GaussianMlpPolicy, Result, RlError};
use serde::Serialize;

use crate::evaluation::{EvalSummary, Evaluator, Perturbation, STANDING_FRACTION};
use crate::experiment::{CassieOptions, EnvName};

/// What to try.
#[derive(Clone, Debug, PartialEq)]
pub struct Sweep {
    /// Episodes per setting.
    pub episodes: usize,
    /// Seed of the first episode's reset.
    pub seed: u64,
    /// Reset-noise multiples to evaluate.
    pub noise_scales: Vec<f64>,
    /// The control step of the push.
    pub push_step: usize,
    /// The largest impulse tried (N s).
    pub max_impulse: f64,
    /// The impulse increment (N s).
    pub impulse_step: f64,
}

/// One evaluated setting.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SettingResult {
    /// The perturbation.
    pub perturbation: Perturbation,
    /// Fraction of full-length episodes.
    pub full_length_fraction: f64,
    /// Mean pelvis height error (m).
    pub mean_height_error: f64,
    /// Mean return.
    pub mean_return: f64,
}

impl SettingResult {
    fn new(perturbation: Perturbation, summary: &EvalSummary) -> Self {
        Self {
            perturbation,
            full_length_fraction: summary.full_length_fraction(),
            mean_height_error: summary.mean_height_error().unwrap_or(f64::NAN),
            mean_return: summary.mean_return(),
        }
    }

    fn survived(&self) -> bool {
        self.full_length_fraction >= STANDING_FRACTION
    }
}

/// The measured robustness of one policy.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RobustnessReport {
    /// One entry per reset-noise multiple.
    pub reset_noise: Vec<SettingResult>,
    /// Every push tried, forward then backward, smallest first.
    pub pushes: Vec<SettingResult>,
    /// The largest forward impulse (N s) such that it and every smaller one tried were
    /// survived (full length) in at least 9 of 10 episodes; 0 if the smallest was not.
    pub largest_forward_impulse: f64,
    /// The same backwards (reported as a positive number).
    pub largest_backward_impulse: f64,
}

/// Runs the sweep on `env` (cassie-stand).
///
/// # Errors
/// If the env is not cassie-stand, the sweep's numbers are invalid, or evaluation fails.
pub fn measure(
    env: EnvName,
    cassie: &CassieOptions,
    policy: &GaussianMlpPolicy,
    sweep: &Sweep,
) -> Result<RobustnessReport> {
    if env != EnvName::CassieStand {
        return Err(RlError::InvalidConfig(
            "robustness is measured on cassie-stand (give --env cassie-stand)".into(),
        ));
    }
    let valid = sweep.impulse_step > 0.0
        && sweep.impulse_step.is_finite()
        && sweep.max_impulse.is_finite()
        && sweep.max_impulse >= 0.0;
    if !valid {
        return Err(RlError::InvalidConfig(
            "the impulse step must be positive and the largest impulse non-negative".into(),
        ));
    }
    let evaluate = |perturbation: Perturbation| -> Result<SettingResult> {
        let mut evaluator = Evaluator::new(env, cassie, &perturbation)?;
        let summary = evaluator.evaluate(policy, sweep.episodes, sweep.seed)?;
        Ok(SettingResult::new(perturbation, &summary))
    };
    let reset_noise = sweep
        .noise_scales
        .iter()
        .map(|&reset_noise_scale| {
            evaluate(Perturbation {
                reset_noise_scale,
                push: None,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let mut pushes = Vec::new();
    let mut largest = [0.0; 2];
    for (d, sign) in [1.0, -1.0].into_iter().enumerate() {
        let mut k = 1;
        while k as f64 * sweep.impulse_step <= sweep.max_impulse + 1e-9 {
            let impulse = k as f64 * sweep.impulse_step;
            let result = evaluate(Perturbation {
                reset_noise_scale: 1.0,
                push: Some((sweep.push_step, sign * impulse)),
            })?;
            let survived = result.survived();
            pushes.push(result);
            if !survived {
                break;
            }
            largest[d] = impulse;
            k += 1;
        }
    }
    Ok(RobustnessReport {
        reset_noise,
        pushes,
        largest_forward_impulse: largest[0],
        largest_backward_impulse: largest[1],
    })
}

impl fmt::Display for RobustnessReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "reset noise x   full length   height error (m)   mean return"
        )?;
        for r in &self.reset_noise {
            writeln!(
                f,
                "{:>13}   {:>10.0}%   {:>16.4}   {:>11.2}",
                r.perturbation.reset_noise_scale,
                100.0 * r.full_length_fraction,
                r.mean_height_error,
                r.mean_return
            )?;
        }
        writeln!(f, "push (N s, at step)   full length   height error (m)")?;
        for r in &self.pushes {
            let (step, impulse) = r.perturbation.push.unwrap_or((0, 0.0));
            writeln!(
                f,
                "{impulse:>+10.1} @ {step:<7}   {:>10.0}%   {:>16.4}",
                100.0 * r.full_length_fraction,
                r.mean_height_error
            )?;
        }
        write!(
            f,
            "largest push survived in >= 90% of episodes: {:.1} N s forward, {:.1} N s backward",
            self.largest_forward_impulse, self.largest_backward_impulse
        )
    }
}
