//! How the standing pose is found: set down by a virtual hand, then Newton's method on the
//! joint targets until the robot rests level at the nominal height.

use rl_core::{Result, RlError};

use super::{CassieStand, STANDING_HEIGHT, SUBSTEPS};

/// The robot's `home` pose (Agility Robotics' nominal configuration, from MuJoCo Menagerie)
/// with the pelvis at rest: the start of the settling run that defines the standing pose.
pub(super) const HOME_QPOS: [f64; 31] = [
    0.0,
    1.0059301,
    0.0,
    0.00449956,
    0.0,
    0.497301,
    0.97861,
    -0.0164104,
    0.0177766,
    -0.204298,
    -1.1997,
    0.0,
    1.42671,
    -2.25907e-06,
    -1.52439,
    1.50645,
    -1.59681,
    -0.00449956,
    0.0,
    0.497301,
    0.97874,
    0.0038687,
    -0.0151572,
    -0.204509,
    -1.1997,
    0.0,
    1.42671,
    0.0,
    -1.52439,
    1.50645,
    -1.59681,
];

impl CassieStand {
    /// Sets the robot down from `home` with the joint PD holding `targets`: a virtual hand
    /// keeps the pelvis in place and level and lowers it at 0.1 m/s until the legs bear the
    /// weight, holds it 0.5 s more, lets go over 0.5 s, and the robot stands alone for 2 s.
    /// Returns whether it stayed up; the final state is left in `self.data`.
    fn set_down(&mut self, targets: &[f64]) -> bool {
        self.set_state(&HOME_QPOS);
        let dt = self.model.opt().timestep;
        let weight = self.model.body_subtreemass()[self.pelvis] * 9.81;
        let (mut t, mut z_target, mut loaded_at) = (0.0, HOME_QPOS[1], None::<f64>);
        while loaded_at.is_none_or(|t0| t < t0 + 3.0) {
            if t > 3.0 && loaded_at.is_none() {
                return false;
            }
            let torques = self.pd_torques(targets);
            self.apply_torques(&torques);
            for _ in 0..SUBSTEPS {
                let (q, v) = (self.data.qpos().to_vec(), self.data.qvel().to_vec());
                let lift = 20_000.0 * (z_target - q[1]) - 2_000.0 * v[1];
                if loaded_at.is_none()
                    && t > 0.05
                    && q[1] < HOME_QPOS[1] - 0.005
                    && lift < 0.1 * weight
                {
                    loaded_at = Some(t);
                }
                let grip =
                    loaded_at.map_or(1.0, |t0| (1.0 - (t - t0 - 0.5).max(0.0) / 0.5).max(0.0));
                let f = self.data.qfrc_applied_mut();
                f[0] = grip * (-20_000.0 * (q[0] - HOME_QPOS[0]) - 2_000.0 * v[0]);
                f[1] = if loaded_at.is_none() {
                    lift
                } else {
                    grip * -2_000.0 * v[1]
                };
                f[2] = grip * (-5_000.0 * (q[2] - HOME_QPOS[2]) - 500.0 * v[2]);
                self.data.step();
                t += dt;
                if loaded_at.is_none() {
                    z_target -= 0.1 * dt;
                }
            }
            if self.data.qpos()[1] < STANDING_HEIGHT - 0.15 {
                self.data.qfrc_applied_mut().fill(0.0);
                return false;
            }
        }
        self.data.qfrc_applied_mut().fill(0.0);
        true
    }

    /// Joint targets: hip roll and yaw at zero (out of the plane), hip pitch at `home`'s,
    /// the knee and foot `home`'s offset by `delta` (both legs alike).
    fn standing_targets(&self, delta: [f64; 2]) -> Vec<f64> {
        self.motors
            .iter()
            .map(|m| match m.gain {
                0 | 1 => 0.0,
                3 => HOME_QPOS[m.qpos] + delta[0],
                4 => HOME_QPOS[m.qpos] + delta[1],
                _ => HOME_QPOS[m.qpos],
            })
            .collect()
    }

    /// (pelvis height - [`STANDING_HEIGHT`], pelvis pitch) after [`set_down`](Self::set_down),
    /// or `None` if the robot fell.
    fn stance_residual(&mut self, delta: [f64; 2]) -> Option<[f64; 2]> {
        let targets = self.standing_targets(delta);
        self.set_down(&targets)
            .then(|| [self.data.qpos()[1] - STANDING_HEIGHT, self.data.qpos()[2]])
    }

    /// Defines the standing pose: the knee and foot targets (both legs alike; hip pitch at
    /// `home`, roll and yaw at zero) are found by a secant-Newton search so that the robot, set down by
    /// [`set_down`](Self::set_down), stands alone with its pelvis level at
    /// [`STANDING_HEIGHT`]. The settled state is the standing pose, those targets the
    /// scripted controller's. Computed once per process.
    pub(super) fn settle_standing_pose(&mut self) -> Result<()> {
        // Start where a coarse search over target offsets found level, balanced stances.
        let mut delta = [-0.04, -0.117];
        let mut residual = self
            .stance_residual(delta)
            .ok_or_else(|| RlError::InvalidConfig("Cassie fell while being set down".into()))?;
        for _ in 0..10 {
            // Millimetre and milliradian accuracy: the settled state is only at rest to about that.
            if residual[0].abs() < 3e-3 && residual[1].abs() < 3e-3 {
                break;
            }
            let h = 1e-2;
            let mut jac = [[0.0; 2]; 2];
            for k in 0..2 {
                let mut d = delta;
                d[k] += h;
                let r = self.stance_residual(d).ok_or_else(|| {
                    RlError::InvalidConfig("Cassie fell while searching its stance".into())
                })?;
                for i in 0..2 {
                    jac[i][k] = (r[i] - residual[i]) / h;
                }
            }
            let det = jac[0][0] * jac[1][1] - jac[0][1] * jac[1][0];
            if det.abs() < 1e-12 {
                break;
            }
            let step = [
                (jac[1][1] * residual[0] - jac[0][1] * residual[1]) / det,
                (-jac[1][0] * residual[0] + jac[0][0] * residual[1]) / det,
            ];
            // Backtrack until the stance holds and the residual shrinks.
            let mut scale = 1.0;
            loop {
                let candidate = [delta[0] - scale * step[0], delta[1] - scale * step[1]];
                if let Some(r) = self.stance_residual(candidate)
                    && r[0].hypot(r[1]) < residual[0].hypot(residual[1])
                {
                    (delta, residual) = (candidate, r);
                    break;
                }
                scale /= 2.0;
                if scale < 1e-2 {
                    return Err(RlError::InvalidConfig(format!(
                        "Cassie's stance search stalled at height error {:.4} m, pitch {:.4} rad",
                        residual[0], residual[1]
                    )));
                }
            }
        }
        let targets = self.standing_targets(delta);
        if !self.set_down(&targets) {
            return Err(RlError::InvalidConfig(
                "Cassie fell while being set down".into(),
            ));
        }
        let mut qpos = self.data.qpos().to_vec();
        qpos[0] = 0.0; // stand at the origin
        self.adopt_stance(&qpos, &targets);
        Ok(())
    }
}
