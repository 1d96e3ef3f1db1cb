<?xml version="1.0"?>
<!--
  Universal Robots UR5, written for roboplace from the published kinematic parameters
  (standard DH: d = (0.089159, 0, 0, 0.10915, 0.09465, 0.0823) m,
  a = (0, -0.425, -0.39225, 0, 0, 0) m, alpha = (pi/2, 0, 0, pi/2, -pi/2, 0)), joint ranges of
  +-360 deg (elbow +-180 deg) and 180 deg/s on every joint. Not derived from vendor files; only
  the frame conventions of ROS-Industrial's ur_description are followed, so q means the same:
  every joint turns about z of its own frame, joint k's origin is Tx(a_k-1) Rx(alpha_k-1) Tz(d_k),
  base_link is REP-103 aligned (x forward) and the controller's Base frame `base` is base_link
  rotated pi about z (that same rotation is folded into shoulder_pan_joint's origin); tool0 is
  the flange face with z pointing out of the flange.
  Collision geometry: simple primitives sized to the real arm, in each link frame (the tubes of
  the upper arm and forearm sit at the lateral offsets 0.13585 m and 0.0165 m along the
  shoulder-lift and elbow axes).
-->
<robot name="ur5">
  <link name="base_link">
    <collision>
      <!-- mounting flange (the joint 1 module above it turns with shoulder_link) -->
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.04"/></geometry>
    </collision>
  </link>
  <link name="shoulder_link">
    <collision>
      <!-- shoulder-pan module around joint 1, from the mounting flange up -->
      <origin xyz="0 0 0.008" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.114"/></geometry>
    </collision>
  </link>
  <link name="upper_arm_link">
    <collision>
      <!-- shoulder-lift module around joint 2, beside the joint 1 module -->
      <origin xyz="0 0 0.13" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
    </collision>
    <collision>
      <!-- upper arm tube, shoulder to elbow -->
      <origin xyz="-0.2125 0 0.13585" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.054" length="0.425"/></geometry>
    </collision>
  </link>
  <link name="forearm_link">
    <collision>
      <!-- elbow module around joint 3 -->
      <origin xyz="0 0 0.076" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.2"/></geometry>
    </collision>
    <collision>
      <!-- forearm tube, from the elbow to where it enters the wrist 1 housing (0.04 m short of the
           wrist 1 axis; the housing itself is wrist_1_link's) -->
      <origin xyz="-0.17613 0 0.0165" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.045" length="0.35225"/></geometry>
    </collision>
  </link>
  <link name="wrist_1_link">
    <collision>
      <!-- wrist 1 module around joint 4 -->
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.12"/></geometry>
    </collision>
  </link>
  <link name="wrist_2_link">
    <collision>
      <!-- wrist 2 module around joint 5 -->
      <origin xyz="0 0 -0.02" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.11"/></geometry>
    </collision>
  </link>
  <link name="wrist_3_link">
    <collision>
      <!-- wrist 3 module and tool flange, behind the flange face -->
      <origin xyz="0 0 -0.02" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.04"/></geometry>
    </collision>
  </link>
  <link name="base"/>
  <link name="flange"/>
  <link name="tool0"/>

  <!-- +-360 deg, 180 deg/s -->
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0.089159" rpy="0 0 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="150"/>
  </joint>
  <!-- +-360 deg, 180 deg/s -->
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="150"/>
  </joint>
  <!-- +-180 deg, 180 deg/s -->
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="-0.425 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" velocity="3.141592653589793" effort="150"/>
  </joint>
  <!-- +-360 deg, 180 deg/s -->
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="-0.39225 0 0.10915" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="28"/>
  </joint>
  <!-- +-360 deg, 180 deg/s -->
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0 -0.09465 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="28"/>
  </joint>
  <!-- +-360 deg, 180 deg/s -->
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0 0.0823 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="28"/>
  </joint>
  <!-- ROS-Industrial 'base': the UR controller's Base frame -->
  <joint name="base_link-base_fixed_joint" type="fixed">
    <parent link="base_link"/>
    <child link="base"/>
    <origin xyz="0 0 0" rpy="0 0 3.141592653589793"/>
  </joint>
  <!-- ROS-Industrial 'flange': x out of the flange -->
  <joint name="wrist_3-flange" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="flange"/>
    <origin xyz="0 0 0" rpy="0 -1.5707963267948966 -1.5707963267948966"/>
  </joint>
  <!-- ROS-Industrial 'tool0': z out of the flange -->
  <joint name="flange-tool0" type="fixed">
    <parent link="flange"/>
    <child link="tool0"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 1.5707963267948966"/>
  </joint>
</robot>
