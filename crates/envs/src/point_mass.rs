//! A planar point mass with quadratic cost: a linear-quadratic problem with a known optimum.

use nalgebra::{Matrix2, Matrix4, Matrix4x2, Vector4};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rl_core::{
    AdvantageConfig, BoxSpace, Env, PolicyGradientConfig, Result, Step, env::check_action,
};

/// A unit mass in the plane pushed by a force: `p' = p + dt v`, `v' = v + dt u` (dt = 0.1);
/// reward `-(|p|^2 + 0.1 |v|^2 + 0.01 |u|^2)` on the state before the step; reset with position
/// uniform in `[-1, 1]^2` and zero velocity; 50 steps then truncated. Observation `[p, v]`
/// (4 values), action `u` (2 values) clipped to `[-5, 5]`.
///
/// The optimal controller of the unconstrained infinite-horizon problem is linear,
/// `u = -K s`, with `K` from the discrete Riccati equation ([`PointMass::lqr_gain`]); from these
/// initial states it never reaches the force bound, which makes it a reference a learner
/// can be measured against.
///
/// ```
/// use rl_core::Env;
/// let mut env = rl_envs::PointMass::new();
/// let s = env.reset(Some(1));
/// let u = rl_envs::PointMass::lqr_action(&s);
/// assert!(env.step(&u).unwrap().reward < 0.0);
/// ```
#[derive(Clone, Debug)]
pub struct PointMass {
    /// `[px, py, vx, vy]`.
    pub state: [f64; 4],
    steps: usize,
    rng: ChaCha8Rng,
    observation_space: BoxSpace,
    action_space: BoxSpace,
}

impl PointMass {
    /// Time step.
    pub const DT: f64 = 0.1;
    /// Force limit.
    pub const MAX_FORCE: f64 = 5.0;
    /// Time limit.
    pub const MAX_EPISODE_STEPS: usize = 50;
    /// Velocity cost weight.
    pub const VELOCITY_COST: f64 = 0.1;
    /// Control cost weight.
    pub const CONTROL_COST: f64 = 0.01;

    /// A point mass at the origin; call [`Env::reset`] first.
    pub fn new() -> Self {
        Self {
            state: [0.0; 4],
            steps: 0,
            rng: ChaCha8Rng::seed_from_u64(0),
            observation_space: BoxSpace::unbounded(4),
            action_space: BoxSpace::symmetric(2, Self::MAX_FORCE as f32),
        }
    }

    /// The batches, discounting and policy that train it (`rl_algos::TrpoConfig::for_env`):
    /// whole 50-step episodes in batches of 1000, gamma 0.99, GAE 0.95, a 64 x 64 policy with
    /// initial std 1.
    ///
    /// ```
    /// assert_eq!(rl_envs::PointMass::preset().max_path_length, 50);
    /// ```
    pub fn preset() -> PolicyGradientConfig {
        PolicyGradientConfig {
            batch_size: 1000,
            max_path_length: Self::MAX_EPISODE_STEPS,
            advantage: AdvantageConfig {
                discount: 0.99,
                gae_lambda: 0.95,
                normalize: true,
            },
            policy: crate::small_task_policy(),
            seed: 0,
        }
    }

    fn matrices() -> (Matrix4<f64>, Matrix4x2<f64>, Matrix4<f64>, Matrix2<f64>) {
        let dt = Self::DT;
        let a = Matrix4::new(
            1.0, 0.0, dt, 0.0, 0.0, 1.0, 0.0, dt, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
        );
        let b = Matrix4x2::new(0.0, 0.0, 0.0, 0.0, dt, 0.0, 0.0, dt);
        let q = Matrix4::from_diagonal(&Vector4::new(
            1.0,
            1.0,
            Self::VELOCITY_COST,
            Self::VELOCITY_COST,
        ));
        let r = Matrix2::identity() * Self::CONTROL_COST;
        (a, b, q, r)
    }

    /// The infinite-horizon LQR gain `K` (2 x 4) of the undiscounted problem, by Riccati
    /// iteration to convergence.
    pub fn lqr_gain() -> nalgebra::Matrix2x4<f64> {
        let (a, b, q, r) = Self::matrices();
        let mut p = q;
        let mut k = nalgebra::Matrix2x4::zeros();
        for _ in 0..10_000 {
            let btp = b.transpose() * p;
            k = (r + btp * b)
                .try_inverse()
                .expect("R + B'PB is positive definite")
                * btp
                * a;
            let next = q + a.transpose() * p * (a - b * k);
            let done = (next - p).abs().max() < 1e-12;
            p = next;
            if done {
                break;
            }
        }
        k
    }

    /// The LQR action for observation `s`.
    pub fn lqr_action(s: &[f32]) -> Vec<f32> {
        let k = Self::lqr_gain();
        let s = Vector4::from_iterator(s.iter().map(|&x| x as f64));
        (-k * s).iter().map(|&u| u as f32).collect()
    }
}

impl Default for PointMass {
    fn default() -> Self {
        Self::new()
    }
}

impl Env for PointMass {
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
            self.rng.random_range(-1.0..=1.0),
            self.rng.random_range(-1.0..=1.0),
            0.0,
            0.0,
        ];
        self.steps = 0;
        self.state.iter().map(|&x| x as f32).collect()
    }

    fn step(&mut self, action: &[f32]) -> Result<Step> {
        check_action(&self.action_space, action)?;
        let u: Vec<f64> = action
            .iter()
            .map(|&a| (a as f64).clamp(-Self::MAX_FORCE, Self::MAX_FORCE))
            .collect();
        let [px, py, vx, vy] = self.state;
        let reward = -(px * px
            + py * py
            + Self::VELOCITY_COST * (vx * vx + vy * vy)
            + Self::CONTROL_COST * (u[0] * u[0] + u[1] * u[1]));
        let dt = Self::DT;
        self.state = [px + dt * vx, py + dt * vy, vx + dt * u[0], vy + dt * u[1]];
        self.steps += 1;
        Ok(Step {
            observation: self.state.iter().map(|&x| x as f32).collect(),
            reward,
            terminated: false,
            truncated: self.steps >= Self::MAX_EPISODE_STEPS,
        })
    }
}
