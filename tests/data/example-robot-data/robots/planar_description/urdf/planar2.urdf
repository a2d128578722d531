<?xml version="1.0"?>
<!-- Laid out as example-robot-data lays out its robots: the meshes are
     package://example-robot-data/robots/<name>/meshes/..., and the package folder
     'example-robot-data' is the fourth ancestor of this file. -->
<robot name="planar2">
  <link name="base_link">
    <visual><geometry><mesh filename="package://example-robot-data/robots/planar_description/meshes/cube.stl" scale="0.1 0.1 0.1"/></geometry></visual>
  </link>
  <link name="link1">
    <inertial><origin xyz="0.25 0 0"/><mass value="1"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial>
    <visual><origin xyz="0.25 0 0"/><geometry><mesh filename="package://example-robot-data/robots/planar_description/meshes/cube.stl" scale="0.5 0.04 0.04"/></geometry></visual>
    <collision><origin xyz="0.25 0 0"/><geometry><mesh filename="package://example-robot-data/robots/planar_description/meshes/cube.stl" scale="0.5 0.04 0.04"/></geometry></collision>
  </link>
  <link name="link2">
    <inertial><origin xyz="0.2 0 0"/><mass value="0.8"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual><origin xyz="0.2 0 0"/><geometry><mesh filename="package://example-robot-data/robots/planar_description/meshes/cube.stl" scale="0.4 0.04 0.04"/></geometry></visual>
  </link>
  <link name="ee"/>
  <joint name="j1" type="revolute">
    <parent link="base_link"/><child link="link1"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="2"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="link1"/><child link="link2"/><origin xyz="0.5 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="2"/>
  </joint>
  <joint name="ee_joint" type="fixed">
    <parent link="link2"/><child link="ee"/><origin xyz="0.4 0 0"/>
  </joint>
</robot>
