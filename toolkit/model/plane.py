"""The plane of motion of a planar chain and the right-handed in-plane basis.

Revolute joints rotate about the plane normal n, so the direction of n in the root
frame does not change with q: checking the axes at q = 0 checks them for every q.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from toolkit.errors import NotPlanarError
from toolkit.model.chain import PARALLEL_TOLERANCE, KinematicChain, format_vector

__all__ = ["PARALLEL_TOLERANCE", "Plane", "find_plane", "in_plane_basis", "rail_normal"]


@dataclass(frozen=True)
class Plane:
    """The plane of motion, in the root (world) frame.

    Task coordinates of a point p are ``basis.T @ p`` (metres along e1 and e2), and an
    orientation angle is measured about ``normal`` from e1 towards e2.

    Attributes:
        normal: Unit normal n (the direction of the first revolute axis).
        basis: (3, 2) columns e1, e2 with e1 × e2 = n.
    """

    normal: np.ndarray
    basis: np.ndarray

    def to_plane(self, vectors: np.ndarray) -> np.ndarray:
        """Project world vectors (3, ...) onto in-plane coordinates (2, ...)."""
        return self.basis.T @ vectors

    def to_world(self, coordinates: np.ndarray) -> np.ndarray:
        """Embed in-plane coordinates (2, ...) as world vectors (3, ...)."""
        return self.basis @ coordinates


def in_plane_basis(normal: np.ndarray) -> np.ndarray:
    """A right-handed basis (e1, e2) of the plane with unit ``normal``.

    e1 is the world axis (x, then y, then z on ties) with the largest projection onto
    the plane, projected and normalised; e2 = n × e1. For n = z this is (x, y); for a
    chain rotating about x it is (y, z).
    """
    n = normal / np.linalg.norm(normal)
    projections = np.eye(3) - np.outer(n, n)
    norms = np.linalg.norm(projections, axis=0)
    best = int(np.argmax(np.round(norms, 12)))
    e1 = projections[:, best] / norms[best]
    e2 = np.cross(n, e1)
    return np.column_stack([e1, e2])


def rail_normal(axis: np.ndarray) -> np.ndarray:
    """The plane normal chosen for a chain whose joints all slide along one ``axis``.

    Such a chain (a cart on a rail) moves along a line, which lies in many planes: the
    normal is the world axis z, then y, then x, most nearly perpendicular to ``axis``,
    made perpendicular to it. A rail along x or y moves in the x-y plane (normal z).
    """
    a = axis / np.linalg.norm(axis)
    world = np.eye(3)[[2, 1, 0]]
    best = world[int(np.argmin(np.round(np.abs(world @ a), 12)))]
    normal = best - float(best @ a) * a
    return normal / np.linalg.norm(normal)


def _parallel(a: np.ndarray, b: np.ndarray) -> bool:
    return float(np.linalg.norm(np.cross(a, b))) < PARALLEL_TOLERANCE


def find_plane(chain: KinematicChain, source: str = "<string>") -> Plane:
    """Find the plane of motion of ``chain``.

    Raises:
        NotPlanarError: Revolute axes that are not parallel, or a prismatic axis that is
            not in the plane. Prismatic joints alone that all slide along one line lie in
            the plane of :func:`rail_normal`.
    """
    frames = chain.joint_frames_at_zero()
    axes = [frames[i][:3, :3] @ chain.axes[i] for i in range(chain.dof)]
    revolute = [i for i, kind in enumerate(chain.joint_types) if kind == "revolute"]
    prismatic = [i for i, kind in enumerate(chain.joint_types) if kind == "prismatic"]
    if revolute:
        normal = axes[revolute[0]]
        for i in revolute[1:]:
            if not _parallel(normal, axes[i]):
                raise NotPlanarError(
                    f"joint '{chain.joint_names[i]}' axis {format_vector(axes[i])} "
                    f"(root frame) is not parallel to the plane normal "
                    f"{format_vector(normal)} set by joint "
                    f"'{chain.joint_names[revolute[0]]}'",
                    source,
                )
    else:
        spanning = [
            (i, k)
            for i in prismatic
            for k in prismatic
            if k > i and not _parallel(axes[i], axes[k])
        ]
        if spanning:
            i, k = spanning[0]
            normal = np.cross(axes[i], axes[k])
            normal /= np.linalg.norm(normal)
        else:
            normal = rail_normal(axes[prismatic[0]])
    for i in prismatic:
        if abs(float(normal @ axes[i])) > PARALLEL_TOLERANCE:
            raise NotPlanarError(
                f"prismatic joint '{chain.joint_names[i]}' axis "
                f"{format_vector(axes[i])} (root frame) is not in the plane with "
                f"normal {format_vector(normal)}",
                source,
            )
    return Plane(normal=normal, basis=in_plane_basis(normal))
