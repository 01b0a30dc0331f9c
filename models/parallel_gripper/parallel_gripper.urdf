<?xml version="1.0"?>
<!-- A simple parallel-jaw gripper for arms that ship without one (controllers/robots/kuka_iiwa.toml
     mounts it at the flange): a 90 x 60 x 50 mm body, two 15 x 20 x 60 mm fingers on prismatic
     joints that each travel 0-40 mm (the right finger mimics the left), and a tool frame between
     the fingertips. Masses and inertias are those of solid aluminium boxes. -->
<robot name="parallel_gripper">
  <link name="gripper_base">
    <inertial>
      <origin xyz="0 0 0.025"/>
      <mass value="0.40"/>
      <inertia ixx="0.000353" ixy="0" ixz="0" iyy="0.000203" iyz="0" izz="0.000390"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.025"/>
      <geometry><box size="0.06 0.09 0.05"/></geometry>
      <material name="gripper_grey"><color rgba="0.35 0.37 0.40 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0.025"/>
      <geometry><box size="0.06 0.09 0.05"/></geometry>
    </collision>
  </link>
  <link name="gripper_left_finger">
    <inertial>
      <origin xyz="0 0 0.03"/>
      <mass value="0.05"/>
      <inertia ixx="0.0000159" ixy="0" ixz="0" iyy="0.0000167" iyz="0" izz="0.0000026"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.03"/>
      <geometry><box size="0.02 0.015 0.06"/></geometry>
      <material name="gripper_pad"><color rgba="0.15 0.15 0.15 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0.03"/>
      <geometry><box size="0.02 0.015 0.06"/></geometry>
    </collision>
  </link>
  <link name="gripper_right_finger">
    <inertial>
      <origin xyz="0 0 0.03"/>
      <mass value="0.05"/>
      <inertia ixx="0.0000159" ixy="0" ixz="0" iyy="0.0000167" iyz="0" izz="0.0000026"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.03"/>
      <geometry><box size="0.02 0.015 0.06"/></geometry>
      <material name="gripper_pad"><color rgba="0.15 0.15 0.15 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0.03"/>
      <geometry><box size="0.02 0.015 0.06"/></geometry>
    </collision>
  </link>
  <link name="gripper_tcp"/>
  <joint name="gripper_left_joint" type="prismatic">
    <parent link="gripper_base"/>
    <child link="gripper_left_finger"/>
    <origin xyz="0 0.0075 0.05"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="0.04" effort="40" velocity="0.5"/>
  </joint>
  <joint name="gripper_right_joint" type="prismatic">
    <parent link="gripper_base"/>
    <child link="gripper_right_finger"/>
    <origin xyz="0 -0.0075 0.05"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0.0" upper="0.04" effort="40" velocity="0.5"/>
    <mimic joint="gripper_left_joint"/>
  </joint>
  <joint name="gripper_tcp_joint" type="fixed">
    <parent link="gripper_base"/>
    <child link="gripper_tcp"/>
    <origin xyz="0 0 0.095"/>
  </joint>
</robot>
