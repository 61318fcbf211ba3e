//! The planar Cassie biped on MuJoCo (feature `mujoco`): our model of the robot, the
//! standing task and the walking task.

pub mod model;
pub mod operational_space;
mod planarize;
mod stand;
pub mod walk;

pub use model::planar_cassie_mjcf;
pub use operational_space::{
    OPERATIONAL_SPACE_SCALE, OperationalSpaceController, OperationalSpaceGains,
};
pub use planarize::load_planar_cassie;
pub use stand::{
    CassieActionSpace, CassieStand, FALL_HEIGHT, MAX_EPISODE_STEPS, PD_KD, PD_KP, PITCH_FEEDBACK,
    Push, RESET_NOISE, RandomPushes, STANDING_HEIGHT, STANDING_PD, STUDY_EFFORT_WEIGHT,
    STUDY_FOOT_WEIGHT, STUDY_HEIGHT_WEIGHT, SUBSTEPS, SUPPORT_MARGIN_CAP, StandingCassie,
    physics_seconds,
};
pub use walk::CassieWalk;
