<?xml version="1.0"?>
<robot name="table">
  <!-- The 1.85 x 0.74 m table, top at 0.735 m (FACTS.md); static. Written by tools/make_urdf.py: edit that, not this. -->
  <link name="table">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <mass value="0" />
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0" />
    </inertial>
    <visual>
      <origin xyz="0 0 0.715" rpy="0 0 0" />
      <geometry>
        <box size="0.74 1.85 0.04" />
      </geometry>
      <material name="table_0">
        <color rgba="0.62 0.45 0.3 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0.715" rpy="0 0 0" />
      <geometry>
        <box size="0.74 1.85 0.04" />
      </geometry>
    </collision>
    <visual>
      <origin xyz="-0.345 -0.9 0.3475" rpy="0 0 0" />
      <geometry>
        <box size="0.05 0.05 0.695" />
      </geometry>
      <material name="table_1">
        <color rgba="0.62 0.45 0.3 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="-0.345 -0.9 0.3475" rpy="0 0 0" />
      <geometry>
        <box size="0.05 0.05 0.695" />
      </geometry>
    </collision>
    <visual>
      <origin xyz="-0.345 0.9 0.3475" rpy="0 0 0" />
      <geometry>
        <box size="0.05 0.05 0.695" />
      </geometry>
      <material name="table_2">
        <color rgba="0.62 0.45 0.3 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="-0.345 0.9 0.3475" rpy="0 0 0" />
      <geometry>
        <box size="0.05 0.05 0.695" />
      </geometry>
    </collision>
    <visual>
      <origin xyz="0.345 -0.9 0.3475" rpy="0 0 0" />
      <geometry>
        <box size="0.05 0.05 0.695" />
      </geometry>
      <material name="table_3">
        <color rgba="0.62 0.45 0.3 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="0.345 -0.9 0.3475" rpy="0 0 0" />
      <geometry>
        <box size="0.05 0.05 0.695" />
      </geometry>
    </collision>
    <visual>
      <origin xyz="0.345 0.9 0.3475" rpy="0 0 0" />
      <geometry>
        <box size="0.05 0.05 0.695" />
      </geometry>
      <material name="table_4">
        <color rgba="0.62 0.45 0.3 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="0.345 0.9 0.3475" rpy="0 0 0" />
      <geometry>
        <box size="0.05 0.05 0.695" />
      </geometry>
    </collision>
  </link>
</robot>
