//! Gymnasium's `Pendulum-v1`, exactly.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rl_core::{
    AdvantageConfig, BoxSpace, Env, PolicyGradientConfig, Result, Step, env::check_action,
};
use std::f64::consts::PI;

/// The classic swing-up: a unit pendulum (g = 10, m = l = 1) driven by a torque in [-2, 2].
///
/// Matches Gymnasium's `Pendulum-v1`: `dt = 0.05`; speed clipped to [-8, 8]; observation
/// `[cos th, sin th, th_dot]`; reward `-(angle_normalize(th)^2 + 0.1 th_dot^2 + 0.001 u^2)`
/// on the state before the update; semi-implicit Euler (`th_dot` updated and clipped first,
/// then `th` with the new `th_dot`); reset uniform in `[-pi, pi] x [-1, 1]`; truncated after
/// 200 steps; actions clipped to the bounds. NaN or infinite actions are rejected.
///
/// ```
/// use rl_core::Env;
/// let mut env = rl_envs::Pendulum::new();
/// let obs = env.reset(Some(0));
/// assert_eq!(obs.len(), 3);
/// let step = env.step(&[0.5]).unwrap();
/// assert!(step.reward <= 0.0 && !step.terminated);
/// ```
#[derive(Clone, Debug)]
pub struct Pendulum {
    /// Angle (0 = upright) and angular velocity.
    pub state: [f64; 2],
    steps: usize,
    rng: ChaCha8Rng,
    observation_space: BoxSpace,
    action_space: BoxSpace,
}

impl Pendulum {
    /// Gravity.
    pub const G: f64 = 10.0;
    /// Mass.
    pub const M: f64 = 1.0;
    /// Length.
    pub const L: f64 = 1.0;
    /// Time step.
    pub const DT: f64 = 0.05;
    /// Speed limit.
    pub const MAX_SPEED: f64 = 8.0;
    /// Torque limit.
    pub const MAX_TORQUE: f64 = 2.0;
    /// Time limit.
    pub const MAX_EPISODE_STEPS: usize = 200;

    /// A pendulum hanging down at rest; call [`Env::reset`] before stepping.
    pub fn new() -> Self {
        Self {
            state: [PI, 0.0],
            steps: 0,
            rng: ChaCha8Rng::seed_from_u64(0),
            observation_space: BoxSpace::new(vec![-1.0, -1.0, -8.0], vec![1.0, 1.0, 8.0]),
            action_space: BoxSpace::symmetric(1, Self::MAX_TORQUE as f32),
        }
    }

    /// The batches, discounting and policy that train it (`rl_algos::TrpoConfig::for_env`):
    /// gamma 0.95 and GAE 0.95, batches of 1000 steps (five whole episodes), a 64 x 64 policy
    /// with initial std 1.
    ///
    /// ```
    /// assert_eq!(rl_envs::Pendulum::preset().max_path_length, 200);
    /// ```
    pub fn preset() -> PolicyGradientConfig {
        PolicyGradientConfig {
            batch_size: 1000,
            max_path_length: Self::MAX_EPISODE_STEPS,
            advantage: AdvantageConfig {
                discount: 0.95,
                gae_lambda: 0.95,
                normalize: true,
            },
            policy: crate::small_task_policy(),
            seed: 0,
        }
    }

    /// The observation of the current state.
    pub fn observation(&self) -> Vec<f32> {
        let [th, th_dot] = self.state;
        vec![th.cos() as f32, th.sin() as f32, th_dot as f32]
    }

    /// One step of the dynamics from `state` with torque `u` (already clipped): the new state
    /// and the reward.
    pub fn dynamics(state: [f64; 2], u: f64) -> ([f64; 2], f64) {
        let [th, th_dot] = state;
        let cost = angle_normalize(th).powi(2) + 0.1 * th_dot.powi(2) + 0.001 * u.powi(2);
        let new_th_dot = (th_dot
            + (3.0 * Self::G / (2.0 * Self::L) * th.sin() + 3.0 / (Self::M * Self::L.powi(2)) * u)
                * Self::DT)
            .clamp(-Self::MAX_SPEED, Self::MAX_SPEED);
        let new_th = th + new_th_dot * Self::DT;
        ([new_th, new_th_dot], -cost)
    }
}

impl Default for Pendulum {
    fn default() -> Self {
        Self::new()
    }
}

/// `x` wrapped into `[-pi, pi)`.
pub fn angle_normalize(x: f64) -> f64 {
    (x + PI).rem_euclid(2.0 * PI) - PI
}

impl Env for Pendulum {
    fn observation_space(&self) -> &BoxSpace {
        &self.observation_space
    }

    fn action_space(&self) -> &BoxSpace {
        &self.action_space
    }

    fn max_episode_steps(&self) -> usize {
        Self::MAX_EPISODE_STEPS
    }

    fn reset(&mut self, seed: Option<u64>) -> Vec<f32> {
        if let Some(seed) = seed {
            self.rng = ChaCha8Rng::seed_from_u64(seed);
        }
        self.state = [
            self.rng.random_range(-PI..=PI),
            self.rng.random_range(-1.0..=1.0),
        ];
        self.steps = 0;
        self.observation()
    }

    fn step(&mut self, action: &[f32]) -> Result<Step> {
        check_action(&self.action_space, action)?;
        let u = (action[0] as f64).clamp(-Self::MAX_TORQUE, Self::MAX_TORQUE);
        let (state, reward) = Self::dynamics(self.state, u);
        self.state = state;
        self.steps += 1;
        Ok(Step {
            observation: self.observation(),
            reward,
            terminated: false,
            truncated: self.steps >= Self::MAX_EPISODE_STEPS,
        })
    }
}
