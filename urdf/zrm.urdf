<?xml version="1.0"?>
<!-- zero-reaction manipulator (Papadopoulos and Abu-Abed), written by zrm_pin; SI units -->
<!-- READ BEFORE USE. This file is a closed chain written as a tree:
     * the nine revolute joints j1..j9 form a tree; the mechanism has three more revolute joints,
       the loop closures (points in each link's frame [m], joints about z):
         R: the point (0.5, 0, 0) of link4 is the point (0.18, 0, 0) of link5,
         U: the point (0.5, 0, 0) of link6 is the point (0.2, 0, 0) of link7,
         W: the point (-0.46, 0, 0) of link8 is the point (0.2, 0, 0) of link9,
       declared as <zrm_loop_closure> and as Drake's <drake:ball_constraint>; a tool that reads neither
       simulates an open chain that is not this arm;
     * only j1, j2, j3 (the three motors on the base axis at O) are actuated: see the <transmission>
       elements; j4..j9 are passive;
     * gravity is along -y, in the plane of motion (<zrm_gravity>; its magnitude is the parameter
       set's g), not a tool's usual -z: along z (the hinge axes) the arm feels no gravity at all;
     * the command `zrm export` writes a MuJoCo model (MJCF) with all of this. -->
<robot name="zrm" xmlns:drake="http://drake.mit.edu">
  <link name="base_link">
    <visual><geometry><cylinder radius="0.03" length="0.08"/></geometry>
      <material name="motor_axis"><color rgba="0.2 0.2 0.2 1"/></material></visual>
  </link>
  <link name="link1">
    <inertial>
      <origin xyz="-0.2214 0 0" rpy="0 0 0"/>
      <mass value="7.0"/>
      <inertia ixx="0.0025009999999999998" ixy="0" ixz="0" iyy="0.2501" iyz="0" izz="0.2501"/>
    </inertial>
    <visual>
      <origin xyz="0.13929999999999998 0 -0.012" rpy="0 0 0"/>
      <geometry><box size="0.7214 0.02 0.008"/></geometry>
      <material name="set1"><color rgba="0.85 0.33 0.1 1.0"/></material>
    </visual>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="-0.1111 0 0" rpy="0 0 0"/>
      <mass value="1.45"/>
      <inertia ixx="2.5e-05" ixy="0" ixz="0" iyy="0.0025" iyz="0" izz="0.0025"/>
    </inertial>
    <visual>
      <origin xyz="0.034449999999999995 0 0.0" rpy="0 0 0"/>
      <geometry><box size="0.2911 0.02 0.008"/></geometry>
      <material name="set2"><color rgba="0.13 0.55 0.13 1.0"/></material>
    </visual>
  </link>
  <link name="link3">
    <inertial>
      <origin xyz="-0.1605 0 0" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.00017999999999999998" ixy="0" ixz="0" iyy="0.018" iyz="0" izz="0.018"/>
    </inertial>
    <visual>
      <origin xyz="0.019750000000000004 0 0.012" rpy="0 0 0"/>
      <geometry><box size="0.36050000000000004 0.02 0.008"/></geometry>
      <material name="set3"><color rgba="0.12 0.35 0.8 1.0"/></material>
    </visual>
  </link>
  <link name="link4">
    <inertial>
      <origin xyz="0.2016 0 0" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.000199" ixy="0" ixz="0" iyy="0.0199" iyz="0" izz="0.0199"/>
    </inertial>
    <visual>
      <origin xyz="0.25 0 -0.012" rpy="0 0 0"/>
      <geometry><box size="0.5 0.02 0.008"/></geometry>
      <material name="set1"><color rgba="0.85 0.33 0.1 1.0"/></material>
    </visual>
  </link>
  <link name="link5">
    <inertial>
      <origin xyz="0.011 0 0" rpy="0 0 0"/>
      <mass value="0.7"/>
      <inertia ixx="0.000215" ixy="0" ixz="0" iyy="0.0215" iyz="0" izz="0.0215"/>
    </inertial>
    <visual>
      <origin xyz="-0.14 0 0.0" rpy="0 0 0"/>
      <geometry><box size="0.64 0.02 0.008"/></geometry>
      <material name="set2"><color rgba="0.13 0.55 0.13 1.0"/></material>
    </visual>
  </link>
  <link name="link6">
    <inertial>
      <origin xyz="-0.0349 0 0" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.000419" ixy="0" ixz="0" iyy="0.0419" iyz="0" izz="0.0419"/>
    </inertial>
    <visual>
      <origin xyz="0.23255 0 -0.012" rpy="0 0 0"/>
      <geometry><box size="0.5349 0.02 0.008"/></geometry>
      <material name="set1"><color rgba="0.85 0.33 0.1 1.0"/></material>
    </visual>
  </link>
  <link name="link7">
    <inertial>
      <origin xyz="-0.0682 0 0" rpy="0 0 0"/>
      <mass value="1.15"/>
      <inertia ixx="0.000143" ixy="0" ixz="0" iyy="0.0143" iyz="0" izz="0.0143"/>
    </inertial>
    <visual>
      <origin xyz="0.06590000000000001 0 0.012" rpy="0 0 0"/>
      <geometry><box size="0.2682 0.02 0.008"/></geometry>
      <material name="set3"><color rgba="0.12 0.35 0.8 1.0"/></material>
    </visual>
  </link>
  <link name="link8">
    <inertial>
      <origin xyz="-0.0032 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.000162" ixy="0" ixz="0" iyy="0.0162" iyz="0" izz="0.0162"/>
    </inertial>
    <visual>
      <origin xyz="-0.23 0 0.0" rpy="0 0 0"/>
      <geometry><box size="0.46 0.02 0.008"/></geometry>
      <material name="set2"><color rgba="0.13 0.55 0.13 1.0"/></material>
    </visual>
  </link>
  <link name="link9">
    <inertial>
      <origin xyz="-0.0027 0 0" rpy="0 0 0"/>
      <mass value="0.25"/>
      <inertia ixx="5.8e-05" ixy="0" ixz="0" iyy="0.0058" iyz="0" izz="0.0058"/>
    </inertial>
    <visual>
      <origin xyz="-0.04999999999999999 0 0.012" rpy="0 0 0"/>
      <geometry><box size="0.5 0.02 0.008"/></geometry>
      <material name="set3"><color rgba="0.12 0.35 0.8 1.0"/></material>
    </visual>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0.0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1e3" upper="1e3" effort="1e3" velocity="1e3"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="base_link"/>
    <child link="link2"/>
    <origin xyz="0.0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1e3" upper="1e3" effort="1e3" velocity="1e3"/>
  </joint>
  <joint name="j3" type="revolute">
    <parent link="base_link"/>
    <child link="link3"/>
    <origin xyz="0.0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1e3" upper="1e3" effort="1e3" velocity="1e3"/>
  </joint>
  <joint name="j4" type="revolute">
    <parent link="link2"/>
    <child link="link4"/>
    <origin xyz="0.18 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1e3" upper="1e3" effort="1e3" velocity="1e3"/>
  </joint>
  <joint name="j5" type="revolute">
    <parent link="link1"/>
    <child link="link5"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1e3" upper="1e3" effort="1e3" velocity="1e3"/>
  </joint>
  <joint name="j6" type="revolute">
    <parent link="link3"/>
    <child link="link6"/>
    <origin xyz="0.2 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1e3" upper="1e3" effort="1e3" velocity="1e3"/>
  </joint>
  <joint name="j7" type="revolute">
    <parent link="link1"/>
    <child link="link7"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1e3" upper="1e3" effort="1e3" velocity="1e3"/>
  </joint>
  <joint name="j8" type="revolute">
    <parent link="link7"/>
    <child link="link8"/>
    <origin xyz="0.2 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1e3" upper="1e3" effort="1e3" velocity="1e3"/>
  </joint>
  <joint name="j9" type="revolute">
    <parent link="link5"/>
    <child link="link9"/>
    <origin xyz="-0.46 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1e3" upper="1e3" effort="1e3" velocity="1e3"/>
  </joint>
  <zrm_link_set set="1" links="link1 link4 link6"/>
  <zrm_link_set set="2" links="link2 link5 link8"/>
  <zrm_link_set set="3" links="link3 link7 link9"/>
  <zrm_loop_closure name="R" link1="link4" xyz1="0.5 0.0 0.0" link2="link5" xyz2="0.18 0.0 0.0"/>
  <zrm_loop_closure name="U" link1="link6" xyz1="0.5 0.0 0.0" link2="link7" xyz2="0.2 0.0 0.0"/>
  <zrm_loop_closure name="W" link1="link8" xyz1="-0.46 0.0 0.0" link2="link9" xyz2="0.2 0.0 0.0"/>
  <zrm_assembly joints="j1 j2 j3 j4 j5 j6 j7 j8 j9" values="0.0 2.0943951023931953 4.1887902047863905 -2.0943951023931953 2.0943951023931953 -4.1887902047863905 4.1887902047863905 -2.0943951023931953 2.0943951023931953"/>
  <zrm_end_effector link="link9" xyz="-0.3 0.0 0.0"/>
  <zrm_gravity direction="0 -1 0"/>
  <transmission name="transmission1">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="j1">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="motor1">
      <mechanicalReduction>1.0</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="transmission2">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="j2">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="motor2">
      <mechanicalReduction>1.0</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="transmission3">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="j3">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="motor3">
      <mechanicalReduction>1.0</mechanicalReduction>
    </actuator>
  </transmission>
  <drake:ball_constraint>  <!-- closure R -->
    <drake:ball_constraint_body_A name="link4"/>
    <drake:ball_constraint_p_AP value="0.5 0.0 0.0"/>
    <drake:ball_constraint_body_B name="link5"/>
    <drake:ball_constraint_p_BQ value="0.18 0.0 0.0"/>
  </drake:ball_constraint>
  <drake:ball_constraint>  <!-- closure U -->
    <drake:ball_constraint_body_A name="link6"/>
    <drake:ball_constraint_p_AP value="0.5 0.0 0.0"/>
    <drake:ball_constraint_body_B name="link7"/>
    <drake:ball_constraint_p_BQ value="0.2 0.0 0.0"/>
  </drake:ball_constraint>
  <drake:ball_constraint>  <!-- closure W -->
    <drake:ball_constraint_body_A name="link8"/>
    <drake:ball_constraint_p_AP value="-0.46 0.0 0.0"/>
    <drake:ball_constraint_body_B name="link9"/>
    <drake:ball_constraint_p_BQ value="0.2 0.0 0.0"/>
  </drake:ball_constraint>
</robot>
