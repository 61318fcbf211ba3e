//! `InvertedDoublePendulum-v5`: a cart on a rail balancing two poles, one on the other.

use std::sync::{Arc, OnceLock};

use mujoco_rs::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use rl_core::{BoxSpace, Env, Result, Step, env::check_action};

use super::simulation::{Simulation, compiled};

/// Our model of Gymnasium's `inverted_double_pendulum.xml`, written out: the same bodies,
/// geoms (masses and inertias from their volumes), joints (damping 0.05, the slider's limit
/// and margin), the tip site, gear, control range, timestep, integrator and (slightly
/// tilted) gravity.
pub const INVERTED_DOUBLE_PENDULUM_MJCF: &str = r#"<mujoco model="inverted-double-pendulum">
  <compiler inertiafromgeom="true" angle="degree"/>
  <option timestep="0.01" integrator="RK4" gravity="1e-5 0 -9.81"/>
  <worldbody>
    <!-- World geoms: drawn by Gymnasium, without mass or contacts in the dynamics. -->
    <geom name="floor" type="plane" size="40 40 40" pos="0 0 -3.0" contype="0"
          friction="1 0.1 0.1"/>
    <geom name="rail" type="capsule" size="0.02 1" pos="0 0 0" quat="0.707 0 0.707 0"
          contype="0" friction="1 0.1 0.1"/>
    <body name="cart" pos="0 0 0">
      <joint name="slider" type="slide" axis="1 0 0" pos="0 0 0" limited="true"
             range="-1 1" margin="0.01" damping="0.05"/>
      <geom name="cart" type="capsule" size="0.1 0.1" pos="0 0 0" quat="0.707 0 0.707 0"
            contype="0" friction="1 0.1 0.1"/>
      <body name="pole" pos="0 0 0">
        <joint name="hinge" type="hinge" axis="0 1 0" pos="0 0 0" damping="0.05"/>
        <geom name="cpole" type="capsule" fromto="0 0 0 0 0 0.6" size="0.045 0.3"
              contype="0" friction="1 0.1 0.1"/>
        <body name="pole2" pos="0 0 0.6">
          <joint name="hinge2" type="hinge" axis="0 1 0" pos="0 0 0" damping="0.05"/>
          <geom name="cpole2" type="capsule" fromto="0 0 0 0 0 0.6" size="0.045 0.3"
                contype="0" friction="1 0.1 0.1"/>
          <site name="tip" pos="0 0 0.6" size="0.01 0.01"/>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="slide" joint="slider" gear="500" ctrllimited="true" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
"#;

/// The compiled model, once per process.
fn model() -> Result<Arc<MjModel>> {
    static MODEL: OnceLock<std::result::Result<Arc<MjModel>, String>> = OnceLock::new();
    compiled(&MODEL, INVERTED_DOUBLE_PENDULUM_MJCF, "the double pendulum")
}

/// The terms of the last step's reward, as Gymnasium's `info` reports them.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DoublePendulumReward {
    /// 10 while the tip is above 1 m, else 0.
    pub reward_survive: f64,
    /// `-(0.01 x^2 + (y - 2)^2)` of the tip's position.
    pub distance_penalty: f64,
    /// `-(1e-3 w1^2 + 5e-3 w2^2)` of the hinges' angular velocities.
    pub velocity_penalty: f64,
}

/// Gymnasium's `InvertedDoublePendulum-v5`: observation `[cart x, sin and cos of both hinge
/// angles, the three velocities clipped to +-10, the cart's constraint force clipped to
/// +-10]` (9), one action (the cart's force command in [-1, 1], gear 500), five MuJoCo steps
/// of 0.01 s per env step, reward `10 - 0.01 x^2 - (y - 2)^2 - 1e-3 w1^2 - 5e-3 w2^2` of the
/// tip's position `(x, y)` (the 10 only while alive), terminated once the tip is at or below
/// 1 m, truncated after 1000 steps; reset: positions uniform within +-0.1, velocities
/// normal with std 0.1. The reset noise comes from this env's own generator: Gymnasium's
/// distribution, not numpy's draws.
///
/// ```
/// use rl_core::Env;
/// let mut env = rl_envs::gymnasium::InvertedDoublePendulum::new().unwrap();
/// assert_eq!(env.reset(Some(0)).len(), 9);
/// let step = env.step(&[0.0]).unwrap();
/// assert!(step.reward > 9.0 && !step.terminated);
/// ```
pub struct InvertedDoublePendulum {
    sim: Simulation,
    rng: ChaCha8Rng,
    steps: usize,
    last_reward: DoublePendulumReward,
    observation_space: BoxSpace,
    action_space: BoxSpace,
}

impl InvertedDoublePendulum {
    /// MuJoCo steps per env step.
    pub const FRAME_SKIP: usize = 5;
    /// Gymnasium's time limit.
    pub const MAX_EPISODE_STEPS: usize = 1000;
    /// The reset noise: half-width on positions, std on velocities.
    pub const RESET_NOISE_SCALE: f64 = 0.1;
    /// The reward for each step alive.
    pub const HEALTHY_REWARD: f64 = 10.0;

    /// The task upright at rest; call [`Env::reset`] before stepping.
    ///
    /// # Errors
    /// If MuJoCo cannot compile the model.
    pub fn new() -> Result<Self> {
        Ok(Self {
            sim: Simulation::new(model()?),
            rng: ChaCha8Rng::seed_from_u64(0),
            steps: 0,
            last_reward: DoublePendulumReward::default(),
            observation_space: BoxSpace::unbounded(9),
            action_space: BoxSpace::symmetric(1, 1.0),
        })
    }

    /// The compiled model.
    pub fn model(&self) -> &MjModel {
        self.sim.data.model()
    }

    /// Sets the state (positions, velocities, the solver's warm start and the time), as the
    /// fidelity tests replay Gymnasium's recorded states.
    ///
    /// # Errors
    /// If a slice has the wrong length.
    pub fn set_state(
        &mut self,
        qpos: &[f64],
        qvel: &[f64],
        warmstart: &[f64],
        time: f64,
    ) -> Result<()> {
        self.sim.set_state(qpos, qvel, warmstart, time)
    }

    /// The observation in full precision.
    pub fn observation_f64(&self) -> Vec<f64> {
        let (q, v) = (self.sim.data.qpos(), self.sim.data.qvel());
        let mut obs = vec![q[0], q[1].sin(), q[2].sin(), q[1].cos(), q[2].cos()];
        obs.extend(v.iter().map(|x| x.clamp(-10.0, 10.0)));
        obs.push(self.sim.data.qfrc_constraint()[0].clamp(-10.0, 10.0));
        obs
    }

    /// The terms of the last step's reward (Gymnasium's `info`).
    pub fn last_reward(&self) -> DoublePendulumReward {
        self.last_reward
    }

    /// The cart's position and the two hinge angles (rad).
    pub fn positions(&self) -> [f64; 3] {
        let q = self.sim.data.qpos();
        [q[0], q[1], q[2]]
    }
}

impl Env for InvertedDoublePendulum {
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
        let noise = Self::RESET_NOISE_SCALE;
        let qpos: Vec<f64> = (0..3)
            .map(|_| self.rng.random_range(-noise..=noise))
            .collect();
        let qvel: Vec<f64> = (0..3)
            .map(|_| noise * self.rng.sample::<f64, _>(StandardNormal))
            .collect();
        self.sim.reset_to(&qpos, &qvel).expect("the model's sizes");
        self.steps = 0;
        self.last_reward = DoublePendulumReward::default();
        self.observation_f64().iter().map(|&x| x as f32).collect()
    }

    fn step(&mut self, action: &[f32]) -> Result<Step> {
        check_action(&self.action_space, action)?;
        // MuJoCo clamps the control to its range, as in Gymnasium.
        self.sim.advance(&[f64::from(action[0])], Self::FRAME_SKIP);
        self.steps += 1;
        let [x, _, y] = self.sim.data.site_xpos()[0];
        let terminated = y <= 1.0;
        let (w1, w2) = (self.sim.data.qvel()[1], self.sim.data.qvel()[2]);
        self.last_reward = DoublePendulumReward {
            reward_survive: if terminated {
                0.0
            } else {
                Self::HEALTHY_REWARD
            },
            distance_penalty: -(0.01 * x * x + (y - 2.0).powi(2)),
            velocity_penalty: -(1e-3 * w1 * w1 + 5e-3 * w2 * w2),
        };
        let r = self.last_reward;
        Ok(Step {
            observation: self.observation_f64().iter().map(|&x| x as f32).collect(),
            reward: r.reward_survive + r.distance_penalty + r.velocity_penalty,
            terminated,
            truncated: self.steps >= Self::MAX_EPISODE_STEPS,
        })
    }
}
