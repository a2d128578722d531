<?xml version="1.0"?>
<!-- Bullet's convention: lower > upper means "no limit" (bullet3's
     Pendulum_Tendon_1_Cart_Rail.urdf uses lower = 1, upper = 0). A cart on a rail along x
     (prismatic) carrying a two-link pole about z; the middle joint has a real limit. -->
<robot name="cart_pole">
  <link name="rail"/>
  <link name="cart">
    <inertial><mass value="2"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="pole1">
    <inertial><origin xyz="0.3 0 0"/><mass value="0.5"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.015" iyz="0" izz="0.015"/></inertial>
  </link>
  <link name="pole2">
    <inertial><origin xyz="0.25 0 0"/><mass value="0.4"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.008" iyz="0" izz="0.008"/></inertial>
  </link>
  <link name="pole_tip"/>
  <joint name="slider" type="prismatic">
    <parent link="rail"/><child link="cart"/>
    <axis xyz="1 0 0"/>
    <limit lower="1" upper="0" effort="100" velocity="10"/>
  </joint>
  <joint name="hinge1" type="revolute">
    <parent link="cart"/><child link="pole1"/>
    <origin xyz="0 0 0.1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5" upper="1.5" effort="10" velocity="10"/>
  </joint>
  <joint name="hinge2" type="revolute">
    <parent link="pole1"/><child link="pole2"/>
    <origin xyz="0.6 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="1" upper="0" effort="10" velocity="10"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="pole2"/><child link="pole_tip"/>
    <origin xyz="0.5 0 0"/>
  </joint>
</robot>
