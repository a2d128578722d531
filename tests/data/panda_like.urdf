<?xml version="1.0"?>
<!-- panda_like: a non-planar arm (axes as in its public description). -->
<robot name="panda_like">
  <link name="base_link"/>
  <link name="link1"><inertial><mass value="2"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="link2"><inertial><mass value="2"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="link3"><inertial><mass value="2"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="link4"><inertial><mass value="2"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="link5"><inertial><mass value="2"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="link6"><inertial><mass value="2"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="link7"><inertial><mass value="2"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="tool0"/>
  <joint name="joint1" type="revolute"><parent link="base_link"/><child link="link1"/><origin xyz="0 0 0.333" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.9" upper="2.9" effort="87" velocity="2.1"/></joint>
  <joint name="joint2" type="revolute"><parent link="link1"/><child link="link2"/><origin xyz="0 0 0" rpy="-1.570796 0 0"/><axis xyz="0 0 1"/><limit lower="-2.9" upper="2.9" effort="87" velocity="2.1"/></joint>
  <joint name="joint3" type="revolute"><parent link="link2"/><child link="link3"/><origin xyz="0 -0.316 0" rpy="1.570796 0 0"/><axis xyz="0 0 1"/><limit lower="-2.9" upper="2.9" effort="87" velocity="2.1"/></joint>
  <joint name="joint4" type="revolute"><parent link="link3"/><child link="link4"/><origin xyz="0.0825 0 0" rpy="1.570796 0 0"/><axis xyz="0 0 1"/><limit lower="-2.9" upper="2.9" effort="87" velocity="2.1"/></joint>
  <joint name="joint5" type="revolute"><parent link="link4"/><child link="link5"/><origin xyz="-0.0825 0.384 0" rpy="-1.570796 0 0"/><axis xyz="0 0 1"/><limit lower="-2.9" upper="2.9" effort="87" velocity="2.1"/></joint>
  <joint name="joint6" type="revolute"><parent link="link5"/><child link="link6"/><origin xyz="0 0 0" rpy="1.570796 0 0"/><axis xyz="0 0 1"/><limit lower="-2.9" upper="2.9" effort="87" velocity="2.1"/></joint>
  <joint name="joint7" type="revolute"><parent link="link6"/><child link="link7"/><origin xyz="0.088 0 0" rpy="1.570796 0 0"/><axis xyz="0 0 1"/><limit lower="-2.9" upper="2.9" effort="87" velocity="2.1"/></joint>
  <joint name="tool_joint" type="fixed"><parent link="link7"/><child link="tool0"/><origin xyz="0 0 0.1"/></joint>
<link name="left_finger"><inertial><mass value="0.02"/><inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/></inertial></link>
  <link name="right_finger"><inertial><mass value="0.02"/><inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/></inertial></link>
  <joint name="finger_joint1" type="prismatic"><parent link="link7"/><child link="left_finger"/><origin xyz="0 0 0.1"/><axis xyz="0 1 0"/><limit lower="0" upper="0.04" effort="20" velocity="0.2"/></joint>
  <joint name="finger_joint2" type="prismatic"><parent link="link7"/><child link="right_finger"/><origin xyz="0 0 0.1"/><axis xyz="0 -1 0"/><limit lower="0" upper="0.04" effort="20" velocity="0.2"/><mimic joint="finger_joint1"/></joint>
</robot>
