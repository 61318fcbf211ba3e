//! Gymnasium's planar locomotion tasks (`Hopper-v5`, `Walker2d-v5`, `HalfCheetah-v5`,
//! `Swimmer-v5`): one env, [`Locomotion`], and per task a [`TaskSpec`] of figures, because
//! the four differ only in their model, frame skip, weights, health check and reset noise.

use std::sync::{Arc, OnceLock};

use mujoco_rs::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use rl_core::{BoxSpace, Env, Result, Step, env::check_action};

use super::simulation::{Simulation, compiled};
use super::task_spec::{TaskSpec, VelocityNoise};
use super::{half_cheetah, hopper, swimmer, walker2d};

/// Which of Gymnasium's locomotion tasks a [`Locomotion`] env is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LocomotionTask {
    /// `Hopper-v5`: a one-legged hopper, 11 observations, 3 actions.
    Hopper,
    /// `Walker2d-v5`: a planar biped, 17 observations, 6 actions.
    Walker2d,
    /// `HalfCheetah-v5`: a planar quadruped that cannot fall, 17 observations, 6 actions.
    HalfCheetah,
    /// `Swimmer-v5`: a three-link swimmer in a viscous fluid, 8 observations, 2 actions.
    Swimmer,
}

impl LocomotionTask {
    /// Every task, in the order of Gymnasium's docs.
    pub const ALL: [LocomotionTask; 4] = [
        LocomotionTask::Hopper,
        LocomotionTask::Walker2d,
        LocomotionTask::HalfCheetah,
        LocomotionTask::Swimmer,
    ];

    /// The task's figures.
    pub fn spec(self) -> &'static TaskSpec {
        match self {
            LocomotionTask::Hopper => &hopper::SPEC,
            LocomotionTask::Walker2d => &walker2d::SPEC,
            LocomotionTask::HalfCheetah => &half_cheetah::SPEC,
            LocomotionTask::Swimmer => &swimmer::SPEC,
        }
    }

    /// The env step's duration, the model's timestep times the frame skip (s).
    ///
    /// # Errors
    /// If MuJoCo cannot compile the model.
    pub fn dt(self) -> Result<f64> {
        Ok(self.model()?.opt().timestep * self.spec().frame_skip as f64)
    }

    /// The compiled model, once per process and task.
    fn model(self) -> Result<Arc<MjModel>> {
        type Cell = OnceLock<std::result::Result<Arc<MjModel>, String>>;
        static MODELS: [Cell; 4] = [const { OnceLock::new() }; 4];
        let spec = self.spec();
        compiled(&MODELS[self as usize], spec.mjcf, spec.gymnasium_id)
    }
}

/// What Gymnasium's `step` returns in `info`, for the last step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LocomotionInfo {
    /// The torso's x after the step.
    pub x_position: f64,
    /// The torso's y after the step (Swimmer).
    pub y_position: f64,
    /// `qpos[1]` less its rest value (Hopper, Walker2d).
    pub z_distance_from_origin: f64,
    /// The distance in the plane from the rest position (Swimmer).
    pub distance_from_origin: f64,
    /// `(x after - x before) / dt`.
    pub x_velocity: f64,
    /// `(y after - y before) / dt` (Swimmer).
    pub y_velocity: f64,
    /// `forward_reward_weight * x_velocity`.
    pub reward_forward: f64,
    /// `-ctrl_cost_weight * |action|^2`.
    pub reward_ctrl: f64,
    /// The healthy reward when healthy, else 0 (Hopper, Walker2d).
    pub reward_survive: f64,
}

/// Gymnasium's planar locomotion tasks, one [`LocomotionTask`] each: observation
/// `qpos[excluded..]` then `qvel` (clipped to +-10 for Hopper and Walker2d), actions in
/// [-1, 1] per motor, reward `forward_weight * x_velocity + healthy_reward * healthy -
/// ctrl_weight * |action|^2`, terminated when a legged task leaves its healthy ranges,
/// truncated after 1000 steps; reset: the rest pose plus uniform position noise and
/// uniform or normal velocity noise. The noise comes from this env's own generator:
/// Gymnasium's distribution, not numpy's draws.
///
/// As in Gymnasium, the control cost is of the action given (MuJoCo clamps the control
/// itself); [`with_action_clipping`](Self::with_action_clipping) clips the action to its box
/// first, as Stable-Baselines3 does with every policy sample before `env.step`.
///
/// ```
/// use rl_core::Env;
/// use rl_envs::gymnasium::{Locomotion, LocomotionTask};
/// let mut env = Locomotion::new(LocomotionTask::Hopper).unwrap();
/// assert_eq!(env.reset(Some(0)).len(), 11);
/// let step = env.step(&[0.0; 3]).unwrap();
/// assert!(!step.terminated && step.reward > 0.9);
/// assert_eq!(env.info()[0], ("x_position", env.last_info().x_position));
/// ```
pub struct Locomotion {
    task: LocomotionTask,
    spec: &'static TaskSpec,
    sim: Simulation,
    rng: ChaCha8Rng,
    steps: usize,
    clip_actions: bool,
    noise_multiplier: f64,
    push: Option<(usize, f64)>,
    total_mass: f64,
    dt: f64,
    rest_qpos: Vec<f64>,
    last_info: LocomotionInfo,
    observation_space: BoxSpace,
    action_space: BoxSpace,
}

impl Locomotion {
    /// Gymnasium's time limit.
    pub const MAX_EPISODE_STEPS: usize = 1000;

    /// `task` at its rest pose; call [`Env::reset`] before stepping.
    ///
    /// # Errors
    /// If MuJoCo cannot compile the model.
    pub fn new(task: LocomotionTask) -> Result<Self> {
        let model = task.model()?;
        let spec = task.spec();
        let (nq, nv, nu) = (model.ffi().nq, model.ffi().nv, model.ffi().nu);
        let dt = task.dt()?;
        let rest_qpos = model.qpos0().to_vec();
        let total_mass = model.body_mass().iter().sum();
        let obs_dim = nq as usize - spec.excluded_positions + nv as usize;
        Ok(Self {
            task,
            spec,
            sim: Simulation::new(model),
            rng: ChaCha8Rng::seed_from_u64(0),
            steps: 0,
            clip_actions: false,
            noise_multiplier: 1.0,
            push: None,
            total_mass,
            dt,
            rest_qpos,
            last_info: LocomotionInfo::default(),
            observation_space: BoxSpace::unbounded(obs_dim),
            action_space: BoxSpace::symmetric(nu as usize, 1.0),
        })
    }

    /// Clips each action to [-1, 1] before the step (and its control cost).
    pub fn with_action_clipping(mut self, clip: bool) -> Self {
        self.clip_actions = clip;
        self
    }

    /// Multiplies the reset noise (1: Gymnasium's), for robustness sweeps.
    ///
    /// # Errors
    /// If `multiplier` is negative or not finite.
    pub fn with_reset_noise_multiplier(mut self, multiplier: f64) -> Result<Self> {
        if !(multiplier.is_finite() && multiplier >= 0.0) {
            return Err(rl_core::RlError::InvalidConfig(format!(
                "the reset noise scale must be a non-negative number, not {multiplier}"
            )));
        }
        self.noise_multiplier = multiplier;
        Ok(self)
    }

    /// Pushes the whole robot along +x before env step `step` of every episode: its x
    /// velocity changes by `impulse` (N s) over its total mass.
    ///
    /// # Errors
    /// If `impulse` is not finite.
    pub fn with_push(mut self, step: usize, impulse: f64) -> Result<Self> {
        if !impulse.is_finite() {
            return Err(rl_core::RlError::InvalidConfig(format!(
                "the push impulse must be a number, not {impulse}"
            )));
        }
        self.push = Some((step, impulse));
        Ok(self)
    }

    /// The robot's mass (kg).
    pub fn total_mass(&self) -> f64 {
        self.total_mass
    }

    /// Which task this is.
    pub fn task(&self) -> LocomotionTask {
        self.task
    }

    /// The compiled model.
    pub fn model(&self) -> &MjModel {
        self.sim.data.model()
    }

    /// The simulation's state (body positions for drawing).
    pub fn data(&self) -> &MjData<Arc<MjModel>> {
        &self.sim.data
    }

    /// Every capsule's two end points in the world (m), for stick figures.
    pub fn capsules(&self) -> Vec<[[f64; 3]; 2]> {
        let (model, data) = (self.model(), &self.sim.data);
        (0..model.ffi().ngeom as usize)
            .filter(|&g| model.geom_type()[g] == MjtGeomBase::mjGEOM_CAPSULE)
            .map(|g| {
                let (c, m) = (data.geom_xpos()[g], data.geom_xmat()[g]);
                let half = model.geom_size()[g][1];
                // The capsule's axis is its frame's z: xmat's (row-major) third column.
                let end = |s: f64| std::array::from_fn(|i| c[i] + s * half * m[3 * i + 2]);
                [end(1.0), end(-1.0)]
            })
            .collect()
    }

    /// The env step's duration, `timestep * frame_skip` (s).
    pub fn dt(&self) -> f64 {
        self.dt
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
        self.observed().collect()
    }

    /// The observation's values: `qpos` without the excluded positions, then `qvel`
    /// (clipped where the task clips it).
    fn observed(&self) -> impl Iterator<Item = f64> + '_ {
        let (q, v) = (self.sim.data.qpos(), self.sim.data.qvel());
        let clip = self.spec.velocity_clip.unwrap_or(f64::INFINITY);
        q[self.spec.excluded_positions..]
            .iter()
            .copied()
            .chain(v.iter().map(move |x| x.clamp(-clip, clip)))
    }

    /// The observation the policy sees, built once per step without an `f64` copy.
    fn observation(&self) -> Vec<f32> {
        self.observed().map(|x| x as f32).collect()
    }

    /// Whether the legged tasks' health check holds now (always for the others).
    pub fn is_healthy(&self) -> bool {
        let (q, v) = (self.sim.data.qpos(), self.sim.data.qvel());
        self.spec.healthy.is_none_or(|h| h.holds(q, v))
    }

    /// The last step's `info`.
    pub fn last_info(&self) -> LocomotionInfo {
        self.last_info
    }

    /// The last step's `info` under Gymnasium's keys, in its order, only those the task has.
    pub fn info(&self) -> Vec<(&'static str, f64)> {
        let i = &self.last_info;
        match self.task {
            LocomotionTask::Hopper | LocomotionTask::Walker2d => vec![
                ("x_position", i.x_position),
                ("z_distance_from_origin", i.z_distance_from_origin),
                ("x_velocity", i.x_velocity),
                ("reward_forward", i.reward_forward),
                ("reward_ctrl", i.reward_ctrl),
                ("reward_survive", i.reward_survive),
            ],
            LocomotionTask::HalfCheetah => vec![
                ("x_position", i.x_position),
                ("x_velocity", i.x_velocity),
                ("reward_forward", i.reward_forward),
                ("reward_ctrl", i.reward_ctrl),
            ],
            LocomotionTask::Swimmer => vec![
                ("x_position", i.x_position),
                ("y_position", i.y_position),
                ("distance_from_origin", i.distance_from_origin),
                ("x_velocity", i.x_velocity),
                ("y_velocity", i.y_velocity),
                ("reward_forward", i.reward_forward),
                ("reward_ctrl", i.reward_ctrl),
            ],
        }
    }

    /// The torso's x and y (y only moves for the swimmer).
    fn planar_position(&self) -> [f64; 2] {
        let q = self.sim.data.qpos();
        if self.task == LocomotionTask::Swimmer {
            [q[0], q[1]]
        } else {
            [q[0], 0.0]
        }
    }
}

impl Env for Locomotion {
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
        let noise = self.spec.reset_noise_scale * self.noise_multiplier;
        let qpos: Vec<f64> = self
            .rest_qpos
            .iter()
            .map(|q| q + self.rng.random_range(-noise..=noise))
            .collect();
        let nv = self.sim.data.qvel().len();
        let qvel: Vec<f64> = (0..nv)
            .map(|_| match self.spec.velocity_noise {
                VelocityNoise::Uniform => self.rng.random_range(-noise..=noise),
                VelocityNoise::Normal => noise * self.rng.sample::<f64, _>(StandardNormal),
            })
            .collect();
        self.sim.reset_to(&qpos, &qvel).expect("the model's sizes");
        self.steps = 0;
        self.last_info = LocomotionInfo::default();
        self.observation()
    }

    fn step(&mut self, action: &[f32]) -> Result<Step> {
        check_action(&self.action_space, action)?;
        let action: Vec<f64> = action
            .iter()
            .map(|&a| {
                let a = f64::from(a);
                if self.clip_actions {
                    a.clamp(-1.0, 1.0)
                } else {
                    a
                }
            })
            .collect();
        if let Some((step, impulse)) = self.push
            && step == self.steps
        {
            // The planar root's x slide carries the whole robot.
            self.sim.data.qvel_mut()[0] += impulse / self.total_mass;
        }
        let before = self.planar_position();
        // MuJoCo clamps the control to its range, as in Gymnasium.
        self.sim.advance(&action, self.spec.frame_skip);
        self.steps += 1;
        let after = self.planar_position();
        let spec = self.spec;
        let x_velocity = (after[0] - before[0]) / self.dt;
        let healthy = self.is_healthy();
        let ctrl_cost = spec.ctrl_cost_weight * action.iter().map(|a| a * a).sum::<f64>();
        let q1 = self.sim.data.qpos()[1];
        self.last_info = LocomotionInfo {
            x_position: after[0],
            y_position: after[1],
            z_distance_from_origin: q1 - self.rest_qpos[1],
            distance_from_origin: (after[0] - self.rest_qpos[0])
                .hypot(after[1] - self.rest_qpos[1]),
            x_velocity,
            y_velocity: (after[1] - before[1]) / self.dt,
            reward_forward: spec.forward_reward_weight * x_velocity,
            reward_ctrl: -ctrl_cost,
            reward_survive: spec
                .healthy
                .map_or(0.0, |h| if healthy { h.healthy_reward } else { 0.0 }),
        };
        let i = &self.last_info;
        Ok(Step {
            observation: self.observation(),
            reward: i.reward_forward + i.reward_survive + i.reward_ctrl,
            terminated: !healthy,
            truncated: self.steps >= Self::MAX_EPISODE_STEPS,
        })
    }
}
