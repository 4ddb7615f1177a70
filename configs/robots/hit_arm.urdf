<?xml version="1.0"?>
<!--
  The HIT light-weight arm of Jiang, Zhou, Sun, Liu (Optics and Precision Engineering 21(7),
  2013), Table 2, as READ by the selfmotion project (shared/design/AVOIDANCE.md section 1).
  The table is loose; this file is one consistent reading of it, not the maker's data.

  - Seven joints, six rows: base-to-shoulder 0.10 m, upper arm 0.20 + 0.20 (joint 3 mid upper
    arm), forearm 0.14 + 0.14 (joint 5 mid forearm), wrist-to-flange 0.14; the last mass row
    lumps links 6 and 7, so link 7 carries it and link 6 (zero length, between the crossing
    axes 6 and 7 at the wrist) is massless.
    d_bs = 0.10, d_se = 0.40, d_ew = 0.28, d_wf = 0.14 m.
  - Mounting: z-up world, the arm hanging from the base at the origin. At q = 0 the arm points
    straight down; joint axes -z, +y, -z, +y, -z, +y, -z; joints 2, 4, 6 sit at the shoulder
    S = (0, 0, -0.10), the elbow E = (0, 0, -0.50) and the wrist W = (0, 0, -0.78).
  - Each centre of mass mid-link; of each row's principal inertias the first is about the link's
    long axis (z here), the second about x, the third about y.
  - Tip frame tool0 at the flange (0, 0, -0.92) with its z axis pointing straight down.
  - Limits are the project's choice (the paper gives none): +-170 deg on every joint, 2.0 rad/s
    on joints 1-4 and 2.5 rad/s on 5-7, 150 N m on joints 1-2 and 100 N m on 3-7.
-->
<robot name="hit_arm">
  <link name="base"/>

  <joint name="joint_1" type="revolute">
    <parent link="base"/>
    <child link="link_1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-2.9671" upper="2.9671" velocity="2.0" effort="150"/>
  </joint>
  <link name="link_1">
    <!-- base to shoulder, 0.10 m -->
    <inertial>
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <mass value="3.47"/>
      <inertia ixx="0.010" ixy="0" ixz="0" iyy="0.009" iyz="0" izz="0.012"/>
    </inertial>
  </link>

  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0 0 -0.10" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.9671" upper="2.9671" velocity="2.0" effort="150"/>
  </joint>
  <link name="link_2">
    <!-- shoulder to joint 3, first half of the upper arm, 0.20 m -->
    <inertial>
      <origin xyz="0 0 -0.10" rpy="0 0 0"/>
      <mass value="2.37"/>
      <inertia ixx="0.025" ixy="0" ixz="0" iyy="0.023" iyz="0" izz="0.020"/>
    </inertial>
  </link>

  <joint name="joint_3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0 0 -0.20" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-2.9671" upper="2.9671" velocity="2.0" effort="100"/>
  </joint>
  <link name="link_3">
    <!-- joint 3 to elbow, second half of the upper arm, 0.20 m -->
    <inertial>
      <origin xyz="0 0 -0.10" rpy="0 0 0"/>
      <mass value="2.25"/>
      <inertia ixx="0.008" ixy="0" ixz="0" iyy="0.009" iyz="0" izz="0.003"/>
    </inertial>
  </link>

  <joint name="joint_4" type="revolute">
    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="0 0 -0.20" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.9671" upper="2.9671" velocity="2.0" effort="100"/>
  </joint>
  <link name="link_4">
    <!-- elbow to joint 5, first half of the forearm, 0.14 m -->
    <inertial>
      <origin xyz="0 0 -0.07" rpy="0 0 0"/>
      <mass value="1.79"/>
      <inertia ixx="0.044" ixy="0" ixz="0" iyy="0.044" iyz="0" izz="0.002"/>
    </inertial>
  </link>

  <joint name="joint_5" type="revolute">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="0 0 -0.14" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-2.9671" upper="2.9671" velocity="2.5" effort="100"/>
  </joint>
  <link name="link_5">
    <!-- joint 5 to wrist, second half of the forearm, 0.14 m -->
    <inertial>
      <origin xyz="0 0 -0.07" rpy="0 0 0"/>
      <mass value="1.72"/>
      <inertia ixx="0.003" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.003"/>
    </inertial>
  </link>

  <joint name="joint_6" type="revolute">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0 0 -0.14" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.9671" upper="2.9671" velocity="2.5" effort="100"/>
  </joint>
  <link name="link_6">
    <!-- zero length at the wrist; Table 2's last row is lumped into link_7 -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>

  <joint name="joint_7" type="revolute">
    <parent link="link_6"/>
    <child link="link_7"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-2.9671" upper="2.9671" velocity="2.5" effort="100"/>
  </joint>
  <link name="link_7">
    <!-- wrist to flange, 0.14 m, links 6 and 7 together -->
    <inertial>
      <origin xyz="0 0 -0.07" rpy="0 0 0"/>
      <mass value="1.80"/>
      <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.002"/>
    </inertial>
  </link>

  <joint name="tool0_joint" type="fixed">
    <parent link="link_7"/>
    <child link="tool0"/>
    <!-- rotated pi about x: the tool's z axis points straight down at q = 0 -->
    <origin xyz="0 0 -0.14" rpy="3.141592653589793 0 0"/>
  </joint>
  <link name="tool0"/>
</robot>
