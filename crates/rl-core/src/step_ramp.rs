//! Where training stands between two env-step counts: what the schedules in env steps
//! ([`StdSchedule`](crate::policy::StdSchedule),
//! [`LearningRateSchedule`](crate::optimizer::LearningRateSchedule)) share. Each decides
//! what it interpolates (the std log-linearly, the rate linearly); both start at
//! `start_step`, end at `end_step`, and are functions of the env steps alone, so that a
//! resumed run follows them as the unbroken one.

use crate::{Result, RlError};

/// How far `env_steps` is from `start_step` (0) to `end_step` (1): exactly 0 up to
/// `start_step` and 1 from `end_step` on, linear between.
pub(crate) fn progress(start_step: usize, end_step: usize, env_steps: usize) -> f64 {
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
pub(crate) fn check_steps(name: &str, start_step: usize, end_step: usize) -> Result<()> {
    if end_step <= start_step {
        return Err(RlError::InvalidConfig(format!(
            "{name}.end_step ({end_step}) must be above its start_step ({start_step})"
        )));
    }
    Ok(())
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
