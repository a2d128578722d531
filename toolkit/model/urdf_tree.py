"""A strict, self-contained reading of a URDF into plain numpy records.

This is the toolkit's own parse of the file (no urdfdom): it checks every number it
reads, so that a value which urdfdom would silently read as 0 (``np.float64(2.0)``,
``1_000``, ``nan``) is an error here, and it is what the Euler–Lagrange reference and
the cross-check of Pinocchio's parse are built from.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from xml.etree import ElementTree

import numpy as np

from toolkit.errors import InertialError, UnsupportedJointError, UrdfSyntaxError

#: Largest URDF the toolkit reads [bytes]; anything larger is refused, not read.
MAX_URDF_BYTES = 20 * 1024 * 1024

#: Joint types a planar serial arm may have (continuous is read as unbounded revolute).
MOVABLE_TYPES = ("revolute", "continuous", "prismatic")
_KNOWN_TYPES = (*MOVABLE_TYPES, "fixed", "floating", "planar")

_NUMBER = re.compile(r"^[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?$")


@dataclass(frozen=True)
class Inertial:
    """A link's inertial: mass [kg], COM [m] and inertia about the COM [kg m²], link frame."""

    mass: float
    com: np.ndarray
    inertia: np.ndarray


@dataclass(frozen=True)
class UrdfLink:
    """A link; ``inertial`` is None when the file gives none."""

    name: str
    inertial: Inertial | None
    has_geometry: bool


@dataclass(frozen=True)
class UrdfJoint:
    """A joint, with its origin as a 4×4 transform parent-link → joint frame at q = 0."""

    name: str
    type: str
    parent: str
    child: str
    origin: np.ndarray
    axis: np.ndarray
    lower: float
    upper: float


@dataclass(frozen=True)
class UrdfTree:
    """All links and joints of a URDF, as read and checked by :func:`parse_urdf`."""

    name: str
    source: str
    links: dict[str, UrdfLink]
    joints: dict[str, UrdfJoint]
    xml: str = field(repr=False)

    def child_joints(self, link: str) -> list[UrdfJoint]:
        """The joints whose parent is ``link``, in file order."""
        return [j for j in self.joints.values() if j.parent == link]

    def parent_joint(self, link: str) -> UrdfJoint | None:
        """The joint whose child is ``link`` (None for the root)."""
        for joint in self.joints.values():
            if joint.child == link:
                return joint
        return None


def read_urdf_text(path_or_xml: str | Path) -> tuple[str, str]:
    """Return ``(xml_text, source)`` for a path or an XML string.

    A string that starts with ``<`` (after white space) is taken as XML; anything else
    is a path.

    Raises:
        UrdfSyntaxError: When the file cannot be read, is too large or is not text.
    """
    if isinstance(path_or_xml, str) and path_or_xml.lstrip().startswith("<"):
        return path_or_xml, "<string>"
    path = Path(path_or_xml)
    source = str(path)
    try:
        with path.open("rb") as stream:
            data = stream.read(MAX_URDF_BYTES + 1)
    except OSError as error:
        raise UrdfSyntaxError(f"cannot read the file ({error.strerror or error})", source) from None
    if len(data) > MAX_URDF_BYTES:
        raise UrdfSyntaxError(f"file larger than {MAX_URDF_BYTES} bytes", source)
    try:
        return data.decode("utf-8"), source
    except UnicodeDecodeError:
        raise UrdfSyntaxError("not UTF-8 text", source) from None


def _number(text: str | None, what: str, source: str) -> float:
    if text is None or not _NUMBER.match(text.strip()):
        raise UrdfSyntaxError(f"{what} is {text!r}, not a plain decimal number", source)
    value = float(text)
    if not math.isfinite(value):
        raise UrdfSyntaxError(f"{what} is {text!r}, not finite", source)
    return value


def _vector(text: str | None, what: str, source: str, default: tuple[float, ...]) -> np.ndarray:
    if text is None:
        return np.array(default, dtype=float)
    parts = text.split()
    if len(parts) != len(default):
        raise UrdfSyntaxError(f"{what} is {text!r}, expected {len(default)} numbers", source)
    return np.array([_number(p, what, source) for p in parts])


def rpy_matrix(rpy: np.ndarray) -> np.ndarray:
    """Rotation matrix of URDF roll-pitch-yaw angles [rad]: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr = math.cos(rpy[0]), math.sin(rpy[0])
    cp, sp = math.cos(rpy[1]), math.sin(rpy[1])
    cy, sy = math.cos(rpy[2]), math.sin(rpy[2])
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def _origin(element: ElementTree.Element | None, where: str, source: str) -> np.ndarray:
    transform = np.eye(4)
    if element is None:
        return transform
    xyz = _vector(element.get("xyz"), f"{where} origin xyz", source, (0.0, 0.0, 0.0))
    rpy = _vector(element.get("rpy"), f"{where} origin rpy", source, (0.0, 0.0, 0.0))
    transform[:3, :3] = rpy_matrix(rpy)
    transform[:3, 3] = xyz
    return transform


def _inertial(element: ElementTree.Element, link: str, source: str) -> Inertial:
    where = f"link '{link}' inertial"
    mass_element = element.find("mass")
    if mass_element is None:
        raise InertialError(f"{where} has no <mass>", source)
    mass = _number(mass_element.get("value"), f"{where} mass", source)
    if mass < 0.0:
        raise InertialError(f"{where} mass is {mass} kg; a mass must be >= 0", source)
    tensor = element.find("inertia")
    if tensor is None:
        raise InertialError(f"{where} has no <inertia>", source)
    values = {
        key: _number(tensor.get(key), f"{where} inertia {key}", source)
        for key in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
    }
    inertia_frame = np.array(
        [
            [values["ixx"], values["ixy"], values["ixz"]],
            [values["ixy"], values["iyy"], values["iyz"]],
            [values["ixz"], values["iyz"], values["izz"]],
        ]
    )
    eigenvalues = np.linalg.eigvalsh(inertia_frame)
    scale = max(1.0, float(np.max(np.abs(eigenvalues))))
    tolerance = 1e-9 * scale
    a, b, c = np.sort(eigenvalues)
    if a < -tolerance or a + b < c - tolerance:
        raise InertialError(
            f"{where} inertia has principal moments {a:.6g}, {b:.6g}, {c:.6g} kg m²; "
            "they must be >= 0 and satisfy the triangle inequality",
            source,
        )
    origin = _origin(element.find("origin"), where, source)
    rotation = origin[:3, :3]
    return Inertial(
        mass=mass, com=origin[:3, 3].copy(), inertia=rotation @ inertia_frame @ rotation.T
    )


def _joint(element: ElementTree.Element, source: str) -> UrdfJoint:
    name = element.get("name")
    if not name:
        raise UrdfSyntaxError("a <joint> has no name", source)
    kind = element.get("type")
    where = f"joint '{name}'"
    if kind not in _KNOWN_TYPES:
        raise UrdfSyntaxError(
            f"{where} has type {kind!r}; valid types: {', '.join(_KNOWN_TYPES)}", source
        )
    if kind in ("floating", "planar"):
        raise UnsupportedJointError(
            f"{where} is of type '{kind}'; a planar serial arm has only revolute, "
            "continuous, prismatic and fixed joints",
            source,
        )
    ends = {}
    for tag in ("parent", "child"):
        child = element.find(tag)
        link = None if child is None else child.get("link")
        if not link:
            raise UrdfSyntaxError(f"{where} has no <{tag} link=...>", source)
        ends[tag] = link
    axis = _vector(
        None if element.find("axis") is None else element.find("axis").get("xyz"),  # type: ignore[union-attr]
        f"{where} axis",
        source,
        (1.0, 0.0, 0.0),
    )
    lower, upper = -math.inf, math.inf
    if kind in ("revolute", "prismatic"):
        limit = element.find("limit")
        if limit is None:
            raise UrdfSyntaxError(f"{where} of type '{kind}' has no <limit>", source)
        lower = _number(limit.get("lower", "0"), f"{where} limit lower", source)
        upper = _number(limit.get("upper", "0"), f"{where} limit upper", source)
        if lower > upper:
            raise UrdfSyntaxError(f"{where} has lower limit {lower} > upper {upper}", source)
    if kind in MOVABLE_TYPES:
        norm = float(np.linalg.norm(axis))
        if norm < 1e-9:
            raise UrdfSyntaxError(f"{where} axis is zero", source)
        axis = axis / norm
    return UrdfJoint(
        name=name,
        type=kind,
        parent=ends["parent"],
        child=ends["child"],
        origin=_origin(element.find("origin"), where, source),
        axis=axis,
        lower=lower,
        upper=upper,
    )


def parse_urdf(path_or_xml: str | Path) -> UrdfTree:
    """Read and check a URDF (a path or the XML itself).

    Returns:
        The links and joints, every number checked.

    Raises:
        UrdfSyntaxError: Unreadable file, malformed XML, missing or duplicate names,
            unparsable numbers, joints that name links the file does not have.
        UnsupportedJointError: Floating or planar joints.
        InertialError: Negative masses, missing mass or inertia, unphysical inertia.
    """
    text, source = read_urdf_text(path_or_xml)
    try:
        root = ElementTree.fromstring(text)
    except ElementTree.ParseError as error:
        raise UrdfSyntaxError(f"malformed XML ({error})", source) from None
    if root.tag != "robot":
        raise UrdfSyntaxError(f"the root element is <{root.tag}>, expected <robot>", source)
    links: dict[str, UrdfLink] = {}
    for element in root.findall("link"):
        name = element.get("name")
        if not name:
            raise UrdfSyntaxError("a <link> has no name", source)
        if name in links:
            raise UrdfSyntaxError(f"link '{name}' is defined twice", source)
        inertial = element.find("inertial")
        links[name] = UrdfLink(
            name=name,
            inertial=None if inertial is None else _inertial(inertial, name, source),
            has_geometry=element.find("visual") is not None
            or element.find("collision") is not None,
        )
    if not links:
        raise UrdfSyntaxError("the robot has no <link>", source)
    joints: dict[str, UrdfJoint] = {}
    children: set[str] = set()
    for element in root.findall("joint"):
        joint = _joint(element, source)
        if joint.name in joints:
            raise UrdfSyntaxError(f"joint '{joint.name}' is defined twice", source)
        for end in (joint.parent, joint.child):
            if end not in links:
                raise UrdfSyntaxError(
                    f"joint '{joint.name}' names link '{end}', which is not defined", source
                )
        if joint.child in children:
            raise UrdfSyntaxError(f"link '{joint.child}' is the child of two joints", source)
        if joint.child == joint.parent:
            raise UrdfSyntaxError(
                f"joint '{joint.name}' connects link '{joint.child}' to itself", source
            )
        children.add(joint.child)
        joints[joint.name] = joint
    return UrdfTree(
        name=root.get("name") or "robot", source=source, links=links, joints=joints, xml=text
    )
