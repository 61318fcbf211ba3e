//! The test rig: a virtual fixture that holds the pelvis, so that the legs can be exercised
//! in the air.

use super::CassieStand;

/// Physics steps of the test rig's relaxation to rest, and the factor that bleeds the
/// velocities after each of them (a 10 ms time constant).
const RELAX_STEPS: usize = 2000;
const RELAX_DECAY: f64 = 0.95;

/// The test rig's virtual fixture: PD gains per pelvis joint and the pose it holds.
#[derive(Clone, Copy, Debug)]
pub(super) struct PelvisHold {
    pose: [f64; 3],
    kp: [f64; 3],
    kd: [f64; 3],
}

impl CassieStand {
    /// Hangs the robot on a test rig with its pelvis held at `pose` (x, z, pitch): the legs
    /// in the standing posture, then relaxed to rest under gravity (springs included) with
    /// the joint PD holding the standing angles, by 1 s of physics with the velocities
    /// bled by 5% after every step. From then on a stiff virtual fixture holds the pelvis and the
    /// operational-space controller knows it is held, until
    /// [`release_from_rig`](Self::release_from_rig). Used to test the controller with the
    /// feet in the air; returns the observation.
    ///
    /// The fixture is a critically damped PD per pelvis joint, as stiff as explicit
    /// integration at 0.5 ms allows: damping = half the joint's apparent inertia
    /// (`1 / (M^-1)_ii` in the current state, the legs free) over the time step.
    pub fn hang_on_rig(&mut self, pose: [f64; 3]) -> Vec<f32> {
        let mut qpos = self.stand.clone();
        qpos[..3].copy_from_slice(&pose);
        self.set_state(&qpos);
        let nv = self.model.ffi().nv as usize;
        let mut m = vec![0.0; nv * nv];
        self.data.full_m(&mut m).expect("buffer is nv x nv");
        let inverse = nalgebra::DMatrix::from_row_slice(nv, nv, &m)
            .cholesky()
            .map(|c| c.inverse());
        let dt = self.model.opt().timestep;
        let (mut kp, mut kd) = ([0.0; 3], [0.0; 3]);
        for i in 0..3 {
            let apparent = inverse.as_ref().map_or(1e-3, |inv| 1.0 / inv[(i, i)]);
            kd[i] = 0.5 * apparent / dt;
            kp[i] = kd[i] * kd[i] / (4.0 * apparent);
        }
        let hold = PelvisHold { pose, kp, kd };
        self.pelvis_hold = Some(hold);
        // Roll and yaw at zero, as the env's servo holds them; the rest at the standing angles.
        let targets: Vec<f64> = self
            .motors
            .iter()
            .map(|m| if m.gain < 2 { 0.0 } else { self.stand[m.qpos] })
            .collect();
        for _ in 0..RELAX_STEPS {
            let torques = self.pd_torques(&targets);
            self.apply_torques(&torques);
            self.apply_pelvis_hold(hold);
            self.data.step();
            self.data
                .qvel_mut()
                .iter_mut()
                .for_each(|v| *v *= RELAX_DECAY);
        }
        self.data.forward();
        self.start_episode()
    }

    /// Takes the robot off the test rig: the pelvis is free again.
    pub fn release_from_rig(&mut self) {
        self.pelvis_hold = None;
        self.data.qfrc_applied_mut()[..3].fill(0.0);
    }

    pub(super) fn apply_pelvis_hold(&mut self, hold: PelvisHold) {
        let (q, v) = (self.data.qpos(), self.data.qvel());
        let force: [f64; 3] =
            std::array::from_fn(|i| hold.kp[i] * (hold.pose[i] - q[i]) - hold.kd[i] * v[i]);
        self.data.qfrc_applied_mut()[..3].copy_from_slice(&force);
    }
}
