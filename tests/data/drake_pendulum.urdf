<?xml version="1.0"?>
<!-- A pendulum written as Drake writes its examples: a default XML namespace on <robot>,
     a parent link 'world' that is never defined, a revolute joint without <limit>, and a
     degenerate inertia (principal moments 0, 0, 0.01) on the base welded to the world.
     One joint (n = 1), swinging about +y. -->
<robot xmlns="http://drake.mit.edu" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
       xsi:schemaLocation="http://drake.mit.edu ../../doc/drakeURDF.xsd" name="Pendulum">
  <material name="green"><color rgba="0.3 0.6 0.4 1"/></material>
  <link name="base">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0.01"/>
    </inertial>
    <visual><geometry><box size="0.2 0.2 0.2"/></geometry><material name="green"/></visual>
  </link>
  <link name="arm">
    <inertial>
      <origin xyz="0 0 -0.5" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.0001"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.375"/>
      <geometry><cylinder length="0.75" radius="0.01"/></geometry>
      <material name="green"/>
    </visual>
  </link>
  <link name="arm_com"/>
  <joint name="theta" type="revolute">
    <parent link="base"/>
    <child link="arm"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.1"/>
  </joint>
  <joint name="arm_com_weld" type="fixed">
    <parent link="arm"/>
    <child link="arm_com"/>
    <origin xyz="0 0 -1"/>
  </joint>
  <joint name="base_weld" type="fixed">
    <parent link="world"/>
    <child link="base"/>
  </joint>
  <transmission type="SimpleTransmission" name="elbow_trans">
    <actuator name="tau"/>
    <joint name="theta"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
</robot>
