//! `Hopper-v5`: a one-legged hopper (torso, thigh, leg, foot) hopping forward.

use super::task_spec::{HealthyRanges, TaskSpec, VelocityNoise};

/// Our model of Gymnasium's `hopper.xml`, written out: the same capsules (masses and
/// inertias from their volumes at MuJoCo's default density), joints (armature 1, damping 1,
/// the same limits), contact parameters (margin, solimp, solref, condim 1 on the body,
/// condim 3 on the floor, friction 0.9 and 2.0 on the foot), gears of 200, timestep 2 ms,
/// RK4. Lengths keep Gymnasium's decimals (`0.19999999999999996`), so the compiled figures
/// are equal bit for bit.
pub const HOPPER_MJCF: &str = r#"<mujoco model="hopper">
  <compiler angle="degree" inertiafromgeom="true"/>
  <option integrator="RK4" timestep="0.002"/>
  <default>
    <joint armature="1" damping="1" limited="true"/>
    <geom conaffinity="1" condim="1" contype="1" margin="0.001" solimp=".8 .8 .01"
          solref=".02 1"/>
    <motor ctrllimited="true" ctrlrange="-.4 .4"/>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="20 20 .125" pos="0 0 0" conaffinity="1" condim="3"/>
    <body name="torso" pos="0 0 1.25">
      <!-- The planar root: x and z slides about the floor, pitch about the torso. -->
      <joint name="rootx" type="slide" axis="1 0 0" pos="0 0 -1.25" armature="0" damping="0"
             limited="false" stiffness="0"/>
      <joint name="rootz" type="slide" axis="0 0 1" pos="0 0 -1.25" ref="1.25" armature="0"
             damping="0" limited="false" stiffness="0"/>
      <joint name="rooty" type="hinge" axis="0 1 0" pos="0 0 0" armature="0" damping="0"
             limited="false" stiffness="0"/>
      <geom name="torso_geom" type="capsule" size="0.05 0.19999999999999996" friction="0.9"/>
      <body name="thigh" pos="0 0 -0.19999999999999996">
        <joint name="thigh_joint" type="hinge" axis="0 -1 0" pos="0 0 0" range="-150 0"/>
        <geom name="thigh_geom" type="capsule" size="0.05 0.22500000000000003"
              pos="0 0 -0.22500000000000009" friction="0.9"/>
        <body name="leg" pos="0 0 -0.70000000000000007">
          <joint name="leg_joint" type="hinge" axis="0 -1 0" pos="0 0 0.25" range="-150 0"/>
          <geom name="leg_geom" type="capsule" size="0.04 0.25" friction="0.9"/>
          <body name="foot" pos="0.13 0 -0.35">
            <joint name="foot_joint" type="hinge" axis="0 -1 0" pos="-0.13 0 0.1"
                   range="-45 45"/>
            <geom name="foot_geom" type="capsule" size="0.06 0.195" pos="-0.065 0 0.1"
                  quat="0.70710678118654757 0 -0.70710678118654746 0" friction="2.0"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor joint="thigh_joint" gear="200.0" ctrllimited="true" ctrlrange="-1.0 1.0"/>
    <motor joint="leg_joint" gear="200.0" ctrllimited="true" ctrlrange="-1.0 1.0"/>
    <motor joint="foot_joint" gear="200.0" ctrllimited="true" ctrlrange="-1.0 1.0"/>
  </actuator>
</mujoco>
"#;

/// Hopper-v5's constructor defaults.
pub(super) const SPEC: TaskSpec = TaskSpec {
    gymnasium_id: "Hopper-v5",
    mjcf: HOPPER_MJCF,
    frame_skip: 4,
    excluded_positions: 1,
    velocity_clip: Some(10.0),
    forward_reward_weight: 1.0,
    ctrl_cost_weight: 1e-3,
    healthy: Some(HealthyRanges {
        healthy_reward: 1.0,
        z: (0.7, f64::INFINITY),
        angle: (-0.2, 0.2),
        state: Some((-100.0, 100.0)),
    }),
    reset_noise_scale: 5e-3,
    velocity_noise: VelocityNoise::Uniform,
};
