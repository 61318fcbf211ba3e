//! The environment interface, with Gymnasium's semantics.

use crate::{BoxSpace, Result};

/// What one call of [`Env::step`] returns.
#[derive(Clone, Debug, PartialEq)]
pub struct Step {
    /// The observation after the step.
    pub observation: Vec<f32>,
    /// The reward for the transition.
    pub reward: f64,
    /// The episode ended in a terminal state of the MDP (e.g. the robot fell): the value of
    /// the next state is zero and algorithms do not bootstrap.
    pub terminated: bool,
    /// The episode was cut by the time limit: the next state still has a value, and algorithms
    /// bootstrap it from the baseline.
    pub truncated: bool,
}

/// A reinforcement-learning environment with continuous observations and actions.
///
/// Semantics follow Gymnasium: [`reset`](Env::reset) starts an episode and returns its first
/// observation; [`step`](Env::step) applies an action; `terminated` and `truncated` are separate
/// flags; an env truncates by itself at [`max_episode_steps`](Env::max_episode_steps).
///
/// Implementing one for your own system:
///
/// ```
/// use rl_core::{BoxSpace, Env, Result, RlError, Step};
///
/// /// Drive x to zero: x' = x + a.
/// struct Integrator { x: f32, t: usize, obs: BoxSpace, act: BoxSpace }
///
/// impl Env for Integrator {
///     fn observation_space(&self) -> &BoxSpace { &self.obs }
///     fn action_space(&self) -> &BoxSpace { &self.act }
///     fn max_episode_steps(&self) -> usize { 20 }
///     fn reset(&mut self, seed: Option<u64>) -> Vec<f32> {
///         self.x = seed.map_or(1.0, |s| (s % 3) as f32);
///         self.t = 0;
///         vec![self.x]
///     }
///     fn step(&mut self, action: &[f32]) -> Result<Step> {
///         rl_core::env::check_action(self.action_space(), action)?;
///         let a = self.act.clip(action)[0];
///         let reward = -(self.x as f64).powi(2);
///         self.x += a;
///         self.t += 1;
///         Ok(Step { observation: vec![self.x], reward, terminated: false,
///                   truncated: self.t >= self.max_episode_steps() })
///     }
/// }
///
/// let mut env = Integrator { x: 0.0, t: 0, obs: BoxSpace::unbounded(1), act: BoxSpace::symmetric(1, 1.0) };
/// assert_eq!(env.reset(Some(2)), vec![2.0]);
/// assert_eq!(env.step(&[-1.0]).unwrap().observation, vec![1.0]);
/// assert!(env.step(&[0.0, 1.0]).is_err());
/// ```
pub trait Env {
    /// The space observations live in.
    fn observation_space(&self) -> &BoxSpace;
    /// The space of valid actions; actions outside it are clipped by the env.
    fn action_space(&self) -> &BoxSpace;
    /// The time limit: the step that reaches it returns `truncated = true`.
    fn max_episode_steps(&self) -> usize;
    /// Starts a new episode. `Some(seed)` reseeds the env's random generator first, so the same
    /// seed gives the same initial state; `None` continues the current generator.
    fn reset(&mut self, seed: Option<u64>) -> Vec<f32>;
    /// Applies `action`. A wrong length or a non-finite value is an error, not a panic.
    fn step(&mut self, action: &[f32]) -> Result<Step>;

    /// Told by a training sampler, before each batch, how many env steps training has taken
    /// so far: for a task that changes over training (a curriculum, e.g. pushes that grow, as
    /// `cassie-stand`'s `pushes.ramp`). The default ignores it. An env that is never told
    /// (evaluation, robustness sweeps) is the task at its full strength.
    ///
    /// Every sampler tells every env the same count before the same batch, so a curriculum
    /// keeps batches bit-identical for any thread or process count, and across a resume.
    fn set_training_env_steps(&mut self, env_steps: usize) {
        let _ = env_steps;
    }
}

/// Makes fresh envs: one per sampler worker. Any `Fn() -> E` closure is a factory.
///
/// ```
/// use rl_core::EnvFactory;
/// fn count<F: EnvFactory>(f: &F) -> usize { f.make().max_episode_steps() }
/// # use rl_core::{Env, BoxSpace, Step, Result};
/// # struct E(BoxSpace);
/// # impl Env for E {
/// #   fn observation_space(&self) -> &BoxSpace { &self.0 }
/// #   fn action_space(&self) -> &BoxSpace { &self.0 }
/// #   fn max_episode_steps(&self) -> usize { 7 }
/// #   fn reset(&mut self, _: Option<u64>) -> Vec<f32> { vec![0.0] }
/// #   fn step(&mut self, _: &[f32]) -> Result<Step> { unimplemented!() }
/// # }
/// assert_eq!(count(&|| E(BoxSpace::unbounded(1))), 7);
/// ```
pub trait EnvFactory: Send + Sync {
    /// The env type made.
    type Env: Env;
    /// A new env.
    fn make(&self) -> Self::Env;
}

impl<E: Env, F: Fn() -> E + Send + Sync> EnvFactory for F {
    type Env = E;
    fn make(&self) -> E {
        self()
    }
}

/// Checks an action's length and finiteness against a space: the shared guard of every env's
/// `step`. NaN and infinite actions are rejected (clipping would hide a broken policy).
///
/// ```
/// use rl_core::{env::check_action, BoxSpace};
/// let space = BoxSpace::symmetric(2, 1.0);
/// assert!(check_action(&space, &[0.0, 5.0]).is_ok());
/// assert!(check_action(&space, &[0.0]).is_err());
/// assert!(check_action(&space, &[0.0, f32::NAN]).is_err());
/// ```
pub fn check_action(space: &BoxSpace, action: &[f32]) -> Result<()> {
    if action.len() != space.dim() {
        return Err(crate::RlError::ActionLength {
            expected: space.dim(),
            got: action.len(),
        });
    }
    crate::error::ensure_finite(action.iter().copied(), "action")
}
