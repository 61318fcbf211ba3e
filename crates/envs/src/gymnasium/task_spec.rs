//! The figures that tell Gymnasium's four locomotion tasks apart ([`TaskSpec`]), one
//! constant per task in `hopper.rs`, `walker2d.rs`, `half_cheetah.rs` and `swimmer.rs`.

/// When a legged task's episode ends early (Gymnasium's `is_healthy`; every bound strict).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HealthyRanges {
    /// The reward for each healthy step (`healthy_reward`).
    pub healthy_reward: f64,
    /// The torso's height `qpos[1]` (`healthy_z_range`).
    pub z: (f64, f64),
    /// The torso's pitch `qpos[2]` (`healthy_angle_range`).
    pub angle: (f64, f64),
    /// Every position but x and z, and every velocity (`healthy_state_range`; Hopper only).
    pub state: Option<(f64, f64)>,
}

impl HealthyRanges {
    pub(super) fn holds(&self, qpos: &[f64], qvel: &[f64]) -> bool {
        let inside = |x: f64, (low, high): (f64, f64)| low < x && x < high;
        let state_ok = self
            .state
            .is_none_or(|range| qpos[2..].iter().chain(qvel).all(|&x| inside(x, range)));
        state_ok && inside(qpos[1], self.z) && inside(qpos[2], self.angle)
    }
}

/// How a reset perturbs the model's rest velocities (positions are always uniform).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VelocityNoise {
    /// Uniform within +-`reset_noise_scale`.
    Uniform,
    /// Normal with std `reset_noise_scale` (HalfCheetah).
    Normal,
}

/// One locomotion task's figures, as in Gymnasium's v5 constructor defaults.
#[derive(Clone, Copy, Debug)]
pub struct TaskSpec {
    /// Gymnasium's id (`Hopper-v5`).
    pub gymnasium_id: &'static str,
    /// Our model file of Gymnasium's figures.
    pub mjcf: &'static str,
    /// MuJoCo steps per env step.
    pub frame_skip: usize,
    /// Leading positions left out of the observation: x (1), or x and y (Swimmer, 2).
    pub excluded_positions: usize,
    /// Velocities clipped to +-this in the observation (Hopper, Walker2d).
    pub velocity_clip: Option<f64>,
    /// `forward_reward_weight`.
    pub forward_reward_weight: f64,
    /// `ctrl_cost_weight`.
    pub ctrl_cost_weight: f64,
    /// The health check and its reward; `None`: the task never terminates.
    pub healthy: Option<HealthyRanges>,
    /// `reset_noise_scale`.
    pub reset_noise_scale: f64,
    /// The velocities' reset distribution.
    pub velocity_noise: VelocityNoise,
}
