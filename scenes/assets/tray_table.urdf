<?xml version="1.0"?>
<!-- A free-standing table: the robot can reach it from its front (+x) side. Written by
     scripts/gen-tabletop.py. -->
<robot name="tray_table">
  <link name="legs">
    <visual><origin xyz="0 0 0.35" rpy="0 0 0"/><geometry><box size="0.15999999999999998 0.26 0.7"/></geometry><material name="legs"><color rgba="0.55 0.42 0.30 1"/></material></visual>
    <collision><origin xyz="0 0 0.35" rpy="0 0 0"/><geometry><box size="0.15999999999999998 0.26 0.7"/></geometry></collision>
  </link>
  <link name="top">
    <visual><origin xyz="0 0 0.72" rpy="0 0 0"/><geometry><box size="0.36 0.36 0.04"/></geometry><material name="top"><color rgba="0.35 0.55 0.75 1"/></material></visual>
    <collision><origin xyz="0 0 0.72" rpy="0 0 0"/><geometry><box size="0.36 0.36 0.04"/></geometry></collision>
  </link>
  <joint name="top_joint" type="fixed">
    <parent link="legs"/><child link="top"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
</robot>
