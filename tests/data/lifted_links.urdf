<?xml version="1.0"?>
<!-- A 2-link arm whose joint origins are offset along the plane normal (z): each link is
     0.5 m long in the plane and 2 m out of it. Its in-plane reach is 1 m. -->
<robot name="lifted_links">
  <link name="base"/>
  <link name="l1">
    <inertial><origin xyz="0.25 0 1"/><mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.02"/></inertial>
  </link>
  <link name="l2">
    <inertial><origin xyz="0.25 0 1"/><mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.02"/></inertial>
  </link>
  <link name="tip"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="10"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="l1"/><child link="l2"/><origin xyz="0.5 0 2"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="10"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="l2"/><child link="tip"/><origin xyz="0.5 0 2"/>
  </joint>
</robot>
