<?xml version="1.0"?>
<!-- Bounding cylinder of a walking human, for the 2-DoF (x, y) interactive mode: a
     vertical cylinder of radius 0.28 m standing on the floor, z from 0 to 1.75 m.
     One link "character_cylinder"; its origin is on the floor, on the cylinder axis. -->
<robot name="character_cylinder">
  <material name="character_blue">
    <color rgba="0.25 0.45 0.85 0.6"/>
  </material>
  <link name="character_cylinder">
    <inertial>
      <origin xyz="0 0 0.95" rpy="0 0 0"/>
      <mass value="70.0"/>
      <inertia ixx="19.2" ixy="0" ixz="0" iyy="19.2" iyz="0" izz="2.7"/>
    </inertial>
    <visual name="character_cylinder_visual">
      <origin xyz="0 0 0.875" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.28" length="1.75"/>
      </geometry>
      <material name="character_blue"/>
    </visual>
    <collision name="character_cylinder_collision">
      <origin xyz="0 0 0.875" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.28" length="1.75"/>
      </geometry>
    </collision>
  </link>
</robot>
