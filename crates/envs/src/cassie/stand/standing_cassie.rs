//! A planar Cassie model together with its standing pose.

use std::sync::{Arc, OnceLock};

use mujoco_rs::prelude::*;
use rl_core::{Result, RlError};

use super::{CassieActionSpace, CassieStand};
use crate::cassie::model::planar_cassie_mjcf;

fn our_model() -> Result<Arc<MjModel>> {
    static MODEL: OnceLock<std::result::Result<Arc<MjModel>, String>> = OnceLock::new();
    MODEL
        .get_or_init(|| {
            crate::mujoco_model::warnings_to_stderr();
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
    /// made planar by [`load_planar_cassie`](crate::cassie::load_planar_cassie).
    ///
    /// # Errors
    /// Naming the file, as [`load_planar_cassie`](crate::cassie::load_planar_cassie); then as
    /// [`StandingCassie::new`].
    pub fn from_file(path: impl AsRef<std::path::Path>) -> Result<Self> {
        let path = path.as_ref();
        let model = crate::cassie::load_planar_cassie(path)?;
        Self::new(Arc::new(model))
            .map_err(|e| RlError::InvalidConfig(format!("model file {}: {e}", path.display())))
    }

    /// A `cassie-stand` env on this model.
    ///
    /// # Errors
    /// Only if the model lost a name since (it cannot).
    pub fn env(&self, action_space: CassieActionSpace) -> Result<CassieStand> {
        let mut env = CassieStand::assemble(self.model.clone(), action_space)?;
        env.adopt_stance(&self.stand, &self.targets);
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
