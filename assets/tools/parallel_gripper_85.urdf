<?xml version="1.0"?>
<!--
  orcestra's parallel-jaw gripper of the Robotiq 2F-85 class, written for orcestra (not a
  vendor file): 85 mm stroke, two jaws moving symmetrically along the gripper's y axis,
  force-limited (60 N per jaw, 2F-85: 20-235 N adjustable), 0.15 m/s per jaw, 0.9 kg.
  Frames: gripper_base is the arm's tool0 (z out of the flange = approach direction);
  each jaw's joint value is the distance of its pad face from the centre plane (0 closed,
  0.0425 open); gripper_tcp is the grasp centre, midway between the pads, 20 mm above the
  finger tips. Primitive geometry only.
-->
<robot name="parallel_gripper_85">
  <link name="gripper_base">
    <inertial>
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.0009" ixy="0" ixz="0" iyy="0.0007" iyz="0" izz="0.0005"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.006" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0375" length="0.012"/></geometry>
      <material name="gripper_dark"><color rgba="0.15 0.15 0.17 1"/></material>
    </visual>
    <visual>
      <origin xyz="0 0 0.0485" rpy="0 0 0"/>
      <geometry><box size="0.04 0.1 0.073"/></geometry>
      <material name="gripper_dark"><color rgba="0.15 0.15 0.17 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0.006" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0375" length="0.012"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.0485" rpy="0 0 0"/>
      <geometry><box size="0.04 0.1 0.073"/></geometry>
    </collision>
  </link>
  <link name="left_finger">
    <inertial>
      <origin xyz="0 0.006 0.115" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="0.00002" ixy="0" ixz="0" iyy="0.00002" iyz="0" izz="0.000005"/>
    </inertial>
    <visual>
      <origin xyz="0 0.006 0.115" rpy="0 0 0"/>
      <geometry><box size="0.022 0.012 0.06"/></geometry>
      <material name="gripper_pad"><color rgba="0.55 0.57 0.6 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 0.006 0.115" rpy="0 0 0"/>
      <geometry><box size="0.022 0.012 0.06"/></geometry>
    </collision>
  </link>
  <joint name="left_finger_joint" type="prismatic">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="gripper_base"/>
    <child link="left_finger"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.0425" effort="60" velocity="0.15"/>
  </joint>
  <link name="right_finger">
    <inertial>
      <origin xyz="0 -0.006 0.115" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="0.00002" ixy="0" ixz="0" iyy="0.00002" iyz="0" izz="0.000005"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.006 0.115" rpy="0 0 0"/>
      <geometry><box size="0.022 0.012 0.06"/></geometry>
      <material name="gripper_pad"><color rgba="0.55 0.57 0.6 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 -0.006 0.115" rpy="0 0 0"/>
      <geometry><box size="0.022 0.012 0.06"/></geometry>
    </collision>
  </link>
  <joint name="right_finger_joint" type="prismatic">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="gripper_base"/>
    <child link="right_finger"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.0425" effort="60" velocity="0.15"/>
  </joint>
  <link name="gripper_tcp"/>
  <joint name="gripper_base-tcp" type="fixed">
    <origin xyz="0 0 0.125" rpy="0 0 0"/>
    <parent link="gripper_base"/>
    <child link="gripper_tcp"/>
  </joint>
</robot>
