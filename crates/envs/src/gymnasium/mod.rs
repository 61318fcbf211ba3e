//! Gymnasium's MuJoCo tasks (v5), with our own model files of the same figures and the same
//! observations, rewards, termination, frame skip and reset noise (feature `mujoco`).
//! Fidelity tests (`tests/gymnasium_fidelity.rs`) hold them against Gymnasium's models and
//! against step-by-step traces recorded with gymnasium 1.4.0 on MuJoCo 3.17.0.
//!
//! The balance tasks are an env each ([`InvertedPendulum`], [`InvertedDoublePendulum`]); the
//! four locomotion tasks are one env, [`Locomotion`], of a [`LocomotionTask`].

mod half_cheetah;
mod hopper;
mod inverted_double_pendulum;
mod inverted_pendulum;
mod locomotion;
mod simulation;
mod swimmer;
mod task_spec;
mod walker2d;

pub use half_cheetah::HALF_CHEETAH_MJCF;
pub use hopper::HOPPER_MJCF;
pub use inverted_double_pendulum::{
    DoublePendulumReward, INVERTED_DOUBLE_PENDULUM_MJCF, InvertedDoublePendulum,
};
pub use inverted_pendulum::{INVERTED_PENDULUM_MJCF, InvertedPendulum};
pub use locomotion::{Locomotion, LocomotionInfo, LocomotionTask};
pub use swimmer::SWIMMER_MJCF;
pub use task_spec::{HealthyRanges, TaskSpec, VelocityNoise};
pub use walker2d::WALKER2D_MJCF;
