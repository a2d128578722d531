<?xml version="1.0"?>
<!-- The gazebo ROS demos' two-link arm, ROS style: a defined 'world' link, continuous
     joints about y. With tip link2 it is a one-joint chain (n = 1); link3 rides on it. -->
<robot name="rrbot">
  <link name="world"/>
  <joint name="fixed" type="fixed"><parent link="world"/><child link="link1"/></joint>
  <link name="link1">
    <collision><origin xyz="0 0 1"/><geometry><box size="0.1 0.1 2"/></geometry></collision>
    <visual><origin xyz="0 0 1"/><geometry><box size="0.1 0.1 2"/></geometry></visual>
    <inertial><origin xyz="0 0 1"/><mass value="1"/>
      <inertia ixx="1.0" ixy="0.0" ixz="0.0" iyy="1.0" iyz="0.0" izz="1.0"/></inertial>
  </link>
  <joint name="joint1" type="continuous">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="0 0.1 1.95"/><axis xyz="0 1 0"/>
    <dynamics damping="0.7"/>
  </joint>
  <link name="link2">
    <collision><origin xyz="0 0 0.45"/><geometry><box size="0.1 0.1 1"/></geometry></collision>
    <visual><origin xyz="0 0 0.45"/><geometry><box size="0.1 0.1 1"/></geometry></visual>
    <inertial><origin xyz="0 0 0.45"/><mass value="1"/>
      <inertia ixx="1.0" ixy="0.0" ixz="0.0" iyy="1.0" iyz="0.0" izz="1.0"/></inertial>
  </link>
  <joint name="joint2" type="continuous">
    <parent link="link2"/><child link="link3"/>
    <origin xyz="0 0.1 0.9"/><axis xyz="0 1 0"/>
    <dynamics damping="0.7"/>
  </joint>
  <link name="link3">
    <collision><origin xyz="0 0 0.45"/><geometry><box size="0.1 0.1 1"/></geometry></collision>
    <visual><origin xyz="0 0 0.45"/><geometry><box size="0.1 0.1 1"/></geometry></visual>
    <inertial><origin xyz="0 0 0.45"/><mass value="1"/>
      <inertia ixx="1.0" ixy="0.0" ixz="0.0" iyy="1.0" iyz="0.0" izz="1.0"/></inertial>
  </link>
  <joint name="hokuyo_joint" type="fixed">
    <parent link="link3"/><child link="hokuyo_link"/><origin xyz="0 0 1"/>
  </joint>
  <link name="hokuyo_link">
    <inertial><mass value="1e-5"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
  </link>
  <gazebo reference="link1"><material>Gazebo/Orange</material></gazebo>
  <transmission name="tran1"><type>transmission_interface/SimpleTransmission</type>
    <joint name="joint1"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="motor1"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
</robot>
