"""Load any planar serial URDF into a :class:`PlanarModel`."""

from __future__ import annotations

import logging
import math
import warnings
from collections.abc import Sequence
from pathlib import Path
from xml.etree import ElementTree

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from toolkit.errors import ChainError, InputError, ModelMismatchError, UrdfSyntaxError
from toolkit.model.chain import KinematicChain, build_chain
from toolkit.model.planar_model import PlanarModel
from toolkit.model.plane import find_plane
from toolkit.model.urdf_tree import UrdfTree, parse_urdf

LOGGER = logging.getLogger(__name__)

#: Limit written into Pinocchio's model for a continuous joint [rad] (read as unbounded).
_UNBOUNDED = 1.0e6
#: How many ancestor folders of a URDF file are searched for package:// URIs.
_PACKAGE_ANCESTORS = 4
#: Relative tolerance of the mass cross-check between the file and Pinocchio.
_MASS_RTOL = 1e-9


class MissingGeometryWarning(UserWarning):
    """Geometry (typically meshes) could not be loaded; kinematics and dynamics still work."""


def _pinocchio_xml(tree: UrdfTree) -> str:
    """The URDF as Pinocchio should read it: continuous joints become unbounded revolute.

    A continuous joint in Pinocchio has nq = 2 (cos, sin) and nv = 1; a planar arm's
    configuration is its angles, so it is read as a revolute joint without limits.
    """
    root = ElementTree.fromstring(tree.xml)
    for joint in root.iter("joint"):
        if joint.get("type") == "continuous":
            joint.set("type", "revolute")
            limit = joint.find("limit")
            if limit is None:
                limit = ElementTree.SubElement(joint, "limit")
            limit.set("lower", repr(-_UNBOUNDED))
            limit.set("upper", repr(_UNBOUNDED))
            limit.set("effort", limit.get("effort", "0"))
            limit.set("velocity", limit.get("velocity", "0"))
    return ElementTree.tostring(root, encoding="unicode")


def _build_pinocchio(xml: str, source: str) -> pin.Model:
    try:
        return pin.buildModelFromXML(xml)
    except Exception as error:  # Pinocchio raises ValueError/RuntimeError on bad input
        message = str(error).strip().splitlines()[0] if str(error).strip() else type(error).__name__
        raise UrdfSyntaxError(f"Pinocchio cannot read the URDF: {message}", source) from None


def _load_geometry(
    full_model: pin.Model,
    xml: str,
    kind: pin.GeometryType,
    package_dirs: Sequence[str],
    source: str,
) -> pin.GeometryModel | None:
    label = "collision" if kind == pin.GeometryType.COLLISION else "visual"
    try:
        return pin.buildGeomFromUrdfString(full_model, xml, kind, None, list(package_dirs))
    except Exception as error:
        message = str(error).strip().splitlines()[0] if str(error).strip() else type(error).__name__
        text = (
            f"{source}: {label} geometry not loaded ({message}); kinematics and dynamics unaffected"
        )
        LOGGER.warning(text)
        warnings.warn(text, MissingGeometryWarning, stacklevel=3)
        return None


def _check_against_chain(model: pin.Model, chain: KinematicChain, source: str) -> None:
    """Check that Pinocchio's reduced model is the chain the toolkit read from the file."""
    names = tuple(model.names[j] for j in range(1, model.njoints))
    if names != chain.joint_names or model.nq != chain.dof or model.nv != chain.dof:
        raise ModelMismatchError(
            f"Pinocchio's joints {list(names)} (nq={model.nq}, nv={model.nv}) differ from "
            f"the chain {list(chain.joint_names)}",
            source,
        )
    for j, (name, mass) in enumerate(zip(chain.joint_names, chain.masses, strict=True), start=1):
        parsed = float(model.inertias[j].mass)
        if not math.isclose(parsed, float(mass), rel_tol=_MASS_RTOL, abs_tol=1e-12):
            raise ModelMismatchError(
                f"the body moved by joint '{name}' has mass {mass!r} kg in the file but "
                f"Pinocchio read {parsed!r} kg (urdfdom reads 0 for a value it cannot parse)",
                source,
            )


def _add_midpoint_frames(model: pin.Model, chain: KinematicChain) -> tuple[int, ...]:
    ids = []
    for j, (link, distal) in enumerate(
        zip(chain.link_names, chain.distal_points, strict=True), start=1
    ):
        name = f"{link}_mid"
        if model.existFrame(name):
            raise ChainError(f"the URDF already has a frame named '{name}'")
        parent_frame = model.getFrameId(link, pin.BODY)
        placement = pin.SE3(np.eye(3), 0.5 * np.asarray(distal, dtype=float))
        ids.append(
            model.addFrame(pin.Frame(name, j, int(parent_frame), placement, pin.FrameType.OP_FRAME))
        )
    return tuple(int(i) for i in ids)


def load(
    path_or_xml: str | Path,
    tip: str | None = None,
    package_dirs: Sequence[str | Path] = (),
    gravity: npt.ArrayLike | None = None,
) -> PlanarModel:
    """Load a planar serial arm from a URDF file or string.

    The chain runs from the root link to ``tip``. Fixed joints may appear anywhere in it;
    movable joints off the chain are locked at zero. All revolute axes must be parallel:
    their common direction is the plane normal, whatever it is; prismatic axes must lie
    in the plane. Continuous joints are read as revolute joints without limits.

    Args:
        path_or_xml: A path, or the URDF text itself (a string starting with ``<``).
        tip: The end-effector link; default: the unique leaf link.
        package_dirs: Folders in which ``package://`` mesh URIs are resolved (the URDF
            file's nearest ancestor folders are searched too).
        gravity: Gravity in plane coordinates (e1, e2) [m/s²]; default none (the
            thesis's horizontal plane).

    Returns:
        The loaded model. Its geometry models are None, with a
        :class:`MissingGeometryWarning`, when geometry (meshes) cannot be loaded.

    Raises:
        UrdfError: A subclass saying what is wrong with the file (see :mod:`toolkit.errors`).
        InputError: A gravity that is not a finite 2-vector.
    """
    tree = parse_urdf(path_or_xml)
    chain = build_chain(tree, tip)
    plane = find_plane(chain, tree.source)
    xml = _pinocchio_xml(tree)
    full_model = _build_pinocchio(xml, tree.source)
    dirs = tuple(str(Path(d)) for d in package_dirs)
    if tree.source != "<string>":
        # package://pkg/... resolves in a folder holding pkg/: in the usual layout
        # (pkg/urdf/robot.urdf) that is an ancestor of the file, so the nearest few are tried.
        ancestors = Path(tree.source).resolve().parents
        dirs = (*dirs, *(str(a) for a in list(ancestors)[:_PACKAGE_ANCESTORS]))
    collision = _load_geometry(full_model, xml, pin.GeometryType.COLLISION, dirs, tree.source)
    visual = _load_geometry(full_model, xml, pin.GeometryType.VISUAL, dirs, tree.source)
    locked = [full_model.getJointId(name) for name in chain.locked_joints]
    if locked:
        LOGGER.info(
            "%s: locking joints off the chain at zero: %s", tree.source, chain.locked_joints
        )
        reference = pin.neutral(full_model)
        model = pin.buildReducedModel(full_model, locked, reference)
        if collision is not None:
            _, collision = pin.buildReducedModel(full_model, collision, locked, reference)
        if visual is not None:
            _, visual = pin.buildReducedModel(full_model, visual, locked, reference)
    else:
        model = full_model
    _check_against_chain(model, chain, tree.source)
    midpoints = _add_midpoint_frames(model, chain)
    if gravity is None:
        model.gravity = pin.Motion.Zero()
    else:
        g = np.asarray(gravity, dtype=float)
        if g.shape != (2,) or not np.all(np.isfinite(g)):
            raise InputError(f"gravity must be a finite in-plane 2-vector [m/s²], got {gravity!r}")
        model.gravity = pin.Motion(plane.to_world(g), np.zeros(3))
    return PlanarModel(
        name=tree.name,
        source=tree.source,
        model=model,
        chain=chain,
        plane=plane,
        tip_frame_id=int(model.getFrameId(chain.tip_link, pin.BODY)),
        link_frame_ids=tuple(int(model.getFrameId(name, pin.BODY)) for name in chain.link_names),
        midpoint_frame_ids=midpoints,
        collision_model=collision,
        visual_model=visual,
        urdf_xml=tree.xml,
        package_dirs=dirs,
    )
