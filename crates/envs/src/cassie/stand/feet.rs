//! What the feet do: where they are, how fast they move and how hard they press on the
//! ground. Standing does not need it; walking's reward and gait metrics do
//! ([`crate::cassie::CassieWalk`]).

use mujoco_rs::prelude::*;

use super::CassieStand;

impl CassieStand {
    /// Each foot's mid-sole point (left, then right): world x and z (m).
    pub fn foot_positions(&self) -> [[f64; 2]; 2] {
        let site_xpos = self.data.site_xpos();
        self.sites.map(|[mid, _, _]| {
            let p = site_xpos[mid];
            [p[0], p[2]]
        })
    }

    /// Each foot's mid-sole point (left, then right): world x and z velocity (m/s).
    pub fn foot_velocities(&self) -> [[f64; 2]; 2] {
        self.sites.map(|[mid, _, _]| {
            let v = self
                .data
                .object_velocity(MjtObjBase::mjOBJ_SITE, mid, false);
            [v[3], v[5]]
        })
    }

    /// The normal force (N) the ground exerts on each foot (left, then right): the sum over
    /// the contacts between the foot body's geoms and the world's (the floor), as of the
    /// last physics step. A foot touching the other leg does not count.
    pub fn foot_contact_forces(&self) -> [f64; 2] {
        let geom_body = self.model.geom_bodyid();
        let mut forces = [0.0; 2];
        for (i, contact) in self.data.contact().iter().enumerate() {
            let bodies = contact.geom.map(|g| geom_body[g as usize] as usize);
            if !bodies.contains(&0) {
                continue;
            }
            for (force, &foot) in forces.iter_mut().zip(&self.foot_bodies) {
                if bodies.contains(&foot) {
                    // The contact frame's first axis is the normal.
                    *force += self.data.contact_force(i)[0].abs();
                }
            }
        }
        forces
    }

    /// Generalised velocities (`qvel`): the pelvis's x, z and pitch rates first.
    pub fn qvel(&self) -> &[f64] {
        self.data.qvel()
    }
}
