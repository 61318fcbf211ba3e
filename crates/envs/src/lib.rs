//! Environments for `cassie-rl`: sanity tasks with known answers.
//!
//! - [`Pendulum`]: Gymnasium's `Pendulum-v1`, the standard sanity check for continuous control.
//! - [`PointMass`]: a linear-quadratic problem whose optimum (LQR) is known.
//! - `cassie` (feature `mujoco`): the planar Cassie and its standing task.
//! - `gymnasium` (feature `mujoco`): Gymnasium's MuJoCo v5 tasks (`InvertedPendulum`, `InvertedDoublePendulum`, and `Locomotion`: Hopper, Walker2d, HalfCheetah, Swimmer).

mod pendulum;
mod point_mass;

pub use pendulum::{Pendulum, angle_normalize};
pub use point_mass::PointMass;

/// The policy of the small envs' presets: 64 x 64 tanh layers, initial std 1.
fn small_task_policy() -> rl_core::GaussianMlpConfig {
    rl_core::GaussianMlpConfig {
        hidden_sizes: vec![64, 64],
        init_std: 1.0,
        ..rl_core::GaussianMlpConfig::default()
    }
}

#[cfg(feature = "mujoco")]
pub mod cassie;
#[cfg(feature = "mujoco")]
pub mod gymnasium;
#[cfg(feature = "mujoco")]
pub mod mujoco_model;
