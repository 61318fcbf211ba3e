//! `cassie-stand`: the study's standing task on the planar Cassie.
//!
//! This file holds the env itself (state, step, observation, reward); its parts live beside
//! it: `standing_cassie` (a model plus its standing pose), `stance` (how that pose is found),
//! `rig` (the test rig that holds the pelvis), `scripted` (the scripted standing controllers),
//! `random_pushes` (the pushes drawn per episode for training under pushes), `feet` (what the
//! feet do: their velocities and contact forces), `support` (the capture point and its margin
//! inside the feet's support, which the reward may pay for).

mod feet;
mod random_pushes;
mod rig;
mod scripted;
mod stance;
mod standing_cassie;
mod support;

pub use random_pushes::RandomPushes;
use rig::PelvisHold;
pub use scripted::{PITCH_FEEDBACK, STANDING_PD};
use stance::HOME_QPOS;
pub use standing_cassie::StandingCassie;

use std::sync::Arc;

use mujoco_rs::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rl_core::{BoxSpace, Env, Result, RlError, Step, env::check_action};

use super::model::MOTORS;
use super::operational_space::{
    ControllerIndices, OPERATIONAL_SPACE_SCALE, OperationalSpaceController, OperationalSpaceGains,
};
use super::planarize::PELVIS_NAMES;

/// Physics steps per control step: 0.5 ms physics, 200 Hz control.
pub const SUBSTEPS: usize = 10;

/// Nanoseconds every `CassieStand` in the process has spent in its physics substeps.
static PHYSICS_NANOS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// Seconds all `CassieStand` envs of this process (on every thread) have spent stepping the
/// physics: the `SUBSTEPS` `mj_step`s of each control step with their joint servo. A profiling
/// clock: a run's wall time minus this, per thread, is what the policy, the env's own
/// bookkeeping and the algorithm cost on top of the simulation (two clock reads per control
/// step, about 0.03% of it).
///
/// ```no_run
/// let before = rl_envs::cassie::physics_seconds();
/// // ... train ...
/// let physics = rl_envs::cassie::physics_seconds() - before;
/// ```
pub fn physics_seconds() -> f64 {
    PHYSICS_NANOS.load(std::sync::atomic::Ordering::Relaxed) as f64 * 1e-9
}
/// Control steps per episode (5 s), then truncated.
pub const MAX_EPISODE_STEPS: usize = 1000;
/// Below this pelvis height the robot has fallen: terminated.
pub const FALL_HEIGHT: f64 = 0.5;
/// Pelvis height of Cassie's nominal standing posture (Agility Robotics' figure, as in the
/// reference model's standing keyframe): the standing pose is chosen at this height.
pub const STANDING_HEIGHT: f64 = 0.965;
/// Joint-angle noise of a reset (uniform, radians, on every actuated joint).
pub const RESET_NOISE: f64 = 0.001;
/// The study's weight of the squared height error in the reward (the task's default; see
/// [`CassieStand::set_height_weight`]).
pub const STUDY_HEIGHT_WEIGHT: f64 = 5.0;
/// The study's weight of the squared action (the effort term) in the reward (the task's
/// default; see [`CassieStand::set_effort_weight`]).
pub const STUDY_EFFORT_WEIGHT: f64 = 0.01;
/// The study's weight of each foot's squared horizontal offset from the pelvis's centre of
/// mass in the reward (the task's default; see [`CassieStand::set_foot_weight`]).
pub const STUDY_FOOT_WEIGHT: f64 = 2.0;
/// The support margin the reward's support term pays for at most, and charges for at most
/// below zero, unless set otherwise (m; see [`CassieStand::set_support_margin_cap`]). A push
/// of 10 N s moves the capture point of the 33 kg robot by about 0.09 m (`J / (m omega)`);
/// feet side by side (a foot's heel-to-toe, 0.17 m) leave at most 0.085 m either way. Most
/// push-trained stances that take 10 N s both ways stand with margins of 0.18-0.37 m (the
/// ankles cannot move the centre of pressure all the way to a toe or heel; one takes
/// 12 / 10 N s at 0.13 m), and with a cap of 0.15 m one seed's margin stayed at 0.18 m and
/// fell from 10 N s forwards: at 0.25 m the term pays for a stagger of about 0.35 m between
/// the feet and not for wider splits.
pub const SUPPORT_MARGIN_CAP: f64 = 0.25;

/// The joint PD gains of the scripted standing controller and of the hip roll/yaw servo,
/// in the order of [`MOTORS`] (hip roll, hip yaw, hip pitch, knee, foot): stiffness (N m/rad).
pub const PD_KP: [f64; 5] = [400.0, 400.0, 2500.0, 2500.0, 800.0];
/// Damping (N m s/rad), same order.
pub const PD_KD: [f64; 5] = [20.0, 20.0, 25.0, 25.0, 20.0];

/// A horizontal shove on the pelvis, for robustness tests: `impulse` newton-seconds along +x
/// (the robot's forward direction; negative pushes it backwards), spread evenly over the
/// physics steps of control step `at_step` (counting from 0 after a reset), i.e. a force of
/// `impulse / 5 ms` for 5 ms.
///
/// ```
/// let push = rl_envs::cassie::Push { at_step: 200, impulse: 5.0 };
/// assert_eq!(push.force(0.005), 1000.0);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Push {
    /// The control step during which the force acts.
    pub at_step: usize,
    /// N s, along +x.
    pub impulse: f64,
}

impl Push {
    /// The force (N) that gives the impulse over `duration` seconds.
    pub fn force(&self, duration: f64) -> f64 {
        self.impulse / duration
    }
}

/// Which actions the policy emits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CassieActionSpace {
    /// 6 values in [-1, 1]: hip-pitch, knee and foot motor of the left leg, then the right,
    /// scaled to their control ranges (joint torque = gear x ctrl). The out-of-plane hip roll
    /// and yaw are held at zero by a stiff PD servo at 2 kHz.
    Torque,
    /// 7 values in [-1, 1]: commanded x and z accelerations of the left foot, the right foot
    /// and the centre of mass, and the pelvis pitch acceleration, scaled by
    /// [`OPERATIONAL_SPACE_SCALE`] and turned into the six motor torques by the
    /// [`OperationalSpaceController`] (see its module for the control law). Hip roll and yaw
    /// as in [`Torque`](Self::Torque).
    OperationalSpace,
}

impl CassieActionSpace {
    /// Number of action values.
    pub fn dim(self) -> usize {
        match self {
            Self::Torque => 6,
            Self::OperationalSpace => 7,
        }
    }
}

/// Indices into the model for one actuated joint.
#[derive(Clone, Copy, Debug)]
struct Motor {
    actuator: usize,
    qpos: usize,
    dof: usize,
    gear: f64,
    limit: f64,
    gain: usize,
}

/// The planar Cassie standing task of the study (section 3).
///
/// - **Control**: 200 Hz; each step holds the action for 10 physics steps of 0.5 ms.
/// - **Observation** (18): pelvis x, z, pitch (`qpos[0..3]`) and their velocities; for the
///   left then the right foot: the foot-mid site's x and z minus the pelvis position (world
///   frame), the foot pitch (angle of the heel-to-toe vector in the x-z plane, minus the
///   pelvis pitch), and the time derivatives of those three (site velocity minus pelvis
///   velocity; foot angular velocity about y minus the pelvis pitch rate).
/// - **Reward**: `1 - 5 (h_target - h)^2 - 2 x_left^2 - 2 x_right^2 - 0.01 sum(a^2)`, with
///   `h` the pelvis height, `h_target` the standing pose's pelvis height
///   ([`CassieStand::target_height`]) and `x_left`, `x_right` the feet's horizontal offsets
///   from the pelvis's centre of mass. The height weight 5 ([`STUDY_HEIGHT_WEIGHT`]) can be
///   raised ([`CassieStand::set_height_weight`]): at 5 a stance 5 cm too tall loses only
///   0.0125 per step; the foot weight 2 and the effort weight 0.01 are set by
///   [`CassieStand::set_foot_weight`] and [`CassieStand::set_effort_weight`]. Not in the
///   study: a support term, `+ w * clamp(margin, -cap, cap)` for the capture point's margin
///   inside the feet ([`CassieStand::set_support_weight`]: 0 by default; the cap 0.25 m by
///   default).
/// - **Termination** when the pelvis is below 0.5 m; **truncation** after 1000 steps (5 s).
/// - **Reset**: the standing pose, every actuated joint perturbed by uniform noise of
///   +-[`RESET_NOISE`] (1 mrad) from the env's seeded generator.
/// - **Actions**: see [`CassieActionSpace`] (6 torques or 7 task-space accelerations).
/// - **Bad input**: a wrong action length or a NaN/infinite value is an error; in-range
///   clipping to [-1, 1] otherwise.
pub struct CassieStand {
    model: Arc<MjModel>,
    data: MjData<Arc<MjModel>>,
    action_space_kind: CassieActionSpace,
    motors: Vec<Motor>,
    stand: Vec<f64>,
    stand_targets: Vec<f64>,
    target_height: f64,
    sites: [[usize; 3]; 2],
    foot_bodies: [usize; 2],
    pelvis: usize,
    controller: OperationalSpaceController,
    pelvis_hold: Option<PelvisHold>,
    standing_com_height: f64,
    steps: usize,
    reset_noise: f64,
    height_weight: f64,
    effort_weight: f64,
    foot_weight: f64,
    support_weight: f64,
    support_margin_cap: f64,
    push: Option<Push>,
    random_pushes: Option<RandomPushes>,
    training_env_steps: Option<usize>,
    rng: ChaCha8Rng,
    observation_space: BoxSpace,
    action_space: BoxSpace,
}

impl CassieStand {
    /// The task on our planar Cassie model.
    ///
    /// # Errors
    /// If the model does not compile (a bug) or the standing pose cannot be settled.
    pub fn new(action_space: CassieActionSpace) -> Result<Self> {
        StandingCassie::builtin()?.env(action_space)
    }

    /// The task on any planar Cassie model with Menagerie's names (its standing pose is
    /// searched anew; build a [`StandingCassie`] once to make many envs).
    ///
    /// # Errors
    /// If a name is missing or no standing pose is found.
    pub fn with_model(model: Arc<MjModel>, action_space_kind: CassieActionSpace) -> Result<Self> {
        StandingCassie::new(model)?.env(action_space_kind)
    }

    /// Makes `stand` (with the joint PD's `targets`) this env's standing pose and puts the
    /// robot there: the reward's target height, the controller's posture and the scripted
    /// controller's centre-of-mass height all come from it.
    fn adopt_stance(&mut self, stand: &[f64], targets: &[f64]) {
        self.stand = stand.to_vec();
        self.stand_targets = targets.to_vec();
        self.target_height = stand[1];
        self.controller.set_posture(stand);
        self.set_state(stand);
        self.standing_com_height = self.data.subtree_com()[self.pelvis][2];
    }

    fn assemble(model: Arc<MjModel>, action_space_kind: CassieActionSpace) -> Result<Self> {
        let find = |kind: MjtObjBase, name: &str| {
            model.name_to_id(kind, name).ok_or_else(|| {
                RlError::InvalidConfig(format!("Cassie model has no {kind:?} named {name}"))
            })
        };
        let mut motors = Vec::new();
        for side in ["left", "right"] {
            for (gain, (joint, gear, limit)) in MOTORS.iter().enumerate() {
                let j = find(MjtObjBase::mjOBJ_JOINT, &format!("{side}-{joint}"))?;
                let actuator = find(MjtObjBase::mjOBJ_ACTUATOR, &format!("{side}-{joint}"))?;
                motors.push(Motor {
                    actuator,
                    qpos: model.jnt_qposadr()[j] as usize,
                    dof: model.jnt_dofadr()[j] as usize,
                    gear: *gear,
                    limit: *limit,
                    gain,
                });
            }
        }
        let mut sites = [[0; 3]; 2];
        for (s, side) in ["left", "right"].iter().enumerate() {
            for (k, site) in ["foot-mid", "heel", "toe"].iter().enumerate() {
                sites[s][k] = find(MjtObjBase::mjOBJ_SITE, &format!("{side}-{site}"))?;
            }
        }
        let foot_bodies = [
            find(MjtObjBase::mjOBJ_BODY, "left-foot")?,
            find(MjtObjBase::mjOBJ_BODY, "right-foot")?,
        ];
        let pelvis = PELVIS_NAMES
            .iter()
            .find_map(|name| model.name_to_id(MjtObjBase::mjOBJ_BODY, name))
            .ok_or_else(|| RlError::InvalidConfig("Cassie model has no pelvis body".into()))?;
        let sagittal: Vec<&Motor> = motors.iter().filter(|m| m.gain >= 2).collect();
        let out_of_plane: Vec<&Motor> = motors.iter().filter(|m| m.gain < 2).collect();
        // Every jointed spring of the legs (the pelvis joints have none).
        let springs = (0..model.ffi().njnt as usize)
            .filter(|&j| model.jnt_stiffness()[j] > 0.0)
            .map(|j| model.jnt_dofadr()[j] as usize);
        // Every env has the controller: the operational-space action space runs on it, and the
        // scripted `standing_action` uses it in both action spaces.
        let indices = ControllerIndices {
            motor_dofs: std::array::from_fn(|i| sagittal[i].dof),
            motor_qpos: std::array::from_fn(|i| sagittal[i].qpos),
            locked_dofs: out_of_plane.iter().map(|m| m.dof).chain(springs).collect(),
            foot_sites: [sites[0][0], sites[1][0]],
            foot_bodies,
            pelvis,
        };
        let controller =
            OperationalSpaceController::new(&model, indices, OperationalSpaceGains::default());
        let data = MjData::new(model.clone());
        let dim = action_space_kind.dim();
        let (low, high): (Vec<f32>, Vec<f32>) = (vec![-1.0; dim], vec![1.0; dim]);
        Ok(Self {
            model,
            data,
            action_space_kind,
            motors,
            stand: HOME_QPOS.to_vec(),
            stand_targets: Vec::new(),
            target_height: 0.0,
            sites,
            foot_bodies,
            pelvis,
            controller,
            pelvis_hold: None,
            standing_com_height: 0.0,
            steps: 0,
            reset_noise: RESET_NOISE,
            height_weight: STUDY_HEIGHT_WEIGHT,
            effort_weight: STUDY_EFFORT_WEIGHT,
            foot_weight: STUDY_FOOT_WEIGHT,
            support_weight: 0.0,
            support_margin_cap: SUPPORT_MARGIN_CAP,
            push: None,
            random_pushes: None,
            training_env_steps: None,
            rng: ChaCha8Rng::seed_from_u64(0),
            observation_space: BoxSpace::unbounded(18),
            action_space: BoxSpace::new(low, high),
        })
    }

    fn set_state(&mut self, qpos: &[f64]) {
        self.data.reset();
        self.data.qpos_mut().copy_from_slice(qpos);
        self.data.forward();
    }

    /// Joint PD torques (N m) toward `targets` (one per motor).
    fn pd_torques(&self, targets: &[f64]) -> Vec<f64> {
        let (q, v) = (self.data.qpos(), self.data.qvel());
        self.motors
            .iter()
            .zip(targets)
            .map(|(m, t)| PD_KP[m.gain] * (t - q[m.qpos]) - PD_KD[m.gain] * v[m.dof])
            .collect()
    }

    fn apply_torques(&mut self, torques: &[f64]) {
        let ctrl = self.data.ctrl_mut();
        for (m, tau) in self.motors.iter().zip(torques) {
            ctrl[m.actuator] = (tau / m.gear).clamp(-m.limit, m.limit);
        }
    }

    /// Starts an episode exactly at the standing pose, at rest, without reset noise.
    pub fn reset_to_standing_pose(&mut self) -> Vec<f32> {
        self.set_state(&self.stand.clone());
        self.start_episode()
    }

    /// Starts an episode from the state in `data`: returns its observation.
    fn start_episode(&mut self) -> Vec<f32> {
        self.steps = 0;
        self.controller.reset();
        self.observation()
    }

    /// The sagittal motors' controls (left hip pitch, knee, foot, then the right) for a
    /// clipped action.
    fn motor_controls(&mut self, action: &[f32]) -> Result<[f64; 6]> {
        let sagittal = |k: usize| &self.motors[(k / 3) * 5 + 2 + k % 3];
        match self.action_space_kind {
            CassieActionSpace::OperationalSpace => {
                let command =
                    std::array::from_fn(|i| action[i] as f64 * OPERATIONAL_SPACE_SCALE[i]);
                let held = self.pelvis_hold.is_some();
                let tau = self.controller.torques(&mut self.data, &command, held)?;
                Ok(std::array::from_fn(|k| {
                    let m = sagittal(k);
                    (tau[k] / m.gear).clamp(-m.limit, m.limit)
                }))
            }
            CassieActionSpace::Torque => Ok(std::array::from_fn(|k| {
                action[k] as f64 * sagittal(k).limit
            })),
        }
    }

    /// Sets the reset's joint-angle noise (uniform, radians, on every actuated joint; the
    /// task's default is [`RESET_NOISE`]), e.g. `10.0 * RESET_NOISE` for harder starts.
    ///
    /// # Errors
    /// If `radians` is negative or not finite.
    pub fn set_reset_noise(&mut self, radians: f64) -> Result<()> {
        self.reset_noise = non_negative(
            radians,
            "reset noise must be a non-negative number of radians",
        )?;
        Ok(())
    }

    /// The reset's joint-angle noise (radians).
    pub fn reset_noise(&self) -> f64 {
        self.reset_noise
    }

    /// Sets the weight of the squared height error in the reward (the study's:
    /// [`STUDY_HEIGHT_WEIGHT`], 5). With torque actions the study's weight leaves the learned
    /// stances about 5 cm too tall (straighter legs need less knee torque, and 5 cm cost only
    /// 0.0125 a step); a weight of 50 makes the same error cost 0.125.
    ///
    /// ```no_run
    /// let mut env = rl_envs::cassie::CassieStand::new(rl_envs::cassie::CassieActionSpace::Torque)?;
    /// env.set_height_weight(50.0)?;
    /// assert!(env.set_height_weight(f64::NAN).is_err());
    /// # Ok::<(), rl_core::RlError>(())
    /// ```
    ///
    /// # Errors
    /// If `weight` is negative or not finite.
    pub fn set_height_weight(&mut self, weight: f64) -> Result<()> {
        self.height_weight =
            non_negative(weight, "the height weight must be a non-negative number")?;
        Ok(())
    }

    /// The weight of the squared height error in the reward.
    pub fn height_weight(&self) -> f64 {
        self.height_weight
    }

    /// Sets the weight of the squared action in the reward (the study's:
    /// [`STUDY_EFFORT_WEIGHT`], 0.01). The effort term is the one reward term that prefers
    /// weaker feedback: a policy that corrects less saves effort now and falls hundreds of
    /// steps later (docs/findings/collapse.md, "Collapse after success").
    ///
    /// ```no_run
    /// let mut env = rl_envs::cassie::CassieStand::new(rl_envs::cassie::CassieActionSpace::Torque)?;
    /// env.set_effort_weight(0.0)?;
    /// assert!(env.set_effort_weight(-1.0).is_err());
    /// # Ok::<(), rl_core::RlError>(())
    /// ```
    ///
    /// # Errors
    /// If `weight` is negative or not finite.
    pub fn set_effort_weight(&mut self, weight: f64) -> Result<()> {
        self.effort_weight =
            non_negative(weight, "the effort weight must be a non-negative number")?;
        Ok(())
    }

    /// The weight of the squared action in the reward.
    pub fn effort_weight(&self) -> f64 {
        self.effort_weight
    }

    /// Sets the weight of each foot's squared horizontal offset from the pelvis's centre of
    /// mass in the reward (the study's: [`STUDY_FOOT_WEIGHT`], 2). The term keeps both feet
    /// under the body, so it also charges for the step a recovery from a push needs (a
    /// foot 0.2 m out costs 0.08 a step for as long as it stays there).
    ///
    /// ```no_run
    /// let mut env = rl_envs::cassie::CassieStand::new(rl_envs::cassie::CassieActionSpace::Torque)?;
    /// env.set_foot_weight(0.5)?;
    /// assert!(env.set_foot_weight(f64::INFINITY).is_err());
    /// # Ok::<(), rl_core::RlError>(())
    /// ```
    ///
    /// # Errors
    /// If `weight` is negative or not finite.
    pub fn set_foot_weight(&mut self, weight: f64) -> Result<()> {
        self.foot_weight = non_negative(weight, "the foot weight must be a non-negative number")?;
        Ok(())
    }

    /// The weight of each foot's squared horizontal offset in the reward.
    pub fn foot_weight(&self) -> f64 {
        self.foot_weight
    }

    /// Sets the weight of the support term (not in the study: 0 by default): the reward gains
    /// `weight * clamp(support_margin, -cap, cap)`, the capture point's distance inside the
    /// feet's support ([`CassieStand::support_margin`], capped at
    /// [`CassieStand::set_support_margin_cap`], by default [`SUPPORT_MARGIN_CAP`]). It pays
    /// for the margin a push uses up, so a stance can learn to widen its support before any
    /// push shows it must: the push-trained stances that ride out 10 N s either way stand
    /// with the feet staggered, those with the feet side by side fall (docs/findings/pushes.md,
    /// "What the stances that survive pushes do"). In single support only the stance foot
    /// counts, so a recovery step costs margin while the foot is in the air.
    ///
    /// ```no_run
    /// let mut env = rl_envs::cassie::CassieStand::new(rl_envs::cassie::CassieActionSpace::Torque)?;
    /// env.set_support_weight(2.0)?;
    /// assert!(env.set_support_weight(-1.0).is_err());
    /// # Ok::<(), rl_core::RlError>(())
    /// ```
    ///
    /// # Errors
    /// If `weight` is negative or not finite.
    pub fn set_support_weight(&mut self, weight: f64) -> Result<()> {
        self.support_weight =
            non_negative(weight, "the support weight must be a non-negative number")?;
        Ok(())
    }

    /// The weight of the support term in the reward.
    pub fn support_weight(&self) -> f64 {
        self.support_weight
    }

    /// Sets the margin (m) beyond which the support term pays no more, and below minus which
    /// it charges no more ([`SUPPORT_MARGIN_CAP`], 0.25 m, by default).
    ///
    /// ```no_run
    /// let mut env = rl_envs::cassie::CassieStand::new(rl_envs::cassie::CassieActionSpace::Torque)?;
    /// env.set_support_margin_cap(0.15)?;
    /// assert!(env.set_support_margin_cap(0.0).is_err());
    /// # Ok::<(), rl_core::RlError>(())
    /// ```
    ///
    /// # Errors
    /// If `cap` is not a positive finite number.
    pub fn set_support_margin_cap(&mut self, cap: f64) -> Result<()> {
        self.support_margin_cap =
            positive(cap, "the support margin cap must be a positive number (m)")?;
        Ok(())
    }

    /// The margin beyond which the support term pays no more (m).
    pub fn support_margin_cap(&self) -> f64 {
        self.support_margin_cap
    }

    /// Shoves the pelvis once per episode (see [`Push`]); `None` for no push (the task's
    /// default).
    ///
    /// # Errors
    /// If the impulse is not finite.
    pub fn set_push(&mut self, push: Option<Push>) -> Result<()> {
        if let Some(p) = push
            && !p.impulse.is_finite()
        {
            return Err(RlError::InvalidConfig(format!(
                "push impulse must be finite, not {}",
                p.impulse
            )));
        }
        self.push = push;
        Ok(())
    }

    /// Draws each episode's push at its reset (see [`RandomPushes`]), for training a stance
    /// that recovers; it replaces any push of [`set_push`](Self::set_push). `None`: no
    /// random pushes (the task's default).
    ///
    /// # Errors
    /// If the ranges are invalid ([`RandomPushes::validate`]).
    pub fn set_random_pushes(&mut self, pushes: Option<RandomPushes>) -> Result<()> {
        if let Some(p) = &pushes {
            p.validate()?;
        }
        self.random_pushes = pushes;
        Ok(())
    }

    /// The robot as line segments in the sagittal (x, z) plane, for drawing it: one from
    /// every body's parent to the body (world-attached bodies excluded), then each foot's
    /// heel-to-toe segment. World frame, metres.
    pub fn skeleton(&self) -> Vec<[[f64; 2]; 2]> {
        let xpos = self.data.xpos();
        let parents = self.model.body_parentid();
        let mut segments: Vec<[[f64; 2]; 2]> = (1..parents.len())
            .filter(|&b| parents[b] > 0)
            .map(|b| {
                let (p, c) = (xpos[parents[b] as usize], xpos[b]);
                [[p[0], p[2]], [c[0], c[2]]]
            })
            .collect();
        let sites = self.data.site_xpos();
        for [_, heel, toe] in self.sites {
            let (h, t) = (sites[heel], sites[toe]);
            segments.push([[h[0], h[2]], [t[0], t[2]]]);
        }
        segments
    }

    /// The horizontal velocity of the whole robot's centre of mass (m/s, world frame).
    pub fn centre_of_mass_velocity_x(&self) -> f64 {
        // Mass-weighted linear velocities, each at its body's own centre of mass (mjOBJ_BODY).
        let mut momentum = 0.0;
        let mut mass = 0.0;
        for (b, &m) in self.model.body_mass().iter().enumerate().skip(1) {
            let v = self.data.object_velocity(MjtObjBase::mjOBJ_BODY, b, false);
            momentum += m * v[3];
            mass += m;
        }
        momentum / mass
    }

    /// The pelvis height now.
    pub fn pelvis_height(&self) -> f64 {
        self.data.qpos()[1]
    }

    /// The pelvis height the reward aims for: that of the settled standing pose.
    pub fn target_height(&self) -> f64 {
        self.target_height
    }

    /// The settled standing configuration (`qpos`).
    pub fn standing_pose(&self) -> &[f64] {
        &self.stand
    }

    /// The action space this env was built with.
    pub fn action_space_kind(&self) -> CassieActionSpace {
        self.action_space_kind
    }

    /// The MuJoCo model.
    pub fn model(&self) -> &MjModel {
        &self.model
    }

    /// Current generalised positions.
    pub fn qpos(&self) -> &[f64] {
        self.data.qpos()
    }

    /// The whole robot's centre of mass (world frame; as of the last physics step).
    pub fn centre_of_mass(&self) -> [f64; 3] {
        self.data.subtree_com()[self.pelvis]
    }

    /// The 18-value observation of the current state (see the type's documentation).
    pub fn observation(&self) -> Vec<f32> {
        let (q, v) = (self.data.qpos(), self.data.qvel());
        let mut obs = Vec::with_capacity(18);
        obs.extend(q[..3].iter().map(|&x| x as f32));
        obs.extend(v[..3].iter().map(|&x| x as f32));
        let site_xpos = self.data.site_xpos();
        for side in self.sites {
            let [mid, heel, toe] = side;
            let p = site_xpos[mid];
            let (h, t) = (site_xpos[heel], site_xpos[toe]);
            let pitch = (-(t[2] - h[2])).atan2(t[0] - h[0]) - q[2];
            let vel = self
                .data
                .object_velocity(MjtObjBase::mjOBJ_SITE, mid, false);
            obs.extend([(p[0] - q[0]) as f32, (p[2] - q[1]) as f32, pitch as f32]);
            obs.extend([
                (vel[3] - v[0]) as f32,
                (vel[5] - v[1]) as f32,
                (vel[1] - v[2]) as f32,
            ]);
        }
        obs
    }

    fn reward(&self, action: &[f32]) -> f64 {
        let q = self.data.qpos();
        let com_x = self.data.xipos()[self.pelvis][0];
        let site_xpos = self.data.site_xpos();
        let x_left = site_xpos[self.sites[0][0]][0] - com_x;
        let x_right = site_xpos[self.sites[1][0]][0] - com_x;
        let effort: f64 = action.iter().map(|&a| (a as f64).powi(2)).sum();
        let study = 1.0
            - self.height_weight * (self.target_height - q[1]).powi(2)
            - self.foot_weight * x_left.powi(2)
            - self.foot_weight * x_right.powi(2)
            - self.effort_weight * effort;
        // Added only when paid for: the study's reward is then the same expression, bit for bit.
        if self.support_weight > 0.0 {
            let cap = self.support_margin_cap;
            study + self.support_weight * self.support_margin().clamp(-cap, cap)
        } else {
            study
        }
    }
}

/// `value` if it is a finite number >= 0, else an error: `rule`, then the value given.
fn non_negative(value: f64, rule: &str) -> Result<f64> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(RlError::InvalidConfig(format!("{rule}, not {value}")))
    }
}

/// `value` if it is a finite number > 0, else an error: `rule`, then the value given.
fn positive(value: f64, rule: &str) -> Result<f64> {
    let value = non_negative(value, rule)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(RlError::InvalidConfig(format!("{rule}, not {value}")))
    }
}

impl Env for CassieStand {
    fn observation_space(&self) -> &BoxSpace {
        &self.observation_space
    }

    fn action_space(&self) -> &BoxSpace {
        &self.action_space
    }

    fn max_episode_steps(&self) -> usize {
        MAX_EPISODE_STEPS
    }

    fn reset(&mut self, seed: Option<u64>) -> Vec<f32> {
        if let Some(seed) = seed {
            self.rng = ChaCha8Rng::seed_from_u64(seed);
        }
        let mut qpos = self.stand.clone();
        let noise = self.reset_noise;
        for m in &self.motors {
            qpos[m.qpos] += self.rng.random_range(-noise..=noise);
        }
        if let Some(pushes) = self.random_pushes {
            self.push = pushes.draw(&mut self.rng, self.training_env_steps);
        }
        self.set_state(&qpos);
        self.start_episode()
    }

    fn step(&mut self, action: &[f32]) -> Result<Step> {
        check_action(&self.action_space, action)?;
        let action = self.action_space.clip(action);
        let motor_ctrl = self.motor_controls(&action)?;
        let push_force = match self.push {
            Some(p) if p.at_step == self.steps && self.pelvis_hold.is_none() => {
                p.force(SUBSTEPS as f64 * self.model.opt().timestep)
            }
            _ => 0.0,
        };
        let mut ctrl = [0.0; 10];
        let physics_start = std::time::Instant::now();
        for _ in 0..SUBSTEPS {
            // Hip roll and yaw: a stiff servo to zero, at the physics rate; the
            // sagittal motors take the policy's controls, held.
            let (q, v) = (self.data.qpos(), self.data.qvel());
            let mut k = 0;
            for (c, m) in ctrl.iter_mut().zip(&self.motors) {
                *c = if m.gain < 2 {
                    let tau = -PD_KP[m.gain] * q[m.qpos] - PD_KD[m.gain] * v[m.dof];
                    (tau / m.gear).clamp(-m.limit, m.limit)
                } else {
                    k += 1;
                    motor_ctrl[k - 1]
                };
            }
            let data_ctrl = self.data.ctrl_mut();
            for (c, m) in ctrl.iter().zip(&self.motors) {
                data_ctrl[m.actuator] = *c;
            }
            if let Some(hold) = self.pelvis_hold {
                self.apply_pelvis_hold(hold);
            } else if push_force != 0.0 {
                self.data.qfrc_applied_mut()[0] = push_force; // rootx: along +x
            }
            self.data.step();
        }
        PHYSICS_NANOS.fetch_add(
            physics_start.elapsed().as_nanos() as u64,
            std::sync::atomic::Ordering::Relaxed,
        );
        if push_force != 0.0 {
            self.data.qfrc_applied_mut()[0] = 0.0;
        }
        if self
            .data
            .qpos()
            .iter()
            .chain(self.data.qvel())
            .any(|x| !x.is_finite())
        {
            return Err(RlError::NonFinite {
                what: "Cassie simulation state (the physics diverged)".into(),
            });
        }
        self.steps += 1;
        let terminated = self.data.qpos()[1] < FALL_HEIGHT;
        Ok(Step {
            observation: self.observation(),
            reward: self.reward(&action),
            terminated,
            truncated: !terminated && self.steps >= MAX_EPISODE_STEPS,
        })
    }

    /// The clock of the random pushes' ramp ([`RandomPushes::ramp`]).
    fn set_training_env_steps(&mut self, env_steps: usize) {
        self.training_env_steps = Some(env_steps);
    }
}
