<?xml version="1.0"?>
<robot name="pot">
  <link name="body">
    <visual><origin xyz="0.115 0 0.075" rpy="0 0 0"/><geometry><box size="0.01 0.0663078 0.13"/></geometry><material name="body_color"><color rgba="0.55 0.58 0.62 1"/></material></visual>
    <collision><origin xyz="0.115 0 0.075" rpy="0 0 0"/><geometry><box size="0.01 0.0663078 0.13"/></geometry></collision>
    <visual><origin xyz="0.0995929 0.0575 0.075" rpy="0 0 0.523599"/><geometry><box size="0.01 0.0663078 0.13"/></geometry><material name="body_color"><color rgba="0.55 0.58 0.62 1"/></material></visual>
    <collision><origin xyz="0.0995929 0.0575 0.075" rpy="0 0 0.523599"/><geometry><box size="0.01 0.0663078 0.13"/></geometry></collision>
    <visual><origin xyz="0.0575 0.0995929 0.075" rpy="0 0 1.0472"/><geometry><box size="0.01 0.0663078 0.13"/></geometry><material name="body_color"><color rgba="0.55 0.58 0.62 1"/></material></visual>
    <collision><origin xyz="0.0575 0.0995929 0.075" rpy="0 0 1.0472"/><geometry><box size="0.01 0.0663078 0.13"/></geometry></collision>
    <visual><origin xyz="7.04172e-18 0.115 0.075" rpy="0 0 1.5708"/><geometry><box size="0.01 0.0663078 0.13"/></geometry><material name="body_color"><color rgba="0.55 0.58 0.62 1"/></material></visual>
    <collision><origin xyz="7.04172e-18 0.115 0.075" rpy="0 0 1.5708"/><geometry><box size="0.01 0.0663078 0.13"/></geometry></collision>
    <visual><origin xyz="-0.0575 0.0995929 0.075" rpy="0 0 2.0944"/><geometry><box size="0.01 0.0663078 0.13"/></geometry><material name="body_color"><color rgba="0.55 0.58 0.62 1"/></material></visual>
    <collision><origin xyz="-0.0575 0.0995929 0.075" rpy="0 0 2.0944"/><geometry><box size="0.01 0.0663078 0.13"/></geometry></collision>
    <visual><origin xyz="-0.0995929 0.0575 0.075" rpy="0 0 2.61799"/><geometry><box size="0.01 0.0663078 0.13"/></geometry><material name="body_color"><color rgba="0.55 0.58 0.62 1"/></material></visual>
    <collision><origin xyz="-0.0995929 0.0575 0.075" rpy="0 0 2.61799"/><geometry><box size="0.01 0.0663078 0.13"/></geometry></collision>
    <visual><origin xyz="-0.115 1.40834e-17 0.075" rpy="0 0 3.14159"/><geometry><box size="0.01 0.0663078 0.13"/></geometry><material name="body_color"><color rgba="0.55 0.58 0.62 1"/></material></visual>
    <collision><origin xyz="-0.115 1.40834e-17 0.075" rpy="0 0 3.14159"/><geometry><box size="0.01 0.0663078 0.13"/></geometry></collision>
    <visual><origin xyz="-0.0995929 -0.0575 0.075" rpy="0 0 3.66519"/><geometry><box size="0.01 0.0663078 0.13"/></geometry><material name="body_color"><color rgba="0.55 0.58 0.62 1"/></material></visual>
    <collision><origin xyz="-0.0995929 -0.0575 0.075" rpy="0 0 3.66519"/><geometry><box size="0.01 0.0663078 0.13"/></geometry></collision>
    <visual><origin xyz="-0.0575 -0.0995929 0.075" rpy="0 0 4.18879"/><geometry><box size="0.01 0.0663078 0.13"/></geometry><material name="body_color"><color rgba="0.55 0.58 0.62 1"/></material></visual>
    <collision><origin xyz="-0.0575 -0.0995929 0.075" rpy="0 0 4.18879"/><geometry><box size="0.01 0.0663078 0.13"/></geometry></collision>
    <visual><origin xyz="-2.11252e-17 -0.115 0.075" rpy="0 0 4.71239"/><geometry><box size="0.01 0.0663078 0.13"/></geometry><material name="body_color"><color rgba="0.55 0.58 0.62 1"/></material></visual>
    <collision><origin xyz="-2.11252e-17 -0.115 0.075" rpy="0 0 4.71239"/><geometry><box size="0.01 0.0663078 0.13"/></geometry></collision>
    <visual><origin xyz="0.0575 -0.0995929 0.075" rpy="0 0 5.23599"/><geometry><box size="0.01 0.0663078 0.13"/></geometry><material name="body_color"><color rgba="0.55 0.58 0.62 1"/></material></visual>
    <collision><origin xyz="0.0575 -0.0995929 0.075" rpy="0 0 5.23599"/><geometry><box size="0.01 0.0663078 0.13"/></geometry></collision>
    <visual><origin xyz="0.0995929 -0.0575 0.075" rpy="0 0 5.75959"/><geometry><box size="0.01 0.0663078 0.13"/></geometry><material name="body_color"><color rgba="0.55 0.58 0.62 1"/></material></visual>
    <collision><origin xyz="0.0995929 -0.0575 0.075" rpy="0 0 5.75959"/><geometry><box size="0.01 0.0663078 0.13"/></geometry></collision>
    <visual><origin xyz="0 0.145 0.11" rpy="0 0 0"/><geometry><box size="0.03 0.06 0.02"/></geometry><material name="body_color"><color rgba="0.55 0.58 0.62 1"/></material></visual>
    <collision><origin xyz="0 0.145 0.11" rpy="0 0 0"/><geometry><box size="0.03 0.06 0.02"/></geometry></collision>
    <visual><origin xyz="0 -0.145 0.11" rpy="0 0 0"/><geometry><box size="0.03 0.06 0.02"/></geometry><material name="body_color"><color rgba="0.55 0.58 0.62 1"/></material></visual>
    <collision><origin xyz="0 -0.145 0.11" rpy="0 0 0"/><geometry><box size="0.03 0.06 0.02"/></geometry></collision>
  </link>
  <link name="bottom">
    <visual><origin xyz="0 0 0.005" rpy="0 0 0"/><geometry><cylinder radius="0.12" length="0.01"/></geometry><material name="bottom_color"><color rgba="0.4 0.42 0.45 1"/></material></visual>
    <collision><origin xyz="0 0 0.005" rpy="0 0 0"/><geometry><cylinder radius="0.12" length="0.01"/></geometry></collision>
  </link>
  <joint name="bottom_joint" type="fixed">
    <parent link="body"/><child link="bottom"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
</robot>
