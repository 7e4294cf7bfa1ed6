<?xml version="1.0"?>
<robot name="counter">
  <link name="base">
    <visual><origin xyz="-0.015 0 0.43" rpy="0 0 0"/><geometry><box size="0.62 0.6 0.86"/></geometry><material name="base_color"><color rgba="0.62 0.45 0.28 1"/></material></visual>
    <collision><origin xyz="-0.015 0 0.43" rpy="0 0 0"/><geometry><box size="0.62 0.6 0.86"/></geometry></collision>
  </link>
  <link name="top">
    <visual><origin xyz="0 0 0.88" rpy="0 0 0"/><geometry><box size="0.65 0.6 0.04"/></geometry><material name="top_color"><color rgba="0.35 0.33 0.32 1"/></material></visual>
    <collision><origin xyz="0 0 0.88" rpy="0 0 0"/><geometry><box size="0.65 0.6 0.04"/></geometry></collision>
  </link>
  <joint name="top_joint" type="fixed">
    <parent link="base"/><child link="top"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
</robot>
