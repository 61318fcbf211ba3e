//! `Walker2d-v5`: a planar biped (torso, two thighs, legs and feet) walking forward.

use super::task_spec::{HealthyRanges, TaskSpec, VelocityNoise};

/// Our model of Gymnasium's `walker2d_v5.xml`, written out: the same capsules at density
/// 1000 (masses and inertias from their volumes), joints (armature 0.01, damping 0.1, the
/// same limits), contacts (condim 3; friction 0.7 on the body, 0.9 on torso and legs, 1.9 on
/// both feet as in v5), gears of 100, timestep 2 ms, RK4. Lengths keep Gymnasium's decimals,
/// so the compiled figures are equal bit for bit.
pub const WALKER2D_MJCF: &str = r#"<mujoco model="walker2d">
  <compiler angle="degree" inertiafromgeom="true"/>
  <option integrator="RK4" timestep="0.002"/>
  <default>
    <joint armature="0.01" damping=".1" limited="true"/>
    <geom conaffinity="0" condim="3" contype="1" density="1000" friction=".7 .1 .1"/>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="40 40 40" pos="0 0 0" conaffinity="1" condim="3"/>
    <body name="torso" pos="0 0 1.25">
      <!-- The planar root: x and z slides about the floor, pitch about the torso. -->
      <joint name="rootx" type="slide" axis="1 0 0" pos="0 0 -1.25" armature="0" damping="0"
             limited="false" stiffness="0"/>
      <joint name="rootz" type="slide" axis="0 0 1" pos="0 0 -1.25" ref="1.25" armature="0"
             damping="0" limited="false" stiffness="0"/>
      <joint name="rooty" type="hinge" axis="0 1 0" pos="0 0 0" armature="0" damping="0"
             limited="false" stiffness="0"/>
      <geom name="torso_geom" type="capsule" size="0.050000000000000003 0.19999999999999996"
            friction="0.9"/>
      <body name="thigh" pos="0 0 -0.19999999999999996">
        <joint name="thigh_joint" type="hinge" axis="0 -1 0" pos="0 0 0" range="-150 0"/>
        <geom name="thigh_geom" type="capsule" size="0.050000000000000003 0.22500000000000003"
              pos="0 0 -0.22500000000000009" friction="0.9"/>
        <body name="leg" pos="0 0 -0.70000000000000007">
          <joint name="leg_joint" type="hinge" axis="0 -1 0" pos="0 0 0.25" range="-150 0"/>
          <geom name="leg_geom" type="capsule" size="0.040000000000000001 0.25" friction="0.9"/>
          <body name="foot" pos="0.20000000000000001 0 -0.34999999999999998">
            <joint name="foot_joint" type="hinge" axis="0 -1 0"
                   pos="-0.20000000000000001 0 0.10000000000000001" range="-45 45"/>
            <geom name="foot_geom" type="capsule"
                  size="0.059999999999999998 0.10000000000000001"
                  pos="-0.10000000000000001 0 0.10000000000000001"
                  quat="0.70710678118654757 0 -0.70710678118654746 0" friction="1.9"/>
          </body>
        </body>
      </body>
      <body name="thigh_left" pos="0 0 -0.19999999999999996">
        <joint name="thigh_left_joint" type="hinge" axis="0 -1 0" pos="0 0 0" range="-150 0"/>
        <geom name="thigh_left_geom" type="capsule"
              size="0.050000000000000003 0.22500000000000003" pos="0 0 -0.22500000000000009"
              friction="0.9"/>
        <body name="leg_left" pos="0 0 -0.70000000000000007">
          <joint name="leg_left_joint" type="hinge" axis="0 -1 0" pos="0 0 0.25"
                 range="-150 0"/>
          <geom name="leg_left_geom" type="capsule" size="0.040000000000000001 0.25"
                friction="0.9"/>
          <body name="foot_left" pos="0.20000000000000001 0 -0.34999999999999998">
            <joint name="foot_left_joint" type="hinge" axis="0 -1 0"
                   pos="-0.20000000000000001 0 0.10000000000000001" range="-45 45"/>
            <geom name="foot_left_geom" type="capsule"
                  size="0.059999999999999998 0.10000000000000001"
                  pos="-0.10000000000000001 0 0.10000000000000001"
                  quat="0.70710678118654757 0 -0.70710678118654746 0" friction="1.9"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor joint="thigh_joint" gear="100" ctrllimited="true" ctrlrange="-1.0 1.0"/>
    <motor joint="leg_joint" gear="100" ctrllimited="true" ctrlrange="-1.0 1.0"/>
    <motor joint="foot_joint" gear="100" ctrllimited="true" ctrlrange="-1.0 1.0"/>
    <motor joint="thigh_left_joint" gear="100" ctrllimited="true" ctrlrange="-1.0 1.0"/>
    <motor joint="leg_left_joint" gear="100" ctrllimited="true" ctrlrange="-1.0 1.0"/>
    <motor joint="foot_left_joint" gear="100" ctrllimited="true" ctrlrange="-1.0 1.0"/>
  </actuator>
</mujoco>
"#;

/// Walker2d-v5's constructor defaults.
pub(super) const SPEC: TaskSpec = TaskSpec {
    gymnasium_id: "Walker2d-v5",
    mjcf: WALKER2D_MJCF,
    frame_skip: 4,
    excluded_positions: 1,
    velocity_clip: Some(10.0),
    forward_reward_weight: 1.0,
    ctrl_cost_weight: 1e-3,
    healthy: Some(HealthyRanges {
        healthy_reward: 1.0,
        z: (0.8, 2.0),
        angle: (-1.0, 1.0),
        state: None,
    }),
    reset_noise_scale: 5e-3,
    velocity_noise: VelocityNoise::Uniform,
};
