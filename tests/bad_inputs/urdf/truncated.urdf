<?xml version="1.0"?>
<robot name="arm">
  <link name="link_0"><collision><geometry><box size="0.05 0.05 0.1"/></geometry></collision></link>
  <link name="link_1"><collision><geometry><box size="0.05 0.05 0.1"/></geometry></collision></link>
  <link name="link_2"><collision><geometry><box size="0.05 0.05 0.1"/></geometry></collision></link>
  <link name="link_3"><collision><geometry><box size="0.05 0.05 0.1"/></geometry></collision></link>
  <link name="link_4"><collision><geometry><box size="0.05 0.05 0.1"/></geometry></collision></link>
  <link name="link_5"><collision><geometry><box size="0.05 0.05 0.1"/></geometry></collision></link>
  <link name="link_6"><collision><geometry><box size=