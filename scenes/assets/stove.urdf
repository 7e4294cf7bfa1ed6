<?xml version="1.0"?>
<robot name="stove">
  <link name="body">
    <visual><origin xyz="0 0 0.45" rpy="0 0 0"/><geometry><box size="0.65 0.8 0.9"/></geometry><material name="body_color"><color rgba="0.2 0.2 0.22 1"/></material></visual>
    <collision><origin xyz="0 0 0.45" rpy="0 0 0"/><geometry><box size="0.65 0.8 0.9"/></geometry></collision>
  </link>
  <link name="left_burner">
    <visual><origin xyz="0 0 0.906" rpy="0 0 0"/><geometry><cylinder radius="0.11" length="0.012"/></geometry><material name="left_burner_color"><color rgba="0.55 0.1 0.05 1"/></material></visual>
    <collision><origin xyz="0 0 0.906" rpy="0 0 0"/><geometry><cylinder radius="0.11" length="0.012"/></geometry></collision>
  </link>
  <joint name="left_burner_joint" type="fixed">
    <parent link="body"/><child link="left_burner"/>
    <origin xyz="0.02 -0.2 0" rpy="0 0 0"/>
  </joint>
  <link name="left_knob">
    <visual><origin xyz="0.015 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.028" length="0.03"/></geometry><material name="left_knob_color"><color rgba="0.85 0.85 0.85 1"/></material></visual>
    <collision><origin xyz="0.015 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.028" length="0.03"/></geometry></collision>
    <visual><origin xyz="0.0325 0 0.015" rpy="0 0 0"/><geometry><box size="0.025 0.016 0.04"/></geometry><material name="left_knob_color"><color rgba="0.85 0.85 0.85 1"/></material></visual>
    <collision><origin xyz="0.0325 0 0.015" rpy="0 0 0"/><geometry><box size="0.025 0.016 0.04"/></geometry></collision>
  </link>
  <joint name="left_knob_joint" type="revolute">
    <parent link="body"/><child link="left_knob"/>
    <origin xyz="0.325 -0.2 0.8" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="1.57" effort="10" velocity="1"/>
  </joint>
  <link name="right_burner">
    <visual><origin xyz="0 0 0.906" rpy="0 0 0"/><geometry><cylinder radius="0.11" length="0.012"/></geometry><material name="right_burner_color"><color rgba="0.55 0.1 0.05 1"/></material></visual>
    <collision><origin xyz="0 0 0.906" rpy="0 0 0"/><geometry><cylinder radius="0.11" length="0.012"/></geometry></collision>
  </link>
  <joint name="right_burner_joint" type="fixed">
    <parent link="body"/><child link="right_burner"/>
    <origin xyz="0.02 0.2 0" rpy="0 0 0"/>
  </joint>
  <link name="right_knob">
    <visual><origin xyz="0.015 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.028" length="0.03"/></geometry><material name="right_knob_color"><color rgba="0.85 0.85 0.85 1"/></material></visual>
    <collision><origin xyz="0.015 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.028" length="0.03"/></geometry></collision>
    <visual><origin xyz="0.0325 0 0.015" rpy="0 0 0"/><geometry><box size="0.025 0.016 0.04"/></geometry><material name="right_knob_color"><color rgba="0.85 0.85 0.85 1"/></material></visual>
    <collision><origin xyz="0.0325 0 0.015" rpy="0 0 0"/><geometry><box size="0.025 0.016 0.04"/></geometry></collision>
  </link>
  <joint name="right_knob_joint" type="revolute">
    <parent link="body"/><child link="right_knob"/>
    <origin xyz="0.325 0.2 0.8" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="1.57" effort="10" velocity="1"/>
  </joint>
</robot>
