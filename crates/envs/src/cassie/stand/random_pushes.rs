//! Pushes of random size, direction and time, one per episode at most: what a stance has to
//! recover from if it is trained to stand under pushes rather than only tested with them.

use rand::Rng;
use rl_core::{Result, RlError};

use super::Push;

/// How an episode's push is drawn at its reset: with probability `probability` one push, at
/// a control step uniform in `first_step..=last_step`, of an impulse uniform in
/// `min_impulse..=max_impulse` N s, forwards or backwards with equal chance.
///
/// The draws come from the env's own generator after the reset's joint noise, so a seeded
/// reset gives the same episode, push included, on any thread.
///
/// ```
/// use rand::SeedableRng;
/// let pushes = rl_envs::cassie::RandomPushes {
///     probability: 1.0, first_step: 100, last_step: 800, min_impulse: 5.0, max_impulse: 15.0,
/// };
/// pushes.validate().unwrap();
/// let push = pushes.draw(&mut rand_chacha::ChaCha8Rng::seed_from_u64(0)).unwrap();
/// assert!((100..=800).contains(&push.at_step));
/// assert!((5.0..=15.0).contains(&push.impulse.abs()));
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
}

impl RandomPushes {
    /// Checks the ranges.
    ///
    /// # Errors
    /// A probability outside [0, 1], `first_step > last_step`, or impulse sizes that are
    /// negative, not finite or in the wrong order, each named.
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
        Ok(())
    }

    /// This episode's push, if any. Always draws the same count of numbers, so that
    /// whether an episode is pushed does not shift the draws of the next.
    pub fn draw(&self, rng: &mut impl Rng) -> Option<Push> {
        let pushed = rng.random::<f64>() < self.probability;
        let at_step = rng.random_range(self.first_step..=self.last_step);
        let size = rng.random_range(self.min_impulse..=self.max_impulse);
        let forward = rng.random::<bool>();
        pushed.then_some(Push {
            at_step,
            impulse: if forward { size } else { -size },
        })
    }
}
