"""Random planar URDFs for the tests: random lengths, masses, full inertias, COM offsets,
fixed joints, prismatic joints, anti-parallel axes and a plane normal in any direction."""

from __future__ import annotations

import numpy as np

from toolkit.model.urdf_tree import rpy_matrix


def _rpy_of(rotation: np.ndarray) -> tuple[float, float, float]:
    """URDF roll-pitch-yaw of a rotation matrix (R = Rz Ry Rx)."""
    pitch = float(np.arcsin(-np.clip(rotation[2, 0], -1.0, 1.0)))
    roll = float(np.arctan2(rotation[2, 1], rotation[2, 2]))
    yaw = float(np.arctan2(rotation[1, 0], rotation[0, 0]))
    assert np.allclose(rpy_matrix(np.array([roll, pitch, yaw])), rotation, atol=1e-12)
    return roll, pitch, yaw


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    """A uniformly random rotation matrix (away from the rpy gimbal lock)."""
    while True:
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        w, x, y, z = q
        R = np.array(
            [
                [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
            ]
        )
        if abs(R[2, 0]) < 0.99:
            return R


def _origin(xyz: np.ndarray, rotation: np.ndarray) -> str:
    r, p, y = _rpy_of(rotation)
    return f'<origin xyz="{xyz[0]:.17g} {xyz[1]:.17g} {xyz[2]:.17g}" rpy="{r:.17g} {p:.17g} {y:.17g}"/>'


def _rot_z(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _random_inertial(rng: np.random.Generator, length: float) -> str:
    mass = float(rng.uniform(0.5, 20.0))
    com = rng.uniform([-0.1, -0.1, -0.1], [1.0, 0.1, 0.1]) * np.array([length, length, length])
    # Principal moments of a random box: always physical (triangle inequality holds).
    a, b, c = rng.uniform(0.01, 1.0, size=3) * length
    moments = mass / 12.0 * np.array([b * b + c * c, a * a + c * c, a * a + b * b])
    R = random_rotation(rng)
    inertia = R @ np.diag(moments) @ R.T
    return (
        f'<inertial>{_origin(com, np.eye(3))}<mass value="{mass:.17g}"/>'
        f'<inertia ixx="{inertia[0, 0]:.17g}" ixy="{inertia[0, 1]:.17g}" ixz="{inertia[0, 2]:.17g}" '
        f'iyy="{inertia[1, 1]:.17g}" iyz="{inertia[1, 2]:.17g}" izz="{inertia[2, 2]:.17g}"/></inertial>'
    )


def random_planar_urdf(
    rng: np.random.Generator,
    n: int,
    tilted: bool = False,
    prismatic: bool = False,
    fixed_links: bool = True,
) -> str:
    """A random planar serial arm of ``n`` movable joints.

    Args:
        rng: Random generator.
        n: Number of movable joints.
        tilted: Rotate the whole arm by a random rotation (plane normal not z).
        prismatic: Make one joint (not the first) prismatic, along the link.
        fixed_links: Insert fixed joints (with mass) between some movable joints.
    """
    base_rotation = random_rotation(rng) if tilted else np.eye(3)
    parts = ['<robot name="random">', '<link name="world"/>', '<link name="base"/>']
    parts.append(
        '<joint name="mount" type="fixed"><parent link="world"/><child link="base"/>'
        f"{_origin(rng.uniform(-0.5, 0.5, 3), base_rotation)}</joint>"
    )
    parent = "base"
    offset = np.zeros(3)
    slider = int(rng.integers(1, n)) if prismatic and n > 1 else -1
    for i in range(n):
        length = float(rng.uniform(0.2, 1.5))
        # Rotations only about the local z keep every axis parallel to the normal.
        rotation = _rot_z(float(rng.uniform(-np.pi, np.pi)))
        sign = -1.0 if rng.random() < 0.3 else 1.0
        kind = "prismatic" if i == slider else "revolute"
        axis = "1 0 0" if kind == "prismatic" else f"0 0 {sign:.17g}"
        parts.append(f'<link name="l{i}">{_random_inertial(rng, length)}</link>')
        parts.append(
            f'<joint name="j{i}" type="{kind}"><parent link="{parent}"/><child link="l{i}"/>'
            f'{_origin(offset, rotation)}<axis xyz="{axis}"/>'
            '<limit lower="-3.0" upper="3.0" effort="10" velocity="10"/></joint>'
        )
        parent = f"l{i}"
        offset = np.array([length, 0.0, float(rng.uniform(-0.05, 0.05))])
        if fixed_links and rng.random() < 0.4:
            parts.append(f'<link name="f{i}">{_random_inertial(rng, length)}</link>')
            parts.append(
                f'<joint name="fj{i}" type="fixed"><parent link="{parent}"/><child link="f{i}"/>'
                f"{_origin(offset * 0.5, _rot_z(float(rng.uniform(-1, 1))))}</joint>"
            )
            parent = f"f{i}"
            offset = np.array([length * 0.5, 0.0, 0.0])
    parts.append('<link name="ee"/>')
    parts.append(
        f'<joint name="ee_joint" type="fixed"><parent link="{parent}"/><child link="ee"/>'
        f"{_origin(offset, np.eye(3))}</joint>"
    )
    parts.append("</robot>")
    return "\n".join(parts)
