//! Pushes of random size, direction and time, one per episode at most: what a stance has to
//! recover from if it is trained to stand under pushes rather than only tested with them.

use rand::Rng;
use rl_core::step_ramp::StepRamp;
use rl_core::{Result, RlError};

use super::Push;

/// How an episode's push is drawn at its reset: with probability `probability` one push, at
/// a control step uniform in `first_step..=last_step`, of an impulse uniform in
/// `min_impulse..=max_impulse` N s, forwards or backwards with equal chance.
///
/// With a [`ramp`](Self::ramp), the pushes of training grow: the impulse is scaled by how
/// far training is through the ramp (0 up to and including its `start_step` env steps, so no
/// push; 1 from its `end_step`), so that a stance can be learned before it is shoved. An env
/// that is not training (never told its env steps) pushes at full size.
///
/// The draws come from the env's own generator after the reset's joint noise, so a seeded
/// reset gives the same episode, push included, on any thread.
///
/// ```
/// use rand::SeedableRng;
/// use rl_core::step_ramp::StepRamp;
/// use rl_envs::cassie::RandomPushes;
/// let pushes = RandomPushes {
///     probability: 1.0, first_step: 100, last_step: 800, min_impulse: 5.0, max_impulse: 15.0,
///     ramp: Some(StepRamp { start_step: 1000, end_step: 3000 }),
/// };
/// pushes.validate().unwrap();
/// let rng = || rand_chacha::ChaCha8Rng::seed_from_u64(0);
/// let push = pushes.draw(&mut rng(), None).unwrap();
/// assert!((100..=800).contains(&push.at_step));
/// assert!((5.0..=15.0).contains(&push.impulse.abs()));
/// // Halfway through the ramp: the same draw at half the impulse; before it: none.
/// let half = pushes.draw(&mut rng(), Some(2000)).unwrap();
/// assert_eq!((half.at_step, half.impulse), (push.at_step, push.impulse * 0.5));
/// assert!(pushes.draw(&mut rng(), Some(1000)).is_none());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RandomPushes {
    /// The chance that an episode is pushed at all, in [0, 1].
    pub probability: f64,
    /// The earliest control step of a push (0: the first step after the reset).
    pub first_step: usize,
    /// The latest control step of a push.
    pub last_step: usize,
    /// The smallest impulse's size (N s).
    pub min_impulse: f64,
    /// The largest impulse's size (N s).
    pub max_impulse: f64,
    /// Pushes that grow over training: none up to and including the ramp's `start_step` env
    /// steps of training, impulses scaled linearly up to full size at its `end_step`; `None`:
    /// full size from the start.
    pub ramp: Option<StepRamp>,
}

impl RandomPushes {
    /// Checks the ranges.
    ///
    /// # Errors
    /// A probability outside [0, 1], `first_step > last_step`, or impulse sizes that are
    /// negative, not finite or in the wrong order, a ramp that does not end after it starts,
    /// each named.
    pub fn validate(&self) -> Result<()> {
        let bad = |what: String| Err(RlError::InvalidConfig(format!("random pushes: {what}")));
        if !(0.0..=1.0).contains(&self.probability) {
            return bad(format!(
                "probability must be in [0, 1], not {}",
                self.probability
            ));
        }
        if self.first_step > self.last_step {
            return bad(format!(
                "first_step {} is after last_step {}",
                self.first_step, self.last_step
            ));
        }
        let sizes = [self.min_impulse, self.max_impulse];
        if sizes.iter().any(|x| !x.is_finite() || *x < 0.0) || sizes[0] > sizes[1] {
            return bad(format!(
                "impulses must satisfy 0 <= min_impulse <= max_impulse, not {} and {}",
                sizes[0], sizes[1]
            ));
        }
        if let Some(ramp) = &self.ramp {
            ramp.validate("pushes.ramp")?;
        }
        Ok(())
    }

    /// This episode's push, if any, after `training_env_steps` env steps of training (`None`:
    /// not training, full size). Always draws the same count of numbers, so that whether an
    /// episode is pushed does not shift the draws of the next.
    pub fn draw(&self, rng: &mut impl Rng, training_env_steps: Option<usize>) -> Option<Push> {
        let pushed = rng.random::<f64>() < self.probability;
        let at_step = rng.random_range(self.first_step..=self.last_step);
        let size = rng.random_range(self.min_impulse..=self.max_impulse);
        let forward = rng.random::<bool>();
        let scale = match (self.ramp, training_env_steps) {
            (Some(ramp), Some(steps)) => ramp.progress(steps),
            _ => 1.0,
        };
        let size = size * scale;
        (pushed && scale > 0.0).then_some(Push {
            at_step,
            impulse: if forward { size } else { -size },
        })
    }
}
