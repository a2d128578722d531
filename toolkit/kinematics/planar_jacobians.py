r"""Planar Jacobians from the world joint Jacobian: of many points at once, and ∂J/∂q.

Each function reads the (6, n) world joint Jacobian (v_j, ω_j) of Pinocchio's ``data.J``
(linear rows first): in a planar chain every ω_j is w_j n (w_j = n·ω_j: ±1 for a revolute
joint, 0 for a prismatic one), so in plane coordinates B^T(ω_j × p) = w_j (−p₂, p₁).
:class:`~toolkit.kinematics.Configuration` caches their results per state.
"""

from __future__ import annotations

import numpy as np

from toolkit.kinematics.spatial import cross
from toolkit.model.plane import Plane

#: (p₂, p₁) * _TURN = (−p₂, p₁): the in-plane quarter turn of a reversed point.
_TURN = np.array([-1.0, 1.0])


def points_jacobians(
    world_jacobian: np.ndarray, plane: Plane, points: np.ndarray, moves: np.ndarray
) -> np.ndarray:
    r"""(P, 2, n) Jacobians of world points (P, 3) in plane coordinates [m/rad].

    .. math:: J_{p}[:, j] = B^T (v_j + \omega_j \times p)

    Args:
        world_jacobian: (6, n) the world joint Jacobian (v_j, ω_j).
        plane: The arm's plane (basis B, normal n).
        points: (P, 3) the points in world coordinates [m].
        moves: (P, 1, n) ``moves[i, 0, j]``: whether joint j moves point i (comes before
            the Pinocchio joint the point rides on).

    Returns:
        A new (P, 2, n) array.
    """
    J = world_jacobian
    v = plane.to_plane(J[:3])
    w = plane.normal @ J[3:]
    p = points @ plane.basis
    perpendicular = p[:, ::-1] * _TURN  # (−p₂, p₁)
    jacobians = v[None, :, :] + perpendicular[:, :, None] * w[None, None, :]
    jacobians *= moves
    return jacobians


def joint_senses_origins(world_jacobian: np.ndarray, plane: Plane) -> tuple[np.ndarray, np.ndarray]:
    """(s, o): each joint's sense s_j = ±1 about the normal, and its origin o_j [m].

    A revolute joint has ω_j = s_j n and v_j = o_j × ω_j, so o_j = ω_j × v_j in the plane.

    Args:
        world_jacobian: (6, n) the world joint Jacobian (v_j, ω_j).
        plane: The arm's plane.

    Returns:
        (n,) and (n, 2) in plane coordinates.
    """
    J = world_jacobian
    senses = np.sign(plane.normal @ J[3:])
    origins = plane.to_plane(cross(J[3:].T, J[:3].T).T).T
    return senses, origins


def point_jacobian_derivative(
    world_jacobian: np.ndarray,
    plane: Plane,
    point: np.ndarray,
    body: int,
    revolute: np.ndarray,
    senses_origins: tuple[np.ndarray, np.ndarray],
) -> np.ndarray:
    r"""∂J/∂q of a point of a planar chain, analytic: [:, j, k] = ∂J_j/∂q_k.

    With R the in-plane rotation by +90°, s_j = ±1 the sense of revolute axis j about
    the normal, o_j joint j's origin, a_j prismatic axis j (in the plane) and p the
    point, for joints j, k that move the point (columns of other joints are zero):

    .. math::
        \partial J_j/\partial q_k = \begin{cases}
          -s_j s_k (p - o_{\max(j,k)}) & j, k \text{ revolute} \\
          s_{\min} R\, a_{\max} & \text{one revolute (the lower index), one prismatic} \\
          0 & \text{otherwise}
        \end{cases}

    Args:
        world_jacobian: (6, n) the world joint Jacobian (v_j, ω_j).
        plane: The arm's plane.
        point: (2,) the point p in plane coordinates [m].
        body: Index of the Pinocchio joint the point rides on (joints j < body move it).
        revolute: (n,) whether each joint is revolute.
        senses_origins: (s, o) of :func:`joint_senses_origins`.

    Returns:
        (2, n, n) [m/rad²], symmetric in its last two indices.
    """
    n = revolute.size
    # A prismatic joint has ω_j = 0 and v_j its axis.
    Jv = world_jacobian[:3]
    senses, origins = senses_origins
    turned = (plane.to_plane(Jv).T @ np.array([[0.0, 1.0], [-1.0, 0.0]])).reshape(n, 2)
    index = np.arange(n)
    high = np.maximum.outer(index, index)
    low = np.minimum.outer(index, index)
    both = revolute[low] & revolute[high] & (high < body)
    mixed = revolute[low] & ~revolute[high] & (high < body)
    sense_product = (senses[:, None] * senses[None, :])[:, :, None]
    value = np.where(
        both[:, :, None],
        -sense_product * (point - origins[high]),
        np.where(mixed[:, :, None], senses[low][:, :, None] * turned[high], 0.0),
    )
    return np.ascontiguousarray(value.transpose(2, 0, 1))
