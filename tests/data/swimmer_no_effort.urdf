<?xml version="1.0"?>
<!-- Limits without effort or velocity, as tiny-differentiable-simulator's swimmer writes
     them (urdfdom requires both; Drake and Bullet do not). Three links about z. -->
<robot name="swimmer">
  <link name="head">
    <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="body1">
    <inertial><origin xyz="0.5 0 0"/><mass value="1"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.083" iyz="0" izz="0.083"/></inertial>
  </link>
  <link name="body2">
    <inertial><origin xyz="0.5 0 0"/><mass value="1"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.083" iyz="0" izz="0.083"/></inertial>
  </link>
  <link name="body3">
    <inertial><origin xyz="0.5 0 0"/><mass value="1"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.083" iyz="0" izz="0.083"/></inertial>
  </link>
  <link name="tail"/>
  <joint name="rot1" type="revolute">
    <parent link="head"/><child link="body1"/>
    <origin xyz="0.1 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1.745" upper="1.745"/>
  </joint>
  <joint name="rot2" type="revolute">
    <parent link="body1"/><child link="body2"/>
    <origin xyz="1 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1.745" upper="1.745" effort="5"/>
  </joint>
  <joint name="rot3" type="revolute">
    <parent link="body2"/><child link="body3"/>
    <origin xyz="1 0 0"/><axis xyz="0 0 -1"/>
    <limit lower="-1.745" upper="1.745" velocity="3"/>
  </joint>
  <joint name="tail_joint" type="fixed">
    <parent link="body3"/><child link="tail"/>
    <origin xyz="1 0 0"/>
  </joint>
</robot>
