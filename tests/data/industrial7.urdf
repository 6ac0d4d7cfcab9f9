<?xml version="1.0"?>
<!-- A 7-joint industrial-style arm written for the uvms URDF importer tests (invented numbers,
     proportions of a 7-axis collaborative arm): revolute joints with origins rotated by rpy
     (axes along z, y and x of their joint frames), a continuous last joint, fixed joints on the
     chain (a flange between the base and joint 1, an elbow cover between joints 3 and 4, the tool
     flange after joint 7), off-diagonal and rotated inertias, a massless camera branch off link 3
     (ignored), and a gripper below the tip with a prismatic finger and a mimic finger (ignored,
     or folded as a fixed load with beyond_tip: fold). -->
<robot name="industrial7">
  <link name="base_link">
    <inertial>
      <origin xyz="-0.02 0.0 0.05" rpy="0 0 0"/>
      <mass value="4.2"/>
      <inertia ixx="0.021" ixy="0.0004" ixz="-0.0011" iyy="0.024" iyz="0.0002" izz="0.017"/>
    </inertial>
  </link>
  <joint name="base_flange" type="fixed">
    <parent link="base_link"/>
    <child link="flange"/>
    <origin xyz="0 0 0.09" rpy="0 0 0.3"/>
  </joint>
  <link name="flange">
    <inertial>
      <origin xyz="0 0.01 0.01" rpy="0.1 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.0011" ixy="0" ixz="0" iyy="0.0011" iyz="0" izz="0.0019"/>
    </inertial>
  </link>
  <joint name="a1" type="revolute">
    <parent link="flange"/>
    <child link="link_1"/>
    <origin xyz="0 0 0.11" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="176" velocity="1.7"/>
    <dynamics damping="0.8" friction="0"/>
  </joint>
  <link name="link_1">
    <inertial>
      <origin xyz="0 -0.03 0.12" rpy="0.2 0.1 0"/>
      <mass value="3.9"/>
      <inertia ixx="0.033" ixy="0.0007" ixz="0.0009" iyy="0.033" iyz="-0.0015" izz="0.012"/>
    </inertial>
  </link>
  <joint name="a2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0 0 0.2" rpy="1.5707963267948966 0 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0" upper="2.0" effort="176" velocity="1.7"/>
    <dynamics damping="0.8"/>
  </joint>
  <link name="link_2">
    <inertial>
      <origin xyz="0.0003 0.059 0.042" rpy="0 0 0"/>
      <mass value="4.5"/>
      <inertia ixx="0.0305" ixy="0.0002" ixz="0.0001" iyy="0.0110" iyz="0.0061" izz="0.0304"/>
    </inertial>
  </link>
  <joint name="a3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0 0.2045 0" rpy="1.5707963267948966 0 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="110" velocity="1.7"/>
    <dynamics damping="0.5"/>
  </joint>
  <link name="link_3">
    <inertial>
      <origin xyz="0 0.03 0.13" rpy="0 0 0"/>
      <mass value="2.45"/>
      <inertia ixx="0.025" ixy="0" ixz="0.0003" iyy="0.0238" iyz="-0.0048" izz="0.0076"/>
    </inertial>
  </link>
  <joint name="camera_mount" type="fixed">
    <parent link="link_3"/>
    <child link="camera_link"/>
    <origin xyz="0.05 0 0.1" rpy="0 -0.5 0"/>
  </joint>
  <link name="camera_link"/>
  <joint name="elbow_cover_joint" type="fixed">
    <parent link="link_3"/>
    <child link="elbow_cover"/>
    <origin xyz="0 0 0.2155" rpy="0 0 0.7"/>
  </joint>
  <link name="elbow_cover">
    <inertial>
      <origin xyz="0.01 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0004" iyz="0" izz="0.0006"/>
    </inertial>
  </link>
  <joint name="a4" type="revolute">
    <parent link="elbow_cover"/>
    <child link="link_4"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 -0.7"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0" upper="2.0" effort="110" velocity="2.2"/>
    <dynamics damping="0.5"/>
  </joint>
  <link name="link_4">
    <inertial>
      <origin xyz="0 0.067 0.034" rpy="0 0 0"/>
      <mass value="2.61"/>
      <inertia ixx="0.0172" ixy="0.0001" ixz="0" iyy="0.0059" iyz="0.0028" izz="0.0164"/>
    </inertial>
  </link>
  <joint name="a5" type="revolute">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="0 0.1845 0" rpy="-1.5707963267948966 3.141592653589793 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="110" velocity="2.3"/>
    <dynamics damping="0.3"/>
  </joint>
  <link name="link_5">
    <inertial>
      <origin xyz="0.0001 0.021 0.076" rpy="0 0 0"/>
      <mass value="3.41"/>
      <inertia ixx="0.0126" ixy="0" ixz="0" iyy="0.0109" iyz="-0.0039" izz="0.0057"/>
    </inertial>
  </link>
  <joint name="a6" type="revolute">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0 0 0.2155" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0" upper="2.0" effort="40" velocity="3.1"/>
    <dynamics damping="0.2"/>
  </joint>
  <link name="link_6">
    <inertial>
      <origin xyz="0 0.0006 0.0004" rpy="0 0 0"/>
      <mass value="3.39"/>
      <inertia ixx="0.0050" ixy="0" ixz="0" iyy="0.0047" iyz="0.0002" izz="0.0036"/>
    </inertial>
  </link>
  <joint name="a7" type="continuous">
    <parent link="link_6"/>
    <child link="link_7"/>
    <origin xyz="0 0.081 0" rpy="-1.5707963267948966 3.141592653589793 0"/>
    <axis xyz="0 0 1"/>
    <dynamics damping="0.1"/>
  </joint>
  <link name="link_7">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <mass value="0.35"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0003"/>
    </inertial>
  </link>
  <joint name="tool_joint" type="fixed">
    <parent link="link_7"/>
    <child link="tool0"/>
    <origin xyz="0 0 0.045" rpy="0 0 -0.785"/>
  </joint>
  <link name="tool0"/>
  <joint name="gripper_joint" type="fixed">
    <parent link="tool0"/>
    <child link="gripper_base"/>
    <origin xyz="0 0 0.01" rpy="0 0 0"/>
  </joint>
  <link name="gripper_base">
    <inertial>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <mass value="0.9"/>
      <inertia ixx="0.0011" ixy="0" ixz="0" iyy="0.0009" iyz="0" izz="0.0008"/>
    </inertial>
  </link>
  <joint name="finger_left_joint" type="prismatic">
    <parent link="gripper_base"/>
    <child link="finger_left"/>
    <origin xyz="0 0.02 0.09" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="100" velocity="0.1"/>
  </joint>
  <link name="finger_left">
    <inertial>
      <origin xyz="0 0.005 0.02" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="2e-5" ixy="0" ixz="0" iyy="2e-5" iyz="0" izz="1e-5"/>
    </inertial>
  </link>
  <joint name="finger_right_joint" type="prismatic">
    <parent link="gripper_base"/>
    <child link="finger_right"/>
    <origin xyz="0 -0.02 0.09" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.04" effort="100" velocity="0.1"/>
    <mimic joint="finger_left_joint" multiplier="1" offset="0"/>
  </joint>
  <link name="finger_right">
    <inertial>
      <origin xyz="0 -0.005 0.02" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="2e-5" ixy="0" ixz="0" iyy="2e-5" iyz="0" izz="1e-5"/>
    </inertial>
  </link>
</robot>
