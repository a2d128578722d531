<?xml version="1.0"?>
<!-- An acrobot as Drake writes it: default namespace, implicit 'world', continuous joints
     with <dynamics>, transmissions and a frame of Drake's own namespace. Swings about +y
     in the x-z plane, the base one metre above the origin. -->
<robot xmlns="http://drake.mit.edu" xmlns:drake="http://drake.mit.edu/extensions"
       name="Acrobot">
  <link name="base_link">
    <visual><geometry><box size="0.2 0.2 0.2"/></geometry></visual>
  </link>
  <joint name="base_weld" type="fixed">
    <parent link="world"/><child link="base_link"/>
    <origin xyz="0 0 1"/>
  </joint>
  <link name="upper_link">
    <inertial>
      <origin xyz="0 0 -0.5" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="0.083" iyz="0" izz="1"/>
    </inertial>
    <visual><origin xyz="0 0 -0.5"/><geometry><cylinder length="1.1" radius="0.05"/></geometry></visual>
  </link>
  <link name="lower_link">
    <inertial>
      <origin xyz="0 0 -1" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="0.33" iyz="0" izz="1"/>
    </inertial>
    <visual><origin xyz="0 0 -1"/><geometry><cylinder length="2.1" radius="0.05"/></geometry></visual>
  </link>
  <link name="hand"/>
  <joint name="shoulder" type="continuous">
    <parent link="base_link"/><child link="upper_link"/>
    <origin xyz="0 0.15 0"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.1"/>
  </joint>
  <joint name="elbow" type="continuous">
    <parent link="upper_link"/><child link="lower_link"/>
    <origin xyz="0 0.1 -1"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.1"/>
  </joint>
  <joint name="hand_weld" type="fixed">
    <parent link="lower_link"/><child link="hand"/>
    <origin xyz="0 0 -2"/>
  </joint>
  <drake:frame name="elbow_marker" link="lower_link" xyz="0 0 0"/>
  <transmission type="SimpleTransmission" name="elbow_trans">
    <actuator name="elbow"/><joint name="elbow"/><mechanicalReduction>1</mechanicalReduction>
  </transmission>
</robot>
