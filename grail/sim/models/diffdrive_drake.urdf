<?xml version="1.0"?>
<!--
  GRAIL differential-drive base for Drake (grail/sim/drake_sim.py): the same robot as
  diffdrive.urdf (PyBullet), with Drake's contact properties instead of PyBullet's <contact> tags.
  A test checks that both files give the same masses, inertias and frames.

  Frames: the base link origin is the chassis centre, at wheel-axle height (0.10 m above the
  ground when standing); x forward, y left, z up.
  Numbers the Python side relies on (ROBOTS["diffdrive"] in grail/sim/world.py):
    wheel radius 0.10 m, track width 0.46 m (wheel centres at y = +/-0.23 m),
    joints left_wheel_joint / right_wheel_joint, positive rotation about +y drives forward.
  The wheel actuators (torque-limited velocity control) are added in code from ROBOTS.
  Collision footprint (for maze walls): x +/-0.25 m (chassis), y +/-0.33 m (wheel spheres).
  Total mass 12.4 kg.
-->
<robot name="grail_diffdrive" xmlns:drake="http://drake.mit.edu">

  <material name="grey"><color rgba="0.6 0.6 0.6 1"/></material>
  <material name="black"><color rgba="0.1 0.1 0.1 1"/></material>
  <material name="white"><color rgba="0.9 0.9 0.9 1"/></material>

  <!-- Chassis: 0.50 x 0.40 x 0.10 m, 10 kg; friction 0.5, PyBullet's default for a body -->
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
      <drake:proximity_properties>
        <drake:mu_dynamic value="0.5"/>
        <drake:mu_static value="0.5"/>
      </drake:proximity_properties>
    </collision>
  </link>

  <!-- Driven wheels: r = 0.10 m, 1 kg; collision as a sphere of the wheel radius (one contact
       point under the axle, as in the PyBullet model) -->
  <link name="left_wheel">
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
    <collision>
      <geometry><sphere radius="0.10"/></geometry>
      <drake:proximity_properties>
        <drake:mu_dynamic value="1.0"/>
        <drake:mu_static value="1.0"/>
      </drake:proximity_properties>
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
    <collision>
      <geometry><sphere radius="0.10"/></geometry>
      <drake:proximity_properties>
        <drake:mu_dynamic value="1.0"/>
        <drake:mu_static value="1.0"/>
      </drake:proximity_properties>
    </collision>
  </link>
  <joint name="right_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="right_wheel"/>
    <origin xyz="0 -0.23 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>

  <!-- Casters: spheres r = 0.05 m, 0.2 kg, touching the ground; frictionless so they only hold
       the chassis level and never resist a turn -->
  <link name="front_caster">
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
      <drake:proximity_properties>
        <drake:mu_dynamic value="0.0"/>
        <drake:mu_static value="0.0"/>
      </drake:proximity_properties>
    </collision>
  </link>
  <joint name="front_caster_joint" type="fixed">
    <parent link="base_link"/>
    <child link="front_caster"/>
    <origin xyz="0.20 0 -0.05" rpy="0 0 0"/>
  </joint>

  <link name="back_caster">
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
      <drake:proximity_properties>
        <drake:mu_dynamic value="0.0"/>
        <drake:mu_static value="0.0"/>
      </drake:proximity_properties>
    </collision>
  </link>
  <joint name="back_caster_joint" type="fixed">
    <parent link="base_link"/>
    <child link="back_caster"/>
    <origin xyz="-0.20 0 -0.05" rpy="0 0 0"/>
  </joint>

</robot>
