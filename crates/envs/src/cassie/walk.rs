//! `cassie-walk`: the planar Cassie walks forward at a commanded speed, in torque space: the
//! study's future work, set up as the walking literature does it.
//!
//! The robot, its 200 Hz torque interface, the out-of-plane servo, the reset and the fall
//! test are `cassie-stand`'s in torque space ([`CassieStand`]); this task adds what walking
//! needs on top: a command, a clock, a reward composed of periodic terms, 10 s episodes and
//! gait counters. Choices and sources (docs/cassie.md, "cassie-walk"):
//!
//! - **Command**: a forward speed drawn per episode, uniform in [`COMMAND_RANGE`], in the
//!   observation (Xie et al. 2018, "Feedback control for Cassie with deep reinforcement
//!   learning", condition their policy on the commanded speed).
//! - **Clock**: `sin` and `cos` of the gait phase of a [`GAIT_PERIOD_STEPS`] cycle (0.8 s) in
//!   the observation, and a fixed contact schedule on it: the left foot swings in phases
//!   0.05-0.45, the right in 0.55-0.95, both stand in between (Siekmann et al. 2021,
//!   "Sim-to-real learning of all common bipedal gaits via periodic reward composition": a
//!   walking gait as swing ratio ~0.4 per foot with two short double-support phases).
//! - **Reward** (each term in [0, 1], weights summing to 1):
//!   `0.3 exp(-10 (v - v_cmd)^2)` speed tracking (pelvis forward velocity `v`),
//!   `0.1 exp(-20 pitch^2)` upright pelvis, `0.1 exp(-50 (h - h_stand)^2)` pelvis height,
//!   per foot `0.2 exp(-F / 100 N)` while it should swing (no ground force) or
//!   `0.2 exp(-|v_foot|^2 / 0.05)` while it should stand (no slip), Siekmann et al.'s
//!   periodic force/velocity composition; and `0.1 exp(-sum(a^2) / 6)` effort.
//! - **Termination** when the pelvis falls below 0.5 m, as in the study; **truncation** after
//!   [`WALK_EPISODE_STEPS`] (10 s).
//! - **Observation** (20): `cassie-stand`'s 18 values without the pelvis's x position (it
//!   grows without bound while walking; Gymnasium's walkers leave it out likewise), then the
//!   clock's `sin` and `cos`, then the command.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rl_core::{BoxSpace, Env, Result, RlError, Step};

use super::{CassieActionSpace, CassieStand, StandingCassie};

/// Control steps per episode: 10 s at 200 Hz.
pub const WALK_EPISODE_STEPS: usize = 2000;
/// Control steps of one gait cycle (0.8 s): the clock's period.
pub const GAIT_PERIOD_STEPS: usize = 160;
/// The forward speeds (m/s) commands are drawn from, uniformly, one per episode.
pub const COMMAND_RANGE: (f64, f64) = (0.3, 1.0);
/// A foot touches down when its ground force rises above this (N) ...
pub const TOUCHDOWN_FORCE: f64 = 30.0;
/// ... at least this many control steps (50 ms) after it lifted off (its force fell below
/// [`LIFTOFF_FORCE`]; the steps between count however the force varies below
/// [`TOUCHDOWN_FORCE`]): a step, not a shuffle's chatter.
pub const MIN_AIR_STEPS: usize = 10;
/// A foot lifts off when its ground force falls below this (N).
pub const LIFTOFF_FORCE: f64 = 5.0;

/// Whether a foot should be swinging at gait phase `phase` in [0, 1) (left foot: `side` 0).
///
/// ```
/// use rl_envs::cassie::walk::swinging;
/// assert!(swinging(0, 0.2) && !swinging(1, 0.2));
/// assert!(!swinging(0, 0.5) && !swinging(1, 0.5)); // double support
/// assert!(swinging(1, 0.7) && !swinging(0, 0.7));
/// ```
pub fn swinging(side: usize, phase: f64) -> bool {
    let start = 0.05 + 0.5 * side as f64;
    (start..start + 0.4).contains(&phase)
}

/// Counts one foot's touchdowns.
#[derive(Clone, Copy, Debug, Default)]
struct FootTracker {
    in_the_air: bool,
    air_steps: usize,
    touchdowns: usize,
}

impl FootTracker {
    fn observe(&mut self, force: f64) {
        if self.in_the_air {
            self.air_steps += 1;
            if force > TOUCHDOWN_FORCE {
                if self.air_steps >= MIN_AIR_STEPS {
                    self.touchdowns += 1;
                }
                self.in_the_air = false;
            }
        } else if force < LIFTOFF_FORCE {
            self.in_the_air = true;
            self.air_steps = 0;
        }
    }
}

/// The planar Cassie walking task (see the module documentation for its design and sources).
///
/// ```no_run
/// use rl_core::Env;
/// let mut env = rl_envs::cassie::CassieWalk::new()?;
/// env.set_command(Some(0.5))?; // walk at 0.5 m/s in every episode
/// let obs = env.reset(Some(0));
/// assert_eq!(obs.len(), 20);
/// let step = env.step(&[0.0; 6])?;
/// # Ok::<(), rl_core::RlError>(())
/// ```
pub struct CassieWalk {
    body: CassieStand,
    command: f64,
    fixed_command: Option<f64>,
    steps: usize,
    start_x: f64,
    feet: [FootTracker; 2],
    rng: ChaCha8Rng,
    observation_space: BoxSpace,
}

impl CassieWalk {
    /// The task on the built-in planar model.
    ///
    /// # Errors
    /// If the model does not compile (a bug).
    pub fn new() -> Result<Self> {
        Self::on(&StandingCassie::builtin()?)
    }

    /// The task on a planar Cassie model with its standing pose (the reset's).
    ///
    /// # Errors
    /// Only if the model lost a name since (it cannot).
    pub fn on(cassie: &StandingCassie) -> Result<Self> {
        let body = cassie.env(CassieActionSpace::Torque)?;
        Ok(Self {
            command: 0.5 * (COMMAND_RANGE.0 + COMMAND_RANGE.1),
            fixed_command: None,
            steps: 0,
            start_x: body.qpos()[0],
            feet: [FootTracker::default(); 2],
            rng: ChaCha8Rng::seed_from_u64(0),
            observation_space: BoxSpace::unbounded(20),
            body,
        })
    }

    /// Walk at `speed` m/s in every episode instead of a command drawn from
    /// [`COMMAND_RANGE`] (`None`, the default): for evaluating at given speeds.
    ///
    /// # Errors
    /// If `speed` is not a finite number between -3 and 3 m/s.
    pub fn set_command(&mut self, speed: Option<f64>) -> Result<()> {
        if let Some(v) = speed
            && !(v.is_finite() && v.abs() <= 3.0)
        {
            return Err(RlError::InvalidConfig(format!(
                "the commanded speed must be a number of m/s within +-3, not {v}"
            )));
        }
        self.fixed_command = speed;
        Ok(())
    }

    /// This episode's commanded forward speed (m/s).
    pub fn command(&self) -> f64 {
        self.command
    }

    /// The gait phase in [0, 1) of the coming control step.
    pub fn phase(&self) -> f64 {
        (self.steps % GAIT_PERIOD_STEPS) as f64 / GAIT_PERIOD_STEPS as f64
    }

    /// The pelvis's forward velocity now (m/s).
    pub fn forward_speed(&self) -> f64 {
        self.body.qvel()[0]
    }

    /// How far the pelvis has come since the reset (m, along +x).
    pub fn distance(&self) -> f64 {
        self.body.qpos()[0] - self.start_x
    }

    /// Touchdowns of the left and the right foot since the reset (a landing after at least
    /// [`MIN_AIR_STEPS`] in the air).
    pub fn touchdowns(&self) -> [usize; 2] {
        self.feet.map(|f| f.touchdowns)
    }

    /// The robot underneath: pelvis height, skeleton, feet (see [`CassieStand`]).
    pub fn body(&self) -> &CassieStand {
        &self.body
    }

    /// This task's observation from the body's (`cassie-stand`'s, of the same state).
    fn observation(&self, mut obs: Vec<f32>) -> Vec<f32> {
        obs.remove(0); // the pelvis's x position
        let angle = std::f64::consts::TAU * self.phase();
        obs.extend([angle.sin() as f32, angle.cos() as f32, self.command as f32]);
        obs
    }

    /// The reward of the step just taken with (clipped) `action` at gait phase `phase`, the
    /// feet's ground forces now being `forces`.
    fn reward(&self, action: &[f32], phase: f64, forces: [f64; 2]) -> f64 {
        let (q, v) = (self.body.qpos(), self.body.qvel());
        let speed = (-10.0 * (v[0] - self.command).powi(2)).exp();
        let upright = (-20.0 * q[2].powi(2)).exp();
        let height = (-50.0 * (q[1] - self.body.target_height()).powi(2)).exp();
        let velocities = self.body.foot_velocities();
        let feet: f64 = (0..2)
            .map(|side| {
                if swinging(side, phase) {
                    (-forces[side] / 100.0).exp()
                } else {
                    let [vx, vz] = velocities[side];
                    (-(vx * vx + vz * vz) / 0.05).exp()
                }
            })
            .sum();
        let effort = action.iter().map(|&a| (a as f64).powi(2)).sum::<f64>() / 6.0;
        0.3 * speed + 0.1 * upright + 0.1 * height + 0.2 * feet + 0.1 * (-effort).exp()
    }
}

impl Env for CassieWalk {
    fn observation_space(&self) -> &BoxSpace {
        &self.observation_space
    }

    fn action_space(&self) -> &BoxSpace {
        self.body.action_space()
    }

    fn max_episode_steps(&self) -> usize {
        WALK_EPISODE_STEPS
    }

    fn reset(&mut self, seed: Option<u64>) -> Vec<f32> {
        let body_observation = self.body.reset(seed);
        if let Some(seed) = seed {
            // Its own stream, so the body's reset noise is the same as cassie-stand's.
            self.rng = ChaCha8Rng::seed_from_u64(seed ^ 0x7761_6c6b);
        }
        let (low, high) = COMMAND_RANGE;
        self.command = match self.fixed_command {
            Some(v) => v,
            None => self.rng.random_range(low..=high),
        };
        self.steps = 0;
        self.start_x = self.body.qpos()[0];
        self.feet = [FootTracker::default(); 2];
        self.observation(body_observation)
    }

    fn step(&mut self, action: &[f32]) -> Result<Step> {
        let phase = self.phase();
        let inner = self.body.step(action)?;
        let clipped = self.body.action_space().clip(action);
        let forces = self.body.foot_contact_forces();
        for (tracker, &force) in self.feet.iter_mut().zip(&forces) {
            tracker.observe(force);
        }
        self.steps += 1;
        let reward = self.reward(&clipped, phase, forces);
        Ok(Step {
            observation: self.observation(inner.observation),
            reward,
            terminated: inner.terminated,
            truncated: !inner.terminated && self.steps >= WALK_EPISODE_STEPS,
        })
    }
}
