<?xml version="1.0"?>
<robot name="herb">
  <!-- HERB-like: Barrett WAM 7-DOF kinematics (standard DH), joint limits, HERB's speeds, link masses (FACTS.md); BarrettHand-sized hands; a marker in the right hand. Written by tools/make_urdf.py: edit that, not this. -->
  <link name="herb_base">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <mass value="100" />
      <inertia ixx="3.634166667" ixy="0" ixz="0" iyy="4.020833333" iyz="0" izz="5.613333333" />
    </inertial>
    <visual>
      <origin xyz="-0.05 0 0.175" rpy="0 0 0" />
      <geometry>
        <box size="0.6 0.56 0.35" />
      </geometry>
      <material name="herb_base_0">
        <color rgba="0.75 0.75 0.78 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="-0.05 0 0.175" rpy="0 0 0" />
      <geometry>
        <box size="0.6 0.56 0.35" />
      </geometry>
    </collision>
    <visual>
      <origin xyz="-0.12 0 0.8" rpy="0 0 0" />
      <geometry>
        <box size="0.28 0.44 0.95" />
      </geometry>
      <material name="herb_base_1">
        <color rgba="0.75 0.75 0.78 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="-0.12 0 0.8" rpy="0 0 0" />
      <geometry>
        <box size="0.28 0.44 0.95" />
      </geometry>
    </collision>
    <visual>
      <origin xyz="-0.1 0 1.375" rpy="0 0 0" />
      <geometry>
        <box size="0.06 0.06 0.2" />
      </geometry>
      <material name="herb_base_2">
        <color rgba="0.75 0.75 0.78 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="-0.1 0 1.375" rpy="0 0 0" />
      <geometry>
        <box size="0.06 0.06 0.2" />
      </geometry>
    </collision>
    <visual>
      <origin xyz="-0.08 0 1.515" rpy="0 0 0" />
      <geometry>
        <box size="0.1 0.3 0.08" />
      </geometry>
      <material name="herb_base_3">
        <color rgba="0.75 0.75 0.78 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="-0.08 0 1.515" rpy="0 0 0" />
      <geometry>
        <box size="0.1 0.3 0.08" />
      </geometry>
    </collision>
  </link>
  <link name="right_wam_base">
    <inertial>
      <origin xyz="0 0 -0.22" rpy="0 0 0" />
      <mass value="9.97" />
      <inertia ixx="0.08939766667" ixy="0" ixz="0" iyy="0.08939766667" iyz="0" izz="0.06646666667" />
    </inertial>
    <visual>
      <origin xyz="0 0 -0.22" rpy="0 0 0" />
      <geometry>
        <box size="0.2 0.2 0.26" />
      </geometry>
      <material name="right_wam_base_0">
        <color rgba="0.25 0.25 0.28 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 -0.22" rpy="0 0 0" />
      <geometry>
        <box size="0.2 0.2 0.26" />
      </geometry>
    </collision>
  </link>
  <link name="right_wam_link1">
    <inertial>
      <origin xyz="0 0 -0.06" rpy="0 0 0" />
      <mass value="10.77" />
      <inertia ixx="0.039849" ixy="0" ixz="0" iyy="0.039849" iyz="0" izz="0.05385" />
    </inertial>
    <visual>
      <origin xyz="0 0 -0.06" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.1" length="0.12" />
      </geometry>
      <material name="right_wam_link1_0">
        <color rgba="0.75 0.75 0.78 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 -0.06" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.1" length="0.12" />
      </geometry>
    </collision>
  </link>
  <link name="right_wam_link2">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <mass value="3.87" />
      <inertia ixx="0.0222912" ixy="0" ixz="0" iyy="0.0222912" iyz="0" izz="0.0222912" />
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.12" />
      </geometry>
      <material name="right_wam_link2_0">
        <color rgba="0.75 0.75 0.78 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.12" />
      </geometry>
    </collision>
  </link>
  <link name="right_wam_link3">
    <inertial>
      <origin xyz="0 0 0.31" rpy="0 0 0" />
      <mass value="1.8" />
      <inertia ixx="0.03912" ixy="0" ixz="0" iyy="0.03912" iyz="0" izz="0.00324" />
    </inertial>
    <visual>
      <origin xyz="0 0 0.31" rpy="0 0 0" />
      <geometry>
        <capsule radius="0.06" length="0.38" />
      </geometry>
      <material name="right_wam_link3_0">
        <color rgba="0.75 0.75 0.78 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0.31" rpy="0 0 0" />
      <geometry>
        <capsule radius="0.06" length="0.38" />
      </geometry>
    </collision>
  </link>
  <link name="right_wam_link4">
    <inertial>
      <origin xyz="-0.045 -0.15 0" rpy="1.570796327 0 0" />
      <mass value="2.4" />
      <inertia ixx="0.018035" ixy="0" ixz="0" iyy="0.018035" iyz="0" izz="0.00243" />
    </inertial>
    <visual>
      <origin xyz="-0.045 -0.15 0" rpy="1.570796327 0 0" />
      <geometry>
        <capsule radius="0.045" length="0.2" />
      </geometry>
      <material name="right_wam_link4_0">
        <color rgba="0.75 0.75 0.78 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="-0.045 -0.15 0" rpy="1.570796327 0 0" />
      <geometry>
        <capsule radius="0.045" length="0.2" />
      </geometry>
    </collision>
    <visual>
      <origin xyz="-0.0225 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.07" />
      </geometry>
      <material name="right_wam_link4_1">
        <color rgba="0.75 0.75 0.78 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="-0.0225 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.07" />
      </geometry>
    </collision>
  </link>
  <link name="right_wam_link5">
    <inertial>
      <origin xyz="0 0 0.25" rpy="0 0 0" />
      <mass value="0.124" />
      <inertia ixx="9.9975e-05" ixy="0" ixz="0" iyy="9.9975e-05" iyz="0" izz="0.00012555" />
    </inertial>
    <visual>
      <origin xyz="0 0 0.25" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.045" length="0.06" />
      </geometry>
      <material name="right_wam_link5_0">
        <color rgba="0.25 0.25 0.28 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0.25" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.045" length="0.06" />
      </geometry>
    </collision>
  </link>
  <link name="right_wam_link6">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <mass value="0.418" />
      <inertia ixx="0.000418" ixy="0" ixz="0" iyy="0.000418" iyz="0" izz="0.000418" />
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.05" />
      </geometry>
      <material name="right_wam_link6_0">
        <color rgba="0.25 0.25 0.28 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.05" />
      </geometry>
    </collision>
  </link>
  <link name="right_wam_link7">
    <inertial>
      <origin xyz="0 0 0.03" rpy="0 0 0" />
      <mass value="0.069" />
      <inertia ixx="4.83e-05" ixy="0" ixz="0" iyy="4.83e-05" iyz="0" izz="5.52e-05" />
    </inertial>
    <visual>
      <origin xyz="0 0 0.03" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.04" length="0.06" />
      </geometry>
      <material name="right_wam_link7_0">
        <color rgba="0.25 0.25 0.28 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0.03" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.04" length="0.06" />
      </geometry>
    </collision>
  </link>
  <link name="right_hand_palm">
    <inertial>
      <origin xyz="0 0 0.0435" rpy="0 0 0" />
      <mass value="0.71" />
      <inertia ixx="0.00080727" ixy="0" ixz="0" iyy="0.00080727" iyz="0" izz="0.000718875" />
    </inertial>
    <visual>
      <origin xyz="0 0 0.0435" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.045" length="0.087" />
      </geometry>
      <material name="right_hand_palm_0">
        <color rgba="0.25 0.25 0.28 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0.0435" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.045" length="0.087" />
      </geometry>
    </collision>
  </link>
  <link name="right_finger_1">
    <inertial>
      <origin xyz="0 0 0.0615" rpy="0 0 0" />
      <mass value="0.15" />
      <inertia ixx="0.0001945125" ixy="0" ixz="0" iyy="0.0001945125" iyz="0" izz="1.08e-05" />
    </inertial>
    <visual>
      <origin xyz="0 0 0.0615" rpy="0 0 0" />
      <geometry>
        <capsule radius="0.012" length="0.099" />
      </geometry>
      <material name="right_finger_1_0">
        <color rgba="0.25 0.25 0.28 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0.0615" rpy="0 0 0" />
      <geometry>
        <capsule radius="0.012" length="0.099" />
      </geometry>
    </collision>
  </link>
  <link name="right_finger_2">
    <inertial>
      <origin xyz="0 0 0.0615" rpy="0 0 0" />
      <mass value="0.15" />
      <inertia ixx="0.0001945125" ixy="0" ixz="0" iyy="0.0001945125" iyz="0" izz="1.08e-05" />
    </inertial>
    <visual>
      <origin xyz="0 0 0.0615" rpy="0 0 0" />
      <geometry>
        <capsule radius="0.012" length="0.099" />
      </geometry>
      <material name="right_finger_2_0">
        <color rgba="0.25 0.25 0.28 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0.0615" rpy="0 0 0" />
      <geometry>
        <capsule radius="0.012" length="0.099" />
      </geometry>
    </collision>
  </link>
  <link name="right_finger_3">
    <inertial>
      <origin xyz="0 0 0.0615" rpy="0 0 0" />
      <mass value="0.15" />
      <inertia ixx="0.0001945125" ixy="0" ixz="0" iyy="0.0001945125" iyz="0" izz="1.08e-05" />
    </inertial>
    <visual>
      <origin xyz="0 0 0.0615" rpy="0 0 0" />
      <geometry>
        <capsule radius="0.012" length="0.099" />
      </geometry>
      <material name="right_finger_3_0">
        <color rgba="0.25 0.25 0.28 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0.0615" rpy="0 0 0" />
      <geometry>
        <capsule radius="0.012" length="0.099" />
      </geometry>
    </collision>
  </link>
  <link name="right_stamp">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <mass value="0.02" />
      <inertia ixx="1.866666667e-05" ixy="0" ixz="0" iyy="1.866666667e-05" iyz="0" izz="4e-06" />
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.02" length="0.1" />
      </geometry>
      <material name="right_stamp_0">
        <color rgba="0.8 0.1 0.1 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.02" length="0.1" />
      </geometry>
    </collision>
  </link>
  <link name="right_stamp_tip">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <mass value="0.001" />
      <inertia ixx="4e-08" ixy="0" ixz="0" iyy="4e-08" iyz="0" izz="4e-08" />
    </inertial>
  </link>
  <link name="left_wam_base">
    <inertial>
      <origin xyz="0 0 -0.22" rpy="0 0 0" />
      <mass value="9.97" />
      <inertia ixx="0.08939766667" ixy="0" ixz="0" iyy="0.08939766667" iyz="0" izz="0.06646666667" />
    </inertial>
    <visual>
      <origin xyz="0 0 -0.22" rpy="0 0 0" />
      <geometry>
        <box size="0.2 0.2 0.26" />
      </geometry>
      <material name="left_wam_base_0">
        <color rgba="0.25 0.25 0.28 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 -0.22" rpy="0 0 0" />
      <geometry>
        <box size="0.2 0.2 0.26" />
      </geometry>
    </collision>
  </link>
  <link name="left_wam_link1">
    <inertial>
      <origin xyz="0 0 -0.06" rpy="0 0 0" />
      <mass value="10.77" />
      <inertia ixx="0.039849" ixy="0" ixz="0" iyy="0.039849" iyz="0" izz="0.05385" />
    </inertial>
    <visual>
      <origin xyz="0 0 -0.06" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.1" length="0.12" />
      </geometry>
      <material name="left_wam_link1_0">
        <color rgba="0.75 0.75 0.78 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 -0.06" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.1" length="0.12" />
      </geometry>
    </collision>
  </link>
  <link name="left_wam_link2">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <mass value="3.87" />
      <inertia ixx="0.0222912" ixy="0" ixz="0" iyy="0.0222912" iyz="0" izz="0.0222912" />
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.12" />
      </geometry>
      <material name="left_wam_link2_0">
        <color rgba="0.75 0.75 0.78 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.12" />
      </geometry>
    </collision>
  </link>
  <link name="left_wam_link3">
    <inertial>
      <origin xyz="0 0 0.31" rpy="0 0 0" />
      <mass value="1.8" />
      <inertia ixx="0.03912" ixy="0" ixz="0" iyy="0.03912" iyz="0" izz="0.00324" />
    </inertial>
    <visual>
      <origin xyz="0 0 0.31" rpy="0 0 0" />
      <geometry>
        <capsule radius="0.06" length="0.38" />
      </geometry>
      <material name="left_wam_link3_0">
        <color rgba="0.75 0.75 0.78 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0.31" rpy="0 0 0" />
      <geometry>
        <capsule radius="0.06" length="0.38" />
      </geometry>
    </collision>
  </link>
  <link name="left_wam_link4">
    <inertial>
      <origin xyz="-0.045 -0.15 0" rpy="1.570796327 0 0" />
      <mass value="2.4" />
      <inertia ixx="0.018035" ixy="0" ixz="0" iyy="0.018035" iyz="0" izz="0.00243" />
    </inertial>
    <visual>
      <origin xyz="-0.045 -0.15 0" rpy="1.570796327 0 0" />
      <geometry>
        <capsule radius="0.045" length="0.2" />
      </geometry>
      <material name="left_wam_link4_0">
        <color rgba="0.75 0.75 0.78 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="-0.045 -0.15 0" rpy="1.570796327 0 0" />
      <geometry>
        <capsule radius="0.045" length="0.2" />
      </geometry>
    </collision>
    <visual>
      <origin xyz="-0.0225 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.07" />
      </geometry>
      <material name="left_wam_link4_1">
        <color rgba="0.75 0.75 0.78 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="-0.0225 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.07" />
      </geometry>
    </collision>
  </link>
  <link name="left_wam_link5">
    <inertial>
      <origin xyz="0 0 0.25" rpy="0 0 0" />
      <mass value="0.124" />
      <inertia ixx="9.9975e-05" ixy="0" ixz="0" iyy="9.9975e-05" iyz="0" izz="0.00012555" />
    </inertial>
    <visual>
      <origin xyz="0 0 0.25" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.045" length="0.06" />
      </geometry>
      <material name="left_wam_link5_0">
        <color rgba="0.25 0.25 0.28 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0.25" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.045" length="0.06" />
      </geometry>
    </collision>
  </link>
  <link name="left_wam_link6">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <mass value="0.418" />
      <inertia ixx="0.000418" ixy="0" ixz="0" iyy="0.000418" iyz="0" izz="0.000418" />
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.05" />
      </geometry>
      <material name="left_wam_link6_0">
        <color rgba="0.25 0.25 0.28 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.05" />
      </geometry>
    </collision>
  </link>
  <link name="left_wam_link7">
    <inertial>
      <origin xyz="0 0 0.03" rpy="0 0 0" />
      <mass value="0.069" />
      <inertia ixx="4.83e-05" ixy="0" ixz="0" iyy="4.83e-05" iyz="0" izz="5.52e-05" />
    </inertial>
    <visual>
      <origin xyz="0 0 0.03" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.04" length="0.06" />
      </geometry>
      <material name="left_wam_link7_0">
        <color rgba="0.25 0.25 0.28 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0.03" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.04" length="0.06" />
      </geometry>
    </collision>
  </link>
  <link name="left_hand_palm">
    <inertial>
      <origin xyz="0 0 0.0435" rpy="0 0 0" />
      <mass value="0.71" />
      <inertia ixx="0.00080727" ixy="0" ixz="0" iyy="0.00080727" iyz="0" izz="0.000718875" />
    </inertial>
    <visual>
      <origin xyz="0 0 0.0435" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.045" length="0.087" />
      </geometry>
      <material name="left_hand_palm_0">
        <color rgba="0.25 0.25 0.28 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0.0435" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.045" length="0.087" />
      </geometry>
    </collision>
  </link>
  <link name="left_finger_1">
    <inertial>
      <origin xyz="0 0 0.0615" rpy="0 0 0" />
      <mass value="0.15" />
      <inertia ixx="0.0001945125" ixy="0" ixz="0" iyy="0.0001945125" iyz="0" izz="1.08e-05" />
    </inertial>
    <visual>
      <origin xyz="0 0 0.0615" rpy="0 0 0" />
      <geometry>
        <capsule radius="0.012" length="0.099" />
      </geometry>
      <material name="left_finger_1_0">
        <color rgba="0.25 0.25 0.28 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0.0615" rpy="0 0 0" />
      <geometry>
        <capsule radius="0.012" length="0.099" />
      </geometry>
    </collision>
  </link>
  <link name="left_finger_2">
    <inertial>
      <origin xyz="0 0 0.0615" rpy="0 0 0" />
      <mass value="0.15" />
      <inertia ixx="0.0001945125" ixy="0" ixz="0" iyy="0.0001945125" iyz="0" izz="1.08e-05" />
    </inertial>
    <visual>
      <origin xyz="0 0 0.0615" rpy="0 0 0" />
      <geometry>
        <capsule radius="0.012" length="0.099" />
      </geometry>
      <material name="left_finger_2_0">
        <color rgba="0.25 0.25 0.28 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0.0615" rpy="0 0 0" />
      <geometry>
        <capsule radius="0.012" length="0.099" />
      </geometry>
    </collision>
  </link>
  <link name="left_finger_3">
    <inertial>
      <origin xyz="0 0 0.0615" rpy="0 0 0" />
      <mass value="0.15" />
      <inertia ixx="0.0001945125" ixy="0" ixz="0" iyy="0.0001945125" iyz="0" izz="1.08e-05" />
    </inertial>
    <visual>
      <origin xyz="0 0 0.0615" rpy="0 0 0" />
      <geometry>
        <capsule radius="0.012" length="0.099" />
      </geometry>
      <material name="left_finger_3_0">
        <color rgba="0.25 0.25 0.28 1" />
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0.0615" rpy="0 0 0" />
      <geometry>
        <capsule radius="0.012" length="0.099" />
      </geometry>
    </collision>
  </link>
  <link name="left_palm_centre">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <mass value="0.001" />
      <inertia ixx="4e-08" ixy="0" ixz="0" iyy="4e-08" iyz="0" izz="4e-08" />
    </inertial>
  </link>
  <joint name="right_wam_mount" type="fixed">
    <parent link="herb_base" />
    <child link="right_wam_base" />
    <origin xyz="0.351 -0.191 0.913" rpy="0 1.570796327 0" />
  </joint>
  <joint name="right_j1" type="revolute">
    <parent link="right_wam_base" />
    <child link="right_wam_link1" />
    <origin xyz="0 0 0" rpy="0 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-2.6" upper="2.6" effort="100" velocity="0.75" />
  </joint>
  <joint name="right_j2" type="revolute">
    <parent link="right_wam_link1" />
    <child link="right_wam_link2" />
    <origin xyz="0 0 0" rpy="-1.570796327 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-2" upper="2" effort="100" velocity="0.75" />
  </joint>
  <joint name="right_j3" type="revolute">
    <parent link="right_wam_link2" />
    <child link="right_wam_link3" />
    <origin xyz="0 0 0" rpy="1.570796327 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-2.8" upper="2.8" effort="100" velocity="2" />
  </joint>
  <joint name="right_j4" type="revolute">
    <parent link="right_wam_link3" />
    <child link="right_wam_link4" />
    <origin xyz="0.045 0 0.55" rpy="-1.570796327 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-0.9" upper="3.1" effort="100" velocity="2" />
  </joint>
  <joint name="right_j5" type="revolute">
    <parent link="right_wam_link4" />
    <child link="right_wam_link5" />
    <origin xyz="-0.045 0 0" rpy="1.570796327 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-4.76" upper="1.24" effort="100" velocity="2.5" />
  </joint>
  <joint name="right_j6" type="revolute">
    <parent link="right_wam_link5" />
    <child link="right_wam_link6" />
    <origin xyz="0 0 0.3" rpy="-1.570796327 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-1.6" upper="1.6" effort="100" velocity="2.5" />
  </joint>
  <joint name="right_j7" type="revolute">
    <parent link="right_wam_link6" />
    <child link="right_wam_link7" />
    <origin xyz="0 0 0" rpy="1.570796327 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-3" upper="3" effort="100" velocity="2.5" />
  </joint>
  <joint name="right_hand_mount" type="fixed">
    <parent link="right_wam_link7" />
    <child link="right_hand_palm" />
    <origin xyz="0 0 0.06" rpy="0 0 0" />
  </joint>
  <joint name="right_finger_1_mount" type="fixed">
    <parent link="right_hand_palm" />
    <child link="right_finger_1" />
    <origin xyz="0.03 0.025 0.087" rpy="0 0 0" />
  </joint>
  <joint name="right_finger_2_mount" type="fixed">
    <parent link="right_hand_palm" />
    <child link="right_finger_2" />
    <origin xyz="0.03 -0.025 0.087" rpy="0 0 0" />
  </joint>
  <joint name="right_finger_3_mount" type="fixed">
    <parent link="right_hand_palm" />
    <child link="right_finger_3" />
    <origin xyz="-0.03 0 0.087" rpy="0 0 0" />
  </joint>
  <joint name="right_stamp_grasp" type="fixed">
    <parent link="right_hand_palm" />
    <child link="right_stamp" />
    <origin xyz="0 -0.02165063509 0.2225" rpy="1.047197551 0 0" />
  </joint>
  <joint name="right_stamp_tip_frame" type="fixed">
    <parent link="right_stamp" />
    <child link="right_stamp_tip" />
    <origin xyz="0 0 0.05" rpy="0 0 0" />
  </joint>
  <joint name="left_wam_mount" type="fixed">
    <parent link="herb_base" />
    <child link="left_wam_base" />
    <origin xyz="0.351 0.216 0.913" rpy="0 1.570796327 0" />
  </joint>
  <joint name="left_j1" type="revolute">
    <parent link="left_wam_base" />
    <child link="left_wam_link1" />
    <origin xyz="0 0 0" rpy="0 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-2.6" upper="2.6" effort="100" velocity="0.75" />
  </joint>
  <joint name="left_j2" type="revolute">
    <parent link="left_wam_link1" />
    <child link="left_wam_link2" />
    <origin xyz="0 0 0" rpy="-1.570796327 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-2" upper="2" effort="100" velocity="0.75" />
  </joint>
  <joint name="left_j3" type="revolute">
    <parent link="left_wam_link2" />
    <child link="left_wam_link3" />
    <origin xyz="0 0 0" rpy="1.570796327 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-2.8" upper="2.8" effort="100" velocity="2" />
  </joint>
  <joint name="left_j4" type="revolute">
    <parent link="left_wam_link3" />
    <child link="left_wam_link4" />
    <origin xyz="0.045 0 0.55" rpy="-1.570796327 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-0.9" upper="3.1" effort="100" velocity="2" />
  </joint>
  <joint name="left_j5" type="revolute">
    <parent link="left_wam_link4" />
    <child link="left_wam_link5" />
    <origin xyz="-0.045 0 0" rpy="1.570796327 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-4.76" upper="1.24" effort="100" velocity="2.5" />
  </joint>
  <joint name="left_j6" type="revolute">
    <parent link="left_wam_link5" />
    <child link="left_wam_link6" />
    <origin xyz="0 0 0.3" rpy="-1.570796327 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-1.6" upper="1.6" effort="100" velocity="2.5" />
  </joint>
  <joint name="left_j7" type="revolute">
    <parent link="left_wam_link6" />
    <child link="left_wam_link7" />
    <origin xyz="0 0 0" rpy="1.570796327 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-3" upper="3" effort="100" velocity="2.5" />
  </joint>
  <joint name="left_hand_mount" type="fixed">
    <parent link="left_wam_link7" />
    <child link="left_hand_palm" />
    <origin xyz="0 0 0.06" rpy="0 0 0" />
  </joint>
  <joint name="left_finger_1_mount" type="fixed">
    <parent link="left_hand_palm" />
    <child link="left_finger_1" />
    <origin xyz="0.03 0.025 0.087" rpy="0 0 0" />
  </joint>
  <joint name="left_finger_2_mount" type="fixed">
    <parent link="left_hand_palm" />
    <child link="left_finger_2" />
    <origin xyz="0.03 -0.025 0.087" rpy="0 0 0" />
  </joint>
  <joint name="left_finger_3_mount" type="fixed">
    <parent link="left_hand_palm" />
    <child link="left_finger_3" />
    <origin xyz="-0.03 0 0.087" rpy="0 0 0" />
  </joint>
  <joint name="left_palm_centre_frame" type="fixed">
    <parent link="left_hand_palm" />
    <child link="left_palm_centre" />
    <origin xyz="0 0 0.087" rpy="1.047197551 0 0" />
  </joint>
</robot>
