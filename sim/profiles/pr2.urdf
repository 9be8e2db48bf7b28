<?xml version="1.0"?>
<!-- PR2 right arm kinematic chain, from pr2_description 1.13.1 (PR2/pr2_common@c36a5c9c):
     base.urdf.xacro, torso.urdf.xacro, shoulder/upper_arm/forearm/gripper .urdf.xacro.
     Velocities include VELOCITY_LIMIT_SCALE = 0.6. Tags and sources: docs/simulator.md, "Robot profiles".
     Only the joints and frames the simulator needs: no visuals, inertias or the left arm. -->
<robot name="pr2">
  <link name="base_footprint"/>
  <link name="base_link"/>
  <link name="torso_lift_link"/>
  <link name="r_shoulder_pan_link"/>
  <link name="r_shoulder_lift_link"/>
  <link name="r_upper_arm_roll_link"/>
  <link name="r_elbow_flex_link"/>
  <link name="r_forearm_roll_link"/>
  <link name="r_wrist_flex_link"/>
  <link name="r_wrist_roll_link"/>
  <link name="r_gripper_tool_frame"/>

  <joint name="base_footprint_joint" type="fixed">
    <parent link="base_footprint"/><child link="base_link"/>
    <origin xyz="0 0 0.051" rpy="0 0 0"/>
  </joint>
  <joint name="torso_lift_joint" type="prismatic">
    <parent link="base_link"/><child link="torso_lift_link"/>
    <origin xyz="-0.05 0 0.739675" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.0" upper="0.33" effort="10000" velocity="0.013"/>
  </joint>
  <joint name="r_shoulder_pan_joint" type="revolute">
    <parent link="torso_lift_link"/><child link="r_shoulder_pan_link"/>
    <origin xyz="0 -0.188 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.2854" upper="0.7146" effort="30" velocity="2.088"/>
  </joint>
  <joint name="r_shoulder_lift_joint" type="revolute">
    <parent link="r_shoulder_pan_link"/><child link="r_shoulder_lift_link"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.5236" upper="1.3963" effort="30" velocity="2.082"/>
  </joint>
  <joint name="r_upper_arm_roll_joint" type="revolute">
    <parent link="r_shoulder_lift_link"/><child link="r_upper_arm_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.9" upper="0.8" effort="30" velocity="3.27"/>
  </joint>
  <joint name="r_elbow_flex_joint" type="revolute">
    <parent link="r_upper_arm_roll_link"/><child link="r_elbow_flex_link"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.3213" upper="0.0" effort="30" velocity="3.3"/>
  </joint>
  <joint name="r_forearm_roll_joint" type="continuous">
    <parent link="r_elbow_flex_link"/><child link="r_forearm_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="30" velocity="3.6"/>
  </joint>
  <joint name="r_wrist_flex_joint" type="revolute">
    <parent link="r_forearm_roll_link"/><child link="r_wrist_flex_link"/>
    <origin xyz="0.321 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.18" upper="0.0" effort="10" velocity="3.078"/>
  </joint>
  <joint name="r_wrist_roll_joint" type="continuous">
    <parent link="r_wrist_flex_link"/><child link="r_wrist_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="10" velocity="3.6"/>
  </joint>
  <joint name="r_gripper_tool_joint" type="fixed">
    <parent link="r_wrist_roll_link"/><child link="r_gripper_tool_frame"/>
    <origin xyz="0.18 0 0" rpy="0 0 0"/>
  </joint>
</robot>
