<?xml version="1.0"?>
<!-- A visual urdfdom cannot read (an ellipsoid), a mesh that does not exist and a box
     whose size is not three numbers; the one good visual (a box) still loads. -->
<robot name="odd_shapes">
  <link name="base"><visual><geometry><box size="0.1 0.1 0.1"/></geometry></visual></link>
  <link name="link1">
    <inertial><origin xyz="0.4 0 0"/><mass value="1"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.05"/></inertial>
    <visual><geometry><ellipsoid radii="0.4 0.05 0.05"/></geometry></visual>
  </link>
  <link name="link2">
    <inertial><origin xyz="0.3 0 0"/><mass value="1"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.03"/></inertial>
    <visual><geometry><mesh filename="package://nowhere/meshes/link2.stl"/></geometry></visual>
    <collision><geometry><box size="0.6 0.05"/></geometry></collision>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="link1"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="link1"/><child link="link2"/><origin xyz="0.8 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
</robot>
