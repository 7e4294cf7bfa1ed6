<?xml version="1.0"?>
<robot name="pr2">
  <material name="Base"><color rgba="0.85 0.85 0.85 1"/></material>
  <material name="Body"><color rgba="0.75 0.75 0.78 1"/></material>
  <material name="Head"><color rgba="0.3 0.3 0.35 1"/></material>
  <material name="Arm"><color rgba="0.55 0.57 0.62 1"/></material>
  <material name="Arm2"><color rgba="0.9 0.9 0.92 1"/></material>
  <material name="Dark"><color rgba="0.15 0.15 0.17 1"/></material>
  <link name="world"/>
  <link name="base_x_link"/>
  <link name="base_y_link"/>
  <joint name="base_x_joint" type="prismatic">
    <parent link="world"/><child link="base_x_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-50" upper="50" effort="1000" velocity="1.0"/>
  </joint>
  <joint name="base_y_joint" type="prismatic">
    <parent link="base_x_link"/><child link="base_y_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-50" upper="50" effort="1000" velocity="1.0"/>
  </joint>
  <link name="base_footprint"/>
  <joint name="base_theta_joint" type="continuous">
    <parent link="base_y_link"/><child link="base_footprint"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="30" velocity="3.6"/>
  </joint>
  <link name="base_link">
    <visual><origin xyz="0 0 0.15" rpy="0 0 0"/><geometry><box size="0.668 0.668 0.3"/></geometry><material name="Base"/></visual>
    <collision><origin xyz="0 0 0.15" rpy="0 0 0"/><geometry><box size="0.668 0.668 0.3"/></geometry></collision>
    <visual><origin xyz="-0.145 0 0.478" rpy="0 0 0"/><geometry><box size="0.37 0.48 0.356"/></geometry><material name="Base"/></visual>
    <collision><origin xyz="-0.145 0 0.478" rpy="0 0 0"/><geometry><box size="0.37 0.48 0.356"/></geometry></collision>
  </link>
  <joint name="base_footprint_joint" type="fixed">
    <parent link="base_footprint"/><child link="base_link"/>
    <origin xyz="0 0 0.051" rpy="0 0 0"/>
  </joint>
  <link name="torso_lift_link">
    <visual><origin xyz="-0.119 0 -0.096" rpy="0 0 0"/><geometry><box size="0.338 0.4 0.82"/></geometry><material name="Body"/></visual>
    <collision><origin xyz="-0.119 0 -0.096" rpy="0 0 0"/><geometry><box size="0.338 0.4 0.82"/></geometry></collision>
  </link>
  <joint name="torso_lift_joint" type="prismatic">
    <parent link="base_link"/><child link="torso_lift_link"/>
    <origin xyz="-0.05 0 0.739675" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.0" upper="0.33" effort="10000" velocity="0.013"/>
  </joint>
  <link name="head_pan_link">
    <visual><origin xyz="0.016 0 0.0065" rpy="0 0 0"/><geometry><box size="0.258 0.32 0.145"/></geometry><material name="Body"/></visual>
    <collision><origin xyz="0.016 0 0.0065" rpy="0 0 0"/><geometry><box size="0.258 0.32 0.145"/></geometry></collision>
  </link>
  <joint name="head_pan_joint" type="revolute">
    <parent link="torso_lift_link"/><child link="head_pan_link"/>
    <origin xyz="-0.01707 0 0.38145" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.007" upper="3.007" effort="6" velocity="6"/>
  </joint>
  <link name="head_tilt_link">
    <visual><origin xyz="-0.051 0 0.1005" rpy="0 0 0"/><geometry><box size="0.264 0.294 0.109"/></geometry><material name="Head"/></visual>
    <collision><origin xyz="-0.051 0 0.1005" rpy="0 0 0"/><geometry><box size="0.264 0.294 0.109"/></geometry></collision>
  </link>
  <joint name="head_tilt_joint" type="revolute">
    <parent link="head_pan_link"/><child link="head_tilt_link"/>
    <origin xyz="0.068 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.471238" upper="1.39626" effort="100" velocity="5"/>
  </joint>
  <link name="laser_tilt_mount_link">
    <visual><origin xyz="-0.0025 0 0.0035" rpy="0 0 0"/><geometry><box size="0.121 0.162 0.123"/></geometry><material name="Dark"/></visual>
    <collision><origin xyz="-0.0025 0 0.0035" rpy="0 0 0"/><geometry><box size="0.121 0.162 0.123"/></geometry></collision>
  </link>
  <joint name="laser_tilt_mount_joint" type="fixed">
    <parent link="torso_lift_link"/><child link="laser_tilt_mount_link"/>
    <origin xyz="0.09893 0 0.227" rpy="0 0 0"/>
  </joint>
  <link name="l_shoulder_pan_link">
    <visual><origin xyz="0 0 -0.1745" rpy="0 0 0"/><geometry><capsule radius="0.127" length="0.379"/></geometry><material name="Arm"/></visual>
    <collision><origin xyz="0 0 -0.1745" rpy="0 0 0"/><geometry><capsule radius="0.127" length="0.379"/></geometry></collision>
  </link>
  <joint name="l_shoulder_pan_joint" type="revolute">
    <parent link="torso_lift_link"/><child link="l_shoulder_pan_link"/>
    <origin xyz="0 0.188 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.714601836603" upper="2.2853981634" effort="30" velocity="2.088"/>
  </joint>
  <link name="l_shoulder_lift_link">
    <visual><origin xyz="-0.0025 0 0" rpy="0 0 0"/><geometry><box size="0.249 0.154 0.254"/></geometry><material name="Arm"/></visual>
    <collision><origin xyz="-0.0025 0 0" rpy="0 0 0"/><geometry><box size="0.249 0.154 0.254"/></geometry></collision>
  </link>
  <joint name="l_shoulder_lift_joint" type="revolute">
    <parent link="l_shoulder_pan_link"/><child link="l_shoulder_lift_link"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.5236" upper="1.3963" effort="30" velocity="2.082"/>
  </joint>
  <link name="l_upper_arm_roll_link"/>
  <joint name="l_upper_arm_roll_joint" type="revolute">
    <parent link="l_shoulder_lift_link"/><child link="l_upper_arm_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.8" upper="3.9" effort="30" velocity="3.27"/>
  </joint>
  <link name="l_upper_arm_link">
    <visual><origin xyz="0.216 0 0" rpy="0 1.5708 0"/><geometry><capsule radius="0.082" length="0.372"/></geometry><material name="Arm2"/></visual>
    <collision><origin xyz="0.216 0 0" rpy="0 1.5708 0"/><geometry><capsule radius="0.082" length="0.372"/></geometry></collision>
  </link>
  <joint name="l_upper_arm_joint" type="fixed">
    <parent link="l_upper_arm_roll_link"/><child link="l_upper_arm_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="l_elbow_flex_link">
    <visual><origin xyz="0.0065 0 0" rpy="0 0 0"/><geometry><box size="0.173 0.094 0.16"/></geometry><material name="Arm"/></visual>
    <collision><origin xyz="0.0065 0 0" rpy="0 0 0"/><geometry><box size="0.173 0.094 0.16"/></geometry></collision>
  </link>
  <joint name="l_elbow_flex_joint" type="revolute">
    <parent link="l_upper_arm_link"/><child link="l_elbow_flex_link"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.3213" upper="0.0" effort="30" velocity="3.3"/>
  </joint>
  <link name="l_forearm_roll_link">
    <visual><origin xyz="0.0415 0 0" rpy="0 1.5708 0"/><geometry><capsule radius="0.042" length="0.047"/></geometry><material name="Arm"/></visual>
    <collision><origin xyz="0.0415 0 0" rpy="0 1.5708 0"/><geometry><capsule radius="0.042" length="0.047"/></geometry></collision>
  </link>
  <joint name="l_forearm_roll_joint" type="continuous">
    <parent link="l_elbow_flex_link"/><child link="l_forearm_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="30" velocity="3.6"/>
  </joint>
  <link name="l_forearm_link">
    <visual><origin xyz="0.226 0 0.006" rpy="0 1.5708 0"/><geometry><capsule radius="0.065" length="0.132"/></geometry><material name="Arm2"/></visual>
    <collision><origin xyz="0.226 0 0.006" rpy="0 1.5708 0"/><geometry><capsule radius="0.065" length="0.132"/></geometry></collision>
  </link>
  <joint name="l_forearm_joint" type="fixed">
    <parent link="l_forearm_roll_link"/><child link="l_forearm_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="l_wrist_flex_link">
    <visual><origin xyz="-0.0045 0 -0.002" rpy="0 0 0"/><geometry><box size="0.065 0.042 0.078"/></geometry><material name="Arm"/></visual>
    <collision><origin xyz="-0.0045 0 -0.002" rpy="0 0 0"/><geometry><box size="0.065 0.042 0.078"/></geometry></collision>
  </link>
  <joint name="l_wrist_flex_joint" type="revolute">
    <parent link="l_forearm_link"/><child link="l_wrist_flex_link"/>
    <origin xyz="0.321 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.18" upper="0.0" effort="10" velocity="3.078"/>
  </joint>
  <link name="l_wrist_roll_link"/>
  <joint name="l_wrist_roll_joint" type="continuous">
    <parent link="l_wrist_flex_link"/><child link="l_wrist_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="30" velocity="3.6"/>
  </joint>
  <link name="l_gripper_palm_link">
    <visual><origin xyz="0.077 0 0" rpy="0 0 0"/><geometry><box size="0.096 0.1 0.048"/></geometry><material name="Dark"/></visual>
    <collision><origin xyz="0.077 0 0" rpy="0 0 0"/><geometry><box size="0.096 0.1 0.048"/></geometry></collision>
  </link>
  <joint name="l_gripper_palm_joint" type="fixed">
    <parent link="l_wrist_roll_link"/><child link="l_gripper_palm_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="l_gripper_tool_frame"/>
  <joint name="l_gripper_tool_joint" type="fixed">
    <parent link="l_gripper_palm_link"/><child link="l_gripper_tool_frame"/>
    <origin xyz="0.18 0 0" rpy="0 0 0"/>
  </joint>
  <link name="l_gripper_l_finger_link">
    <visual><origin xyz="0.1625 0.009 0" rpy="0 0 0"/><geometry><box size="0.075 0.018 0.04"/></geometry><material name="Dark"/></visual>
    <collision><origin xyz="0.1625 0.009 0" rpy="0 0 0"/><geometry><box size="0.075 0.018 0.04"/></geometry></collision>
  </link>
  <joint name="l_gripper_l_finger_joint" type="prismatic">
    <parent link="l_gripper_palm_link"/><child link="l_gripper_l_finger_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="0.045" effort="1000" velocity="0.2"/>
  </joint>
  <link name="l_gripper_r_finger_link">
    <visual><origin xyz="0.1625 -0.009 0" rpy="0 0 0"/><geometry><box size="0.075 0.018 0.04"/></geometry><material name="Dark"/></visual>
    <collision><origin xyz="0.1625 -0.009 0" rpy="0 0 0"/><geometry><box size="0.075 0.018 0.04"/></geometry></collision>
  </link>
  <joint name="l_gripper_r_finger_joint" type="prismatic">
    <parent link="l_gripper_palm_link"/><child link="l_gripper_r_finger_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0.0" upper="0.045" effort="1000" velocity="0.2"/>
    <mimic joint="l_gripper_l_finger_joint" multiplier="1" offset="0"/>
  </joint>
  <link name="r_shoulder_pan_link">
    <visual><origin xyz="0 0 -0.1745" rpy="0 0 0"/><geometry><capsule radius="0.127" length="0.379"/></geometry><material name="Arm"/></visual>
    <collision><origin xyz="0 0 -0.1745" rpy="0 0 0"/><geometry><capsule radius="0.127" length="0.379"/></geometry></collision>
  </link>
  <joint name="r_shoulder_pan_joint" type="revolute">
    <parent link="torso_lift_link"/><child link="r_shoulder_pan_link"/>
    <origin xyz="0 -0.188 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.2853981634" upper="0.714601836603" effort="30" velocity="2.088"/>
  </joint>
  <link name="r_shoulder_lift_link">
    <visual><origin xyz="-0.0025 0 0" rpy="0 0 0"/><geometry><box size="0.249 0.154 0.254"/></geometry><material name="Arm"/></visual>
    <collision><origin xyz="-0.0025 0 0" rpy="0 0 0"/><geometry><box size="0.249 0.154 0.254"/></geometry></collision>
  </link>
  <joint name="r_shoulder_lift_joint" type="revolute">
    <parent link="r_shoulder_pan_link"/><child link="r_shoulder_lift_link"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.5236" upper="1.3963" effort="30" velocity="2.082"/>
  </joint>
  <link name="r_upper_arm_roll_link"/>
  <joint name="r_upper_arm_roll_joint" type="revolute">
    <parent link="r_shoulder_lift_link"/><child link="r_upper_arm_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.9" upper="0.8" effort="30" velocity="3.27"/>
  </joint>
  <link name="r_upper_arm_link">
    <visual><origin xyz="0.216 0 0" rpy="0 1.5708 0"/><geometry><capsule radius="0.082" length="0.372"/></geometry><material name="Arm2"/></visual>
    <collision><origin xyz="0.216 0 0" rpy="0 1.5708 0"/><geometry><capsule radius="0.082" length="0.372"/></geometry></collision>
  </link>
  <joint name="r_upper_arm_joint" type="fixed">
    <parent link="r_upper_arm_roll_link"/><child link="r_upper_arm_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="r_elbow_flex_link">
    <visual><origin xyz="0.0065 0 0" rpy="0 0 0"/><geometry><box size="0.173 0.094 0.16"/></geometry><material name="Arm"/></visual>
    <collision><origin xyz="0.0065 0 0" rpy="0 0 0"/><geometry><box size="0.173 0.094 0.16"/></geometry></collision>
  </link>
  <joint name="r_elbow_flex_joint" type="revolute">
    <parent link="r_upper_arm_link"/><child link="r_elbow_flex_link"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.3213" upper="0.0" effort="30" velocity="3.3"/>
  </joint>
  <link name="r_forearm_roll_link">
    <visual><origin xyz="0.0415 0 0" rpy="0 1.5708 0"/><geometry><capsule radius="0.042" length="0.047"/></geometry><material name="Arm"/></visual>
    <collision><origin xyz="0.0415 0 0" rpy="0 1.5708 0"/><geometry><capsule radius="0.042" length="0.047"/></geometry></collision>
  </link>
  <joint name="r_forearm_roll_joint" type="continuous">
    <parent link="r_elbow_flex_link"/><child link="r_forearm_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="30" velocity="3.6"/>
  </joint>
  <link name="r_forearm_link">
    <visual><origin xyz="0.226 0 0.006" rpy="0 1.5708 0"/><geometry><capsule radius="0.065" length="0.132"/></geometry><material name="Arm2"/></visual>
    <collision><origin xyz="0.226 0 0.006" rpy="0 1.5708 0"/><geometry><capsule radius="0.065" length="0.132"/></geometry></collision>
  </link>
  <joint name="r_forearm_joint" type="fixed">
    <parent link="r_forearm_roll_link"/><child link="r_forearm_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="r_wrist_flex_link">
    <visual><origin xyz="-0.0045 0 -0.002" rpy="0 0 0"/><geometry><box size="0.065 0.042 0.078"/></geometry><material name="Arm"/></visual>
    <collision><origin xyz="-0.0045 0 -0.002" rpy="0 0 0"/><geometry><box size="0.065 0.042 0.078"/></geometry></collision>
  </link>
  <joint name="r_wrist_flex_joint" type="revolute">
    <parent link="r_forearm_link"/><child link="r_wrist_flex_link"/>
    <origin xyz="0.321 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.18" upper="0.0" effort="10" velocity="3.078"/>
  </joint>
  <link name="r_wrist_roll_link"/>
  <joint name="r_wrist_roll_joint" type="continuous">
    <parent link="r_wrist_flex_link"/><child link="r_wrist_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="30" velocity="3.6"/>
  </joint>
  <link name="r_gripper_palm_link">
    <visual><origin xyz="0.077 0 0" rpy="0 0 0"/><geometry><box size="0.096 0.1 0.048"/></geometry><material name="Dark"/></visual>
    <collision><origin xyz="0.077 0 0" rpy="0 0 0"/><geometry><box size="0.096 0.1 0.048"/></geometry></collision>
  </link>
  <joint name="r_gripper_palm_joint" type="fixed">
    <parent link="r_wrist_roll_link"/><child link="r_gripper_palm_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="r_gripper_tool_frame"/>
  <joint name="r_gripper_tool_joint" type="fixed">
    <parent link="r_gripper_palm_link"/><child link="r_gripper_tool_frame"/>
    <origin xyz="0.18 0 0" rpy="0 0 0"/>
  </joint>
  <link name="r_gripper_l_finger_link">
    <visual><origin xyz="0.1625 0.009 0" rpy="0 0 0"/><geometry><box size="0.075 0.018 0.04"/></geometry><material name="Dark"/></visual>
    <collision><origin xyz="0.1625 0.009 0" rpy="0 0 0"/><geometry><box size="0.075 0.018 0.04"/></geometry></collision>
  </link>
  <joint name="r_gripper_l_finger_joint" type="prismatic">
    <parent link="r_gripper_palm_link"/><child link="r_gripper_l_finger_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="0.045" effort="1000" velocity="0.2"/>
  </joint>
  <link name="r_gripper_r_finger_link">
    <visual><origin xyz="0.1625 -0.009 0" rpy="0 0 0"/><geometry><box size="0.075 0.018 0.04"/></geometry><material name="Dark"/></visual>
    <collision><origin xyz="0.1625 -0.009 0" rpy="0 0 0"/><geometry><box size="0.075 0.018 0.04"/></geometry></collision>
  </link>
  <joint name="r_gripper_r_finger_joint" type="prismatic">
    <parent link="r_gripper_palm_link"/><child link="r_gripper_r_finger_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0.0" upper="0.045" effort="1000" velocity="0.2"/>
    <mimic joint="r_gripper_l_finger_joint" multiplier="1" offset="0"/>
  </joint>
</robot>
