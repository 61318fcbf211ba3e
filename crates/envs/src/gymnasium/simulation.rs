//! What every Gymnasium MuJoCo task does with its model: compile it once per process, set a
//! recorded state, and step it `frame_skip` times per env step (Gymnasium's `do_simulation`).

use std::sync::{Arc, OnceLock};

use mujoco_rs::prelude::*;
use rl_core::{Result, RlError};

/// A compiled model, cached in `cell` (one per task).
pub(super) fn compiled(
    cell: &'static OnceLock<std::result::Result<Arc<MjModel>, String>>,
    mjcf: &str,
    what: &str,
) -> Result<Arc<MjModel>> {
    cell.get_or_init(|| {
        crate::mujoco_model::warnings_to_stderr();
        MjModel::from_xml_string(mjcf)
            .map(Arc::new)
            .map_err(|e| e.to_string())
    })
    .clone()
    .map_err(|e| RlError::InvalidConfig(format!("{what}'s model: {e}")))
}

/// A task's MuJoCo state.
pub(super) struct Simulation {
    pub(super) data: MjData<Arc<MjModel>>,
}

impl Simulation {
    pub(super) fn new(model: Arc<MjModel>) -> Self {
        Self {
            data: MjData::new(model),
        }
    }

    /// Positions, velocities, the constraint solver's warm start and the time, then MuJoCo's
    /// forward pass (as Gymnasium's `set_state`).
    pub(super) fn set_state(
        &mut self,
        qpos: &[f64],
        qvel: &[f64],
        warmstart: &[f64],
        time: f64,
    ) -> Result<()> {
        let (nq, nv) = (self.data.qpos().len(), self.data.qvel().len());
        if (qpos.len(), qvel.len(), warmstart.len()) != (nq, nv, nv) {
            return Err(RlError::InvalidConfig(format!(
                "the model has {nq} positions and {nv} velocities, the state {}, {} and {}",
                qpos.len(),
                qvel.len(),
                warmstart.len()
            )));
        }
        self.data.qpos_mut().copy_from_slice(qpos);
        self.data.qvel_mut().copy_from_slice(qvel);
        self.data.qacc_warmstart_mut().copy_from_slice(warmstart);
        self.data.set_time(time);
        self.data.forward();
        Ok(())
    }

    /// A fresh start at `qpos`, `qvel` (Gymnasium's `reset_model`).
    pub(super) fn reset_to(&mut self, qpos: &[f64], qvel: &[f64]) -> Result<()> {
        self.data.reset();
        let warmstart = vec![0.0; qvel.len()];
        self.set_state(qpos, qvel, &warmstart, 0.0)
    }

    /// The controls, then `frame_skip` MuJoCo steps (which clamp them to their ranges).
    pub(super) fn advance(&mut self, ctrl: &[f64], frame_skip: usize) {
        self.data.ctrl_mut().copy_from_slice(ctrl);
        for _ in 0..frame_skip {
            self.data.step();
        }
    }
}
