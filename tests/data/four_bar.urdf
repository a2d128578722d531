<?xml version="1.0"?>
<!-- A four-bar linkage as Drake writes it: three links in an open chain, closed back to
     the ground by a <loop_joint>. Read as an open chain it would have 3 free degrees of
     freedom instead of 1; the toolkit refuses it. -->
<robot name="four_bar">
  <link name="ground"/>
  <link name="crank">
    <inertial><origin xyz="0.5 0 0"/><mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>
  </link>
  <link name="coupler">
    <inertial><origin xyz="0.5 0 0"/><mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>
  </link>
  <link name="rocker">
    <inertial><origin xyz="0.5 0 0"/><mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>
  </link>
  <joint name="crank_joint" type="continuous">
    <parent link="ground"/><child link="crank"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="coupler_joint" type="continuous">
    <parent link="crank"/><child link="coupler"/><origin xyz="1 0 0"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="rocker_joint" type="continuous">
    <parent link="coupler"/><child link="rocker"/><origin xyz="1 0 0"/><axis xyz="0 0 1"/>
  </joint>
  <loop_joint name="rocker_ground" type="continuous">
    <parent link="rocker"/>
    <child link="ground"/>
    <parent_origin xyz="1 0 0"/>
    <child_origin xyz="2 0 0"/>
    <axis xyz="0 0 1"/>
  </loop_joint>
</robot>
