<?xml version="1.0"?>
<!-- A box moved on the floor (planar root: x, y, theta): the robot of the "doors" problem.
     One link "planar_box"; origin on the floor under the centre of the box, x along the
     box's length, y across, z up. Box: 0.80 m long (x), 0.40 m wide (y), 0.50 m high (z
     from 0 to 0.50). A visual-only marker on its +x face shows its heading.
     Written by hand (see robots/README.md). -->
<robot name="planar_box">
  <material name="planar_box_blue">
    <color rgba="0.25 0.45 0.85 1"/>
  </material>
  <material name="planar_box_front">
    <color rgba="0.9 0.2 0.2 1"/>
  </material>
  <link name="planar_box">
    <inertial>
      <origin xyz="0 0 0.25" rpy="0 0 0"/>
      <mass value="20.0"/>
      <inertia ixx="0.68" ixy="0" ixz="0" iyy="1.48" iyz="0" izz="1.33"/>
    </inertial>
    <visual name="planar_box_visual">
      <origin xyz="0 0 0.25" rpy="0 0 0"/>
      <geometry><box size="0.80 0.40 0.50"/></geometry>
      <material name="planar_box_blue"/>
    </visual>
    <visual name="planar_box_heading">
      <origin xyz="0.41 0 0.35" rpy="0 0 0"/>
      <geometry><box size="0.02 0.10 0.10"/></geometry>
      <material name="planar_box_front"/>
    </visual>
    <collision name="planar_box_collision">
      <origin xyz="0 0 0.25" rpy="0 0 0"/>
      <geometry><box size="0.80 0.40 0.50"/></geometry>
    </collision>
  </link>
</robot>
