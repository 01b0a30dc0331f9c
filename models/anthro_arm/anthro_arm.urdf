<?xml version="1.0"?>
<!--
  anthro_arm: a 7-DOF human-like right arm with a one-DOF hand, primitives only.
  Zero configuration: arm hanging down (-z), forearm in neutral rotation with the palm facing the
  body (+y) and the thumb side forward (+x). Joint values in rad (revolute) or m (hand opening). Provenance of
  every number: models/anthro_arm/README.md.
-->
<robot name="anthro_arm">
  <material name="shell"><color rgba="0.82 0.84 0.87 1"/></material>
  <material name="joint"><color rgba="0.20 0.22 0.25 1"/></material>
  <material name="pad"><color rgba="0.85 0.35 0.15 1"/></material>

  <link name="base">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="8.0"/>
      <inertia ixx="0.119733" ixy="0" ixz="0" iyy="0.119733" iyz="0" izz="0.0261333"/>
    </inertial>
    <visual><origin xyz="-0.06 0 0.18"/><geometry><box size="0.14 0.14 0.36"/></geometry><material name="joint"/></visual>
    <collision><origin xyz="-0.06 0 0.18"/><geometry><box size="0.14 0.14 0.36"/></geometry></collision>
  </link>

  <joint name="shoulder_flexion" type="revolute">
    <parent link="base"/><child link="shoulder_link"/>
    <origin xyz="0 0 0.40" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.87" upper="3.05" velocity="3.0" effort="40"/>
    <dynamics damping="0.5" friction="0.0"/>
  </joint>
  <link name="shoulder_link">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.000926667" ixy="0" ixz="0" iyy="0.000926667" iyz="0" izz="0.001"/>
    </inertial>
    <visual><origin xyz="0 0 0" rpy="1.5707963 0 0"/><geometry><cylinder radius="0.05" length="0.08"/></geometry><material name="joint"/></visual>
  </link>

  <joint name="shoulder_abduction" type="revolute">
    <parent link="shoulder_link"/><child link="shoulder_link2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.52" upper="2.60" velocity="3.0" effort="40"/>
    <dynamics damping="0.5" friction="0.0"/>
  </joint>
  <link name="shoulder_link2">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.00048375" ixy="0" ixz="0" iyy="0.00048375" iyz="0" izz="0.0006075"/>
    </inertial>
    <visual><origin xyz="0 0 0" rpy="0 1.5707963 0"/><geometry><cylinder radius="0.045" length="0.06"/></geometry><material name="joint"/></visual>
  </link>

  <joint name="shoulder_rotation" type="revolute">
    <parent link="shoulder_link2"/><child link="upper_arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.40" upper="1.40" velocity="3.0" effort="27"/>
    <dynamics damping="0.5" friction="0.0"/>
  </joint>
  <link name="upper_arm">
    <inertial>
      <origin xyz="0 0 -0.15"/>
      <mass value="2.0"/>
      <inertia ixx="0.0160125" ixy="0" ixz="0" iyy="0.0160125" iyz="0" izz="0.002025"/>
    </inertial>
    <visual><origin xyz="0 0 -0.15"/><geometry><cylinder radius="0.045" length="0.24"/></geometry><material name="shell"/></visual>
    <collision><origin xyz="0 0 -0.15"/><geometry><cylinder radius="0.045" length="0.20"/></geometry></collision>
  </link>

  <joint name="elbow_flexion" type="revolute">
    <parent link="upper_arm"/><child link="elbow_link"/>
    <origin xyz="0 0 -0.30" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0.0" upper="2.53" velocity="3.5" effort="27"/>
    <dynamics damping="0.3" friction="0.0"/>
  </joint>
  <link name="elbow_link">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.000243333" ixy="0" ixz="0" iyy="0.000243333" iyz="0" izz="0.00032"/>
    </inertial>
    <visual><origin xyz="0 0 0" rpy="1.5707963 0 0"/><geometry><cylinder radius="0.04" length="0.05"/></geometry><material name="joint"/></visual>
  </link>

  <joint name="forearm_rotation" type="revolute">
    <parent link="elbow_link"/><child link="forearm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.57" upper="1.57" velocity="5.0" effort="10"/>
    <dynamics damping="0.2" friction="0.0"/>
  </joint>
  <link name="forearm">
    <inertial>
      <origin xyz="0 0 -0.125"/>
      <mass value="1.2"/>
      <inertia ixx="0.0066175" ixy="0" ixz="0" iyy="0.0066175" iyz="0" izz="0.000735"/>
    </inertial>
    <visual><origin xyz="0 0 -0.125"/><geometry><cylinder radius="0.035" length="0.19"/></geometry><material name="shell"/></visual>
    <collision><origin xyz="0 0 -0.125"/><geometry><cylinder radius="0.035" length="0.15"/></geometry></collision>
  </link>

  <joint name="wrist_flexion" type="revolute">
    <parent link="forearm"/><child link="wrist_link"/>
    <origin xyz="0 0 -0.25" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.22" upper="1.40" velocity="5.0" effort="10"/>
    <dynamics damping="0.2" friction="0.0"/>
  </joint>
  <link name="wrist_link">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.15"/>
      <inertia ixx="4.5e-05" ixy="0" ixz="0" iyy="4.5e-05" iyz="0" izz="6.75e-05"/>
    </inertial>
    <visual><origin xyz="0 0 0" rpy="1.5707963 0 0"/><geometry><cylinder radius="0.03" length="0.03"/></geometry><material name="joint"/></visual>
  </link>

  <joint name="wrist_deviation" type="revolute">
    <parent link="wrist_link"/><child link="palm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.61" upper="0.35" velocity="5.0" effort="10"/>
    <dynamics damping="0.2" friction="0.0"/>
  </joint>
  <link name="palm">
    <inertial>
      <origin xyz="0 0 -0.065"/>
      <mass value="0.35"/>
      <inertia ixx="0.00044625" ixy="0" ixz="0" iyy="0.000606667" iyz="0" izz="0.000212917"/>
    </inertial>
    <visual><origin xyz="0 0 -0.065"/><geometry><box size="0.08 0.03 0.12"/></geometry><material name="shell"/></visual>
    <collision><origin xyz="0 0 -0.065"/><geometry><box size="0.08 0.03 0.12"/></geometry></collision>
  </link>

  <!-- Fingers 2-5 beyond the palm, as one rigid block (no grasp function). -->
  <joint name="fingers_mount" type="fixed">
    <parent link="palm"/><child link="fingers"/>
    <origin xyz="0 0 -0.1525" rpy="0 0 0"/>
  </joint>
  <link name="fingers">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.08"/>
      <inertia ixx="2.28333e-05" ixy="0" ixz="0" iyy="5.28333e-05" iyz="0" izz="3.53333e-05"/>
    </inertial>
    <visual><geometry><box size="0.07 0.02 0.055"/></geometry><material name="shell"/></visual>
    <collision><geometry><box size="0.07 0.02 0.055"/></geometry></collision>
  </link>

  <!-- Grasp pads protrude from the palm face (+y). The ulnar pad is fixed to the palm. -->
  <joint name="finger_pad_mount" type="fixed">
    <parent link="palm"/><child link="finger_pad"/>
    <origin xyz="-0.035 0.0475 -0.10" rpy="0 0 0"/>
  </joint>
  <link name="finger_pad">
    <contact><lateral_friction value="1.5"/><spinning_friction value="0.003"/><rolling_friction value="0.0001"/></contact>
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.06"/>
      <inertia ixx="3.3625e-05" ixy="0" ixz="0" iyy="1.45e-05" iyz="0" izz="2.3125e-05"/>
    </inertial>
    <visual><geometry><box size="0.02 0.065 0.05"/></geometry><material name="pad"/></visual>
    <collision><geometry><box size="0.02 0.065 0.05"/></geometry></collision>
  </link>

  <!-- The hand's one DOF: the thumb pad slides across the palm (+x opens); q = gap between the pads [m]. -->
  <joint name="hand" type="prismatic">
    <parent link="palm"/><child link="thumb"/>
    <origin xyz="-0.025 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0.0" upper="0.08" velocity="0.15" effort="30"/>
    <dynamics damping="1.0" friction="0.0"/>
  </joint>
  <link name="thumb">
    <contact><lateral_friction value="1.5"/><spinning_friction value="0.003"/><rolling_friction value="0.0001"/></contact>
    <inertial>
      <origin xyz="0.01 0.0475 -0.10"/>
      <mass value="0.06"/>
      <inertia ixx="3.3625e-05" ixy="0" ixz="0" iyy="1.45e-05" iyz="0" izz="2.3125e-05"/>
    </inertial>
    <visual><origin xyz="0.01 0.0475 -0.10"/><geometry><box size="0.02 0.065 0.05"/></geometry><material name="pad"/></visual>
    <collision><origin xyz="0.01 0.0475 -0.10"/><geometry><box size="0.02 0.065 0.05"/></geometry></collision>
  </link>

  <!-- Named frames (massless in intent; a tiny mass keeps every simulator from inventing one). -->
  <joint name="ee_mount" type="fixed">
    <parent link="palm"/><child link="ee"/>
    <origin xyz="0 0.058 -0.10" rpy="0 0 0"/>
  </joint>
  <link name="ee">
    <inertial><mass value="1e-6"/><inertia ixx="1e-12" ixy="0" ixz="0" iyy="1e-12" iyz="0" izz="1e-12"/></inertial>
  </link>
  <joint name="finger_tip_mount" type="fixed">
    <parent link="finger_pad"/><child link="finger_tip"/>
    <origin xyz="0.01 0.0325 0" rpy="0 0 0"/>
  </joint>
  <link name="finger_tip">
    <inertial><mass value="1e-6"/><inertia ixx="1e-12" ixy="0" ixz="0" iyy="1e-12" iyz="0" izz="1e-12"/></inertial>
  </link>
  <joint name="thumb_tip_mount" type="fixed">
    <parent link="thumb"/><child link="thumb_tip"/>
    <origin xyz="0 0.08 -0.10" rpy="0 0 0"/>
  </joint>
  <link name="thumb_tip">
    <inertial><mass value="1e-6"/><inertia ixx="1e-12" ixy="0" ixz="0" iyy="1e-12" iyz="0" izz="1e-12"/></inertial>
  </link>
</robot>
