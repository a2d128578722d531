r"""numba kernels of the control step (compiled once, cached on disk).

Each kernel computes what a numpy reference elsewhere in the package computes, with the
same formulas in loops instead of temporary arrays; the references are named in each
docstring and the tests hold every kernel to its reference to 1e-10
(``tests/test_compiled.py``). A kernel never raises: where the reference would take another
branch (a near-singular matrix, a non-finite entry, a state outside a domain) it returns a
status or a flag, and the caller runs the reference, which raises what it raises.

Planar conventions (:mod:`toolkit.kinematics.planar_jacobians`): ``v`` (2, n) and ``w``
(n,) are the in-plane linear and normal angular parts of the world joint Jacobian, so the
Jacobian of a plane point p has columns v_j + w_j (−p₂, p₁) for the joints that move it.
"""

from __future__ import annotations

import math

import numba
import numpy as np

#: Kernel options: compiled on first call and cached next to this file (or in numba's
#: user cache when the package folder is read-only); no fast-math, so every operation is
#: the IEEE one of the numpy reference, only summed in another order.
_jit = numba.njit(cache=True, nogil=True, fastmath=False)

#: :func:`two_level_exact` statuses.
SOLVED = 0
#: The first level is not a well-conditioned 2×n matrix: the reference takes the SVD route.
NOT_CLOSED_FORM = 1
#: An entry is not finite: the reference raises.
NOT_FINITE = 2
#: The first level is damped (λ² > 0): the reference inverts the projected identity by SVD.
DAMPED = 3


@_jit
def plane_motion(world_jacobian: np.ndarray, basis: np.ndarray, normal: np.ndarray):
    """(v, w): Bᵀ J_v (2, n) and n·J_ω (n,) of the (6, n) world joint Jacobian."""
    n = world_jacobian.shape[1]
    v = np.empty((2, n))
    w = np.empty(n)
    for j in range(n):
        for row in range(2):
            v[row, j] = (
                basis[0, row] * world_jacobian[0, j]
                + basis[1, row] * world_jacobian[1, j]
                + basis[2, row] * world_jacobian[2, j]
            )
        w[j] = (
            normal[0] * world_jacobian[3, j]
            + normal[1] * world_jacobian[4, j]
            + normal[2] * world_jacobian[5, j]
        )
    return v, w


@_jit
def revolute_midpoints(v: np.ndarray, w: np.ndarray, tip: np.ndarray) -> np.ndarray:
    """(n, 2) link midpoints ½(o_j + o_{j+1}) of an all-revolute chain, o_n the tip [m].

    o_j = w_j (−v₂, v₁) is joint j's origin (ω_j × v_j with v_j = o_j × ω_j, w_j = ±1): the
    in-plane part of :func:`~toolkit.kinematics.planar_jacobians.joint_senses_origins`.
    """
    n = w.size
    out = np.empty((n, 2))
    for j in range(n):
        x0 = -w[j] * v[1, j]
        y0 = w[j] * v[0, j]
        if j + 1 < n:
            x1 = -w[j + 1] * v[1, j + 1]
            y1 = w[j + 1] * v[0, j + 1]
        else:
            x1 = tip[0]
            y1 = tip[1]
        out[j, 0] = 0.5 * (x0 + x1)
        out[j, 1] = 0.5 * (y0 + y1)
    return out


@_jit
def points_jacobians(v: np.ndarray, w: np.ndarray, points: np.ndarray, parents: np.ndarray):
    """(P, 2, n) Jacobians of plane points, zero beyond each point's joint.

    Reference: :func:`~toolkit.kinematics.planar_jacobians.points_jacobians` (column j of
    point i is v_j + w_j (−p₂, p₁) for j < ``parents[i]``).
    """
    count, n = points.shape[0], w.size
    out = np.zeros((count, 2, n))
    for i in range(count):
        px, py = points[i, 0], points[i, 1]
        for j in range(min(parents[i], n)):
            out[i, 0, j] = v[0, j] - py * w[j]
            out[i, 1, j] = v[1, j] + px * w[j]
    return out


@_jit
def point_jacobian(v: np.ndarray, w: np.ndarray, point: np.ndarray) -> np.ndarray:
    """(2, n) the Jacobian of a plane point moved by every joint (the tip) [m/rad]."""
    n = w.size
    out = np.empty((2, n))
    for j in range(n):
        out[0, j] = v[0, j] - point[1] * w[j]
        out[1, j] = v[1, j] + point[0] * w[j]
    return out


@_jit
def thesis_contours(
    points: np.ndarray,
    rectangle_centers: np.ndarray,
    rotations: np.ndarray,
    inverse_half: np.ndarray,
    rectangle_columns: np.ndarray,
    circle_centers: np.ndarray,
    inverse_r2: np.ndarray,
    circle_columns: np.ndarray,
    obstacles: int,
):
    """C_o (P, O) and ∂C_o/∂p (P, O, 2) of eq. (5.15) at every point and obstacle [1/m].

    Reference: ``ThesisObstaclePotential._evaluate``. ``rotations`` holds each rectangle's
    (r₀₀, r₀₁, r₁₀, r₁₁).
    """
    count = points.shape[0]
    value = np.empty((count, obstacles))
    gradient = np.empty((count, obstacles, 2))
    for i in range(count):
        for r in range(rectangle_columns.size):
            col = rectangle_columns[r]
            x = points[i, 0] - rectangle_centers[r, 0]
            y = points[i, 1] - rectangle_centers[r, 1]
            r00, r01, r10, r11 = rotations[r, 0], rotations[r, 1], rotations[r, 2], rotations[r, 3]
            hx, hy = inverse_half[r, 0], inverse_half[r, 1]
            sx = (x * r00 + y * r10) * hx
            sy = (x * r01 + y * r11) * hy
            sx2, sy2 = sx * sx, sy * sy
            sx4, sy4 = sx2 * sx2, sy2 * sy2
            value[i, col] = sx4 * sx4 + sy4 * sy4
            lx = 8.0 * sx4 * sx2 * sx * hx
            ly = 8.0 * sy4 * sy2 * sy * hy
            gradient[i, col, 0] = r00 * lx + r01 * ly
            gradient[i, col, 1] = r10 * lx + r11 * ly
        for c in range(circle_columns.size):
            col = circle_columns[c]
            ox = points[i, 0] - circle_centers[c, 0]
            oy = points[i, 1] - circle_centers[c, 1]
            rho2 = (ox * ox + oy * oy) * inverse_r2[c]
            rho4 = rho2 * rho2
            value[i, col] = rho4 * rho4
            scale = 8.0 * rho4 * rho2 * inverse_r2[c]
            gradient[i, col, 0] = scale * ox
            gradient[i, col, 1] = scale * oy
    return value, gradient


@_jit
def thesis_gradient(
    values: np.ndarray,
    gradients: np.ndarray,
    gain: float,
    v: np.ndarray,
    w: np.ndarray,
    points: np.ndarray,
    parents: np.ndarray,
) -> np.ndarray:
    """∂P_o/∂θ = −k_o Σ (C_o − 1)⁻² ∇C_oᵀ J_{p_i} (5.12) [J/rad], from the contours.

    Reference: ``ThesisObstaclePotential.gradient`` (the einsum over the midpoint
    Jacobians, here never formed).
    """
    count, obstacles = values.shape
    n = w.size
    out = np.zeros(n)
    for i in range(count):
        fx = 0.0
        fy = 0.0
        for o in range(obstacles):
            gap = values[i, o] - 1.0
            weight = gain / (gap * gap)
            fx += weight * gradients[i, o, 0]
            fy += weight * gradients[i, o, 1]
        # J_p columns: (v₀ − p_y w, v₁ + p_x w)
        px, py = points[i, 0], points[i, 1]
        for j in range(min(parents[i], n)):
            out[j] -= fx * (v[0, j] - py * w[j]) + fy * (v[1, j] + px * w[j])
    return out


@_jit
def distance_gradients(
    points: np.ndarray,
    normals: np.ndarray,
    world_jacobian: np.ndarray,
    rows: np.ndarray,
    links: np.ndarray,
    moves: np.ndarray,
) -> np.ndarray:
    r"""(k, n) ∂d/∂q = −nᵀ J_{p₁} of pairs ``rows`` (world witness points and normals).

    Row r: −(n·v_j + (p₁ × n)·ω_j) for the joints j that move link ``links[r]``
    (``moves[link, j]``), zero for the others. Reference: ``CollisionScene.compute``.
    """
    count = rows.size
    n = world_jacobian.shape[1]
    out = np.zeros((count, n))
    for r in range(count):
        k = rows[r]
        px, py, pz = points[k, 0], points[k, 1], points[k, 2]
        nx, ny, nz = normals[k, 0], normals[k, 1], normals[k, 2]
        mx = py * nz - pz * ny
        my = pz * nx - px * nz
        mz = px * ny - py * nx
        link = links[r]
        for j in range(n):
            if moves[link, j]:
                out[r, j] = -(
                    nx * world_jacobian[0, j]
                    + ny * world_jacobian[1, j]
                    + nz * world_jacobian[2, j]
                    + mx * world_jacobian[3, j]
                    + my * world_jacobian[4, j]
                    + mz * world_jacobian[5, j]
                )
    return out


@_jit
def two_level_exact(
    J: np.ndarray,
    b1: np.ndarray,
    b2: np.ndarray,
    rcond: float,
    epsilon: float,
    max_damping: float,
    closed_form_condition: float,
):
    r"""A 2×n task over J₂ = I, the exact recursion (4.17)–(4.18) in one call.

    .. math:: x_1 = J^{\#} b_1, \quad N = I - J^{\#} J, \quad x = x_1 + N (b_2 - x_1)

    with J^# the closed-form 2×n (damped) pseudoinverse of
    :class:`~toolkit.solver.pseudoinverse.PseudoInverse` (``epsilon < 0``) or
    :class:`~toolkit.solver.pseudoinverse.DampedPseudoInverse`. Reference:
    :meth:`~toolkit.solver.PrioritySolver.solve` (its closed-form and identity-level paths).

    Returns:
        (status, x, J^#, σ₁, σ₂, N, rank of N); status :data:`SOLVED` or the reason the
        reference must solve it (:data:`NOT_CLOSED_FORM`, :data:`NOT_FINITE`, :data:`DAMPED`).
    """
    n = J.shape[1]
    x = np.zeros(n)
    inverse = np.zeros((n, 2))
    projector = np.zeros((n, n))
    total = 0.0
    for j in range(n):
        total += J[0, j] + J[1, j]
    for row in range(2):
        total += b1[row]
    for j in range(n):
        total += b2[j]
    if not math.isfinite(total):
        return NOT_FINITE, x, inverse, 0.0, 0.0, projector, 0
    a = 0.0
    b = 0.0
    c = 0.0
    for j in range(n):
        a += J[0, j] * J[0, j]
        b += J[0, j] * J[1, j]
        c += J[1, j] * J[1, j]
    half_trace = 0.5 * (a + c)
    spread = math.hypot(0.5 * (a - c), b)
    largest = half_trace + spread
    if n < 2 or not (math.isfinite(largest) and largest > 0.0):
        return NOT_CLOSED_FORM, x, inverse, 0.0, 0.0, projector, 0
    smallest = (a * c - b * b) / largest
    if not smallest > largest / closed_form_condition**2:
        return NOT_CLOSED_FORM, x, inverse, 0.0, 0.0, projector, 0
    s1 = math.sqrt(largest)
    s2 = math.sqrt(smallest)
    if not s2 > rcond * s1:
        return NOT_CLOSED_FORM, x, inverse, 0.0, 0.0, projector, 0
    if epsilon >= 0.0 and s2 < epsilon:
        lam2 = (1.0 - (s2 / epsilon) ** 2) * max_damping**2
        if lam2 > 0.0:
            return DAMPED, x, inverse, s1, s2, projector, 0
    det = a * c - b * b
    g00, g01, g11 = c / det, -b / det, a / det
    for j in range(n):
        inverse[j, 0] = J[0, j] * g00 + J[1, j] * g01
        inverse[j, 1] = J[0, j] * g01 + J[1, j] * g11
    x1 = np.empty(n)
    for j in range(n):
        x1[j] = inverse[j, 0] * b1[0] + inverse[j, 1] * b1[1]
    largest_entry = 0.0
    trace = 0.0
    for i in range(n):
        for j in range(n):
            value = (1.0 if i == j else 0.0) - (inverse[i, 0] * J[0, j] + inverse[i, 1] * J[1, j])
            projector[i, j] = value
            if abs(value) > largest_entry:
                largest_entry = abs(value)
        trace += projector[i, i]
    if largest_entry < 1e-10:  # no null space left: what remains is round-off
        for i in range(n):
            for j in range(n):
                projector[i, j] = 0.0
        trace = 0.0
    for i in range(n):
        step = 0.0
        for j in range(n):
            step += projector[i, j] * (b2[j] - x1[j])
        x[i] = x1[i] + step
    finite = 0.0
    for i in range(n):
        finite += x[i]
    if not math.isfinite(finite):
        return NOT_FINITE, x, inverse, s1, s2, projector, 0
    return SOLVED, x, inverse, s1, s2, projector, round(trace)


@_jit
def pair_checks(
    distance: np.ndarray, normals: np.ndarray, plane_normal: np.ndarray, implausible: float
):
    """(plausible, out-of-plane row, its component) of coal's answers.

    Plausible: every d of ``distance`` (all pairs) finite with |d| < ``implausible``, and
    every row of ``normals`` (the pairs whose normals were read) a unit vector to 1e-6.
    The out-of-plane row is the one whose normal has the largest component along
    ``plane_normal`` (the first on ties; −1 without rows). Reference: the checks of
    ``CollisionScene.signed_distances``.
    """
    plausible = True
    for k in range(distance.size):
        d = distance[k]
        if not (math.isfinite(d) and abs(d) < implausible):
            plausible = False
    worst = -1
    largest = 0.0
    for k in range(normals.shape[0]):
        nx, ny, nz = normals[k, 0], normals[k, 1], normals[k, 2]
        if not abs(math.sqrt(nx * nx + ny * ny + nz * nz) - 1.0) < 1e-6:
            plausible = False
        out = abs(nx * plane_normal[0] + ny * plane_normal[1] + nz * plane_normal[2])
        if worst < 0 or out > largest:
            largest = out
            worst = k
    return plausible, worst, largest
