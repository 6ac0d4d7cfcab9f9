<?xml version="1.0"?>
<!--
  Reach Alpha 5 (RA-5001), written for uvms by scenarios/robots/alpha5/make_alpha5_urdf.py
  from published numbers (nothing copied):
  - joints as the public URDFs place them: Robotic-Decision-Making-Lab/reach @ 5e37b9df,
    reach_description/description/alpha_5/urdf.xacro (MIT); the same geometry in
    edxmorgan/uvms-simulator @ 53c5dcd8, description/alpha/urdf/alpha_5.urdf.xacro;
  - masses, centres of mass and inertias (Table 2; products of inertia given there with the
    SolidWorks sign, negated here), and the DH table (Table 1): Reach Robotics, 'Reach
    Alpha MKII - Kinematic and Dynamic Properties', V7, Aug 2022, re-expressed exactly in
    the URDF link frames (inertial origin and rpy = Reach's inertial frames);
  - volumes and centres of buoyancy (Table 3): alpha5_hydrodynamics.yaml beside this file.
  Choices: axis_e's origin is 13.2 mm above the housing frame (public URDFs: 14 mm) so that
  d_1 = 46.2 mm is the data sheet's (the only disagreement between the sources, 0.8 mm);
  rpy written to full precision (pi, 2 pi / 3); Reach's link 4 includes the closed jaws, so
  the jaw is a fixed load inside m1_link's inertial and the jaw mechanism (push rod axis_a,
  mimic fingers) is massless and off the chain; alpha5_tcp is the data sheet's tool frame
  {5} = frame 4 Rz(-pi/2). The housing m3_inline_link is DH frame 0. FLU frames (URDF).
-->
<robot name="alpha5">
  <link name="m3_inline_link">
    <inertial>
      <origin xyz="-0.052425 -0.0071200000000000005 -3.7e-05" rpy="0 0 0"/>
      <mass value="0.234"/>
      <inertia ixx="4.5011999999999995e-05" ixy="-2.8319999999999997e-06" ixz="4.115e-06" iyy="0.000393932" iyz="1e-08" izz="0.000397995"/>
    </inertial>
  </link>
  <link name="m2_1_1_link">
    <inertial>
      <origin xyz="-0.007746 -0.00011199999999999905 0.011838000000000001" rpy="0 0 3.141592653589793"/>
      <mass value="0.161"/>
      <inertia ixx="0.00010946899999999999" ixy="-8.08e-07" ixz="-2.9828e-05" iyy="0.000122362" iyz="-5.44e-07" izz="4.3987e-05"/>
    </inertial>
  </link>
  <link name="m2_link">
    <inertial>
      <origin xyz="-0.019437256257300625 -0.0007339999999999872 -0.07094868793140596" rpy="1.5707963267948961 1.3021582029078473 3.1415926535897927"/>
      <mass value="0.38"/>
      <inertia ixx="8.2697e-05" ixy="7.4836e-05" ixz="1.866e-06" iyy="0.0008471479999999999" iyz="-3.17e-07" izz="0.0008684829999999999"/>
    </inertial>
  </link>
  <link name="m2_1_3_link">
    <inertial>
      <origin xyz="0.011188 0.00014799999999998023 0.016659999999999987" rpy="-1.5707963267948968 0 0"/>
      <mass value="0.142"/>
      <inertia ixx="6.359599999999999e-05" ixy="2.1363e-05" ixz="8.02e-07" iyy="4.0651e-05" iyz="-3.37e-07" izz="7.5158e-05"/>
    </inertial>
  </link>
  <link name="m1_link">
    <inertial>
      <origin xyz="-0.0007150192378864832 -0.0012984496484085245 0.06788099999999998" rpy="3.141592653589793 0 2.617993877991495"/>
      <mass value="0.355"/>
      <inertia ixx="0.0006159210000000001" ixy="-6.7e-08" ixz="7.916e-06" iyy="0.000625307" iyz="4.2799999999999997e-07" izz="6.2574e-05"/>
    </inertial>
  </link>
  <joint name="axis_e" type="revolute">
    <parent link="m3_inline_link"/>
    <child link="m2_1_1_link"/>
    <origin xyz="0 0 0.0132" rpy="0 0 0"/>
    <axis xyz="0 0 1.0"/>
    <limit lower="0" upper="6.1" effort="9" velocity="0.5"/>
  </joint>
  <joint name="axis_d" type="revolute">
    <parent link="m2_1_1_link"/>
    <child link="m2_link"/>
    <origin xyz="-0.02 0 0.033" rpy="0 0 0"/>
    <axis xyz="0 1.0 0"/>
    <limit lower="0" upper="6.1" effort="9" velocity="0.5"/>
  </joint>
  <joint name="axis_c" type="revolute">
    <parent link="m2_link"/>
    <child link="m2_1_3_link"/>
    <origin xyz="-0.04 0 -0.1453" rpy="0 0 3.141592653589793"/>
    <axis xyz="0 1.0 0"/>
    <limit lower="0" upper="6.1" effort="9" velocity="0.5"/>
  </joint>
  <joint name="axis_b" type="revolute">
    <parent link="m2_1_3_link"/>
    <child link="m1_link"/>
    <origin xyz="0.02 0 0.033" rpy="0 0 2.0943951023931953"/>
    <axis xyz="0 0 -1.0"/>
    <limit lower="0" upper="6.1" effort="9" velocity="0.5"/>
  </joint>
  <joint name="tcp_joint" type="fixed">
    <parent link="m1_link"/>
    <child link="alpha5_tcp"/>
    <origin xyz="0 0 0.14699999999999996" rpy="0 -1.5707963267948966 1.0471975511965983"/>
  </joint>
  <link name="alpha5_tcp"/>
  <joint name="jaws_joint" type="fixed">
    <parent link="m1_link"/>
    <child link="rs1_124_link"/>
    <origin xyz="0 0 0.09975" rpy="0 0 0"/>
  </joint>
  <link name="rs1_124_link"/>
  <joint name="axis_a" type="prismatic">
    <parent link="rs1_124_link"/>
    <child link="push_rod"/>
    <origin xyz="0 0 0.009" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.015" effort="9" velocity="0.5"/>
  </joint>
  <link name="push_rod"/>
  <joint name="rs1_130_joint" type="revolute">
    <parent link="rs1_124_link"/>
    <child link="rs1_130_link"/>
    <origin xyz="0 0.0155 0.0069" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="0" upper="0.5" effort="9" velocity="0.5"/>
    <mimic joint="axis_a" multiplier="51" offset="0"/>
  </joint>
  <link name="rs1_130_link"/>
  <joint name="rs1_139_joint" type="revolute">
    <parent link="rs1_124_link"/>
    <child link="rs1_139_link"/>
    <origin xyz="0 -0.0155 0.0069" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.5" effort="9" velocity="0.5"/>
    <mimic joint="axis_a" multiplier="51" offset="0"/>
  </joint>
  <link name="rs1_139_link"/>
</robot>
