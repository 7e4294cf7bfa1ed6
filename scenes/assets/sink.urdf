<?xml version="1.0"?>
<robot name="sink">
  <link name="body">
    <visual><origin xyz="-0.015 0 0.36" rpy="0 0 0"/><geometry><box size="0.62 1 0.72"/></geometry><material name="body_color"><color rgba="0.62 0.45 0.28 1"/></material></visual>
    <collision><origin xyz="-0.015 0 0.36" rpy="0 0 0"/><geometry><box size="0.62 1 0.72"/></geometry></collision>
  </link>
  <link name="basin_bottom">
    <visual><origin xyz="0.1 0 0.73" rpy="0 0 0"/><geometry><box size="0.34 0.44 0.02"/></geometry><material name="basin_bottom_color"><color rgba="0.72 0.74 0.76 1"/></material></visual>
    <collision><origin xyz="0.1 0 0.73" rpy="0 0 0"/><geometry><box size="0.34 0.44 0.02"/></geometry></collision>
  </link>
  <joint name="basin_bottom_joint" type="fixed">
    <parent link="body"/><child link="basin_bottom"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="counter">
    <visual><origin xyz="0.2975 0 0.81" rpy="0 0 0"/><geometry><box size="0.055 1 0.18"/></geometry><material name="counter_color"><color rgba="0.35 0.33 0.32 1"/></material></visual>
    <collision><origin xyz="0.2975 0 0.81" rpy="0 0 0"/><geometry><box size="0.055 1 0.18"/></geometry></collision>
    <visual><origin xyz="-0.1975 0 0.81" rpy="0 0 0"/><geometry><box size="0.255 1 0.18"/></geometry><material name="counter_color"><color rgba="0.35 0.33 0.32 1"/></material></visual>
    <collision><origin xyz="-0.1975 0 0.81" rpy="0 0 0"/><geometry><box size="0.255 1 0.18"/></geometry></collision>
    <visual><origin xyz="0.1 -0.36 0.81" rpy="0 0 0"/><geometry><box size="0.34 0.28 0.18"/></geometry><material name="counter_color"><color rgba="0.35 0.33 0.32 1"/></material></visual>
    <collision><origin xyz="0.1 -0.36 0.81" rpy="0 0 0"/><geometry><box size="0.34 0.28 0.18"/></geometry></collision>
    <visual><origin xyz="0.1 0.36 0.81" rpy="0 0 0"/><geometry><box size="0.34 0.28 0.18"/></geometry><material name="counter_color"><color rgba="0.35 0.33 0.32 1"/></material></visual>
    <collision><origin xyz="0.1 0.36 0.81" rpy="0 0 0"/><geometry><box size="0.34 0.28 0.18"/></geometry></collision>
  </link>
  <joint name="counter_joint" type="fixed">
    <parent link="body"/><child link="counter"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="faucet">
    <visual><origin xyz="-0.12 0 1.01" rpy="0 0 0"/><geometry><cylinder radius="0.022" length="0.22"/></geometry><material name="faucet_color"><color rgba="0.72 0.74 0.76 1"/></material></visual>
    <collision><origin xyz="-0.12 0 1.01" rpy="0 0 0"/><geometry><cylinder radius="0.022" length="0.22"/></geometry></collision>
    <visual><origin xyz="-0.05 0 1.11" rpy="0 0 0"/><geometry><box size="0.14 0.036 0.04"/></geometry><material name="faucet_color"><color rgba="0.72 0.74 0.76 1"/></material></visual>
    <collision><origin xyz="-0.05 0 1.11" rpy="0 0 0"/><geometry><box size="0.14 0.036 0.04"/></geometry></collision>
    <visual><origin xyz="0.01 0 1.08" rpy="0 0 0"/><geometry><cylinder radius="0.016" length="0.04"/></geometry><material name="faucet_color"><color rgba="0.72 0.74 0.76 1"/></material></visual>
    <collision><origin xyz="0.01 0 1.08" rpy="0 0 0"/><geometry><cylinder radius="0.016" length="0.04"/></geometry></collision>
  </link>
  <joint name="faucet_joint" type="fixed">
    <parent link="body"/><child link="faucet"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="faucet_handle">
    <visual><origin xyz="0 0 0.03" rpy="0 0 0"/><geometry><cylinder radius="0.022" length="0.06"/></geometry><material name="faucet_handle_color"><color rgba="0.72 0.74 0.76 1"/></material></visual>
    <collision><origin xyz="0 0 0.03" rpy="0 0 0"/><geometry><cylinder radius="0.022" length="0.06"/></geometry></collision>
    <visual><origin xyz="0.065 0 0.0525" rpy="0 0 0"/><geometry><box size="0.13 0.018 0.015"/></geometry><material name="faucet_handle_color"><color rgba="0.72 0.74 0.76 1"/></material></visual>
    <collision><origin xyz="0.065 0 0.0525" rpy="0 0 0"/><geometry><box size="0.13 0.018 0.015"/></geometry></collision>
  </link>
  <joint name="faucet_handle_joint" type="revolute">
    <parent link="body"/><child link="faucet_handle"/>
    <origin xyz="-0.12 0 1.12" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="1.57" effort="10" velocity="1"/>
  </joint>
</robot>
