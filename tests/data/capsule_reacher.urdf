<?xml version="1.0"?>
<!-- A reacher like gym's: capsule visuals and collisions, which urdfdom cannot read
     (it prints "Could not parse visual element" for each). Two links about z. -->
<robot name="reacher">
  <material name="arm"><color rgba="0.0 0.4 0.6 1"/></material>
  <link name="world"/>
  <link name="body0">
    <inertial><origin xyz="0.05 0 0"/><mass value="0.035"/><inertia ixx="0.00001" ixy="0" ixz="0" iyy="0.00003" iyz="0" izz="0.00003"/></inertial>
    <visual>
      <origin xyz="0.05 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><capsule radius="0.01" length="0.1"/></geometry>
      <material name="arm"/>
    </visual>
    <collision>
      <origin xyz="0.05 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><capsule radius="0.01" length="0.1"/></geometry>
    </collision>
  </link>
  <link name="body1">
    <inertial><origin xyz="0.05 0 0"/><mass value="0.035"/><inertia ixx="0.00001" ixy="0" ixz="0" iyy="0.00003" iyz="0" izz="0.00003"/></inertial>
    <visual>
      <origin xyz="0.05 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><capsule radius="0.01" length="0.1"/></geometry>
      <material name="arm"/>
    </visual>
    <collision>
      <origin xyz="0.05 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><capsule radius="0.01" length="0.1"/></geometry>
    </collision>
  </link>
  <link name="fingertip">
    <visual><geometry><sphere radius="0.01"/></geometry><material name="arm"/></visual>
  </link>
  <joint name="joint0" type="continuous">
    <parent link="world"/><child link="body0"/>
    <origin xyz="0 0 0.01"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="joint1" type="revolute">
    <parent link="body0"/><child link="body1"/>
    <origin xyz="0.1 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.0" upper="3.0" effort="1" velocity="10"/>
  </joint>
  <joint name="fingertip_joint" type="fixed">
    <parent link="body1"/><child link="fingertip"/>
    <origin xyz="0.11 0 0"/>
  </joint>
</robot>
