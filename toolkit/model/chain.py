"""The serial chain from a URDF's root to its tip, as plain numpy data.

The chain keeps only the movable joints between the root and the tip. Fixed joints are
folded into the placement of the next movable joint; every link rigidly attached to a
moving link (through fixed joints, or through joints off the chain, which are locked at
zero) is merged into that link's body, as Pinocchio does.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from toolkit.errors import ChainError, InertialError
from toolkit.model.urdf_tree import MOVABLE_TYPES, UrdfJoint, UrdfTree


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


def find_tip(tree: UrdfTree, tip: str | None) -> str:
    """Return the tip link: ``tip`` when given, else the unique leaf.

    Raises:
        ChainError: The named tip is not a link, or there is no unique leaf.
    """
    if tip is not None:
        if tip not in tree.links:
            raise ChainError(
                f"tip '{tip}' is not a link; links: {', '.join(sorted(tree.links))}", tree.source
            )
        return tip
    parents = {j.parent for j in tree.joints.values()}
    leaves = [name for name in tree.links if name not in parents]
    if len(leaves) != 1:
        raise ChainError(
            f"{len(leaves)} leaf links ({', '.join(sorted(leaves))}) and no tip named; "
            "name the end effector with tip=",
            tree.source,
        )
    return leaves[0]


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
        InertialError: A moving body without an inertial or with zero mass.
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
    on_path = {j.name for j in movable}
    locked = tuple(
        j.name for j in tree.joints.values() if j.type in MOVABLE_TYPES and j.name not in on_path
    )

    placements, masses, coms, inertias = [], [], [], []
    pending = np.eye(4)  # fixed transforms accumulated since the last movable joint
    for joint in path:
        pending = pending @ joint.origin
        if joint.type in MOVABLE_TYPES:
            placements.append(pending)
            pending = np.eye(4)
    tip_placement = pending

    for joint in movable:
        bodies = []
        stack = [(joint.child, np.eye(4))]
        while stack:
            link, pose = stack.pop()
            inertial = tree.links[link].inertial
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
