"""Write the URDF of a planar serial arm from an :class:`ArmSpec`, with yourdfpy (no xacro).

The chain is ``base -> joint1 -> link1 -> ... -> joint<n> -> link<n> -> tip_joint -> tip``:
revolute joints about z, joint i+1 at x = l_i in link i's frame, a fixed joint to the
``tip`` link at the distal end of the last link.
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from xml.etree import ElementTree

import numpy as np
import yourdfpy
from yourdfpy import urdf as ud

from toolkit.description.arm_spec import ArmSpec
from toolkit.errors import InputError
from toolkit.io_utils import write_text_atomic

#: Colour of the links in every viewer (RGBA in [0, 1]).
LINK_RGBA = (0.90, 0.45, 0.10, 1.0)
#: Colour of the joint discs.
JOINT_RGBA = (0.15, 0.15, 0.15, 1.0)


def _translation(x: float, y: float = 0.0, z: float = 0.0) -> np.ndarray:
    origin = np.eye(4)
    origin[:3, 3] = (x, y, z)
    return origin


def _cylinder_along_x(length: float) -> np.ndarray:
    """Origin of a cylinder (URDF cylinders lie along z) turned onto the link's x axis."""
    c, s = math.cos(math.pi / 2.0), math.sin(math.pi / 2.0)
    origin = np.array([[c, 0.0, s, 0.0], [0.0, 1.0, 0.0, 0.0], [-s, 0.0, c, 0.0], [0, 0, 0, 1.0]])
    origin[0, 3] = length / 2.0
    return origin


def _rod_link(index: int, length: float, mass: float, radius: float) -> ud.Link:
    inertia = mass * length * length / 12.0
    return ud.Link(
        name=f"link{index}",
        inertial=ud.Inertial(
            origin=_translation(length / 2.0),
            mass=float(mass),
            inertia=np.diag([0.0, inertia, inertia]),
        ),
        visuals=[
            ud.Visual(
                name=f"link{index}_rod",
                origin=_cylinder_along_x(length),
                geometry=ud.Geometry(cylinder=ud.Cylinder(radius=radius, length=length)),
                material=ud.Material(name="link"),
            ),
            ud.Visual(
                name=f"link{index}_joint",
                origin=_translation(0.0),
                geometry=ud.Geometry(
                    cylinder=ud.Cylinder(radius=1.5 * radius, length=2.5 * radius)
                ),
                material=ud.Material(name="joint"),
            ),
        ],
        collisions=[
            ud.Collision(
                name=f"link{index}_capsule",
                origin=_cylinder_along_x(length),
                geometry=ud.Geometry(cylinder=ud.Cylinder(radius=radius, length=length)),
            )
        ],
    )


def arm_robot(spec: ArmSpec) -> yourdfpy.URDF:
    """Build the yourdfpy object model of ``spec``.

    Args:
        spec: The arm to describe.

    Returns:
        A validated :class:`yourdfpy.URDF`.

    Raises:
        InputError: When yourdfpy finds the model invalid.
    """
    links = [ud.Link(name="base")]
    joints = []
    parent = "base"
    offset = 0.0
    for i, (length, mass) in enumerate(zip(spec.link_lengths, spec.link_masses, strict=True)):
        index = i + 1
        links.append(_rod_link(index, length, mass, spec.radius))
        joints.append(
            ud.Joint(
                name=f"joint{index}",
                type="revolute",
                parent=parent,
                child=f"link{index}",
                origin=_translation(offset),
                axis=np.array([0.0, 0.0, 1.0]),
                limit=ud.Limit(
                    effort=float(spec.effort),
                    velocity=float(spec.velocity),
                    lower=float(spec.joint_lower[i]),
                    upper=float(spec.joint_upper[i]),
                ),
            )
        )
        parent, offset = f"link{index}", length
    links.append(ud.Link(name="tip"))
    joints.append(
        ud.Joint(
            name="tip_joint", type="fixed", parent=parent, child="tip", origin=_translation(offset)
        )
    )
    robot = ud.Robot(
        name=spec.name,
        links=links,
        joints=joints,
        materials=[
            ud.Material(name="link", color=ud.Color(rgba=np.array(LINK_RGBA))),
            ud.Material(name="joint", color=ud.Color(rgba=np.array(JOINT_RGBA))),
        ],
    )
    model = yourdfpy.URDF(robot=robot, build_scene_graph=False, load_meshes=False)
    if not model.validate():
        raise InputError(f"arm '{spec.name}': yourdfpy rejects the model: {model.errors}")
    return model


_NEGATIVE_ZERO = re.compile(r"(?<![\w.])-0\.0(?![\d])")


def arm_urdf_string(spec: ArmSpec) -> str:
    """Return the URDF text of ``spec``: indented, plain decimal floats, no numpy reprs.

    Raises:
        InputError: When the writer produced anything but plain numbers in an attribute.
    """
    data = arm_robot(spec).write_xml_string()
    root = ElementTree.fromstring(data)
    ElementTree.indent(root, space="  ")
    body = ElementTree.tostring(root, encoding="unicode")
    body = _NEGATIVE_ZERO.sub("0.0", body)
    if "np." in body or "nan" in body.lower() or "inf" in body.lower():
        raise InputError(f"arm '{spec.name}': the URDF writer produced non-numeric text")
    header = (
        '<?xml version="1.0"?>\n'
        f"<!-- Generated by `python -m toolkit urdf` from the preset '{spec.name}'"
        f"{' (' + spec.source + ')' if spec.source else ''}. Do not edit. -->\n"
    )
    return header + body + "\n"


def write_arm_urdf(spec: ArmSpec, path: str | Path) -> Path:
    """Write the URDF of ``spec`` to ``path`` whole or not at all.

    Returns:
        The path written.
    """
    return write_text_atomic(Path(path), arm_urdf_string(spec))
