//! Gymnasium's MuJoCo tasks (v5), with our own model files of the same figures and the same
//! observations, rewards, termination, frame skip and reset noise (feature `mujoco`).
//! Fidelity tests (`tests/gymnasium_fidelity.rs`) hold them against Gymnasium's models and
//! against step-by-step traces recorded with gymnasium 1.4.0 on MuJoCo 3.17.0.

mod inverted_double_pendulum;
mod inverted_pendulum;
mod simulation;

pub use inverted_double_pendulum::{
    DoublePendulumReward, INVERTED_DOUBLE_PENDULUM_MJCF, InvertedDoublePendulum,
};
pub use inverted_pendulum::{INVERTED_PENDULUM_MJCF, InvertedPendulum};
