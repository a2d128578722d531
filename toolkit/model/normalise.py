"""The one normalising step: a URDF as its author's reader reads it → what urdfdom accepts.

:func:`normalise` rewrites the parsed XML in place of the file for everything that
concerns the kinematics and the dynamics (namespaces, an implicit ``world`` link, missing
or inverted limits, continuous joints, elements nothing uses) and records what it assumed;
:func:`prepare_geometry` does the same for visual and collision geometry (capsules,
unsupported shapes, mesh paths). Each normalisation is one entry of
:data:`toolkit.model.dialects.DIALECTS`. The toolkit's own strict parse
(:mod:`toolkit.model.urdf_tree`) and Pinocchio both read the normalised description, so
the two always see the same robot.
"""

from __future__ import annotations

import math
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path
from xml.etree import ElementTree

import numpy as np

from toolkit.errors import UnsupportedJointError, UrdfSyntaxError
from toolkit.model.xml_numbers import MAX_LENGTH, number, rpy_matrix, vector

#: Limit written into Pinocchio's model for an unlimited joint [rad or m].
UNBOUNDED = 1.0e6
#: Deepest element nesting read (a URDF needs about 6: robot/link/visual/geometry/mesh).
MAX_XML_DEPTH = 100

_JOINT_CHILDREN_UNUSED = ("dynamics", "calibration", "safety_controller")
_ROBOT_CHILDREN_UNUSED = ("transmission", "gazebo")
_URDFDOM_SHAPES = ("box", "cylinder", "sphere", "mesh")


@dataclass
class Normalised:
    """The normalised XML and what was assumed to produce it.

    Attributes:
        root: The ``<robot>`` element, rewritten.
        notes: One phrase per assumption, for the :class:`DialectWarning`.
        unlimited: Movable joints read without limits (continuous, no ``<limit>``,
            lower > upper).
    """

    root: ElementTree.Element
    notes: list[str] = field(default_factory=list)
    unlimited: set[str] = field(default_factory=set)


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
    missing, no_bounds, inverted, no_effort = [], [], [], []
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
    if inverted:
        result.notes.append(f"{_joints(inverted)} with lower > upper read as unlimited")
    if no_effort:
        result.notes.append(f"{_joints(no_effort)} without effort or velocity read as 0")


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
    return result


# --- geometry --------------------------------------------------------------------------


@dataclass(frozen=True)
class CapsuleGeometry:
    """A ``<capsule>`` visual or collision that urdfdom cannot read, added after it.

    Attributes:
        link: The link it belongs to.
        kind: ``"visual"`` or ``"collision"``.
        index: Its position among the link's elements of that kind.
        origin: (4, 4) pose in the link frame [m].
        radius: [m].
        length: Length of the cylindrical part [m].
        rgba: Colour (visuals with a ``<color>``), else None.
    """

    link: str
    kind: str
    index: int
    origin: np.ndarray
    radius: float
    length: float
    rgba: tuple[float, float, float, float] | None


@dataclass
class GeometryPlan:
    """The description handed to Pinocchio's geometry parser, and what it leaves out.

    Attributes:
        xml: The description with capsules and unreadable elements removed and mesh
            filenames made absolute.
        capsules: Capsules to add to the geometry models.
        missing: For each link, why some of its geometry was left out.
    """

    xml: str
    capsules: list[CapsuleGeometry] = field(default_factory=list)
    missing: dict[str, list[str]] = field(default_factory=lambda: defaultdict(list))


def _positive(text: str | None) -> bool:
    try:
        value = float(text) if text is not None else math.nan
    except ValueError:
        return False
    return math.isfinite(value) and value >= 0.0 and text is not None and bool(text.strip())


def _floats(text: str | None, count: int) -> list[float] | None:
    if text is None:
        return None
    try:
        values = [float(p) for p in text.split()]
    except ValueError:
        return None
    if len(values) != count or not all(math.isfinite(v) for v in values):
        return None
    return values


def _origin_ok(element: ElementTree.Element) -> np.ndarray | None:
    origin = element.find("origin")
    if origin is None:
        return np.eye(4)
    try:
        xyz = vector(origin.get("xyz"), "origin", "", (0.0, 0.0, 0.0), MAX_LENGTH, "m")
        rpy = vector(origin.get("rpy"), "origin", "", (0.0, 0.0, 0.0), 1e6, "rad")
    except UrdfSyntaxError:
        return None
    pose = np.eye(4)
    pose[:3, :3] = rpy_matrix(rpy)
    pose[:3, 3] = xyz
    return pose


def resolve_mesh(filename: str, source: str, package_dirs: tuple[str, ...]) -> Path | None:
    """The file a mesh ``filename`` names, or None when it is not found.

    ``package://NAME/rest`` (or Gazebo's ``model://NAME/rest``) is looked up in each of
    ``package_dirs`` (as ``dir/NAME/rest``,
    or ``dir/rest`` when the folder itself is named NAME), then in every ancestor folder
    of the URDF file named NAME (as ``ancestor/rest``), nearest first, without a depth
    limit. ``file://`` URIs and absolute paths are used as they are; a relative path is
    relative to the URDF file's folder (the working directory for a URDF string).
    """
    origin = None if source == "<string>" else Path(source).resolve()
    scheme = next((s for s in ("package://", "model://") if filename.startswith(s)), None)
    if scheme is not None:
        package, _, rest = filename[len(scheme) :].partition("/")
        candidates = []
        for folder in map(Path, package_dirs):
            candidates += [folder / package / rest]
            if folder.name == package:
                candidates.append(folder / rest)
        if origin is not None:
            candidates += [a / rest for a in origin.parents if a.name == package]
        return next((c for c in candidates if c.is_file()), None)
    if filename.startswith("file://"):
        path = Path(filename[len("file://") :])
    else:
        path = Path(filename)
        if not path.is_absolute() and origin is not None:
            path = origin.parent / path
    return path if path.is_file() else None


def _shape_problem(shape: ElementTree.Element) -> str | None:
    """Why urdfdom could not read this shape element, or None."""
    if shape.tag == "box":
        values = _floats(shape.get("size"), 3)
        return (
            None if values is not None and min(values) >= 0 else "a box size that is not 3 numbers"
        )
    if shape.tag == "sphere":
        return None if _positive(shape.get("radius")) else "a sphere radius that is not a number"
    if shape.tag == "cylinder":
        ok = _positive(shape.get("radius")) and _positive(shape.get("length"))
        return None if ok else "a cylinder radius or length that is not a number"
    if shape.tag == "mesh":
        if not shape.get("filename"):
            return "a mesh without filename"
        scale = shape.get("scale")
        if scale is not None and _floats(scale, 3) is None:
            return "a mesh scale that is not 3 numbers"
        return None
    return f"shape <{shape.tag}>, which urdfdom does not read"


def _rgba(visual: ElementTree.Element) -> tuple[float, float, float, float] | None:
    material = visual.find("material")
    color = None if material is None else material.find("color")
    values = None if color is None else _floats(color.get("rgba"), 4)
    return None if values is None else (values[0], values[1], values[2], values[3])


def _drop_material(root: ElementTree.Element, visual: ElementTree.Element) -> None:
    """Remove a visual's material reference that urdfdom would refuse (cosmetic only)."""
    material = visual.find("material")
    if material is None:
        return
    defined = {m.get("name") for m in root.findall("material") if len(m)}
    color = material.find("color")
    texture = material.find("texture")
    if color is not None and _floats(color.get("rgba"), 4) is None:
        visual.remove(material)
    elif color is None and texture is None and material.get("name") not in defined:
        visual.remove(material)


def prepare_geometry(description: str, source: str, package_dirs: tuple[str, ...]) -> GeometryPlan:
    """The description for Pinocchio's geometry parser.

    Capsules are taken out (to be added as coal capsules), every element urdfdom could
    not read is left out and recorded per link, and mesh filenames are replaced by the
    absolute paths of the files found (see :func:`resolve_mesh`).
    """
    root = ElementTree.fromstring(description)
    plan = GeometryPlan(xml="")
    for material in root.findall("material"):
        color = material.find("color")
        if (color is None or _floats(color.get("rgba"), 4) is None) and material.find(
            "texture"
        ) is None:
            root.remove(material)
    for link in root.findall("link"):
        name = link.get("name") or "?"
        for kind in ("visual", "collision"):
            for index, element in enumerate(link.findall(kind)):
                problem = None
                geometry = element.find("geometry")
                shapes = [] if geometry is None else [s for s in geometry if isinstance(s.tag, str)]
                origin = _origin_ok(element)
                if not shapes:
                    problem = f"a {kind} without a shape"
                elif origin is None:
                    problem = f"a {kind} <origin> that is not numbers"
                elif shapes[0].tag == "capsule":
                    shape = shapes[0]
                    if _positive(shape.get("radius")) and _positive(shape.get("length")):
                        plan.capsules.append(
                            CapsuleGeometry(
                                link=name,
                                kind=kind,
                                index=index,
                                origin=origin,
                                radius=float(shape.get("radius", "0")),
                                length=float(shape.get("length", "0")),
                                rgba=_rgba(element) if kind == "visual" else None,
                            )
                        )
                    else:
                        problem = "a capsule radius or length that is not a number"
                    link.remove(element)
                    if problem is None:
                        continue
                else:
                    problem = _shape_problem(shapes[0])
                    if problem is None and shapes[0].tag == "mesh":
                        filename = shapes[0].get("filename", "")
                        found = resolve_mesh(filename, source, package_dirs)
                        if found is None:
                            problem = f"mesh '{filename}' not found"
                        else:
                            shapes[0].set("filename", str(found))
                if problem is not None:
                    if element in list(link):
                        link.remove(element)
                    plan.missing[name].append(f"{kind}: {problem}")
                elif kind == "visual":
                    _drop_material(root, element)
    plan.xml = ElementTree.tostring(root, encoding="unicode")
    return plan
