//! The planar Cassie biped on MuJoCo (feature `mujoco`): our model of the robot and the
//! standing task.

pub mod model;
mod stand;

pub use model::planar_cassie_mjcf;
pub use stand::{
    CassieActionSpace, CassieStand, FALL_HEIGHT, MAX_EPISODE_STEPS, PD_KD, PD_KP, PITCH_FEEDBACK,
    RESET_NOISE, STANDING_HEIGHT, SUBSTEPS,
};
