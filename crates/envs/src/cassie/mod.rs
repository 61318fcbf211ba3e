//! The planar Cassie biped on MuJoCo (feature `mujoco`): our model of the robot.

pub mod model;

pub use model::planar_cassie_mjcf;
