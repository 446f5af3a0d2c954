<?xml version="1.0"?>
<!--
  GRAIL omnidirectional base (the paper's MOVO has one): a box chassis on four frictionless
  ball contacts, standing in for mecanum/omni wheels. Its drive is a force-limited body-velocity
  controller (grail/sim/pybullet_sim.py; RobotModel.drive = "force" in grail/sim/world.py): every physics step it applies
  a planar force and a yaw torque proportional to the twist error, capped by the motor limits, so
  the base accelerates over a few samples like a real holonomic base and can move sideways.

  Frames: base link origin at the chassis centre, 0.10 m above the ground; x forward, y left, z up.
  Collision footprint: x +/-0.25 m, y +/-0.20 m. Total mass 12 kg.
-->
<robot name="grail_omni">
  <material name="grey"><color rgba="0.6 0.6 0.6 1"/></material>
  <material name="black"><color rgba="0.1 0.1 0.1 1"/></material>

  <!-- Chassis: 0.50 x 0.40 x 0.10 m, 10 kg -->
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="10.0"/>
      <inertia ixx="0.141667" ixy="0" ixz="0" iyy="0.216667" iyz="0" izz="0.341667"/>
    </inertial>
    <visual>
      <geometry><box size="0.50 0.40 0.10"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <geometry><box size="0.50 0.40 0.10"/></geometry>
    </collision>
  </link>

  <link name="front_left_ball">
    <contact>
      <lateral_friction value="0.0"/>
      <rolling_friction value="0.0"/>
      <spinning_friction value="0.0"/>
      <stiffness value="100000"/>
      <damping value="2000"/>
    </contact>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0008" ixy="0" ixz="0" iyy="0.0008" iyz="0" izz="0.0008"/>
    </inertial>
    <visual>
      <geometry><sphere radius="0.05"/></geometry>
      <material name="black"/>
    </visual>
    <collision>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
  </link>
  <joint name="front_left_ball_joint" type="fixed">
    <parent link="base_link"/>
    <child link="front_left_ball"/>
    <origin xyz="0.2 0.15 -0.05" rpy="0 0 0"/>
  </joint>
  <link name="front_right_ball">
    <contact>
      <lateral_friction value="0.0"/>
      <rolling_friction value="0.0"/>
      <spinning_friction value="0.0"/>
      <stiffness value="100000"/>
      <damping value="2000"/>
    </contact>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0008" ixy="0" ixz="0" iyy="0.0008" iyz="0" izz="0.0008"/>
    </inertial>
    <visual>
      <geometry><sphere radius="0.05"/></geometry>
      <material name="black"/>
    </visual>
    <collision>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
  </link>
  <joint name="front_right_ball_joint" type="fixed">
    <parent link="base_link"/>
    <child link="front_right_ball"/>
    <origin xyz="0.2 -0.15 -0.05" rpy="0 0 0"/>
  </joint>
  <link name="back_left_ball">
    <contact>
      <lateral_friction value="0.0"/>
      <rolling_friction value="0.0"/>
      <spinning_friction value="0.0"/>
      <stiffness value="100000"/>
      <damping value="2000"/>
    </contact>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0008" ixy="0" ixz="0" iyy="0.0008" iyz="0" izz="0.0008"/>
    </inertial>
    <visual>
      <geometry><sphere radius="0.05"/></geometry>
      <material name="black"/>
    </visual>
    <collision>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
  </link>
  <joint name="back_left_ball_joint" type="fixed">
    <parent link="base_link"/>
    <child link="back_left_ball"/>
    <origin xyz="-0.2 0.15 -0.05" rpy="0 0 0"/>
  </joint>
  <link name="back_right_ball">
    <contact>
      <lateral_friction value="0.0"/>
      <rolling_friction value="0.0"/>
      <spinning_friction value="0.0"/>
      <stiffness value="100000"/>
      <damping value="2000"/>
    </contact>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0008" ixy="0" ixz="0" iyy="0.0008" iyz="0" izz="0.0008"/>
    </inertial>
    <visual>
      <geometry><sphere radius="0.05"/></geometry>
      <material name="black"/>
    </visual>
    <collision>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
  </link>
  <joint name="back_right_ball_joint" type="fixed">
    <parent link="base_link"/>
    <child link="back_right_ball"/>
    <origin xyz="-0.2 -0.15 -0.05" rpy="0 0 0"/>
  </joint>
</robot>
