<?xml version="1.0"?>
<robot name="pepper_shaker">
  <link name="shaker">
    <visual><origin xyz="0 0 0.0425" rpy="0 0 0"/><geometry><cylinder radius="0.025" length="0.085"/></geometry><material name="shaker_color"><color rgba="0.18 0.16 0.15 1"/></material></visual>
    <collision><origin xyz="0 0 0.0425" rpy="0 0 0"/><geometry><cylinder radius="0.025" length="0.085"/></geometry></collision>
    <visual><origin xyz="0 0 0.095" rpy="0 0 0"/><geometry><cylinder radius="0.022" length="0.02"/></geometry><material name="shaker_color"><color rgba="0.18 0.16 0.15 1"/></material></visual>
    <collision><origin xyz="0 0 0.095" rpy="0 0 0"/><geometry><cylinder radius="0.022" length="0.02"/></geometry></collision>
  </link>
</robot>
