<?xml version="1.0"?>
<!-- A 0.2 m cube: the free-flying object of the "hole" and "easy" problems.
     One link, origin at the cube centre. -->
<robot name="cube">
  <material name="cube_orange">
    <color rgba="0.95 0.55 0.15 1"/>
  </material>
  <link name="cube">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.006667" ixy="0" ixz="0" iyy="0.006667" iyz="0" izz="0.006667"/>
    </inertial>
    <visual name="cube_visual">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.2 0.2 0.2"/>
      </geometry>
      <material name="cube_orange"/>
    </visual>
    <collision name="cube_collision">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.2 0.2 0.2"/>
      </geometry>
    </collision>
  </link>
</robot>
