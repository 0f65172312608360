<?xml version="1.0"?>
<!--
  orcestra's vacuum plate for the KUKA KR 600, written for orcestra (not a vendor file):
  a 0.4 m x 0.4 m plate with a foam seal and four vacuum cups on a flange adapter, 25 kg,
  rated to hold 150 kg on a sealed flat top of at least 0.12 m x 0.12 m (at -0.6 bar over
  the cups' area with a safety factor of 2). Why vacuum and not a large parallel gripper:
  the KR 600 moves crates, boxes, drums and sheets up to hundreds of kilograms that are
  wider than any finger stroke; a plate picks them from the top without reaching around
  them, so neighbours may stand close. Frames: vacuum_base is the arm's tool0 (z out of
  the flange); vacuum_tcp is the centre of the seal face, z pointing away from the plate.
  Primitive geometry only.
-->
<robot name="vacuum_plate_600">
  <link name="vacuum_base">
    <inertial>
      <origin xyz="0 0 0.07" rpy="0 0 0"/>
      <mass value="25"/>
      <inertia ixx="0.35" ixy="0" ixz="0" iyy="0.35" iyz="0" izz="0.67"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><cylinder radius="0.1" length="0.05"/></geometry>
      <material name="vacuum_frame"><color rgba="0.2 0.22 0.25 1"/></material>
    </visual>
    <visual>
      <origin xyz="0 0 0.07" rpy="0 0 0"/>
      <geometry><box size="0.4 0.4 0.04"/></geometry>
      <material name="vacuum_plate"><color rgba="0.75 0.55 0.1 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><cylinder radius="0.1" length="0.05"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.07" rpy="0 0 0"/>
      <geometry><box size="0.4 0.4 0.04"/></geometry>
    </collision>
  </link>
  <link name="vacuum_tcp"/>
  <joint name="vacuum_base-tcp" type="fixed">
    <origin xyz="0 0 0.09" rpy="0 0 0"/>
    <parent link="vacuum_base"/>
    <child link="vacuum_tcp"/>
  </joint>
</robot>
