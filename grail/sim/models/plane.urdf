<?xml version="1.0"?>
<!--
  GRAIL ground: one static slab (mass 0) whose top face is the ground at z = 0.

  A 200 m x 200 m x 10 m box centred under the origin at z = -5 m, thick enough that no body sinks
  through it. It reaches 100 m each way from the origin (the simulated room's centre, a maze's
  first cell): a maze whose cells reach past that (a lattice of a car's turning radius, ~22 m) is
  refused before it is driven (GROUND_HALF_M in grail/domain/lattice.py). Lateral friction 1, as the
  Drake world's ground (grail/sim/drake_sim.py, GROUND_FRICTION). The visual is the same box, so
  the file needs no mesh.
-->
<robot name="grail_ground">
  <link name="ground_link">
    <contact>
      <lateral_friction value="1"/>
    </contact>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -5" rpy="0 0 0"/>
      <geometry><box size="200 200 10"/></geometry>
      <material name="ground"><color rgba="0.95 0.95 0.95 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 -5" rpy="0 0 0"/>
      <geometry><box size="200 200 10"/></geometry>
    </collision>
  </link>
</robot>
