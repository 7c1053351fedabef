<?xml version="1.0"?>
<!-- A flat key-like plate, 3 mm thick: the free-flying part of the "slot" problem.
     One link "key"; origin at the middle of the blade's root (where it meets the bow),
     x along the key (bow at -x, tip at +x), y across, z through its thickness.
     Bow: a round head, diameter 20 mm (x in [-0.030, -0.010]); blade 50 mm x 8 mm
     (x in [-0.012, 0.038], y in [-0.004, 0.004]); a bit (tooth) 12 mm x 6 mm on the left
     of the blade (x in [0.020, 0.032], y in [0.004, 0.010]). Envelope 68 x 20 x 3 mm.
     Written by hand (see robots/README.md). -->
<robot name="key">
  <material name="key_brass">
    <color rgba="0.80 0.66 0.30 1"/>
  </material>
  <link name="key">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.006"/>
      <inertia ixx="0.0000002" ixy="0" ixz="0" iyy="0.0000016" iyz="0" izz="0.0000018"/>
    </inertial>
    <visual name="key_bow_visual">
      <origin xyz="-0.02 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.01" length="0.003"/></geometry>
      <material name="key_brass"/>
    </visual>
    <visual name="key_blade_visual">
      <origin xyz="0.013 0 0" rpy="0 0 0"/>
      <geometry><box size="0.05 0.008 0.003"/></geometry>
      <material name="key_brass"/>
    </visual>
    <visual name="key_bit_visual">
      <origin xyz="0.026 0.007 0" rpy="0 0 0"/>
      <geometry><box size="0.012 0.006 0.003"/></geometry>
      <material name="key_brass"/>
    </visual>
    <collision name="key_bow">
      <origin xyz="-0.02 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.01" length="0.003"/></geometry>
    </collision>
    <collision name="key_blade">
      <origin xyz="0.013 0 0" rpy="0 0 0"/>
      <geometry><box size="0.05 0.008 0.003"/></geometry>
    </collision>
    <collision name="key_bit">
      <origin xyz="0.026 0.007 0" rpy="0 0 0"/>
      <geometry><box size="0.012 0.006 0.003"/></geometry>
    </collision>
  </link>
</robot>
