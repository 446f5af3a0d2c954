<?xml version="1.0"?>
<!--
  GRAIL differential-drive base: a box chassis, two driven wheels on continuous joints and two
  frictionless caster spheres (front and back).

  Frames: the base link origin is the chassis centre, at wheel-axle height (0.10 m above the
  ground when standing); x forward, y left, z up. The base inertial frame coincides with the link
  origin, so PyBullet's base position/velocity are those of the chassis centre.

  Numbers the Python side relies on (grail/sim/world.py, ROBOTS["diffdrive"]):
    wheel radius 0.10 m, track width 0.46 m (wheel centres at y = +/-0.23 m),
    joints left_wheel_joint / right_wheel_joint, positive rotation about +y drives forward.
  Collision footprint (for maze walls): x +/-0.25 m (chassis), y +/-0.33 m (wheel spheres).
  Total mass 12.4 kg.
-->
<robot name="grail_diffdrive">

  <material name="grey"><color rgba="0.6 0.6 0.6 1"/></material>
  <material name="black"><color rgba="0.1 0.1 0.1 1"/></material>
  <material name="white"><color rgba="0.9 0.9 0.9 1"/></material>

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

  <!-- Driven wheels: r = 0.10 m, width 0.04 m, 1 kg; the visual cylinder's axis is turned onto y -->
  <link name="left_wheel">
    <contact>
      <lateral_friction value="1.0"/>
      <rolling_friction value="0.0"/>
      <spinning_friction value="0.0"/>
    </contact>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.002633" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.002633"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.10" length="0.04"/></geometry>
      <material name="black"/>
    </visual>
    <!-- Collision as a sphere of the wheel radius: Bullet's cylinder-on-plane contact jumps between
         rim points and makes the chassis chatter; a sphere touches at one point under the axle. -->
    <collision>
      <geometry><sphere radius="0.10"/></geometry>
    </collision>
  </link>
  <joint name="left_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="left_wheel"/>
    <origin xyz="0 0.23 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>

  <link name="right_wheel">
    <contact>
      <lateral_friction value="1.0"/>
      <rolling_friction value="0.0"/>
      <spinning_friction value="0.0"/>
    </contact>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.002633" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.002633"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.10" length="0.04"/></geometry>
      <material name="black"/>
    </visual>
    <!-- Collision as a sphere of the wheel radius: Bullet's cylinder-on-plane contact jumps between
         rim points and makes the chassis chatter; a sphere touches at one point under the axle. -->
    <collision>
      <geometry><sphere radius="0.10"/></geometry>
    </collision>
  </link>
  <joint name="right_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="right_wheel"/>
    <origin xyz="0 -0.23 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>

  <!-- Casters: spheres r = 0.05 m, 0.2 kg, touching the ground; no friction so they only hold
       the chassis level and never resist a turn. Their contact is stiff but not rigid (a small
       suspension): with four rigid contacts Bullet gives the casters most of the weight, the
       wheels then slip under the motor torque and every speed change takes ~0.5 s. -->
  <link name="front_caster">
    <contact>
      <lateral_friction value="0.0"/>
      <rolling_friction value="0.0"/>
      <spinning_friction value="0.0"/>
      <stiffness value="100000"/>
      <damping value="2000"/>
    </contact>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0002"/>
    </inertial>
    <visual>
      <geometry><sphere radius="0.05"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
  </link>
  <joint name="front_caster_joint" type="fixed">
    <parent link="base_link"/>
    <child link="front_caster"/>
    <origin xyz="0.20 0 -0.05" rpy="0 0 0"/>
  </joint>

  <link name="back_caster">
    <contact>
      <lateral_friction value="0.0"/>
      <rolling_friction value="0.0"/>
      <spinning_friction value="0.0"/>
      <stiffness value="100000"/>
      <damping value="2000"/>
    </contact>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0002"/>
    </inertial>
    <visual>
      <geometry><sphere radius="0.05"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
  </link>
  <joint name="back_caster_joint" type="fixed">
    <parent link="base_link"/>
    <child link="back_caster"/>
    <origin xyz="-0.20 0 -0.05" rpy="0 0 0"/>
  </joint>

</robot>
