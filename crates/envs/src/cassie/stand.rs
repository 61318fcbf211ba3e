//! `cassie-stand`: the study's standing task on the planar Cassie.

use std::sync::{Arc, OnceLock};

use mujoco_rs::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rl_core::{BoxSpace, Env, Result, RlError, Step, env::check_action};

use super::model::{MOTORS, planar_cassie_mjcf};
use super::operational_space::{
    ControllerIndices, OPERATIONAL_SPACE_SCALE, OperationalSpaceController, OperationalSpaceGains,
};
use super::planarize::PELVIS_NAMES;

/// Physics steps per control step: 0.5 ms physics, 200 Hz control.
pub const SUBSTEPS: usize = 10;
/// Control steps per episode (5 s), then truncated.
pub const MAX_EPISODE_STEPS: usize = 1000;
/// Below this pelvis height the robot has fallen: terminated.
pub const FALL_HEIGHT: f64 = 0.5;
/// Pelvis height of Cassie's nominal standing posture (Agility Robotics' figure, as in the
/// reference model's standing keyframe): the standing pose is chosen at this height.
pub const STANDING_HEIGHT: f64 = 0.965;
/// Joint-angle noise of a reset (uniform, radians, on every actuated joint).
pub const RESET_NOISE: f64 = 0.001;

/// The joint PD gains of the scripted standing controller and of the hip roll/yaw servo,
/// in the order of [`MOTORS`] (hip roll, hip yaw, hip pitch, knee, foot): stiffness (N m/rad).
pub const PD_KP: [f64; 5] = [400.0, 400.0, 2500.0, 2500.0, 800.0];
/// Damping (N m s/rad), same order.
pub const PD_KD: [f64; 5] = [20.0, 20.0, 25.0, 25.0, 20.0];
/// Gains of the scripted [`CassieStand::standing_action`]: centre-of-mass stiffness (1/s^2)
/// and damping (1/s), pelvis-pitch stiffness and damping (critically damped, 4 and 7 rad/s).
pub const STANDING_PD: (f64, f64, f64, f64) = (16.0, 8.0, 49.0, 14.0);

/// Pelvis-pitch feedback of the joint-space standing controller onto both hip-pitch targets:
/// rad per rad of pitch, and rad per rad/s of pitch rate.
pub const PITCH_FEEDBACK: (f64, f64) = (-0.1, -0.01);

/// The robot's `home` pose (Agility Robotics' nominal configuration, from MuJoCo Menagerie)
/// with the pelvis at rest: the start of the settling run that defines the standing pose.
const HOME_QPOS: [f64; 31] = [
    0.0,
    1.0059301,
    0.0,
    0.00449956,
    0.0,
    0.497301,
    0.97861,
    -0.0164104,
    0.0177766,
    -0.204298,
    -1.1997,
    0.0,
    1.42671,
    -2.25907e-06,
    -1.52439,
    1.50645,
    -1.59681,
    -0.00449956,
    0.0,
    0.497301,
    0.97874,
    0.0038687,
    -0.0151572,
    -0.204509,
    -1.1997,
    0.0,
    1.42671,
    0.0,
    -1.52439,
    1.50645,
    -1.59681,
];

/// Which actions the policy emits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CassieActionSpace {
    /// 6 values in [-1, 1]: hip-pitch, knee and foot motor of the left leg, then the right,
    /// scaled to their control ranges (joint torque = gear x ctrl). The out-of-plane hip roll
    /// and yaw are held at their standing angles by a stiff PD servo at 2 kHz.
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

/// Physics steps of the test rig's relaxation to rest, and the factor that bleeds the
/// velocities after each of them (a 10 ms time constant).
const RELAX_STEPS: usize = 2000;
const RELAX_DECAY: f64 = 0.95;

/// The test rig's virtual fixture: PD gains per pelvis joint and the pose it holds.
#[derive(Clone, Copy, Debug)]
struct PelvisHold {
    pose: [f64; 3],
    kp: [f64; 3],
    kd: [f64; 3],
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
///   from the pelvis's centre of mass.
/// - **Termination** when the pelvis is below 0.5 m; **truncation** after 1000 steps (5 s).
/// - **Reset**: the standing pose, every actuated joint perturbed by uniform noise of
///   +-0.01 rad from the env's seeded generator.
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
    pelvis: usize,
    controller_indices: ControllerIndices,
    controller: Option<OperationalSpaceController>,
    pelvis_hold: Option<PelvisHold>,
    standing_com_height: f64,
    steps: usize,
    rng: ChaCha8Rng,
    observation_space: BoxSpace,
    action_space: BoxSpace,
}

fn our_model() -> Result<Arc<MjModel>> {
    static MODEL: OnceLock<std::result::Result<Arc<MjModel>, String>> = OnceLock::new();
    MODEL
        .get_or_init(|| {
            MjModel::from_xml_string(&planar_cassie_mjcf())
                .map(Arc::new)
                .map_err(|e| e.to_string())
        })
        .clone()
        .map_err(|e| RlError::InvalidConfig(format!("built-in Cassie model: {e}")))
}

/// A planar Cassie model with its standing pose found: what every [`CassieStand`] on that
/// model shares. Finding the pose takes about a second; making envs from it is cheap.
///
/// ```no_run
/// use rl_envs::cassie::{CassieActionSpace, StandingCassie};
/// let menagerie = StandingCassie::from_file("mujoco_menagerie/agility_cassie/scene.xml")?;
/// let env = menagerie.env(CassieActionSpace::OperationalSpace)?;
/// # Ok::<(), rl_core::RlError>(())
/// ```
#[derive(Clone)]
pub struct StandingCassie {
    model: Arc<MjModel>,
    stand: Vec<f64>,
    targets: Vec<f64>,
}

impl StandingCassie {
    /// Our planar model ([`planar_cassie_mjcf`]); computed once per process.
    ///
    /// # Errors
    /// If the model does not compile or no standing pose is found (bugs).
    pub fn builtin() -> Result<Self> {
        static BUILTIN: OnceLock<std::result::Result<StandingCassie, String>> = OnceLock::new();
        BUILTIN
            .get_or_init(|| our_model().and_then(Self::new).map_err(|e| e.to_string()))
            .clone()
            .map_err(RlError::InvalidConfig)
    }

    /// Any planar Cassie model with Menagerie's joint, actuator, body and site names: its
    /// standing pose is searched (see `docs/cassie.md`).
    ///
    /// # Errors
    /// If a name is missing or the robot cannot be set down standing.
    pub fn new(model: Arc<MjModel>) -> Result<Self> {
        let mut probe = CassieStand::assemble(model.clone(), CassieActionSpace::Torque)?;
        probe.settle_standing_pose()?;
        Ok(Self {
            model,
            stand: probe.stand,
            targets: probe.stand_targets,
        })
    }

    /// A Cassie MJCF file, free-floating (Menagerie's `cassie.xml` or `scene.xml`) or planar,
    /// made planar by [`load_planar_cassie`](super::load_planar_cassie).
    ///
    /// # Errors
    /// Naming the file, as [`load_planar_cassie`](super::load_planar_cassie); then as
    /// [`StandingCassie::new`].
    pub fn from_file(path: impl AsRef<std::path::Path>) -> Result<Self> {
        let path = path.as_ref();
        let model = super::load_planar_cassie(path)?;
        Self::new(Arc::new(model))
            .map_err(|e| RlError::InvalidConfig(format!("model file {}: {e}", path.display())))
    }

    /// A `cassie-stand` env on this model.
    ///
    /// # Errors
    /// Only if the model lost a name since (it cannot).
    pub fn env(&self, action_space: CassieActionSpace) -> Result<CassieStand> {
        let mut env = CassieStand::assemble(self.model.clone(), action_space)?;
        env.stand_targets = self.targets.clone();
        env.target_height = self.stand[1];
        env.stand = self.stand.clone();
        env.set_state(&self.stand);
        env.install_controller();
        Ok(env)
    }

    /// The compiled model.
    pub fn model(&self) -> &Arc<MjModel> {
        &self.model
    }

    /// The settled standing configuration (`qpos`).
    pub fn standing_pose(&self) -> &[f64] {
        &self.stand
    }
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

    /// The operational-space controller holds the standing pose's joint angles as posture.
    /// Every env has one: the operational-space action space runs on it, and the scripted
    /// [`standing_action`](Self::standing_action) uses it in both action spaces.
    fn install_controller(&mut self) {
        let posture = self.controller_indices.motor_qpos.map(|i| self.stand[i]);
        self.controller = Some(OperationalSpaceController::new(
            &self.model,
            self.controller_indices.clone(),
            posture,
            OperationalSpaceGains::default(),
        ));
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
        let controller_indices = ControllerIndices {
            motor_dofs: std::array::from_fn(|i| sagittal[i].dof),
            motor_qpos: std::array::from_fn(|i| sagittal[i].qpos),
            locked_dofs: out_of_plane.iter().map(|m| m.dof).chain(springs).collect(),
            foot_sites: [sites[0][0], sites[1][0]],
            foot_bodies: [
                find(MjtObjBase::mjOBJ_BODY, "left-foot")?,
                find(MjtObjBase::mjOBJ_BODY, "right-foot")?,
            ],
            pelvis,
        };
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
            pelvis,
            controller_indices,
            controller: None,
            pelvis_hold: None,
            standing_com_height: 0.0,
            steps: 0,
            rng: ChaCha8Rng::seed_from_u64(0),
            observation_space: BoxSpace::unbounded(18),
            action_space: BoxSpace::new(low, high),
        })
    }

    /// Sets the robot down from `home` with the joint PD holding `targets`: a virtual hand
    /// keeps the pelvis in place and level and lowers it at 0.1 m/s until the legs bear the
    /// weight, holds it 0.5 s more, lets go over 0.5 s, and the robot stands alone for 2 s.
    /// Returns whether it stayed up; the final state is left in `self.data`.
    fn set_down(&mut self, targets: &[f64]) -> bool {
        self.set_state(&HOME_QPOS);
        let dt = self.model.opt().timestep;
        let weight = self.model.body_subtreemass()[self.pelvis] * 9.81;
        let (mut t, mut z_target, mut loaded_at) = (0.0, HOME_QPOS[1], None::<f64>);
        while loaded_at.is_none_or(|t0| t < t0 + 3.0) {
            if t > 3.0 && loaded_at.is_none() {
                return false;
            }
            let torques = self.pd_torques(targets);
            self.apply_torques(&torques);
            for _ in 0..SUBSTEPS {
                let (q, v) = (self.data.qpos().to_vec(), self.data.qvel().to_vec());
                let lift = 20_000.0 * (z_target - q[1]) - 2_000.0 * v[1];
                if loaded_at.is_none()
                    && t > 0.05
                    && q[1] < HOME_QPOS[1] - 0.005
                    && lift < 0.1 * weight
                {
                    loaded_at = Some(t);
                }
                let grip =
                    loaded_at.map_or(1.0, |t0| (1.0 - (t - t0 - 0.5).max(0.0) / 0.5).max(0.0));
                let f = self.data.qfrc_applied_mut();
                f[0] = grip * (-20_000.0 * (q[0] - HOME_QPOS[0]) - 2_000.0 * v[0]);
                f[1] = if loaded_at.is_none() {
                    lift
                } else {
                    grip * -2_000.0 * v[1]
                };
                f[2] = grip * (-5_000.0 * (q[2] - HOME_QPOS[2]) - 500.0 * v[2]);
                self.data.step();
                t += dt;
                if loaded_at.is_none() {
                    z_target -= 0.1 * dt;
                }
            }
            if self.data.qpos()[1] < STANDING_HEIGHT - 0.15 {
                self.data.qfrc_applied_mut().fill(0.0);
                return false;
            }
        }
        self.data.qfrc_applied_mut().fill(0.0);
        true
    }

    /// Joint targets: `home`'s, with the knee and foot targets of both legs offset by `delta`.
    fn standing_targets(&self, delta: [f64; 2]) -> Vec<f64> {
        self.motors
            .iter()
            .map(|m| {
                HOME_QPOS[m.qpos]
                    + if m.gain == 3 {
                        delta[0]
                    } else if m.gain == 4 {
                        delta[1]
                    } else {
                        0.0
                    }
            })
            .collect()
    }

    /// (pelvis height - [`STANDING_HEIGHT`], pelvis pitch) after [`set_down`](Self::set_down),
    /// or `None` if the robot fell.
    fn stance_residual(&mut self, delta: [f64; 2]) -> Option<[f64; 2]> {
        let targets = self.standing_targets(delta);
        self.set_down(&targets)
            .then(|| [self.data.qpos()[1] - STANDING_HEIGHT, self.data.qpos()[2]])
    }

    /// Defines the standing pose: the knee and foot targets (both legs alike; hips, roll and
    /// yaw at `home`) are found by Newton's method so that the robot, set down by
    /// [`set_down`](Self::set_down), stands alone with its pelvis level at
    /// [`STANDING_HEIGHT`]. The settled state is the standing pose, those targets the
    /// scripted controller's. Computed once per process.
    fn settle_standing_pose(&mut self) -> Result<()> {
        // Start where a coarse search over target offsets found level, balanced stances.
        let mut delta = [-0.04, -0.117];
        let mut residual = self
            .stance_residual(delta)
            .ok_or_else(|| RlError::InvalidConfig("Cassie fell while being set down".into()))?;
        for _ in 0..10 {
            // Millimetre and milliradian accuracy: the settled state is only at rest to about that.
            if residual[0].abs() < 3e-3 && residual[1].abs() < 3e-3 {
                break;
            }
            let h = 2e-3;
            let mut jac = [[0.0; 2]; 2];
            for k in 0..2 {
                let mut d = delta;
                d[k] += h;
                let r = self.stance_residual(d).ok_or_else(|| {
                    RlError::InvalidConfig("Cassie fell while searching its stance".into())
                })?;
                for i in 0..2 {
                    jac[i][k] = (r[i] - residual[i]) / h;
                }
            }
            let det = jac[0][0] * jac[1][1] - jac[0][1] * jac[1][0];
            if det.abs() < 1e-12 {
                break;
            }
            let step = [
                (jac[1][1] * residual[0] - jac[0][1] * residual[1]) / det,
                (-jac[1][0] * residual[0] + jac[0][0] * residual[1]) / det,
            ];
            // Backtrack until the stance holds and the residual shrinks.
            let mut scale = 1.0;
            loop {
                let candidate = [delta[0] - scale * step[0], delta[1] - scale * step[1]];
                if let Some(r) = self.stance_residual(candidate)
                    && r[0].hypot(r[1]) < residual[0].hypot(residual[1])
                {
                    (delta, residual) = (candidate, r);
                    break;
                }
                scale /= 2.0;
                if scale < 1e-2 {
                    return Err(RlError::InvalidConfig(format!(
                        "Cassie's stance search stalled at height error {:.4} m, pitch {:.4} rad",
                        residual[0], residual[1]
                    )));
                }
            }
        }
        let targets = self.standing_targets(delta);
        if !self.set_down(&targets) {
            return Err(RlError::InvalidConfig(
                "Cassie fell while being set down".into(),
            ));
        }
        self.stand_targets = targets;
        let mut qpos = self.data.qpos().to_vec();
        qpos[0] = 0.0; // stand at the origin
        self.target_height = qpos[1];
        self.stand = qpos;
        self.set_state(&self.stand.clone());
        Ok(())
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
        self.steps = 0;
        if let Some(c) = &mut self.controller {
            c.reset();
        }
        self.observation()
    }

    /// The sagittal motors' controls (left hip pitch, knee, foot, then the right) for a
    /// clipped action.
    fn motor_controls(&mut self, action: &[f32]) -> Result<[f64; 6]> {
        let sagittal = |k: usize| &self.motors[(k / 3) * 5 + 2 + k % 3];
        match (&mut self.controller, self.action_space_kind) {
            (Some(controller), CassieActionSpace::OperationalSpace) => {
                let command =
                    std::array::from_fn(|i| action[i] as f64 * OPERATIONAL_SPACE_SCALE[i]);
                let tau =
                    controller.torques(&mut self.data, &command, self.pelvis_hold.is_some())?;
                Ok(std::array::from_fn(|k| {
                    let m = sagittal(k);
                    (tau[k] / m.gear).clamp(-m.limit, m.limit)
                }))
            }
            _ => Ok(std::array::from_fn(|k| {
                action[k] as f64 * sagittal(k).limit
            })),
        }
    }

    /// Hangs the robot on a test rig with its pelvis held at `pose` (x, z, pitch): the legs
    /// in the standing posture, then relaxed to rest under gravity (springs included) with
    /// the joint PD holding the standing angles, by 1 s of physics with the velocities
    /// bled by 5% after every step. From then on a stiff virtual fixture holds the pelvis and the
    /// operational-space controller knows it is held, until
    /// [`release_from_rig`](Self::release_from_rig). Used to test the controller with the
    /// feet in the air; returns the observation.
    ///
    /// The fixture is a critically damped PD per pelvis joint, as stiff as explicit
    /// integration at 0.5 ms allows: damping = half the joint's apparent inertia
    /// (`1 / (M^-1)_ii` in the current state, the legs free) over the time step.
    pub fn hang_on_rig(&mut self, pose: [f64; 3]) -> Vec<f32> {
        let mut qpos = self.stand.clone();
        qpos[..3].copy_from_slice(&pose);
        self.set_state(&qpos);
        let nv = self.model.ffi().nv as usize;
        let mut m = vec![0.0; nv * nv];
        self.data.full_m(&mut m).expect("buffer is nv x nv");
        let inverse = nalgebra::DMatrix::from_row_slice(nv, nv, &m)
            .cholesky()
            .map(|c| c.inverse());
        let dt = self.model.opt().timestep;
        let (mut kp, mut kd) = ([0.0; 3], [0.0; 3]);
        for i in 0..3 {
            let apparent = inverse.as_ref().map_or(1e-3, |inv| 1.0 / inv[(i, i)]);
            kd[i] = 0.5 * apparent / dt;
            kp[i] = kd[i] * kd[i] / (4.0 * apparent);
        }
        let hold = PelvisHold { pose, kp, kd };
        self.pelvis_hold = Some(hold);
        let targets: Vec<f64> = self.motors.iter().map(|m| self.stand[m.qpos]).collect();
        for _ in 0..RELAX_STEPS {
            let torques = self.pd_torques(&targets);
            self.apply_torques(&torques);
            self.apply_pelvis_hold(hold);
            self.data.step();
            self.data
                .qvel_mut()
                .iter_mut()
                .for_each(|v| *v *= RELAX_DECAY);
        }
        self.data.forward();
        self.steps = 0;
        if let Some(c) = &mut self.controller {
            c.reset();
        }
        self.observation()
    }

    /// Takes the robot off the test rig: the pelvis is free again.
    pub fn release_from_rig(&mut self) {
        self.pelvis_hold = None;
        self.data.qfrc_applied_mut()[..3].fill(0.0);
    }

    fn apply_pelvis_hold(&mut self, hold: PelvisHold) {
        let (q, v) = (self.data.qpos(), self.data.qvel());
        let force: [f64; 3] =
            std::array::from_fn(|i| hold.kp[i] * (hold.pose[i] - q[i]) - hold.kd[i] * v[i]);
        self.data.qfrc_applied_mut()[..3].copy_from_slice(&force);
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

    /// The scripted standing controller, as an action of this env's action space: a
    /// task-space PD through the [`OperationalSpaceController`] that keeps the centre of mass
    /// above the middle of the feet at its standing height and the pelvis level
    /// ([`STANDING_PD`]), the feet commanded still. In the operational space this is the
    /// action itself (scaled and clipped); in torque space, the controller's torques scaled
    /// to the control ranges.
    ///
    /// # Errors
    /// As [`OperationalSpaceController::torques`], on a diverged state.
    pub fn standing_action(&mut self) -> Result<Vec<f32>> {
        let (kp, kd, kp_pitch, kd_pitch) = STANDING_PD;
        let com = self.data.subtree_com()[self.pelvis];
        let jac = self.data.jac_subtree_com(self.pelvis);
        let nv = self.model.ffi().nv as usize;
        let v = self.data.qvel();
        let com_vel = |row: usize| (0..nv).map(|k| jac[row * nv + k] * v[k]).sum::<f64>();
        let site_xpos = self.data.site_xpos();
        let feet_x = 0.5 * (site_xpos[self.sites[0][0]][0] + site_xpos[self.sites[1][0]][0]);
        let (pitch, rate) = (self.data.qpos()[2], v[2]);
        let command = [
            0.0,
            0.0,
            0.0,
            0.0,
            kp * (feet_x - com[0]) - kd * com_vel(0),
            kp * (self.standing_com_height - com[2]) - kd * com_vel(2),
            -kp_pitch * pitch - kd_pitch * rate,
        ];
        match self.action_space_kind {
            CassieActionSpace::OperationalSpace => Ok(command
                .iter()
                .zip(OPERATIONAL_SPACE_SCALE)
                .map(|(c, s)| (c / s).clamp(-1.0, 1.0) as f32)
                .collect()),
            CassieActionSpace::Torque => {
                let held = self.pelvis_hold.is_some();
                let controller = self.controller.as_mut().expect("installed at construction");
                let tau = controller.torques(&mut self.data, &command, held)?;
                let sagittal = self.motors.iter().filter(|m| m.gain >= 2);
                Ok(sagittal
                    .zip(tau)
                    .map(|(m, t)| (t / m.gear / m.limit).clamp(-1.0, 1.0) as f32)
                    .collect())
            }
        }
    }

    /// The joint-space standing controller: the torque-space action (in [-1, 1]) of the joint PD
    /// ([`PD_KP`], [`PD_KD`]) holding the standing pose's joint targets, with a small
    /// pelvis-pitch feedback ([`PITCH_FEEDBACK`]) on the hip-pitch targets.
    ///
    /// Not yet robust: from resets with 1 mrad joint noise it stands the full 1000 steps for
    /// most seeds but not all (the foot PD chatters at 200 Hz and walks the robot backwards;
    /// see `docs/cassie.md`).
    pub fn pd_standing_action(&self) -> Vec<f32> {
        let (kp, kd) = PITCH_FEEDBACK;
        let (pitch, rate) = (self.data.qpos()[2], self.data.qvel()[2]);
        let targets: Vec<f64> = self
            .motors
            .iter()
            .zip(&self.stand_targets)
            .map(|(m, t)| {
                if m.gain == 2 {
                    t + kp * pitch + kd * rate
                } else {
                    *t
                }
            })
            .collect();
        let torques = self.pd_torques(&targets);
        self.motors
            .iter()
            .zip(torques)
            .filter(|(m, _)| m.gain >= 2)
            .map(|(m, tau)| (tau / m.gear / m.limit).clamp(-1.0, 1.0) as f32)
            .collect()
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
        1.0 - 5.0 * (self.target_height - q[1]).powi(2)
            - 2.0 * x_left.powi(2)
            - 2.0 * x_right.powi(2)
            - 0.01 * effort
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
        for m in &self.motors {
            let noise = RESET_NOISE;
            qpos[m.qpos] += self.rng.random_range(-noise..=noise);
        }
        self.set_state(&qpos);
        self.steps = 0;
        if let Some(c) = &mut self.controller {
            c.reset();
        }
        self.observation()
    }

    fn step(&mut self, action: &[f32]) -> Result<Step> {
        check_action(&self.action_space, action)?;
        let action = self.action_space.clip(action);
        let motor_ctrl = self.motor_controls(&action)?;
        let mut ctrl = [0.0; 10];
        for _ in 0..SUBSTEPS {
            // Hip roll and yaw: a stiff servo to the standing angles, at the physics rate; the
            // sagittal motors take the policy's controls, held.
            let (q, v) = (self.data.qpos(), self.data.qvel());
            let mut k = 0;
            for (c, m) in ctrl.iter_mut().zip(&self.motors) {
                *c = if m.gain < 2 {
                    let tau =
                        PD_KP[m.gain] * (self.stand[m.qpos] - q[m.qpos]) - PD_KD[m.gain] * v[m.dof];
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
            }
            self.data.step();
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
}
