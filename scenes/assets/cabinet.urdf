<?xml version="1.0"?>
<robot name="cabinet">
  <link name="body">
    <visual><origin xyz="-0.19 0 0.25" rpy="0 0 0"/><geometry><box size="0.02 0.8 0.5"/></geometry><material name="body_color"><color rgba="0.62 0.45 0.28 1"/></material></visual>
    <collision><origin xyz="-0.19 0 0.25" rpy="0 0 0"/><geometry><box size="0.02 0.8 0.5"/></geometry></collision>
    <visual><origin xyz="0 -0.39 0.25" rpy="0 0 0"/><geometry><box size="0.4 0.02 0.5"/></geometry><material name="body_color"><color rgba="0.62 0.45 0.28 1"/></material></visual>
    <collision><origin xyz="0 -0.39 0.25" rpy="0 0 0"/><geometry><box size="0.4 0.02 0.5"/></geometry></collision>
    <visual><origin xyz="0 0.39 0.25" rpy="0 0 0"/><geometry><box size="0.4 0.02 0.5"/></geometry><material name="body_color"><color rgba="0.62 0.45 0.28 1"/></material></visual>
    <collision><origin xyz="0 0.39 0.25" rpy="0 0 0"/><geometry><box size="0.4 0.02 0.5"/></geometry></collision>
    <visual><origin xyz="0 0 0.49" rpy="0 0 0"/><geometry><box size="0.4 0.8 0.02"/></geometry><material name="body_color"><color rgba="0.62 0.45 0.28 1"/></material></visual>
    <collision><origin xyz="0 0 0.49" rpy="0 0 0"/><geometry><box size="0.4 0.8 0.02"/></geometry></collision>
    <visual><origin xyz="0 0 0.01" rpy="0 0 0"/><geometry><box size="0.4 0.8 0.02"/></geometry><material name="body_color"><color rgba="0.62 0.45 0.28 1"/></material></visual>
    <collision><origin xyz="0 0 0.01" rpy="0 0 0"/><geometry><box size="0.4 0.8 0.02"/></geometry></collision>
  </link>
  <link name="left_door">
    <visual><origin xyz="0.01 0.198 0.25" rpy="0 0 0"/><geometry><box size="0.02 0.396 0.46"/></geometry><material name="left_door_color"><color rgba="0.7 0.52 0.33 1"/></material></visual>
    <collision><origin xyz="0.01 0.198 0.25" rpy="0 0 0"/><geometry><box size="0.02 0.396 0.46"/></geometry></collision>
  </link>
  <joint name="left_door_joint" type="revolute">
    <parent link="body"/><child link="left_door"/>
    <origin xyz="0.2 -0.4 0" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0" upper="1.75" effort="10" velocity="1"/>
  </joint>
  <link name="left_handle">
    <visual><origin xyz="0.035 0.35 0.25" rpy="0 0 0"/><geometry><box size="0.03 0.02 0.2"/></geometry><material name="left_handle_color"><color rgba="0.25 0.25 0.27 1"/></material></visual>
    <collision><origin xyz="0.035 0.35 0.25" rpy="0 0 0"/><geometry><box size="0.03 0.02 0.2"/></geometry></collision>
  </link>
  <joint name="left_handle_joint" type="fixed">
    <parent link="left_door"/><child link="left_handle"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="right_door">
    <visual><origin xyz="0.01 -0.198 0.25" rpy="0 0 0"/><geometry><box size="0.02 0.396 0.46"/></geometry><material name="right_door_color"><color rgba="0.7 0.52 0.33 1"/></material></visual>
    <collision><origin xyz="0.01 -0.198 0.25" rpy="0 0 0"/><geometry><box size="0.02 0.396 0.46"/></geometry></collision>
  </link>
  <joint name="right_door_joint" type="revolute">
    <parent link="body"/><child link="right_door"/>
    <origin xyz="0.2 0.4 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="1.75" effort="10" velocity="1"/>
  </joint>
  <link name="right_handle">
    <visual><origin xyz="0.035 -0.35 0.25" rpy="0 0 0"/><geometry><box size="0.03 0.02 0.2"/></geometry><material name="right_handle_color"><color rgba="0.25 0.25 0.27 1"/></material></visual>
    <collision><origin xyz="0.035 -0.35 0.25" rpy="0 0 0"/><geometry><box size="0.03 0.02 0.2"/></geometry></collision>
  </link>
  <joint name="right_handle_joint" type="fixed">
    <parent link="right_door"/><child link="right_handle"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
</robot>
