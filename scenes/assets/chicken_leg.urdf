<?xml version="1.0"?>
<robot name="chicken_leg">
  <link name="leg">
    <visual><origin xyz="-0.03 0 0.02" rpy="0 1.5708 0"/><geometry><capsule radius="0.02" length="0.08"/></geometry><material name="leg_color"><color rgba="0.8 0.55 0.3 1"/></material></visual>
    <collision><origin xyz="-0.03 0 0.02" rpy="0 1.5708 0"/><geometry><capsule radius="0.02" length="0.08"/></geometry></collision>
    <visual><origin xyz="0.05 0 0.04" rpy="0 0 0"/><geometry><sphere radius="0.04"/></geometry><material name="leg_color"><color rgba="0.8 0.55 0.3 1"/></material></visual>
    <collision><origin xyz="0.05 0 0.04" rpy="0 0 0"/><geometry><sphere radius="0.04"/></geometry></collision>
  </link>
</robot>
