<?xml version="1.0"?>
<!--
  KUKA LBR iiwa 14 R820 for seaic: 7 revolute joints, base iiwa14_link_0, flange iiwa14_link_ee (massless).
  Written for this project from the figures collected in shared/robots/parameters.md (section 2); their sources:
    kinematics: chain C of lbr-stack/lbr_fri_ros2_stack @218d723f817c, lbr_description/urdf/iiwa14/iiwa14_description.xacro
      (base-parallel frames, all rpy 0; every source puts J2 at 0.36, J4 at 0.78, J6 at 1.18 and the flange at 1.306 m);
    position limits (all sources), velocity and torque limits: KUKA brochure "Sensitive robotics_LBR iiwa", p. 30, as
      transcribed in RobotLocomotion/drake manipulation/models/iiwa_description/README.md (secondary, with citation);
    masses, centres of mass, inertia tensors (about the CoM, link-frame axes): the same lbr_fri_ros2_stack xacro (CAD
      via fusion2urdf), chosen because they are given in the frames of this chain. LOW CONFIDENCE: no KUKA-published or
      identified set exists in the sources; the three CAD sets disagree by up to 50 % in gravity (tau2 at the arm
      horizontal: -53.6 / -69.8 / -80.6 N m); see docs/robots.md.
  The drives' reflected rotor inertia is not in URDF: seaic.robots gives it as armature (Drake's estimates).
-->
<robot name="kuka_iiwa14">
  <link name="iiwa14_link_0">
    <inertial>
      <origin xyz="-0.012822 0 0.071507" rpy="0 0 0"/>
      <mass value="7.050378"/>
      <inertia ixx="0.031226" ixy="0" ixz="0.000871" iyy="0.039697" iyz="0" izz="0.043102"/>
    </inertial>
  </link>
  <link name="iiwa14_link_1">
    <inertial>
      <origin xyz="0 -0.033795 0.132404" rpy="0 0 0"/>
      <mass value="5.289529"/>
      <inertia ixx="0.042462" ixy="0" ixz="0" iyy="0.042838" iyz="0.006341" izz="0.01587"/>
    </inertial>
  </link>
  <link name="iiwa14_link_2">
    <inertial>
      <origin xyz="0.000136 0.047548 0.076322" rpy="0 0 0"/>
      <mass value="5.688888"/>
      <inertia ixx="0.055182" ixy="-3.3e-05" ixz="5.6e-05" iyy="0.053983" iyz="0.010034" izz="0.016523"/>
    </inertial>
  </link>
  <link name="iiwa14_link_3">
    <inertial>
      <origin xyz="0 0.034913 0.123108" rpy="0 0 0"/>
      <mass value="3.461245"/>
      <inertia ixx="0.02172" ixy="0" ixz="0" iyy="0.02073" iyz="-0.003845" izz="0.007701"/>
    </inertial>
  </link>
  <link name="iiwa14_link_4">
    <inertial>
      <origin xyz="0 -0.039793 0.086944" rpy="0 0 0"/>
      <mass value="4.122995"/>
      <inertia ixx="0.03241" ixy="0" ixz="0" iyy="0.030758" iyz="-0.006022" izz="0.009883"/>
    </inertial>
  </link>
  <link name="iiwa14_link_5">
    <inertial>
      <origin xyz="0 -0.029824 0.076267" rpy="0 0 0"/>
      <mass value="1.563756"/>
      <inertia ixx="0.008677" ixy="0" ixz="0" iyy="0.007297" iyz="0.002869" izz="0.003935"/>
    </inertial>
  </link>
  <link name="iiwa14_link_6">
    <inertial>
      <origin xyz="0 0.07102 0.00495" rpy="0 0 0"/>
      <mass value="2.457878"/>
      <inertia ixx="0.007227" ixy="0" ixz="0" iyy="0.006958" iyz="0.000318" izz="0.004734"/>
    </inertial>
  </link>
  <link name="iiwa14_link_7">
    <inertial>
      <origin xyz="3e-06 -2e-06 0.013782" rpy="0 0 0"/>
      <mass value="0.265331"/>
      <inertia ixx="0.000175" ixy="0" ixz="0" iyy="0.000175" iyz="0" izz="0.000306"/>
    </inertial>
  </link>
  <link name="iiwa14_link_ee"/>
  <joint name="iiwa14_joint_1" type="revolute">
    <parent link="iiwa14_link_0"/>
    <child link="iiwa14_link_1"/>
    <origin xyz="0 0 0.1475" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96706" upper="2.96706" effort="320" velocity="1.48353"/>
  </joint>
  <joint name="iiwa14_joint_2" type="revolute">
    <parent link="iiwa14_link_1"/>
    <child link="iiwa14_link_2"/>
    <origin xyz="0 -0.01 0.2125" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.094395" upper="2.094395" effort="320" velocity="1.48353"/>
  </joint>
  <joint name="iiwa14_joint_3" type="revolute">
    <parent link="iiwa14_link_2"/>
    <child link="iiwa14_link_3"/>
    <origin xyz="0 0.01 0.228" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96706" upper="2.96706" effort="176" velocity="1.745329"/>
  </joint>
  <joint name="iiwa14_joint_4" type="revolute">
    <parent link="iiwa14_link_3"/>
    <child link="iiwa14_link_4"/>
    <origin xyz="0 0.0105 0.192" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.094395" upper="2.094395" effort="176" velocity="1.308997"/>
  </joint>
  <joint name="iiwa14_joint_5" type="revolute">
    <parent link="iiwa14_link_4"/>
    <child link="iiwa14_link_5"/>
    <origin xyz="0 -0.0105 0.2075" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96706" upper="2.96706" effort="110" velocity="2.268928"/>
  </joint>
  <joint name="iiwa14_joint_6" type="revolute">
    <parent link="iiwa14_link_5"/>
    <child link="iiwa14_link_6"/>
    <origin xyz="0 -0.0707 0.1925" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.094395" upper="2.094395" effort="40" velocity="2.356194"/>
  </joint>
  <joint name="iiwa14_joint_7" type="revolute">
    <parent link="iiwa14_link_6"/>
    <child link="iiwa14_link_7"/>
    <origin xyz="0 0.0707 0.091" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.054326" upper="3.054326" effort="40" velocity="2.356194"/>
  </joint>
  <joint name="iiwa14_joint_ee" type="fixed">
    <parent link="iiwa14_link_7"/>
    <child link="iiwa14_link_ee"/>
    <origin xyz="0 0 0.035" rpy="0 0 0"/>
  </joint>
</robot>
