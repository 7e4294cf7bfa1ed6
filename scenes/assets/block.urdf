<?xml version="1.0"?>
<!-- A 5 x 5 x 9 cm block, frame at its bottom centre. Written by scripts/gen-tabletop.py. -->
<robot name="block">
  <link name="block">
    <visual><origin xyz="0 0 0.045" rpy="0 0 0"/><geometry><box size="0.05 0.05 0.09"/></geometry><material name="block"><color rgba="0.85 0.25 0.2 1"/></material></visual>
    <collision><origin xyz="0 0 0.045" rpy="0 0 0"/><geometry><box size="0.05 0.05 0.09"/></geometry></collision>
  </link>
</robot>
