//! A learning rate that falls with the env steps trained: full steps while the policy is
//! learning, smaller ones once it has learned, so that a converged policy stops drifting.
//!
//! Why: with a fixed rate PPO keeps moving a converged policy by about the same amount per
//! update (Pendulum-v1 at Adam 1e-3: an approximate KL of 0.02-0.05 per update from 30k
//! to 100k steps), and now and then that drift loses what was learned (docs/findings/pendulum.md,
//! "PPO's late falls"). CleanRL's `anneal_lr` and RL Zoo's `lin_` schedules anneal linearly
//! over the whole run (Stable-Baselines3's default is a fixed rate); that slows the first
//! learning too (the Pendulum trials there), so this schedule starts late:
//! before `start_step` the rate is the optimizer's own, from there it falls linearly to
//! `final_learning_rate` at `end_step`, constant after.
//!
//! The schedule is a function of the env steps trained, which a checkpoint keeps, so a
//! resumed run takes the same steps. The optimizer's saved state records its own (base)
//! rate; the schedule only scales its steps ([`GradientOptimizer::set_learning_rate_factor`](super::GradientOptimizer::set_learning_rate_factor)).

use serde::{Deserialize, Serialize};

use crate::step_ramp::{check_steps, progress};
use crate::{Result, RlError};

/// The learning rate's course over training (see the [module docs](self)).
///
/// ```
/// use rl_core::optimizer::LearningRateSchedule;
/// let s = LearningRateSchedule { final_learning_rate: 1e-4, start_step: 50_000, end_step: 100_000 };
/// assert_eq!(s.learning_rate(1e-3, 50_000), 1e-3);
/// assert!((s.learning_rate(1e-3, 75_000) - 5.5e-4).abs() < 1e-12); // half way, linearly
/// assert_eq!(s.learning_rate(1e-3, 200_000), 1e-4);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LearningRateSchedule {
    /// The rate from `end_step` on; positive, at most the optimizer's own.
    pub final_learning_rate: f64,
    /// Env steps up to which the rate is the optimizer's own.
    #[serde(default)]
    pub start_step: usize,
    /// Env steps from which the rate is `final_learning_rate`; above `start_step`.
    pub end_step: usize,
}

impl LearningRateSchedule {
    /// The rate after `env_steps` steps, for an optimizer whose own rate is `base`.
    pub fn learning_rate(&self, base: f64, env_steps: usize) -> f64 {
        match progress(self.start_step, self.end_step, env_steps) {
            0.0 => base,
            1.0 => self.final_learning_rate,
            progress => base + progress * (self.final_learning_rate - base),
        }
    }

    /// The factor on the optimizer's own rate after `env_steps` steps: exactly 1 up to
    /// `start_step`, so that the run before the schedule starts is the unscheduled one.
    pub fn factor(&self, base: f64, env_steps: usize) -> f64 {
        if env_steps <= self.start_step {
            1.0
        } else {
            self.learning_rate(base, env_steps) / base
        }
    }

    /// Checks the schedule against the optimizer's own rate `base`.
    ///
    /// # Errors
    /// [`RlError::InvalidConfig`] naming the bad field.
    pub fn validate(&self, base: f64) -> Result<()> {
        if !(self.final_learning_rate > 0.0 && self.final_learning_rate <= base) {
            return Err(RlError::InvalidConfig(format!(
                "learning_rate_schedule.final_learning_rate must lie in (0, learning_rate] = (0, {base}], not {}",
                self.final_learning_rate
            )));
        }
        check_steps("learning_rate_schedule", self.start_step, self.end_step)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rate_falls_monotonically_from_the_base_to_the_final_one() {
        let s = LearningRateSchedule {
            final_learning_rate: 1e-4,
            start_step: 100,
            end_step: 1100,
        };
        assert_eq!(s.factor(1e-3, 0), 1.0);
        assert_eq!(s.factor(1e-3, 100), 1.0);
        let rates: Vec<f64> = (100..1300)
            .step_by(7)
            .map(|t| s.learning_rate(1e-3, t))
            .collect();
        assert!(rates.windows(2).all(|w| w[1] <= w[0]));
        assert!(rates[1] < 1e-3);
        assert_eq!(*rates.last().unwrap(), 1e-4);
        assert!((s.factor(1e-3, 1100) - 0.1).abs() < 1e-15);
    }

    #[test]
    fn a_schedule_outside_its_bounds_is_refused_by_name() {
        let s = |final_learning_rate, start_step, end_step| LearningRateSchedule {
            final_learning_rate,
            start_step,
            end_step,
        };
        assert!(s(1e-4, 0, 10).validate(1e-3).is_ok());
        assert!(s(1e-3, 0, 10).validate(1e-3).is_ok());
        for bad in [2e-3, 0.0, -1e-4, f64::NAN, f64::INFINITY] {
            let e = s(bad, 0, 10).validate(1e-3).unwrap_err().to_string();
            assert!(e.contains("final_learning_rate"), "{e}");
        }
        let e = s(1e-4, 10, 10).validate(1e-3).unwrap_err().to_string();
        assert!(e.contains("end_step"), "{e}");
    }
}
