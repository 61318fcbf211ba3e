//! How much push the stance can take without a step: the capture point and its margin
//! inside the feet's support.
//!
//! A standing biped absorbs a push without stepping while its *instantaneous capture point*
//! (Pratt et al. 2006, "Capture point: a step toward humanoid push recovery") stays over the
//! interval the feet touch: `xi = x_com + v_com / omega`, `omega = sqrt(g / z_com)`, the
//! point the linear inverted pendulum comes to rest over. A push of impulse `J` moves it
//! by `J / (m omega)`; the distance from it to the nearer end of the support is the push the
//! stance can still take that way (Koolen et al. 2012, "Capturability-based analysis and
//! control of legged locomotion, part 1"). Feet side by side support only a foot's length
//! (0.17 m heel to toe); a staggered stance several times that.

use super::CassieStand;

impl CassieStand {
    /// The instantaneous capture point's world x (m): the centre of mass's x plus its
    /// horizontal velocity over `sqrt(g / z_com)`, with the model's own gravity.
    pub fn capture_point_x(&self) -> f64 {
        let [x, _, z] = self.centre_of_mass();
        let g = self.model.opt().gravity[2].abs();
        x + self.centre_of_mass_velocity_x() / (g / z.max(1e-3)).sqrt()
    }

    /// The world x interval (back, front) spanned by the heels and toes of the feet that
    /// touch the ground (m); `None` when neither foot does.
    pub fn support_interval(&self) -> Option<[f64; 2]> {
        let site_xpos = self.data.site_xpos();
        let forces = self.foot_contact_forces();
        self.sites
            .iter()
            .zip(forces)
            .filter(|(_, force)| *force > 0.0)
            .flat_map(|([_, heel, toe], _)| [site_xpos[*heel][0], site_xpos[*toe][0]])
            .fold(None, |interval, x| match interval {
                None => Some([x, x]),
                Some([back, front]) => Some([f64::min(back, x), f64::max(front, x)]),
            })
    }

    /// The capture point's distance inside the support (m): to the nearer end of
    /// [`CassieStand::support_interval`], negative outside it, `-f64::INFINITY` in the air.
    ///
    /// ```no_run
    /// use rl_core::Env;
    /// let mut env = rl_envs::cassie::CassieStand::new(rl_envs::cassie::CassieActionSpace::Torque)?;
    /// env.reset(Some(0));
    /// // Standing still with the feet side by side: inside a foot's length.
    /// let margin = env.support_margin();
    /// assert!(margin > 0.0 && margin < 0.15);
    /// # Ok::<(), rl_core::RlError>(())
    /// ```
    pub fn support_margin(&self) -> f64 {
        match self.support_interval() {
            None => f64::NEG_INFINITY,
            Some([back, front]) => {
                let xi = self.capture_point_x();
                f64::min(xi - back, front - xi)
            }
        }
    }
}
