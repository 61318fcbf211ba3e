//! The scripted standing controllers: proof that the task is feasible, and baselines.

use rl_core::Result;

use super::{CassieActionSpace, CassieStand, OPERATIONAL_SPACE_SCALE};

/// Gains of the scripted [`CassieStand::standing_action`]: centre-of-mass stiffness (1/s^2)
/// and damping (1/s), pelvis-pitch stiffness and damping (critically damped, 4 and 7 rad/s).
pub const STANDING_PD: (f64, f64, f64, f64) = (16.0, 8.0, 49.0, 14.0);

/// Pelvis-pitch feedback of the joint-space standing controller onto both hip-pitch targets:
/// rad per rad of pitch, and rad per rad/s of pitch rate.
pub const PITCH_FEEDBACK: (f64, f64) = (-0.1, -0.01);

impl CassieStand {
    /// The scripted standing controller, as an action of this env's action space: a
    /// task-space PD through the [`OperationalSpaceController`](crate::cassie::OperationalSpaceController) that keeps the centre of mass
    /// above the middle of the feet at its standing height and the pelvis level
    /// ([`STANDING_PD`]), the feet commanded still. In the operational space this is the
    /// action itself (scaled and clipped); in torque space, the controller's torques scaled
    /// to the control ranges.
    ///
    /// # Errors
    /// As [`OperationalSpaceController::torques`](crate::cassie::OperationalSpaceController::torques), on a diverged state.
    pub fn standing_action(&mut self) -> Result<Vec<f32>> {
        let (kp, kd, kp_pitch, kd_pitch) = STANDING_PD;
        let com = self.data.subtree_com()[self.pelvis];
        let jac = self.data.jac_subtree_com(self.pelvis);
        let nv = self.model.ffi().nv as usize;
        let v = self.data.qvel();
        let com_vel = |row: usize| (0..nv).map(|k| jac[row * nv + k] * v[k]).sum::<f64>();
        let site_xpos = self.data.site_xpos();
        let feet_x = 0.5 * (site_xpos[self.sites[0][0]][0] + site_xpos[self.sites[1][0]][0]);
        let (pitch, rate) = (self.data.qpos()[2], v[2]);
        let command = [
            0.0,
            0.0,
            0.0,
            0.0,
            kp * (feet_x - com[0]) - kd * com_vel(0),
            kp * (self.standing_com_height - com[2]) - kd * com_vel(2),
            -kp_pitch * pitch - kd_pitch * rate,
        ];
        match self.action_space_kind {
            CassieActionSpace::OperationalSpace => Ok(command
                .iter()
                .zip(OPERATIONAL_SPACE_SCALE)
                .map(|(c, s)| (c / s).clamp(-1.0, 1.0) as f32)
                .collect()),
            CassieActionSpace::Torque => {
                let held = self.pelvis_hold.is_some();
                let tau = self.controller.torques(&mut self.data, &command, held)?;
                let sagittal = self.motors.iter().filter(|m| m.gain >= 2);
                Ok(sagittal
                    .zip(tau)
                    .map(|(m, t)| (t / m.gear / m.limit).clamp(-1.0, 1.0) as f32)
                    .collect())
            }
        }
    }

    /// The joint-space standing controller: the torque-space action (in [-1, 1]) of the joint PD
    /// ([`PD_KP`](super::PD_KP), [`PD_KD`](super::PD_KD)) holding the standing pose's joint targets, with a small
    /// pelvis-pitch feedback ([`PITCH_FEEDBACK`]) on the hip-pitch targets.
    ///
    /// Not yet robust: from resets with 1 mrad joint noise it stands the full 1000 steps for
    /// most seeds but not all (the foot PD chatters at 200 Hz and walks the robot backwards;
    /// see `docs/cassie.md`).
    pub fn pd_standing_action(&self) -> Vec<f32> {
        let (kp, kd) = PITCH_FEEDBACK;
        let (pitch, rate) = (self.data.qpos()[2], self.data.qvel()[2]);
        let targets: Vec<f64> = self
            .motors
            .iter()
            .zip(&self.stand_targets)
            .map(|(m, t)| {
                if m.gain == 2 {
                    t + kp * pitch + kd * rate
                } else {
                    *t
                }
            })
            .collect();
        let torques = self.pd_torques(&targets);
        self.motors
            .iter()
            .zip(torques)
            .filter(|(m, _)| m.gain >= 2)
            .map(|(m, tau)| (tau / m.gear / m.limit).clamp(-1.0, 1.0) as f32)
            .collect()
    }
}
