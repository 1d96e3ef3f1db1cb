<?xml version="1.0"?>
<!--
  ABB IRB 120 (3 kg / 0.58 m), written for roboplace from the published kinematic parameters
  (OPW a1 = 0, a2 = -0.070, b = 0, c1 = 0.290, c2 = 0.270, c3 = 0.302, c4 = 0.072 m; joint
  offsets (0, 0, -90, 0, 0, 0) deg), the datasheet axis ranges (+-165, +-110, -110..70, +-160,
  +-120, +-400 deg) and axis speeds (250, 250, 250, 320, 320, 420 deg/s). Not derived from vendor
  files; the frame conventions of ROS-Industrial's abb_irb120_support are followed (all joint
  origins rpy 0, axes z, y, y, x, y, x; at q = 0 the upper arm is vertical and the forearm points
  along +x; tool0 = flange rotated +90 deg about y, z out of the flange).
  Collision geometry: simple primitives sized to the real arm, in each link frame at q = 0.
-->
<robot name="abb_irb120">
  <link name="base_link">
    <collision>
      <!-- base with axis 1 motor -->
      <origin xyz="-0.01 0 0.085" rpy="0 0 0"/>
      <geometry><box size="0.2 0.18 0.17"/></geometry>
    </collision>
  </link>
  <link name="link_1">
    <collision>
      <!-- rotating column -->
      <origin xyz="0 0 0.23" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.12"/></geometry>
    </collision>
    <collision>
      <!-- shoulder housing around the axis 2 -->
      <origin xyz="0 0 0.29" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.065" length="0.16"/></geometry>
    </collision>
  </link>
  <link name="link_2">
    <collision>
      <!-- upper arm, axis 2 to axis 3 -->
      <origin xyz="0 0 0.135" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.27"/></geometry>
    </collision>
  </link>
  <link name="link_3">
    <collision>
      <!-- elbow housing with the axis 4 motor -->
      <origin xyz="0 0 0.035" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
    </collision>
  </link>
  <link name="link_4">
    <collision>
      <!-- forearm up to the wrist -->
      <origin xyz="0.165 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.045" length="0.21"/></geometry>
    </collision>
  </link>
  <link name="link_5">
    <collision>
      <!-- wrist housing around axis 5 -->
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.04" length="0.09"/></geometry>
    </collision>
  </link>
  <link name="link_6">
    <collision>
      <!-- tool flange disc, behind the flange face -->
      <origin xyz="-0.005 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.02" length="0.01"/></geometry>
    </collision>
  </link>
  <link name="flange"/>
  <link name="tool0"/>
  <link name="base"/>

  <!-- axis 1: +-165 deg, 250 deg/s -->
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8797932657906435" upper="2.8797932657906435" velocity="4.363323129985824" effort="0"/>
  </joint>
  <!-- axis 2: +-110 deg, 250 deg/s -->
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0 0 0.290" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.9198621771937625" upper="1.9198621771937625" velocity="4.363323129985824" effort="0"/>
  </joint>
  <!-- axis 3: -110 .. 70 deg, 250 deg/s -->
  <joint name="joint_3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0 0 0.270" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.9198621771937625" upper="1.2217304763960306" velocity="4.363323129985824" effort="0"/>
  </joint>
  <!-- axis 4: +-160 deg, 320 deg/s -->
  <joint name="joint_4" type="revolute">
    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="0 0 0.070" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.792526803190927" upper="2.792526803190927" velocity="5.585053606381854" effort="0"/>
  </joint>
  <!-- axis 5: +-120 deg, 320 deg/s -->
  <joint name="joint_5" type="revolute">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="0.302 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" velocity="5.585053606381854" effort="0"/>
  </joint>
  <!-- axis 6: +-400 deg, 420 deg/s -->
  <joint name="joint_6" type="revolute">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0.072 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-6.981317007977318" upper="6.981317007977318" velocity="7.3303828583761845" effort="0"/>
  </joint>
  <joint name="joint_6-flange" type="fixed">
    <parent link="link_6"/>
    <child link="flange"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="flange-tool0" type="fixed">
    <parent link="flange"/>
    <child link="tool0"/>
    <origin xyz="0 0 0" rpy="0 1.5707963267948966 0"/>
  </joint>
  <joint name="base_link-base" type="fixed">
    <parent link="base_link"/>
    <child link="base"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
</robot>
