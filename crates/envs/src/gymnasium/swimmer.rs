//! `Swimmer-v5`: three capsules linked by two motors, swimming in a viscous fluid.

use super::task_spec::{TaskSpec, VelocityNoise};

/// Our model of Gymnasium's `swimmer.xml`, written out: the same three capsules at density
/// 1000, free to slide and turn in the plane, joints with armature 0.1 (the two motors'
/// limited to +-100 degrees), no contacts, the fluid (density 4000, viscosity 0.1), gears
/// of 150, timestep 10 ms, RK4.
pub const SWIMMER_MJCF: &str = r#"<mujoco model="swimmer">
  <compiler angle="degree" inertiafromgeom="true"/>
  <option density="4000" integrator="RK4" timestep="0.01" viscosity="0.1"/>
  <default>
    <geom conaffinity="0" condim="1" contype="0"/>
    <joint armature="0.1"/>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="40 40 0.1" pos="0 0 -0.1" condim="3"/>
    <body name="torso" pos="0 0 0">
      <geom type="capsule" fromto="1.5 0 0 0.5 0 0" size="0.1" density="1000"/>
      <joint name="slider1" type="slide" axis="1 0 0" pos="0 0 0"/>
      <joint name="slider2" type="slide" axis="0 1 0" pos="0 0 0"/>
      <joint name="free_body_rot" type="hinge" axis="0 0 1" pos="0 0 0"/>
      <body name="mid" pos="0.5 0 0">
        <geom type="capsule" fromto="0 0 0 -1 0 0" size="0.1" density="1000"/>
        <joint name="motor1_rot" type="hinge" axis="0 0 1" pos="0 0 0" limited="true"
               range="-100 100"/>
        <body name="back" pos="-1 0 0">
          <geom type="capsule" fromto="0 0 0 -1 0 0" size="0.1" density="1000"/>
          <joint name="motor2_rot" type="hinge" axis="0 0 1" pos="0 0 0" limited="true"
                 range="-100 100"/>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor joint="motor1_rot" gear="150.0" ctrllimited="true" ctrlrange="-1 1"/>
    <motor joint="motor2_rot" gear="150.0" ctrllimited="true" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
"#;

/// Swimmer-v5's constructor defaults: x and y left out of the observation, uniform noise.
pub(super) const SPEC: TaskSpec = TaskSpec {
    gymnasium_id: "Swimmer-v5",
    mjcf: SWIMMER_MJCF,
    frame_skip: 4,
    excluded_positions: 2,
    velocity_clip: None,
    forward_reward_weight: 1.0,
    ctrl_cost_weight: 1e-4,
    healthy: None,
    reset_noise_scale: 0.1,
    velocity_noise: VelocityNoise::Uniform,
};
