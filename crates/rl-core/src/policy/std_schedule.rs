//! A ceiling on a policy's std that falls with the env steps trained: exploration noise that
//! is taken away over training, so that the policy learns to act without it.
//!
//! Why: a learned std barely moves under a small trust region (the torque pushed preset's
//! TRPO, KL 0.0025: 0.20 to 0.18 in 3M steps), and a policy trained all along under that
//! noise can come to need it. Measured on Cassie in torque space (docs/findings/pushes.md, "Why the
//! mean action falls"): a policy whose sampled actions stand 9 of 10 episodes falls in every
//! one with its mean, and with its noise scaled by 0.25 or 0.5 too; scaled by 1.5 it stands.
//! Before `start_step` there is no ceiling (the run is the unscheduled one); from there it
//! falls log-linearly from the config's `init_std` to `final_std` at `end_step`, constant
//! after. A learned std already below the ceiling is left as it is.

use serde::{Deserialize, Serialize};

use crate::step_ramp::{check_steps, progress};
use crate::{Result, RlError};

/// The ceiling's course over training (see the [module docs](self)).
///
/// ```
/// use rl_core::policy::StdSchedule;
/// let s = StdSchedule { final_std: 0.05, start_step: 1_000_000, end_step: 2_000_000 };
/// assert_eq!(s.ceiling(0.2, 999_999), None);
/// assert_eq!(s.ceiling(0.2, 1_000_000), Some(0.2));
/// assert!((s.ceiling(0.2, 1_500_000).unwrap() - 0.1).abs() < 1e-12); // half way, log-linearly
/// assert_eq!(s.ceiling(0.2, 5_000_000), Some(0.05));
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StdSchedule {
    /// The ceiling from `end_step` on; at most the policy's `init_std`, at least its `min_std`.
    pub final_std: f64,
    /// Env steps before which there is no ceiling; from them on it is `init_std`, falling.
    #[serde(default)]
    pub start_step: usize,
    /// Env steps from which the ceiling is `final_std`; above `start_step`.
    pub end_step: usize,
}

impl StdSchedule {
    /// The ceiling after `env_steps` steps, for a policy that started at `init_std`; none
    /// before `start_step`.
    pub fn ceiling(&self, init_std: f64, env_steps: usize) -> Option<f64> {
        if env_steps < self.start_step {
            return None;
        }
        Some(match progress(self.start_step, self.end_step, env_steps) {
            0.0 => init_std,
            1.0 => self.final_std,
            progress => (init_std.ln() + progress * (self.final_std.ln() - init_std.ln())).exp(),
        })
    }

    /// Checks the schedule against the policy's std bounds.
    ///
    /// # Errors
    /// [`RlError::InvalidConfig`] naming the bad field.
    pub fn validate(&self, init_std: f64, min_std: f64) -> Result<()> {
        if !(self.final_std.is_finite() && self.final_std >= min_std && self.final_std <= init_std)
        {
            return Err(RlError::InvalidConfig(format!(
                "std_schedule.final_std must lie in [min_std, init_std] = [{min_std}, {init_std}], not {}",
                self.final_std
            )));
        }
        check_steps("std_schedule", self.start_step, self.end_step)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ceiling_falls_monotonically_from_the_initial_std_to_the_final_one() {
        let s = StdSchedule {
            final_std: 0.05,
            start_step: 100,
            end_step: 1100,
        };
        assert_eq!(s.ceiling(0.2, 0), None);
        assert_eq!(s.ceiling(0.2, 99), None);
        let ceilings: Vec<f64> = (100..1300)
            .step_by(7)
            .map(|t| s.ceiling(0.2, t).unwrap())
            .collect();
        assert!(ceilings.windows(2).all(|w| w[1] <= w[0]));
        assert_eq!(ceilings[0], 0.2);
        assert_eq!(*ceilings.last().unwrap(), 0.05);
        assert_eq!(s.ceiling(0.2, 1100), Some(0.05));
    }

    #[test]
    fn a_schedule_outside_the_policys_bounds_is_refused_by_name() {
        let s = |final_std, start_step, end_step| StdSchedule {
            final_std,
            start_step,
            end_step,
        };
        assert!(s(0.05, 0, 10).validate(0.2, 1e-3).is_ok());
        let e = s(0.3, 0, 10).validate(0.2, 1e-3).unwrap_err().to_string();
        assert!(e.contains("final_std"), "{e}");
        let e = s(1e-4, 0, 10).validate(0.2, 1e-3).unwrap_err().to_string();
        assert!(e.contains("final_std"), "{e}");
        let e = s(f64::NAN, 0, 10)
            .validate(0.2, 1e-3)
            .unwrap_err()
            .to_string();
        assert!(e.contains("final_std"), "{e}");
        let e = s(0.05, 10, 10).validate(0.2, 1e-3).unwrap_err().to_string();
        assert!(e.contains("end_step"), "{e}");
    }
}
