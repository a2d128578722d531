<?xml version="1.0"?>
<!-- A joint origin at 1e308 m: a link of infinite length and a tip at [inf, 0]. -->
<robot name="huge_origin">
  <link name="base"/>
  <link name="l1"><inertial><origin xyz="0.5 0 0"/><mass value="1"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.08" iyz="0" izz="0.08"/></inertial></link>
  <link name="tip"/>
  <joint name="a" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="tip_joint" type="fixed"><parent link="l1"/><child link="tip"/>
    <origin xyz="1e308 0 0"/></joint>
</robot>
