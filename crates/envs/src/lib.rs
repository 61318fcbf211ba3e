//! Environments for `cassie-rl`: sanity tasks with known answers.
//!
//! - [`Pendulum`]: Gymnasium's `Pendulum-v1`, the standard sanity check for continuous control.
//! - [`PointMass`]: a linear-quadratic problem whose optimum (LQR) is known.

mod pendulum;
mod point_mass;

pub use pendulum::{Pendulum, angle_normalize};
pub use point_mass::PointMass;

#[cfg(feature = "mujoco")]
pub mod cassie;
#[cfg(feature = "mujoco")]
pub mod mujoco_model;
