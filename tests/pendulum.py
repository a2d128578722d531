"""A third-party-style planar URDF: a double pendulum rotating about x, with meshes."""

from __future__ import annotations

from pathlib import Path

_STL_CUBE = """solid cube
{facets}endsolid cube
"""


def _cube_stl(half: float) -> str:
    h = half
    v = [(x, y, z) for x in (-h, h) for y in (-h, h) for z in (-h, h)]
    faces = [
        (0, 1, 3),
        (0, 3, 2),
        (4, 6, 7),
        (4, 7, 5),
        (0, 4, 5),
        (0, 5, 1),
        (2, 3, 7),
        (2, 7, 6),
        (0, 2, 6),
        (0, 6, 4),
        (1, 5, 7),
        (1, 7, 3),
    ]
    facets = ""
    for a, b, c in faces:
        u = [v[b][k] - v[a][k] for k in range(3)]
        w = [v[c][k] - v[a][k] for k in range(3)]
        n = [u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]]
        size = sum(x * x for x in n) ** 0.5
        facets += f"facet normal {n[0] / size} {n[1] / size} {n[2] / size}\n outer loop\n"
        for i in (a, b, c):
            facets += f"  vertex {v[i][0]} {v[i][1]} {v[i][2]}\n"
        facets += " endloop\nendfacet\n"
    return _STL_CUBE.format(facets=facets)


PENDULUM_URDF = """<?xml version="1.0"?>
<robot name="double_pendulum">
  <link name="world"/>
  <joint name="fixed_base" type="fixed">
    <parent link="world"/><child link="base_link"/>
    <origin xyz="0 0 2.0" rpy="0 0 0"/>
  </joint>
  <link name="base_link">
    <visual><geometry><mesh filename="package://pendulum_description/meshes/block.stl"/></geometry></visual>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base_link"/><child link="upper_arm"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.14" upper="3.14" effort="50" velocity="5"/>
  </joint>
  <link name="upper_arm">
    <inertial>
      <origin xyz="0 0 -0.5" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.125" ixy="0" ixz="0" iyy="0.125" iyz="0" izz="0.001"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.5" rpy="0 0 0"/>
      <geometry><mesh filename="package://pendulum_description/meshes/block.stl" scale="0.5 0.5 10"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.5" rpy="0 0 0"/>
      <geometry><mesh filename="package://pendulum_description/meshes/block.stl" scale="0.5 0.5 10"/></geometry>
    </collision>
  </link>
  <joint name="elbow" type="continuous">
    <parent link="upper_arm"/><child link="forearm"/>
    <origin xyz="0 0 -1.0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
  </joint>
  <link name="forearm">
    <inertial>
      <origin xyz="0 0 -0.4" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0533" ixy="0" ixz="0" iyy="0.0533" iyz="0" izz="0.0005"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.4" rpy="0 0 0"/>
      <geometry><mesh filename="package://pendulum_description/meshes/block.stl" scale="0.5 0.5 8"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.4" rpy="0 0 0"/>
      <geometry><mesh filename="package://pendulum_description/meshes/block.stl" scale="0.5 0.5 8"/></geometry>
    </collision>
  </link>
  <joint name="hand_joint" type="fixed">
    <parent link="forearm"/><child link="hand"/>
    <origin xyz="0 0 -0.8" rpy="0 0 0"/>
  </joint>
  <link name="hand"/>
</robot>
"""


def write_pendulum(folder: Path, with_meshes: bool = True) -> Path:
    """Write the pendulum package into ``folder``; return the URDF path."""
    package = folder / "pendulum_description"
    (package / "urdf").mkdir(parents=True, exist_ok=True)
    if with_meshes:
        (package / "meshes").mkdir(parents=True, exist_ok=True)
        (package / "meshes" / "block.stl").write_text(_cube_stl(0.05))
    path = package / "urdf" / "double_pendulum.urdf"
    path.write_text(PENDULUM_URDF)
    return path
