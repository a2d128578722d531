<?xml version="1.0"?>
<!-- A cart on a rail: one prismatic joint along x, n = 1. A line lies in many planes; the
     toolkit's plane for it has normal z (the x-y plane). -->
<robot name="cart_on_rail">
  <link name="rail"/>
  <link name="cart">
    <inertial><mass value="2"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <joint name="slider" type="prismatic">
    <parent link="rail"/><child link="cart"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
</robot>
