<?xml version="1.0"?>
<robot name="arm">
  <link name="link_0"><collision><geometry><box size="0.05 0.05 0.1"/></geometry></collision></link>
  <link name="link_1"><collision><geometry><box size="0.05 0.05 0.1"/></geometry></collision></link>
  <link name="link_2"><collision><geometry><box size="0.05 0.05 0.1"/></geometry></collision></link>
  <link name="link_3"><collision><geometry><box size="0.05 0.05 0.1"/></geometry></collision></link>
  <link name="link_4"><collision><geometry><box size="0.05 0.05 0.1"/></geometry></collision></link>
  <link name="link_5"><collision><geometry><box size="0.05 0.05 0.1"/></geometry></collision></link>
  <link name="link_6"><collision><geometry><box size="0.05 0.05 0.1"/></geometry></collision></link>
  <joint name="joint_1" type="revolute"><parent link="link_0"/><child link="link_1"/><origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" velocity="3" effort="10"/></joint>
  <joint name="joint_2" type="revolute"><parent link="link_1"/><child link="link_2"/><origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="3" effort="10"/></joint>
  <joint name="joint_3" type="revolute"><parent link="link_2"/><child link="link_3"/><origin xyz="nan 0 0.1" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" velocity="3" effort="10"/></joint>
  <joint name="joint_4" type="revolute"><parent link="link_3"/><child link="link_4"/><origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="3" effort="10"/></joint>
  <joint name="joint_5" type="revolute"><parent link="link_4"/><child link="link_5"/><origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" velocity="3" effort="10"/></joint>
  <joint name="joint_6" type="revolute"><parent link="link_5"/><child link="link_6"/><origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="3" effort="10"/></joint>

</robot>
