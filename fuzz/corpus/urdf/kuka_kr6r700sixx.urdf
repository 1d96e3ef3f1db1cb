<?xml version="1.0"?>
<!--
  KUKA KR 6 R700 sixx (KR AGILUS), written for roboplace from the published kinematic parameters
  (OPW a1 = 0.025, a2 = -0.035, b = 0, c1 = 0.400, c2 = 0.315, c3 = 0.365, c4 = 0.080 m;
  joint offsets (0, -90, 0, 0, 0, 0) deg, sign corrections (-1, 1, 1, -1, 1, -1)), the datasheet
  joint ranges and axis speeds. Not derived from vendor files; only the frame conventions of the
  ROS-Industrial support package are followed (same joint axes and signs, so q means the same;
  base_link at the mounting face, flange on the A6 flange face, tool0 = flange rotated +90 deg
  about y so that tool0 z points out of the flange).
  Collision geometry: simple primitives sized to the real arm, in each link frame at q = 0
  (arm stretched forward along +x, upper arm horizontal).
-->
<robot name="kuka_kr6r700sixx">
  <link name="base_link">
    <collision>
      <!-- base frame with A1 motor -->
      <origin xyz="-0.02 0 0.09" rpy="0 0 0"/>
      <geometry><box size="0.26 0.24 0.18"/></geometry>
    </collision>
  </link>
  <link name="link_1">
    <collision>
      <!-- rotating column below the shoulder -->
      <origin xyz="0 0 -0.115" rpy="0 0 0"/>
      <geometry><cylinder radius="0.1" length="0.19"/></geometry>
    </collision>
    <collision>
      <!-- shoulder housing around the A2 axis -->
      <origin xyz="0.025 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.085" length="0.2"/></geometry>
    </collision>
  </link>
  <link name="link_2">
    <collision>
      <!-- upper arm, from the A2 axis to the elbow housing -->
      <origin xyz="0.1225 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.07" length="0.245"/></geometry>
    </collision>
  </link>
  <link name="link_3">
    <collision>
      <!-- elbow housing around the A3 axis -->
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.075" length="0.17"/></geometry>
    </collision>
    <collision>
      <!-- A4 to A6 motor housing behind the elbow, on the A4 axis -->
      <origin xyz="-0.04 0 0.035" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.065" length="0.12"/></geometry>
    </collision>
  </link>
  <link name="link_4">
    <collision>
      <!-- forearm tube up to the wrist -->
      <origin xyz="0.1925 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.06" length="0.185"/></geometry>
    </collision>
  </link>
  <link name="link_5">
    <collision>
      <!-- wrist housing around the A5 axis -->
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
    </collision>
  </link>
  <link name="link_6">
    <collision>
      <!-- A6 flange disc, behind the flange face -->
      <origin xyz="-0.01 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.032" length="0.02"/></geometry>
    </collision>
  </link>
  <link name="flange"/>
  <link name="tool0"/>
  <link name="base"/>

  <!-- A1: +-170 deg, 360 deg/s -->
  <joint name="joint_a1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 0.400" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" velocity="6.283185307179586" effort="0"/>
  </joint>
  <!-- A2: -190 .. 45 deg, 300 deg/s -->
  <joint name="joint_a2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0.025 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.3161255787892263" upper="0.7853981633974483" velocity="5.235987755982989" effort="0"/>
  </joint>
  <!-- A3: -120 .. 156 deg, 360 deg/s -->
  <joint name="joint_a3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0.315 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.722713633111154" velocity="6.283185307179586" effort="0"/>
  </joint>
  <!-- A4: +-185 deg, 381 deg/s -->
  <joint name="joint_a4" type="revolute">
    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="0 0 0.035" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-3.2288591161895095" upper="3.2288591161895095" velocity="6.649704450098396" effort="0"/>
  </joint>
  <!-- A5: +-120 deg, 388 deg/s -->
  <joint name="joint_a5" type="revolute">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="0.365 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" velocity="6.771877497737998" effort="0"/>
  </joint>
  <!-- A6: +-350 deg, 615 deg/s -->
  <joint name="joint_a6" type="revolute">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0.080 0 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-6.1086523819801535" upper="6.1086523819801535" velocity="10.733774899765127" effort="0"/>
  </joint>
  <joint name="joint_a6-flange" type="fixed">
    <parent link="link_6"/>
    <child link="flange"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="flange-tool0" type="fixed">
    <parent link="flange"/>
    <child link="tool0"/>
    <origin xyz="0 0 0" rpy="0 1.5707963267948966 0"/>
  </joint>
  <!-- ROS-Industrial 'base': the controller's $ROBROOT frame, here equal to base_link -->
  <joint name="base_link-base" type="fixed">
    <parent link="base_link"/>
    <child link="base"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
</robot>
