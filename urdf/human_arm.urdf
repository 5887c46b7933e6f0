<?xml version="1.0"?>
<robot name="human_arm">
  <!-- A seated person's torso, head and right arm, 50th-percentile male lengths (FACTS.md); frame at the right shoulder, x forward, y to their left. Written by tools/make_urdf.py: edit that, not this. -->
  <link name="human_torso">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <mass value="30" />
      <inertia ixx="1.08025" ixy="0" ixz="0" iyy="0.87725" iyz="0" izz="0.445" />
    </inertial>
    <visual>
      <origin xyz="0 0.2 -0.275" rpy="0 0 0" />
      <geometry>
        <box size="0.22 0.36 0.55" />
      </geometry>
      <material name="human_torso_0">
        <color rgba="0.3 0.45 0.7 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="0 0.2 -0.275" rpy="0 0 0" />
      <geometry>
        <box size="0.22 0.36 0.55" />
      </geometry>
    </collision>
  </link>
  <link name="human_head">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <mass value="4.5" />
      <inertia ixx="0.018" ixy="0" ixz="0" iyy="0.018" iyz="0" izz="0.018" />
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.1" />
      </geometry>
      <material name="human_head_0">
        <color rgba="0.87 0.72 0.6 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.1" />
      </geometry>
    </collision>
  </link>
  <link name="human_shoulder_pitch_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <mass value="0.001" />
      <inertia ixx="4e-08" ixy="0" ixz="0" iyy="4e-08" iyz="0" izz="4e-08" />
    </inertial>
  </link>
  <link name="human_shoulder_yaw_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <mass value="0.001" />
      <inertia ixx="4e-08" ixy="0" ixz="0" iyy="4e-08" iyz="0" izz="4e-08" />
    </inertial>
  </link>
  <link name="human_upper_arm">
    <inertial>
      <origin xyz="0.1825 0 0" rpy="0 1.570796327 0" />
      <mass value="2" />
      <inertia ixx="0.0372875" ixy="0" ixz="0" iyy="0.0372875" iyz="0" izz="0.0025" />
    </inertial>
    <visual>
      <origin xyz="0.1825 0 0" rpy="0 1.570796327 0" />
      <geometry>
        <capsule radius="0.05" length="0.365" />
      </geometry>
      <material name="human_upper_arm_0">
        <color rgba="0.3 0.45 0.7 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="0.1825 0 0" rpy="0 1.570796327 0" />
      <geometry>
        <capsule radius="0.05" length="0.365" />
      </geometry>
    </collision>
  </link>
  <link name="human_forearm">
    <inertial>
      <origin xyz="0.145 0 0" rpy="0 1.570796327 0" />
      <mass value="1.2" />
      <inertia ixx="0.01417" ixy="0" ixz="0" iyy="0.01417" iyz="0" izz="0.00096" />
    </inertial>
    <visual>
      <origin xyz="0.145 0 0" rpy="0 1.570796327 0" />
      <geometry>
        <capsule radius="0.04" length="0.29" />
      </geometry>
      <material name="human_forearm_0">
        <color rgba="0.87 0.72 0.6 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="0.145 0 0" rpy="0 1.570796327 0" />
      <geometry>
        <capsule radius="0.04" length="0.29" />
      </geometry>
    </collision>
  </link>
  <link name="human_hand">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <mass value="0.45" />
      <inertia ixx="0.0003046875" ixy="0" ixz="0" iyy="0.001554375" iyz="0" izz="0.0013171875" />
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <box size="0.185 0.03 0.085" />
      </geometry>
      <material name="human_hand_0">
        <color rgba="0.87 0.72 0.6 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <box size="0.185 0.03 0.085" />
      </geometry>
    </collision>
  </link>
  <joint name="human_neck" type="fixed">
    <parent link="human_torso" />
    <child link="human_head" />
    <origin xyz="0 0.2 0.22" rpy="0 0 0" />
  </joint>
  <joint name="human_shoulder_pitch" type="revolute">
    <parent link="human_torso" />
    <child link="human_shoulder_pitch_link" />
    <origin xyz="0 0 0" rpy="0 0 0" />
    <axis xyz="0 1 0" />
    <limit lower="-3.141592654" upper="3.141592654" effort="100" velocity="10" />
  </joint>
  <joint name="human_shoulder_yaw" type="revolute">
    <parent link="human_shoulder_pitch_link" />
    <child link="human_shoulder_yaw_link" />
    <origin xyz="0 0 0" rpy="0 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-3.141592654" upper="3.141592654" effort="100" velocity="10" />
  </joint>
  <joint name="human_shoulder_roll" type="revolute">
    <parent link="human_shoulder_yaw_link" />
    <child link="human_upper_arm" />
    <origin xyz="0 0 0" rpy="0 0 0" />
    <axis xyz="1 0 0" />
    <limit lower="-3.141592654" upper="3.141592654" effort="100" velocity="10" />
  </joint>
  <joint name="human_elbow" type="revolute">
    <parent link="human_upper_arm" />
    <child link="human_forearm" />
    <origin xyz="0.365 0 0" rpy="0 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-3.141592654" upper="3.141592654" effort="100" velocity="10" />
  </joint>
  <joint name="human_wrist" type="fixed">
    <parent link="human_forearm" />
    <child link="human_hand" />
    <origin xyz="0.3825 0 0" rpy="0 0 0" />
  </joint>
</robot>
