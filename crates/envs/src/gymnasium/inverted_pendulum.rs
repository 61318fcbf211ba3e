//! `InvertedPendulum-v5`: a cart on a rail balancing a pole.

use std::sync::{Arc, OnceLock};

use mujoco_rs::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rl_core::{BoxSpace, Env, Result, Step, env::check_action};

use super::simulation::{Simulation, compiled};

/// Our model of Gymnasium's `inverted_pendulum.xml`, written out: the same bodies, geoms
/// (so the same masses and inertias from their volumes at MuJoCo's default density), joints,
/// damping, limits, gear, control range, timestep and integrator.
pub const INVERTED_PENDULUM_MJCF: &str = r#"<mujoco model="inverted-pendulum">
  <compiler inertiafromgeom="true" angle="degree"/>
  <option timestep="0.02" integrator="RK4" gravity="0 0 -9.81"/>
  <worldbody>
    <!-- The rail is fixed to the world: it has no mass in the dynamics. -->
    <geom name="rail" type="capsule" size="0.02 1" pos="0 0 0" quat="0.707 0 0.707 0"
          contype="0" friction="1 0.1 0.1"/>
    <body name="cart" pos="0 0 0">
      <joint name="slider" type="slide" axis="1 0 0" pos="0 0 0" limited="true" range="-1 1"
             damping="1" armature="0"/>
      <geom name="cart" type="capsule" size="0.1 0.1" pos="0 0 0" quat="0.707 0 0.707 0"
            contype="0" friction="1 0.1 0.1"/>
      <body name="pole" pos="0 0 0">
        <joint name="hinge" type="hinge" axis="0 1 0" pos="0 0 0" limited="true"
               range="-90 90" damping="1" armature="0"/>
        <geom name="cpole" type="capsule" fromto="0 0 0 0.001 0 0.6" size="0.049 0.3"
              contype="0" friction="1 0.1 0.1"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="slide" joint="slider" gear="100" ctrllimited="true" ctrlrange="-3 3"/>
  </actuator>
</mujoco>
"#;

/// The compiled model, once per process.
fn model() -> Result<Arc<MjModel>> {
    static MODEL: OnceLock<std::result::Result<Arc<MjModel>, String>> = OnceLock::new();
    compiled(&MODEL, INVERTED_PENDULUM_MJCF, "the inverted pendulum")
}

/// Gymnasium's `InvertedPendulum-v5`: observation `[cart x, pole angle, their velocities]`,
/// one action (the cart's force command in [-3, 3], gear 100), two MuJoCo steps of 0.02 s
/// per env step, reward 1 for every step that does not end the episode, terminated when
/// the pole leans more than 0.2 rad or the state is not finite, truncated after 1000 steps;
/// reset: position and velocity uniform within +-0.01 of zero. The reset noise comes from
/// this env's own generator (seeded by `reset(Some(seed))`), not numpy's: the distribution is
/// Gymnasium's, the draws are not.
///
/// ```
/// use rl_core::Env;
/// let mut env = rl_envs::gymnasium::InvertedPendulum::new().unwrap();
/// let obs = env.reset(Some(0));
/// assert!(obs.iter().all(|x| x.abs() <= 0.01));
/// let step = env.step(&[0.0]).unwrap();
/// assert_eq!((step.reward, step.terminated), (1.0, false));
/// ```
pub struct InvertedPendulum {
    sim: Simulation,
    rng: ChaCha8Rng,
    steps: usize,
    observation_space: BoxSpace,
    action_space: BoxSpace,
}

impl InvertedPendulum {
    /// MuJoCo steps per env step.
    pub const FRAME_SKIP: usize = 2;
    /// Gymnasium's time limit.
    pub const MAX_EPISODE_STEPS: usize = 1000;
    /// Half-width of the uniform reset noise on every position and velocity.
    pub const RESET_NOISE_SCALE: f64 = 0.01;
    /// The pole angle (rad) past which the episode ends.
    pub const MAX_ANGLE: f64 = 0.2;

    /// The task at rest at the origin; call [`Env::reset`] before stepping.
    ///
    /// # Errors
    /// If MuJoCo cannot compile the model.
    pub fn new() -> Result<Self> {
        let model = model()?;
        Ok(Self {
            sim: Simulation::new(model),
            rng: ChaCha8Rng::seed_from_u64(0),
            steps: 0,
            observation_space: BoxSpace::unbounded(4),
            action_space: BoxSpace::symmetric(1, 3.0),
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

    /// The observation in full precision: positions, then velocities.
    pub fn observation_f64(&self) -> Vec<f64> {
        self.sim
            .data
            .qpos()
            .iter()
            .chain(self.sim.data.qvel())
            .copied()
            .collect()
    }

    /// The cart's position and the pole's angle (rad, 0 upright).
    pub fn positions(&self) -> [f64; 2] {
        [self.sim.data.qpos()[0], self.sim.data.qpos()[1]]
    }
}

impl Env for InvertedPendulum {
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
        let mut draw = || self.rng.random_range(-noise..=noise);
        let qpos = [draw(), draw()];
        let qvel = [draw(), draw()];
        self.sim.reset_to(&qpos, &qvel).expect("the model's sizes");
        self.steps = 0;
        self.observation_f64().iter().map(|&x| x as f32).collect()
    }

    fn step(&mut self, action: &[f32]) -> Result<Step> {
        check_action(&self.action_space, action)?;
        // MuJoCo clamps the control to its range, as in Gymnasium.
        self.sim.advance(&[f64::from(action[0])], Self::FRAME_SKIP);
        self.steps += 1;
        let observation = self.observation_f64();
        let terminated =
            !observation.iter().all(|x| x.is_finite()) || observation[1].abs() > Self::MAX_ANGLE;
        Ok(Step {
            observation: observation.iter().map(|&x| x as f32).collect(),
            reward: if terminated { 0.0 } else { 1.0 },
            terminated,
            truncated: self.steps >= Self::MAX_EPISODE_STEPS,
        })
    }
}
