<?xml version="1.0"?>
<!-- Two links whose <inertial> has a <mass> and no <inertia>: point masses, as Drake reads
     them (urdfdom refuses the file). Joint j2's <limit> has a lower bound only: Drake reads
     upper = +inf (urdfdom would read 0 and freeze the joint from above). -->
<robot name="point_masses">
  <link name="base"/>
  <link name="l1"><inertial><origin xyz="0.5 0 0"/><mass value="1"/></inertial></link>
  <link name="l2"><inertial><origin xyz="0.4 0 0"/><mass value="0.5"/></inertial></link>
  <link name="tip"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="l1"/><child link="l2"/><origin xyz="1 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-0.5" effort="1" velocity="1"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="l2"/><child link="tip"/><origin xyz="0.8 0 0"/>
  </joint>
</robot>
