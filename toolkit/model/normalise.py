"""The one normalising step: a URDF as its author's reader reads it → what urdfdom accepts.

:func:`normalise` rewrites the parsed XML in place of the file for everything that
concerns the kinematics and the dynamics (namespaces, an implicit ``world`` link, missing
or inverted limits, continuous joints, elements nothing uses) and records what it assumed;
:func:`toolkit.model.geometry_description.prepare_geometry` does the same for visual and
collision geometry (capsules, unsupported shapes, mesh paths). Each normalisation is one
entry of :data:`toolkit.model.dialects.DIALECTS`. The toolkit's own strict parse
(:mod:`toolkit.model.urdf_tree`) and Pinocchio both read the normalised description, so
the two always see the same robot.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from xml.etree import ElementTree

from toolkit.errors import ChainError, UnsupportedJointError, UrdfSyntaxError
from toolkit.model.xml_numbers import number

#: Limit written into Pinocchio's model for an unlimited joint [rad or m].
UNBOUNDED = 1.0e6
#: Deepest element nesting read (a URDF needs about 6: robot/link/visual/geometry/mesh).
MAX_XML_DEPTH = 100

_JOINT_CHILDREN_UNUSED = ("dynamics", "calibration", "safety_controller")
_ROBOT_CHILDREN_UNUSED = ("transmission", "gazebo")
_INERTIA_KEYS = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")


@dataclass
class Normalised:
    """The normalised XML and what was assumed to produce it.

    Attributes:
        root: The ``<robot>`` element, rewritten.
        notes: One phrase per assumption, for the :class:`DialectWarning`.
        unlimited: Movable joints read without limits (continuous, no ``<limit>``,
            lower > upper).
        open_lower: Joints whose ``<limit>`` gives an upper bound and no lower one (read
            as lower = −∞, as Drake reads it).
        open_upper: Joints whose ``<limit>`` gives a lower bound and no upper one (read
            as upper = +∞).
    """

    root: ElementTree.Element
    notes: list[str] = field(default_factory=list)
    unlimited: set[str] = field(default_factory=set)
    open_lower: set[str] = field(default_factory=set)
    open_upper: set[str] = field(default_factory=set)


def _joints(items: list[str]) -> str:
    """``joint 'a'`` or ``joints 'a', 'b'`` (at most five named)."""
    shown = ", ".join(f"'{item}'" for item in items[:5])
    more = f" and {len(items) - 5} more" if len(items) > 5 else ""
    return f"joint{'s' if len(items) > 1 else ''} {shown}{more}"


def check_depth(root: ElementTree.Element, source: str) -> None:
    """Refuse XML nested deeper than :data:`MAX_XML_DEPTH` (without recursion).

    Raises:
        UrdfSyntaxError: Naming the path to the first element too deep.
    """
    stack: list[tuple[ElementTree.Element, int, tuple[str, ...]]] = [(root, 1, (root.tag,))]
    while stack:
        element, depth, path = stack.pop()
        if depth > MAX_XML_DEPTH:
            shown = "/".join(f"<{tag}>" for tag in path[:4])
            raise UrdfSyntaxError(
                f"elements nested more than {MAX_XML_DEPTH} deep ({shown}/… holds "
                f"<{element.tag}> at depth {depth}); a URDF needs only a few levels",
                source,
            )
        for child in element:
            if isinstance(child.tag, str):
                stack.append((child, depth + 1, path if depth > 4 else (*path, child.tag)))


def _local(tag: str) -> tuple[str | None, str]:
    if tag.startswith("{"):
        uri, _, name = tag[1:].partition("}")
        return uri, name
    return None, tag


def _strip_namespaces(result: Normalised, source: str) -> None:
    root = result.root
    default, name = _local(root.tag)
    if default is not None:
        result.notes.append(f"the XML namespace '{default}' of <robot> ignored")
    root.tag = name
    for key in [k for k in root.attrib if k.startswith("{")]:
        del root.attrib[key]
    stack = [root]
    while stack:
        element = stack.pop()
        for child in list(element):
            if not isinstance(child.tag, str):  # comments, processing instructions
                element.remove(child)
                continue
            uri, local = _local(child.tag)
            if element is root and local == "loop_joint":
                _refuse_loop(child, source)
            if uri is not None and uri != default:
                if element is root and local == "joint":
                    raise UnsupportedJointError(
                        f"element <joint> of namespace '{uri}' (name "
                        f"'{child.get('name')}', type '{child.get('type')}') is a joint "
                        "of another reader (Drake's planar or ball joints); a planar serial "
                        "arm has only revolute, continuous, prismatic and fixed joints",
                        source,
                    )
                element.remove(child)  # another reader's extension
                continue
            child.tag = local
            for key in [k for k in child.attrib if k.startswith("{")]:
                del child.attrib[key]
            stack.append(child)


def _refuse_loop(element: ElementTree.Element, source: str) -> None:
    """Refuse a ``<loop_joint>`` (Drake's closed chains): dropping it would open the loop.

    Raises:
        ChainError: Naming the loop joint and the links it connects.
    """
    ends = {
        _local(child.tag)[1]: child.get("link")
        for child in element
        if isinstance(child.tag, str) and _local(child.tag)[1] in ("parent", "child")
    }
    links = [repr(ends[tag]) for tag in ("parent", "child") if ends.get(tag)]
    between = f" between links {' and '.join(links)}" if links else ""
    raise ChainError(
        f"<loop_joint> '{element.get('name')}'{between} closes a kinematic loop; the toolkit "
        "models serial chains only (a loop read as an open chain would have the wrong "
        "kinematics and dynamics)",
        source,
    )


def _drop_unused(root: ElementTree.Element) -> None:
    for child in list(root):
        if child.tag in _ROBOT_CHILDREN_UNUSED:
            root.remove(child)
    for joint in root.findall("joint"):
        for child in list(joint):
            if child.tag in _JOINT_CHILDREN_UNUSED:
                joint.remove(child)


def _implicit_world(result: Normalised) -> None:
    root = result.root
    defined = {link.get("name") for link in root.findall("link")}
    referenced = {
        end.get("link")
        for joint in root.findall("joint")
        for end in (joint.find("parent"), joint.find("child"))
        if end is not None
    }
    if "world" in referenced and "world" not in defined:
        root.insert(0, ElementTree.Element("link", {"name": "world"}))
        result.notes.append("link 'world' added as the fixed root")


def _limits(result: Normalised, source: str) -> None:
    missing, no_bounds, one_bound, inverted, no_effort = [], [], [], [], []
    for joint in result.root.findall("joint"):
        name = joint.get("name") or "?"
        kind = joint.get("type")
        if kind not in ("revolute", "prismatic", "continuous"):
            continue
        where = f"joint '{name}'"
        limit = joint.find("limit")
        unlimited = kind == "continuous"
        if limit is None:
            limit = ElementTree.SubElement(joint, "limit")
            if kind != "continuous":
                missing.append(name)
                unlimited = True
        else:
            if limit.get("lower") is None and limit.get("upper") is None:
                if kind != "continuous":
                    no_bounds.append(name)
                    unlimited = True
            elif kind != "continuous" and None in (limit.get("lower"), limit.get("upper")):
                # Drake reads the missing bound as unbounded; urdfdom reads it as 0
                side, other = (
                    ("lower", "upper") if limit.get("lower") is None else ("upper", "lower")
                )
                given = number(limit.get(other), f"{where} <limit> {other}", source)
                one_bound.append(f"{name} (no {side}, {other} = {given:g})")
                (result.open_lower if side == "lower" else result.open_upper).add(name)
                limit.set(side, repr(-UNBOUNDED if side == "lower" else UNBOUNDED))
            else:
                lower = number(limit.get("lower", "0"), f"{where} <limit> lower", source)
                upper = number(limit.get("upper", "0"), f"{where} <limit> upper", source)
                if lower > upper and kind != "continuous":
                    inverted.append(f"{name} ({lower:g} > {upper:g})")
                    unlimited = True
            for key in ("effort", "velocity"):
                if not (limit.get(key) or "").strip():
                    if kind != "continuous" and name not in no_effort:
                        no_effort.append(name)
                    limit.set(key, "0")
                else:
                    number(limit.get(key), f"{where} <limit> {key}", source)
        if unlimited:
            result.unlimited.add(name)
            limit.set("lower", repr(-UNBOUNDED))
            limit.set("upper", repr(UNBOUNDED))
            limit.set("effort", limit.get("effort", "0"))
            limit.set("velocity", limit.get("velocity", "0"))
        if kind == "continuous":
            joint.set("type", "revolute")
    if missing:
        result.notes.append(f"{_joints(missing)} without <limit> read as unlimited")
    if no_bounds:
        result.notes.append(
            f"{_joints(no_bounds)} with a <limit> without lower and upper read as unlimited "
            "(urdfdom would freeze them at 0)"
        )
    if one_bound:
        result.notes.append(
            f"{_joints(one_bound)} with one bound of <limit> read as unbounded on the other "
            "side (as Drake reads it; urdfdom would read 0)"
        )
    if inverted:
        result.notes.append(f"{_joints(inverted)} with lower > upper read as unlimited")
    if no_effort:
        result.notes.append(f"{_joints(no_effort)} without effort or velocity read as 0")


def _point_masses(result: Normalised) -> None:
    """An ``<inertial>`` with a ``<mass>`` and no ``<inertia>``: a point mass (Drake)."""
    points = []
    for link in result.root.findall("link"):
        inertial = link.find("inertial")
        if inertial is not None and inertial.find("mass") is not None:
            if inertial.find("inertia") is None:
                ElementTree.SubElement(inertial, "inertia", {key: "0" for key in _INERTIA_KEYS})
                points.append(link.get("name") or "?")
    if points:
        shown = ", ".join(f"'{name}'" for name in points[:5])
        more = f" and {len(points) - 5} more" if len(points) > 5 else ""
        result.notes.append(
            f"link{'s' if len(points) > 1 else ''} {shown}{more} with a <mass> and no "
            "<inertia> read as point masses (zero inertia about the centre of mass)"
        )


def normalise(root: ElementTree.Element, source: str) -> Normalised:
    """Rewrite a parsed URDF (``root`` is changed) into the description urdfdom accepts.

    Raises:
        UrdfSyntaxError: Nesting too deep, limits that are not numbers.
        UnsupportedJointError: Joints of another reader's namespace (``drake:joint``).
    """
    check_depth(root, source)
    result = Normalised(root=root)
    _strip_namespaces(result, source)
    if root.tag == "robot":
        if not root.get("name"):
            root.set("name", "robot")
        _drop_unused(root)
        _implicit_world(result)
        _limits(result, source)
        _point_masses(result)
    return result
