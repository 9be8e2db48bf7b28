<?xml version="1.0"?>
<!-- Little Helper arm: KUKA LWR 4+ after CentroEPiaggio/kuka-lwr@f9b638a3
     lwr_description/model/kuka_lwr.urdf.xacro (joint origins, axes, limits; velocities
     from the MoveIt joint_limits.yaml), mounted on a Neobotix-like deck, with a
     WSG-50-like gripper (ipa320/ipa325_wsg50@64c4e98f: 0.0725 m flange to jaw base).
     Tags and sources: docs/simulator.md, "Robot profiles". The mount pose on the deck is a guess (G).
     The tool frame's x axis points out of the gripper, as the skill WIT expects. -->
<robot name="little-helper">
  <link name="base_footprint"/>
  <link name="lwr_base_link"/>
  <link name="lwr_a1_link"/>
  <link name="lwr_a2_link"/>
  <link name="lwr_e1_link"/>
  <link name="lwr_a3_link"/>
  <link name="lwr_a4_link"/>
  <link name="lwr_a5_link"/>
  <link name="lwr_tool_flange"/>
  <link name="wsg_tool_frame"/>

  <!-- G: mount 0.35 m ahead of the base centre (near the front edge, so that the arm
       reaches work surfaces in front and the rack behind) on a 0.60 m deck (the MP-655
       is taller than the MP-500's 0.358 m, by how much is not sourced). -->
  <joint name="lwr_mount_joint" type="fixed">
    <parent link="base_footprint"/><child link="lwr_base_link"/>
    <origin xyz="0.35 0 0.60" rpy="0 0 0"/>
  </joint>
  <joint name="lwr_a1_joint" type="revolute">
    <parent link="lwr_base_link"/><child link="lwr_a1_link"/>
    <origin xyz="0 0 0.11" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9671" upper="2.9671" effort="176" velocity="1.9199"/>
  </joint>
  <joint name="lwr_a2_joint" type="revolute">
    <parent link="lwr_a1_link"/><child link="lwr_a2_link"/>
    <origin xyz="0 0 0.2005" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.0944" upper="2.0944" effort="176" velocity="1.9199"/>
  </joint>
  <joint name="lwr_e1_joint" type="revolute">
    <parent link="lwr_a2_link"/><child link="lwr_e1_link"/>
    <origin xyz="0 0 0.20" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9671" upper="2.9671" effort="100" velocity="2.2340"/>
  </joint>
  <joint name="lwr_a3_joint" type="revolute">
    <parent link="lwr_e1_link"/><child link="lwr_a3_link"/>
    <origin xyz="0 0 0.20" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0944" upper="2.0944" effort="100" velocity="2.2340"/>
  </joint>
  <joint name="lwr_a4_joint" type="revolute">
    <parent link="lwr_a3_link"/><child link="lwr_a4_link"/>
    <origin xyz="0 0 0.20" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9671" upper="2.9671" effort="100" velocity="3.5605"/>
  </joint>
  <joint name="lwr_a5_joint" type="revolute">
    <parent link="lwr_a4_link"/><child link="lwr_a5_link"/>
    <origin xyz="0 0 0.19" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.0944" upper="2.0944" effort="38" velocity="3.2114"/>
  </joint>
  <joint name="lwr_a6_joint" type="revolute">
    <parent link="lwr_a5_link"/><child link="lwr_tool_flange"/>
    <origin xyz="0 0 0.078" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9671" upper="2.9671" effort="38" velocity="3.2114"/>
  </joint>
  <!-- 0.0725 m flange to jaw base (S) + ~0.07 m to the point between the fingertips (G);
       rotated so that tool x = flange z. -->
  <joint name="wsg_tool_joint" type="fixed">
    <parent link="lwr_tool_flange"/><child link="wsg_tool_frame"/>
    <origin xyz="0 0 0.1425" rpy="0 -1.5707963267948966 0"/>
  </joint>
</robot>
