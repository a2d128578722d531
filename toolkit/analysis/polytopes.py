r"""Velocity and force polytopes of a frame's position for box joint limits: exact vertices.

Where the joint limits are boxes, the reachable task velocities and the forces the arm can
resist are polygons in the plane [Chiacchio1997] P. Chiacchio, Y. Bouffard-Vercelli,
F. Pierrot, "Force polytope and force ellipsoid for redundant manipulators", J. Robotic
Systems 14(8), 1997:

- velocity: P_v = {J q̇ : q̇_min ≤ q̇ ≤ q̇_max}, a zonogon (Minkowski sum of the segments
  J_j [q̇_min,j, q̇_max,j]). With centre c = J (q̇_max + q̇_min)/2 and generators
  g_j = J_j (q̇_max,j − q̇_min,j)/2 turned into the upper half-plane and sorted by angle
  (parallel ones merged), its 2k vertices in counter-clockwise order are

  .. math:: v_t = c - \sum_{j \ge t} g_j + \sum_{j < t} g_j, \quad v_{k+t} = -(v_t - c) + c

- force: P_f = {f : τ_min ≤ Jᵀ f ≤ τ_max} (static balance τ = Jᵀ f), an intersection of
  2n half-planes; its vertices are the feasible intersections of two bounding lines
  (each a 2 × 2 solve), ordered by scipy's ConvexHull.

Vertices are computed each on its own (no running sums), so they carry rounding errors of
a few ε ‖J‖ ‖limits‖. Position rows only: the (x, y, φ) versions are polytopes in 3-D.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations
from typing import Literal

import numpy as np
import numpy.typing as npt

from toolkit.analysis.measures import Frame, frame_id, task_jacobian
from toolkit.errors import InputError
from toolkit.kinematics.configuration import Configuration

PolytopeKind = Literal["velocity", "force"]


@dataclass(frozen=True)
class Polytope:
    """A convex polygon (a 2-D polytope) of task quantities at one state.

    Attributes:
        kind: ``"velocity"`` [m/s] or ``"force"`` [N].
        vertices: (k, 2) counter-clockwise, no repeats (k = 1 or 2 for a degenerate one).
        origin: (2,) where the frame is [m] (where it is drawn).
        q: The configuration [rad].
        frame: The Pinocchio frame id.
        lower: (n,) the lower joint bounds (q̇_min [rad/s] or τ_min [N m]).
        upper: (n,) the upper joint bounds.
    """

    kind: PolytopeKind
    vertices: np.ndarray
    origin: np.ndarray
    q: np.ndarray
    frame: int
    lower: np.ndarray
    upper: np.ndarray

    def support(self, direction: npt.ArrayLike) -> float:
        """h(d) = max over the polygon of d·x: the support function."""
        return float(np.max(self.vertices @ np.asarray(direction, dtype=float)))


def _bounds(
    state: Configuration, upper: npt.ArrayLike, lower: npt.ArrayLike | None, what: str
) -> tuple[np.ndarray, np.ndarray]:
    n = state.model.dof
    high = np.array(upper, dtype=float).reshape(-1)
    low = -high if lower is None else np.array(lower, dtype=float).reshape(-1)
    if high.shape != (n,) or low.shape != (n,):
        raise InputError(f"{what} need {n} values each, got {high.size} and {low.size}")
    if not (np.all(np.isfinite(high)) and np.all(np.isfinite(low)) and np.all(low <= high)):
        raise InputError(
            f"{what} must be finite with lower ≤ upper: {low.tolist()}, {high.tolist()}"
        )
    return low, high


def zonogon_vertices(generators: np.ndarray, centre: np.ndarray) -> np.ndarray:
    """Vertices of {centre + Σ a_j g_j : −1 ≤ a_j ≤ 1}, counter-clockwise (module docstring).

    Args:
        generators: (k, 2) the half-segments g_j.
        centre: (2,) c.

    Returns:
        (2k', 2) with k' the number of distinct generator directions ((1, 2) for none).
    """
    scale = float(np.max(np.abs(generators), initial=0.0))
    kept = generators[np.linalg.norm(generators, axis=1) > 1e-14 * max(scale, 1e-300)]
    if kept.size == 0:
        return centre[None, :].copy()
    flip = (kept[:, 1] < 0) | ((kept[:, 1] == 0) & (kept[:, 0] < 0))
    kept = np.where(flip[:, None], -kept, kept)
    angles = np.arctan2(kept[:, 1], kept[:, 0])
    order = np.argsort(angles, kind="stable")
    kept, angles = kept[order], angles[order]
    merged: list[np.ndarray] = []
    last = None
    for g, angle in zip(kept, angles, strict=True):
        if last is not None and abs(angle - last) < 1e-12:
            merged[-1] = merged[-1] + g
        else:
            merged.append(g.copy())
        last = angle
    G = np.array(merged)
    k = len(G)
    signs = np.array(
        [[1.0 if j < t else -1.0 for j in range(k)] for t in range(k)]
        + [[-1.0 if j < t else 1.0 for j in range(k)] for t in range(k)]
    )
    return centre + signs @ G


def velocity_polytope(
    state: Configuration,
    upper: npt.ArrayLike,
    lower: npt.ArrayLike | None = None,
    frame: Frame = None,
) -> Polytope:
    """The velocity polygon {J q̇ : q̇_min ≤ q̇ ≤ q̇_max} of the frame's position.

    Args:
        state: The arm at q.
        upper: q̇_max per joint [rad/s].
        lower: q̇_min per joint [rad/s]; default −q̇_max.
        frame: A frame name or id; default the tip.

    Raises:
        InputError: Bounds of the wrong length, not finite, or lower > upper.
    """
    fid = frame_id(state, frame)
    low, high = _bounds(state, upper, lower, "joint velocity bounds")
    J = task_jacobian(state, fid)
    generators = (J * (0.5 * (high - low))).T
    vertices = zonogon_vertices(generators, J @ (0.5 * (high + low)))
    return Polytope("velocity", vertices, state.frame_position(fid), state.q.copy(), fid, low, high)


def force_polytope(
    state: Configuration,
    upper: npt.ArrayLike,
    lower: npt.ArrayLike | None = None,
    frame: Frame = None,
) -> Polytope:
    """The force polygon {f : τ_min ≤ Jᵀ f ≤ τ_max} of the frame's position.

    Args:
        state: The arm at q.
        upper: τ_max per joint [N m].
        lower: τ_min per joint [N m]; default −τ_max.
        frame: A frame name or id; default the tip.

    Raises:
        InputError: Bad bounds, or a singular J (rank < 2: the polygon is unbounded
            along the null space of Jᵀ), or bounds that admit no force (empty polygon).
    """
    from scipy.spatial import ConvexHull

    fid = frame_id(state, frame)
    low, high = _bounds(state, upper, lower, "joint torque bounds")
    J = task_jacobian(state, fid)
    sigma = np.linalg.svd(J, compute_uv=False)
    if sigma.size < 2 or not sigma[1] > 1e-12 * max(sigma[0], 1e-300):
        raise InputError(
            f"the force polygon is unbounded at q = {state.q.tolist()}: J has rank < 2"
        )
    # Half-planes a·f ≤ b: J_jᵀ f ≤ τ_max,j and −J_jᵀ f ≤ −τ_min,j.
    A = np.vstack([J.T, -J.T])
    b = np.concatenate([high, -low])
    scale = np.linalg.norm(A, axis=1) * (np.abs(b).max() + 1.0)
    points = []
    for i, j in combinations(range(len(A)), 2):
        pair = A[[i, j]]
        if abs(np.linalg.det(pair)) <= 1e-12 * np.linalg.norm(pair[0]) * np.linalg.norm(pair[1]):
            continue
        f = np.linalg.solve(pair, b[[i, j]])
        if np.all(A @ f <= b + 1e-12 * scale):
            points.append(f)
    if not points:
        raise InputError("the torque bounds admit no force (empty polygon)")
    cloud = np.array(points)
    spread = np.ptp(cloud, axis=0)
    if len(cloud) < 3 or np.min(spread) <= 1e-12 * max(np.max(spread), 1e-300):
        vertices = np.unique(np.round(cloud, 12), axis=0)
    else:
        hull = ConvexHull(cloud)
        vertices = cloud[hull.vertices]  # counter-clockwise in 2-D
    return Polytope("force", vertices, state.frame_position(fid), state.q.copy(), fid, low, high)
