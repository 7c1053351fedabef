<?xml version="1.0"?>
<!-- Bounding box of a walking human, for planar locomotion (x, y, theta).
     One link "character_box"; its origin is on the floor, under the centre of the box,
     x forward (chest direction), y to the left, z up.
     Box: 0.30 m deep (x), 0.50 m wide (y, shoulders), 1.75 m high (z from 0 to 1.75). -->
<robot name="character_box">
  <material name="character_blue">
    <color rgba="0.25 0.45 0.85 0.6"/>
  </material>
  <material name="character_nose">
    <color rgba="0.9 0.2 0.2 1"/>
  </material>
  <link name="character_box">
    <inertial>
      <origin xyz="0 0 0.95" rpy="0 0 0"/>
      <mass value="70.0"/>
      <inertia ixx="18.8" ixy="0" ixz="0" iyy="18.4" iyz="0" izz="2.0"/>
    </inertial>
    <visual name="character_box_visual">
      <origin xyz="0 0 0.875" rpy="0 0 0"/>
      <geometry>
        <box size="0.30 0.50 1.75"/>
      </geometry>
      <material name="character_blue"/>
    </visual>
    <!-- A small marker on the chest shows which way the character faces (visual only). -->
    <visual name="character_box_heading">
      <origin xyz="0.17 0 1.45" rpy="0 0 0"/>
      <geometry>
        <box size="0.04 0.10 0.10"/>
      </geometry>
      <material name="character_nose"/>
    </visual>
    <collision name="character_box_collision">
      <origin xyz="0 0 0.875" rpy="0 0 0"/>
      <geometry>
        <box size="0.30 0.50 1.75"/>
      </geometry>
    </collision>
  </link>
</robot>
