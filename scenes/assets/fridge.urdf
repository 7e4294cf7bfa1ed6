<?xml version="1.0"?>
<robot name="fridge">
  <link name="body">
    <visual><origin xyz="-0.355 0 0.9" rpy="0 0 0"/><geometry><box size="0.04 0.8 1.8"/></geometry><material name="body_color"><color rgba="0.93 0.93 0.9 1"/></material></visual>
    <collision><origin xyz="-0.355 0 0.9" rpy="0 0 0"/><geometry><box size="0.04 0.8 1.8"/></geometry></collision>
    <visual><origin xyz="0 -0.38 0.9" rpy="0 0 0"/><geometry><box size="0.75 0.04 1.8"/></geometry><material name="body_color"><color rgba="0.93 0.93 0.9 1"/></material></visual>
    <collision><origin xyz="0 -0.38 0.9" rpy="0 0 0"/><geometry><box size="0.75 0.04 1.8"/></geometry></collision>
    <visual><origin xyz="0 0.38 0.9" rpy="0 0 0"/><geometry><box size="0.75 0.04 1.8"/></geometry><material name="body_color"><color rgba="0.93 0.93 0.9 1"/></material></visual>
    <collision><origin xyz="0 0.38 0.9" rpy="0 0 0"/><geometry><box size="0.75 0.04 1.8"/></geometry></collision>
    <visual><origin xyz="0 0 1.78" rpy="0 0 0"/><geometry><box size="0.75 0.8 0.04"/></geometry><material name="body_color"><color rgba="0.93 0.93 0.9 1"/></material></visual>
    <collision><origin xyz="0 0 1.78" rpy="0 0 0"/><geometry><box size="0.75 0.8 0.04"/></geometry></collision>
    <visual><origin xyz="0 0 0.15" rpy="0 0 0"/><geometry><box size="0.75 0.8 0.3"/></geometry><material name="body_color"><color rgba="0.93 0.93 0.9 1"/></material></visual>
    <collision><origin xyz="0 0 0.15" rpy="0 0 0"/><geometry><box size="0.75 0.8 0.3"/></geometry></collision>
  </link>
  <link name="shelf">
    <visual><origin xyz="-0.01 0 0.89" rpy="0 0 0"/><geometry><box size="0.65 0.72 0.02"/></geometry><material name="shelf_color"><color rgba="0.85 0.9 0.95 1"/></material></visual>
    <collision><origin xyz="-0.01 0 0.89" rpy="0 0 0"/><geometry><box size="0.65 0.72 0.02"/></geometry></collision>
  </link>
  <joint name="shelf_joint" type="fixed">
    <parent link="body"/><child link="shelf"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="door">
    <visual><origin xyz="0.025 0.4 0.9" rpy="0 0 0"/><geometry><box size="0.05 0.8 1.76"/></geometry><material name="door_color"><color rgba="0.93 0.93 0.9 1"/></material></visual>
    <collision><origin xyz="0.025 0.4 0.9" rpy="0 0 0"/><geometry><box size="0.05 0.8 1.76"/></geometry></collision>
  </link>
  <joint name="door_joint" type="revolute">
    <parent link="body"/><child link="door"/>
    <origin xyz="0.375 -0.4 0" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0" upper="1.75" effort="10" velocity="1"/>
  </joint>
  <link name="door_handle">
    <visual><origin xyz="0.065 0.715 1.15" rpy="0 0 0"/><geometry><box size="0.03 0.03 0.4"/></geometry><material name="door_handle_color"><color rgba="0.25 0.25 0.27 1"/></material></visual>
    <collision><origin xyz="0.065 0.715 1.15" rpy="0 0 0"/><geometry><box size="0.03 0.03 0.4"/></geometry></collision>
  </link>
  <joint name="door_handle_joint" type="fixed">
    <parent link="door"/><child link="door_handle"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
</robot>
