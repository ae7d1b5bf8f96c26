<?xml version="1.0"?>
<!--
  KUKA LWR 4+ for seaic: 7 revolute joints, tool = flange (lwr_7_link). Zero configuration: arm straight up.
  Written for this project from the figures collected in shared/lwr4/parameters.md; sources of those figures:
    kinematics, joint limits, velocity and effort limits: CentroEPiaggio/kuka-lwr, lwr_description/model/kuka_lwr.urdf.xacro
      (limits "from the kuka manuals");
    masses, centres of mass and inertia tensors (CAD, about the CoM, in the link frame): kuka-isir/rtt_lwr,
      lwr_description/urdf/lwr.urdf.xacro at commit da09857 (SolidWorks inertias of commit 659fabe), CoMs moved into
      the frames above; products of inertia below 1e-6 kg m^2 set to 0.
  Collision shapes are simple cylinders chosen for this project (no meshes), radii approximate the real arm.
  Units: m, kg, kg m^2, rad, rad/s, N m.
-->
<robot name="kuka_lwr4plus">
  <link name="lwr_base_link">
    <inertial>
      <origin xyz="-0.000638 0.000005 0.048229" rpy="0 0 0"/>
      <mass value="1.21032"/>
      <inertia ixx="0.0026256" ixy="0" ixz="3.78e-05" iyy="0.0028072" iyz="0" izz="0.00307"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.05500" rpy="0 0 0"/>
      <geometry><cylinder radius="0.08" length="0.11"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.05500" rpy="0 0 0"/>
      <geometry><cylinder radius="0.08" length="0.11"/></geometry>
    </collision>
  </link>
  <link name="lwr_1_link">
    <inertial>
      <origin xyz="0 0.023327 0.110146" rpy="0 0 0"/>
      <mass value="2.3034"/>
      <inertia ixx="0.0156081" ixy="0" ixz="0" iyy="0.0153468" iyz="0.0031917" izz="0.0044074"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.10025" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.2005"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.10025" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.2005"/></geometry>
    </collision>
  </link>
  <link name="lwr_2_link">
    <inertial>
      <origin xyz="0 -0.032746 0.073656" rpy="0 0 0"/>
      <mass value="2.30344"/>
      <inertia ixx="0.0142349" ixy="0" ixz="0" iyy="0.014132" iyz="0.0022809" izz="0.0042479"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.10000" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.2"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.10000" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.2"/></geometry>
    </collision>
  </link>
  <link name="lwr_3_link">
    <inertial>
      <origin xyz="0 -0.023330 0.109650" rpy="0 0 0"/>
      <mass value="2.30342"/>
      <inertia ixx="0.0156098" ixy="0" ixz="0" iyy="0.0153477" iyz="-0.0031922" izz="0.0044071"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.10000" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.2"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.10000" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.2"/></geometry>
    </collision>
  </link>
  <link name="lwr_4_link">
    <inertial>
      <origin xyz="0 0.032744 0.073659" rpy="0 0 0"/>
      <mass value="2.30344"/>
      <inertia ixx="0.0142337" ixy="0" ixz="0" iyy="0.0141316" iyz="-0.0022806" izz="0.0042482"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.10000" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.2"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.10000" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.2"/></geometry>
    </collision>
  </link>
  <link name="lwr_5_link">
    <inertial>
      <origin xyz="0 0.020775 0.077705" rpy="0 0 0"/>
      <mass value="1.6006"/>
      <inertia ixx="0.0088081" ixy="0" ixz="0" iyy="0.0081352" iyz="0.0026144" izz="0.0035971"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.09500" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.19"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.09500" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.19"/></geometry>
    </collision>
  </link>
  <link name="lwr_6_link">
    <inertial>
      <origin xyz="0 -0.004518 -0.002953" rpy="0 0 0"/>
      <mass value="1.49302"/>
      <inertia ixx="0.0029854" ixy="0" ixz="0" iyy="0.0029983" iyz="-2.54e-05" izz="0.0032363"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.03900" rpy="0 0 0"/>
      <geometry><cylinder radius="0.055" length="0.078"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.03900" rpy="0 0 0"/>
      <geometry><cylinder radius="0.055" length="0.078"/></geometry>
    </collision>
  </link>
  <link name="lwr_7_link">
    <inertial>
      <origin xyz="0 0 -0.015815" rpy="0 0 0"/>
      <mass value="0.10869"/>
      <inertia ixx="4.179e-05" ixy="0" ixz="0" iyy="4.179e-05" iyz="0" izz="7.008e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.01500" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.03"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.01500" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.03"/></geometry>
    </collision>
  </link>
  <joint name="lwr_a1_joint" type="revolute">
    <parent link="lwr_base_link"/>
    <child link="lwr_1_link"/>
    <origin xyz="0 0 0.11" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96706" upper="2.96706" velocity="1.91986" effort="176"/>
  </joint>
  <joint name="lwr_a2_joint" type="revolute">
    <parent link="lwr_1_link"/>
    <child link="lwr_2_link"/>
    <origin xyz="0 0 0.2005" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.0944" upper="2.0944" velocity="1.91986" effort="176"/>
  </joint>
  <joint name="lwr_e1_joint" type="revolute">
    <parent link="lwr_2_link"/>
    <child link="lwr_3_link"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96706" upper="2.96706" velocity="2.23402" effort="100"/>
  </joint>
  <joint name="lwr_a3_joint" type="revolute">
    <parent link="lwr_3_link"/>
    <child link="lwr_4_link"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0944" upper="2.0944" velocity="2.23402" effort="100"/>
  </joint>
  <joint name="lwr_a4_joint" type="revolute">
    <parent link="lwr_4_link"/>
    <child link="lwr_5_link"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96706" upper="2.96706" velocity="3.56047" effort="100"/>
  </joint>
  <joint name="lwr_a5_joint" type="revolute">
    <parent link="lwr_5_link"/>
    <child link="lwr_6_link"/>
    <origin xyz="0 0 0.19" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.0944" upper="2.0944" velocity="3.21141" effort="38"/>
  </joint>
  <joint name="lwr_a6_joint" type="revolute">
    <parent link="lwr_6_link"/>
    <child link="lwr_7_link"/>
    <origin xyz="0 0 0.078" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96706" upper="2.96706" velocity="3.21141" effort="38"/>
  </joint>
</robot>
