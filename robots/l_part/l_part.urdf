<?xml version="1.0"?>
<!-- An L-shaped part of 40 x 40 mm bar: the free-flying part of the "crate" problem.
     One link "l_part"; origin at the centre of the long arm, x along the long arm, y along
     the short one, z through the thickness.
     Long arm: 240 x 40 x 40 mm, x in [-0.12, 0.12], y in [-0.02, 0.02];
     short arm: 40 x 100 x 40 mm at the +x end, x in [0.08, 0.12], y in [0.02, 0.12].
     Envelope 240 x 140 x 40 mm. Written by hand (see robots/README.md). -->
<robot name="l_part">
  <material name="l_part_green">
    <color rgba="0.30 0.70 0.35 1"/>
  </material>
  <link name="l_part">
    <inertial>
      <origin xyz="0.02 0.02 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0012" ixy="0" ixz="0" iyy="0.0045" iyz="0" izz="0.0055"/>
    </inertial>
    <visual name="l_part_long_arm_visual">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.24 0.04 0.04"/></geometry>
      <material name="l_part_green"/>
    </visual>
    <visual name="l_part_short_arm_visual">
      <origin xyz="0.10 0.07 0" rpy="0 0 0"/>
      <geometry><box size="0.04 0.10 0.04"/></geometry>
      <material name="l_part_green"/>
    </visual>
    <collision name="l_part_long_arm">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.24 0.04 0.04"/></geometry>
    </collision>
    <collision name="l_part_short_arm">
      <origin xyz="0.10 0.07 0" rpy="0 0 0"/>
      <geometry><box size="0.04 0.10 0.04"/></geometry>
    </collision>
  </link>
</robot>
