"""The serial chain from a URDF's root to its tip, as plain numpy data.

The chain keeps only the movable joints between the root and the tip. Fixed joints are
folded into the placement of the next movable joint; every link rigidly attached to a
moving link (through fixed joints, or through joints off the chain, which are locked at
zero) is merged into that link's body, as Pinocchio does.
"""

from __future__ import annotations

import logging
import warnings
from dataclasses import dataclass

import numpy as np

from toolkit.errors import (
    AmbiguousTipError,
    ChainError,
    InertialError,
    NotPlanarError,
    UnsupportedJointError,
)
from toolkit.model.dialects import InertialWarning
from toolkit.model.urdf_tree import MOVABLE_TYPES, UrdfJoint, UrdfTree

LOGGER = logging.getLogger(__name__)
#: Largest |sin| of the angle between two axes that still counts as parallel. Files write
#: π/2 as 1.5708 (3.7e-6 off) or 1.570796 (3.3e-7 off); twice compounded stays below it.
PARALLEL_TOLERANCE = 1e-5
#: Most movable joints on a chain. Pinocchio's data for one state holds n × n × n tensors
#: (second derivatives of the dynamics): 100 joints take about 50 MB, 300 about 1.8 GB.
MAX_DOF = 100


@dataclass(frozen=True)
class KinematicChain:
    """A serial chain of n movable joints, each body's inertia expressed in its joint frame.

    Attributes:
        root_link: The URDF's root link (the fixed base, the world frame).
        tip_link: The link whose frame is the end effector.
        joint_names: Movable joints from root to tip.
        joint_types: ``"revolute"`` or ``"prismatic"`` for each (continuous is revolute).
        link_names: The child link of each movable joint.
        placements: (n, 4, 4) transform from the previous joint frame (the root for the
            first) to joint i's frame at q_i = 0 [m].
        axes: (n, 3) unit joint axes in their joint frames.
        lower: (n,) lower joint limits [rad or m]; -inf when unbounded.
        upper: (n,) upper joint limits [rad or m]; +inf when unbounded.
        masses: (n,) mass of each moving body [kg].
        coms: (n, 3) centre of mass of each body in its joint frame [m].
        inertias: (n, 3, 3) inertia of each body about its COM, joint-frame axes [kg m²].
        tip_placement: (4, 4) transform from the last joint frame to the tip link [m].
        locked_joints: Movable joints off the chain, locked at zero.
    """

    root_link: str
    tip_link: str
    joint_names: tuple[str, ...]
    joint_types: tuple[str, ...]
    link_names: tuple[str, ...]
    placements: np.ndarray
    axes: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    masses: np.ndarray
    coms: np.ndarray
    inertias: np.ndarray
    tip_placement: np.ndarray
    locked_joints: tuple[str, ...]

    @property
    def dof(self) -> int:
        """Number of movable joints n."""
        return len(self.joint_names)

    @property
    def distal_points(self) -> np.ndarray:
        """(n, 3) the next joint's origin (the tip for the last link) in each joint frame [m]."""
        nxt = [self.placements[i + 1][:3, 3] for i in range(self.dof - 1)]
        return np.array([*nxt, self.tip_placement[:3, 3]])

    def joint_frames_at_zero(self) -> np.ndarray:
        """(n, 4, 4) pose of every joint frame in the root frame at q = 0."""
        poses = []
        pose = np.eye(4)
        for placement in self.placements:
            pose = pose @ placement
            poses.append(pose.copy())
        return np.array(poses)


def _root(tree: UrdfTree) -> str:
    children = {j.child for j in tree.joints.values()}
    roots = [name for name in tree.links if name not in children]
    if len(roots) != 1:
        raise ChainError(
            f"expected one root link, found {len(roots)}"
            + (f": {', '.join(sorted(roots))}" if roots else " (the joints form a cycle)"),
            tree.source,
        )
    return roots[0]


def _descendants(tree: UrdfTree, link: str) -> list[str]:
    order, stack = [], [link]
    while stack:
        current = stack.pop()
        order.append(current)
        stack.extend(j.child for j in tree.child_joints(current))
    return order


def _path_to(tree: UrdfTree, root: str, tip: str) -> list[UrdfJoint]:
    path: list[UrdfJoint] = []
    current = tip
    while current != root:
        joint = tree.parent_joint(current)
        if joint is None or len(path) > len(tree.joints):
            raise ChainError(f"link '{tip}' is not connected to the root '{root}'", tree.source)
        path.append(joint)
        current = joint.parent
    return path[::-1]


def format_vector(vector: np.ndarray) -> list[float]:
    """A vector for a message: rounded to 6 decimals, without ``-0.0``."""
    return [float(x) + 0.0 for x in np.round(np.asarray(vector, dtype=float), 6)]


def _parallel(a: np.ndarray, b: np.ndarray) -> bool:
    return float(np.linalg.norm(np.cross(a, b))) < PARALLEL_TOLERANCE


@dataclass(frozen=True)
class _PathState:
    """What the path from the root to a link says about planarity (one pass, see below)."""

    pose: np.ndarray  # the link frame in the root frame at q = 0
    movable: int  # movable joints on the path
    normal: np.ndarray | None  # the first revolute axis on the path (root frame)
    normal_joint: str
    offence: str | None  # the first revolute axis not parallel to ``normal``


def _path_states(tree: UrdfTree, root: str) -> dict[str, _PathState]:
    """For every link, the planarity of its path from the root, in one linear pass."""
    states = {root: _PathState(np.eye(4), 0, None, "", None)}
    stack = [root]
    while stack:
        link = stack.pop()
        state = states[link]
        for joint in tree.child_joints(link):
            frame = state.pose @ joint.origin
            normal, normal_joint, offence = state.normal, state.normal_joint, state.offence
            if joint.type in ("revolute", "continuous"):
                axis = frame[:3, :3] @ joint.axis
                if normal is None:
                    normal, normal_joint = axis, joint.name
                elif offence is None and not _parallel(normal, axis):
                    offence = (
                        f"joint '{joint.name}' axis {format_vector(axis)} (root frame) is not "
                        f"parallel to the plane normal {format_vector(normal)} set by joint "
                        f"'{normal_joint}'"
                    )
            moves = int(joint.type in MOVABLE_TYPES)
            states[joint.child] = _PathState(
                frame, state.movable + moves, normal, normal_joint, offence
            )
            stack.append(joint.child)
    return states


def find_tip(tree: UrdfTree, tip: str | None) -> str:
    """Return the tip link: ``tip`` when given, else the unique leaf.

    With several leaves and no tip, the error says which leaves end a planar chain; when
    none does, the robot is not planar and the error says which axis is not parallel.

    Raises:
        ChainError: The named tip is not a link.
        AmbiguousTipError: Several leaves, some of them ending a planar chain.
        NotPlanarError: Several leaves, and the chain to each one is not planar.
    """
    if tip is not None:
        if tip not in tree.links:
            names = sorted(tree.links)
            shown = ", ".join(names[:20]) + (
                f" and {len(names) - 20} more" if len(names) > 20 else ""
            )
            raise ChainError(f"tip '{tip}' is not a link; links: {shown}", tree.source)
        return tip
    parents = {j.parent for j in tree.joints.values()}
    leaves = [name for name in tree.links if name not in parents]
    if len(leaves) == 1:
        return leaves[0]
    states = _path_states(tree, _root(tree))
    moving = [leaf for leaf in leaves if leaf in states and states[leaf].movable > 0]
    planar = tuple(sorted(leaf for leaf in moving if states[leaf].offence is None))
    if moving and not planar:
        deepest = max(moving, key=lambda leaf: states[leaf].movable)
        raise NotPlanarError(
            f"{states[deepest].offence} (the chain to every leaf link is non-planar)",
            tree.source,
        )
    raise AmbiguousTipError(tuple(sorted(leaves)), planar, tree.source)


def _merge_inertia(
    bodies: list[tuple[float, np.ndarray, np.ndarray]],
) -> tuple[float, np.ndarray, np.ndarray]:
    """Combine (mass, com, inertia about com) records given in one frame."""
    mass = float(sum(m for m, _, _ in bodies))
    if mass <= 0.0:
        return 0.0, np.zeros(3), np.zeros((3, 3))
    com = np.sum([m * c for m, c, _ in bodies], axis=0) / mass
    inertia = np.zeros((3, 3))
    for m, c, tensor in bodies:
        d = c - com
        inertia += tensor + m * (float(d @ d) * np.eye(3) - np.outer(d, d))
    return mass, com, inertia


def _check_mimic(tree: UrdfTree, on_path: set[str]) -> None:
    """Refuse a ``<mimic>`` the model would get wrong (coupled joints are not modelled).

    A mimic pair wholly off the chain is locked at zero like any joint off the chain;
    that satisfies q_mimic = multiplier · q_master + offset only when the offset is 0. A
    mimic off the chain naming a joint the file does not have is locked like the others.
    """
    for joint in tree.joints.values():
        if joint.mimic is None or joint.type not in MOVABLE_TYPES:
            continue
        if joint.name in on_path:
            why = "it is on the chain"
            if joint.mimic not in tree.joints:
                why = f"it is on the chain ('{joint.mimic}' is not defined)"
        elif joint.mimic in on_path:
            why = f"'{joint.mimic}' is on the chain"
        elif joint.mimic_offset != 0.0:
            why = f"its offset {joint.mimic_offset:g} is not 0 (locked at zero, it would break it)"
        else:
            continue
        raise UnsupportedJointError(
            f"joint '{joint.name}' <mimic> couples it to joint '{joint.mimic}' and {why}; "
            "coupled joints are not modelled (each joint is an independent degree of freedom)",
            tree.source,
        )


def _warn_welded_inertials(tree: UrdfTree, moving_links: set[str]) -> None:
    """One warning for the unphysical inertials of links that never move."""
    welded = [
        name
        for name, link in tree.links.items()
        if name not in moving_links and link.inertial is not None and link.inertial.problem
    ]
    if welded:
        first = tree.links[welded[0]].inertial
        detail = "" if first is None else f" ({first.problem})"
        many = len(welded) > 1
        text = (
            f"{tree.source}: link{'s' if many else ''} {', '.join(repr(w) for w in welded[:5])}"
            f"{' have unphysical inertials' if many else ' has an unphysical inertial'}{detail}; "
            "welded to the base, it never enters the dynamics"
        )
        LOGGER.info(text)
        warnings.warn(text, InertialWarning, stacklevel=4)


def _check_last_body_turns(
    joint: UrdfJoint, mass: float, com: np.ndarray, inertia: np.ndarray, source: str
) -> None:
    """Refuse a last revolute body with no inertia about its axis (M(q) would be singular).

    Its inertia about the joint axis a, ``aᵀ I a + m (|c|² − (a·c)²)``, is the last
    diagonal entry of M(q) at every q; a point mass on the axis makes it zero.

    Raises:
        InertialError: Naming the joint.
    """
    if joint.type == "prismatic":
        return
    axis = joint.axis
    about_axis = float(axis @ inertia @ axis) + mass * float(com @ com - (axis @ com) ** 2)
    if about_axis <= 1e-15 * mass:  # [kg m²]; zero up to rounding
        raise InertialError(
            f"the body moved by the last joint '{joint.name}' has no inertia about its axis "
            f"({about_axis:.3g} kg m²: a point mass on the axis); the mass matrix would be "
            "singular",
            source,
        )


def build_chain(tree: UrdfTree, tip: str | None = None) -> KinematicChain:
    """Extract the serial chain root → tip of ``tree``.

    Args:
        tree: A parsed URDF.
        tip: The end-effector link; default: the unique leaf.

    Returns:
        The chain, with merged body inertias.

    Raises:
        ChainError: No single root, no unique leaf and no tip, a tip that is not a link
            or not connected, or no movable joint between root and tip.
        NotPlanarError: Several leaves, no tip, and no planar chain to any of them.
        InertialError: A moving body without an inertial, with zero mass, or with an
            unphysical inertial on one of its links.
        UnsupportedJointError: A ``<mimic>`` on or tied to the chain.
    """
    root = _root(tree)
    if len(_descendants(tree, root)) != len(tree.links):
        raise ChainError("some links are not connected to the root", tree.source)
    tip_link = find_tip(tree, tip)
    path = _path_to(tree, root, tip_link)
    movable = [j for j in path if j.type in MOVABLE_TYPES]
    if not movable:
        raise ChainError(
            f"no movable joint between the root '{root}' and the tip '{tip_link}'", tree.source
        )
    if len(movable) > MAX_DOF:
        raise ChainError(
            f"the chain to '{tip_link}' has {len(movable)} movable joints; the toolkit models "
            f"at most {MAX_DOF} (Pinocchio's data for one state grows as n³)",
            tree.source,
        )
    on_path = {j.name for j in movable}
    locked = tuple(
        j.name for j in tree.joints.values() if j.type in MOVABLE_TYPES and j.name not in on_path
    )
    _check_mimic(tree, on_path)

    placements, masses, coms, inertias = [], [], [], []
    pending = np.eye(4)  # fixed transforms accumulated since the last movable joint
    for joint in path:
        pending = pending @ joint.origin
        if joint.type in MOVABLE_TYPES:
            placements.append(pending)
            pending = np.eye(4)
    tip_placement = pending

    moving_links: set[str] = set()
    for joint in movable:
        bodies = []
        stack = [(joint.child, np.eye(4))]
        while stack:
            link, pose = stack.pop()
            moving_links.add(link)
            inertial = tree.links[link].inertial
            if inertial is not None and inertial.problem is not None:
                raise InertialError(
                    f"{inertial.problem} (the link moves with joint '{joint.name}')",
                    tree.source,
                )
            if inertial is not None and inertial.mass > 0.0:
                rotation = pose[:3, :3]
                bodies.append(
                    (
                        inertial.mass,
                        pose[:3, :3] @ inertial.com + pose[:3, 3],
                        rotation @ inertial.inertia @ rotation.T,
                    )
                )
            for child in tree.child_joints(link):
                if child.name not in on_path:
                    stack.append((child.child, pose @ child.origin))
        mass, com, inertia = _merge_inertia(bodies)
        if mass <= 0.0:
            has_inertial = tree.links[joint.child].inertial is not None
            raise InertialError(
                f"link '{joint.child}' moved by joint '{joint.name}' has "
                + ("zero mass" if has_inertial else "no <inertial>")
                + "; every moving link needs a positive mass",
                tree.source,
            )
        masses.append(mass)
        coms.append(com)
        inertias.append(inertia)
    _warn_welded_inertials(tree, moving_links)
    _check_last_body_turns(movable[-1], masses[-1], coms[-1], inertias[-1], tree.source)

    return KinematicChain(
        root_link=root,
        tip_link=tip_link,
        joint_names=tuple(j.name for j in movable),
        joint_types=tuple("prismatic" if j.type == "prismatic" else "revolute" for j in movable),
        link_names=tuple(j.child for j in movable),
        placements=np.array(placements),
        axes=np.array([j.axis for j in movable]),
        lower=np.array([j.lower for j in movable]),
        upper=np.array([j.upper for j in movable]),
        masses=np.array(masses),
        coms=np.array(coms),
        inertias=np.array(inertias),
        tip_placement=tip_placement,
        locked_joints=locked,
    )
