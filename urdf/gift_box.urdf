<?xml version="1.0"?>
<robot name="gift_box">
  <!-- A 0.16 x 0.12 x 0.08 m gift box (FACTS.md); static. Written by tools/make_urdf.py: edit that, not this. -->
  <link name="gift_box">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <mass value="0" />
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0" />
    </inertial>
    <visual>
      <origin xyz="0 0 0.04" rpy="0 0 0" />
      <geometry>
        <box size="0.12 0.16 0.08" />
      </geometry>
      <material name="gift_box_0">
        <color rgba="0.75 0.75 0.78 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0.04" rpy="0 0 0" />
      <geometry>
        <box size="0.12 0.16 0.08" />
      </geometry>
    </collision>
  </link>
</robot>
