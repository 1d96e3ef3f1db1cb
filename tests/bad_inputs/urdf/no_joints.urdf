<?xml version="1.0"?>
<robot name="lonely">
  <link name="base_link"/>
</robot>
