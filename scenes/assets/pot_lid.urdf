<?xml version="1.0"?>
<robot name="pot_lid">
  <link name="lid">
    <visual><origin xyz="0 0 0.006" rpy="0 0 0"/><geometry><cylinder radius="0.124" length="0.012"/></geometry><material name="lid_color"><color rgba="0.65 0.68 0.72 1"/></material></visual>
    <collision><origin xyz="0 0 0.006" rpy="0 0 0"/><geometry><cylinder radius="0.124" length="0.012"/></geometry></collision>
    <visual><origin xyz="0 0 0.0285" rpy="0 0 0"/><geometry><cylinder radius="0.018" length="0.033"/></geometry><material name="lid_color"><color rgba="0.65 0.68 0.72 1"/></material></visual>
    <collision><origin xyz="0 0 0.0285" rpy="0 0 0"/><geometry><cylinder radius="0.018" length="0.033"/></geometry></collision>
  </link>
</robot>
