//! Where training stands between two env-step counts: what the schedules in env steps
//! ([`StdSchedule`](crate::policy::StdSchedule),
//! [`LearningRateSchedule`](crate::optimizer::LearningRateSchedule)) share. Each decides
//! what it interpolates (the std log-linearly, the rate linearly); both start at
//! `start_step`, end at `end_step`, and are functions of the env steps alone, so that a
//! resumed run follows them as the unbroken one. An env's curriculum (e.g. `cassie-stand`'s
//! growing pushes, told the env steps through `Env::set_training_env_steps`) ramps the same
//! way.

use crate::{Result, RlError};

/// How far `env_steps` is from `start_step` (0) to `end_step` (1): exactly 0 up to
/// `start_step` and 1 from `end_step` on, linear between.
///
/// ```
/// use rl_core::step_ramp::progress;
/// assert_eq!(progress(100, 300, 50), 0.0);
/// assert_eq!(progress(100, 300, 200), 0.5);
/// assert_eq!(progress(100, 300, 400), 1.0);
/// ```
pub fn progress(start_step: usize, end_step: usize, env_steps: usize) -> f64 {
    if env_steps <= start_step {
        0.0
    } else if env_steps >= end_step {
        1.0
    } else {
        (env_steps - start_step) as f64 / (end_step - start_step) as f64
    }
}

/// Checks that `end_step` is above `start_step`, naming the schedule's config key `name`.
///
/// # Errors
/// [`RlError::InvalidConfig`] naming `name.end_step`.
///
/// ```
/// let e = rl_core::step_ramp::check_steps("pushes.ramp", 5, 5).unwrap_err();
/// assert!(e.to_string().contains("pushes.ramp.end_step (5) must be above its start_step (5)"));
/// ```
pub fn check_steps(name: &str, start_step: usize, end_step: usize) -> Result<()> {
    if end_step <= start_step {
        return Err(RlError::InvalidConfig(format!(
            "{name}.end_step ({end_step}) must be above its start_step ({start_step})"
        )));
    }
    Ok(())
}

/// A ramp from `start_step` to `end_step` env steps of training, as a config value
/// (`{"start_step": 1000000, "end_step": 2000000}`): for a schedule that needs nothing but
/// where it is on the ramp, such as an env's curriculum (`cassie-stand`'s `pushes.ramp`).
///
/// ```
/// let ramp = rl_core::step_ramp::StepRamp { start_step: 100, end_step: 300 };
/// assert_eq!(ramp.progress(250), 0.75);
/// assert!(ramp.validate("pushes.ramp").is_ok());
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StepRamp {
    /// Where the ramp leaves 0 (env steps of training).
    pub start_step: usize,
    /// Where it reaches 1.
    pub end_step: usize,
}

impl StepRamp {
    /// [`progress`] along this ramp after `env_steps` env steps of training, in [0, 1].
    pub fn progress(&self, env_steps: usize) -> f64 {
        progress(self.start_step, self.end_step, env_steps)
    }

    /// Checks that the ramp ends after it starts, naming its config key `name`.
    ///
    /// # Errors
    /// [`RlError::InvalidConfig`] naming `name.end_step`.
    pub fn validate(&self, name: &str) -> Result<()> {
        check_steps(name, self.start_step, self.end_step)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn progress_runs_from_zero_to_one_between_the_steps() {
        assert_eq!(progress(100, 300, 0), 0.0);
        assert_eq!(progress(100, 300, 100), 0.0);
        assert_eq!(progress(100, 300, 200), 0.5);
        assert_eq!(progress(100, 300, 300), 1.0);
        assert_eq!(progress(100, 300, 1000), 1.0);
        assert!(check_steps("s", 10, 11).is_ok());
        let e = check_steps("s", 10, 10).unwrap_err().to_string();
        assert!(
            e.contains("s.end_step (10) must be above its start_step (10)"),
            "{e}"
        );
    }
}
