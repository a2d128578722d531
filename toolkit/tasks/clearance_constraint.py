r"""Link–obstacle clearance as inequality rows: d ≥ d_s on the true whole-link distances.

For every pair of a link and an *active* obstacle closer than ``watch`` [m], with d the
signed distance of the pair and ∂d/∂q = −nᵀJ_{p₁} (see :mod:`toolkit.collision.scene`):

Velocity level, a first-order barrier: ḋ ≥ −γ(d − d_s), i.e. the row

.. math:: -\frac{\partial d}{\partial q}\,\dot q \le \gamma (d - d_s)

Acceleration level, a second-order barrier d̈ + k₁ḋ + k₂(d − d_s) ≥ 0 with
d̈ = (∂d/∂q) q̈ + κ, where κ = q̇ᵀ(∂²d/∂q²)q̇ is the part of d̈ at q̈ = 0:

.. math:: -\frac{\partial d}{\partial q}\,\ddot q \le \kappa + k_1 \dot d + k_2 (d - d_s)

κ is the true second derivative of d along the motion, from the witness point's J̇q̇ and the
geometry of the two features coal's witness points lie on. With b the point of the link's
axis nearest the obstacle (b = p₁ − r n, taken as a point fixed in the link), a_b = J̇_b q̇ its
acceleration at q̈ = 0, v_b = J_b q̇ its velocity and ω the link's angular velocity:

- link end cap against an obstacle edge (the edge normal is fixed): κ = −nᵀa_b;
- link end cap against an obstacle corner or a circle's centre P, at distance ρ = |P − b|:
  κ = −nᵀa_b + (|v_b|² − (nᵀv_b)²)/ρ (the normal turns as the cap passes the point);
- link side against a corner or circle centre P: κ = −nᵀa_b + 2σω uᵀv_b − ω²ρ, with u the
  link's unit axis and σ = nᵀR₉₀u = ±1 (the witness slides along the turning side);
- link side against an edge (parallel, where d has a kink): κ = −nᵀa_b, the one-sided value.

The test checks κ against central differences of d along q(t) = q + t q̇ + ½t² q̈.

Self pairs (when the scene avoids self-contact,
``self_contact`` of :class:`~toolkit.collision.scene.CollisionScene`): two links i < j − 1 closer
than ``watch`` and than their distance with every joint at zero get the same rows, with
∂d/∂q = nᵀ(J_{p_j} − J_{p_i}). Both links move: with b_i, b_j the axis points behind the
witness points (each fixed in its link), V = v_{b_j} − v_{b_i}, A = a_{b_j} − a_{b_i} (at
q̈ = 0) and ρ = nᵀ(b_j − b_i),

- both on end caps: κ = nᵀA + (|V|² − (nᵀV)²)/ρ;
- an end cap against the other link's side (or two parallel sides, one-sided):
  κ = nᵀA + 2ω (R₉₀n)ᵀV − ω²ρ, ω the angular velocity of the link whose side it is.

The watched pairs come from :meth:`~toolkit.kinematics.Configuration.near_distances` (the
pairs within ``watch`` only, with their witness points).
"""

from __future__ import annotations

import weakref
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from toolkit import arrays
from toolkit.errors import InputError
from toolkit.kinematics.spatial import cross
from toolkit.obstacles.shapes import Circle, Obstacle
from toolkit.potentials.clearance import keep_self_distances
from toolkit.tasks.checks import non_negative
from toolkit.watched import Watched

if TYPE_CHECKING:
    from toolkit.collision.scene import CollisionScene
    from toolkit.kinematics.configuration import Configuration

#: In-plane rotation by +90° about the normal (e1 → e2).
_R90 = np.array([[0.0, -1.0], [1.0, 0.0]])
#: A witness point closer than this to a corner is at the corner [m].
_AT_CORNER = 1e-7
#: A witness point closer than this fraction of the link to its end is on the end cap.
_AT_END = 1e-7
#: What the constants belong to, in the messages of :func:`~toolkit.tasks.checks.non_negative`.
_OWNER = "clearance constraint"


class ClearanceConstraint(Watched):
    """d ≥ d_s for every link and every active obstacle within ``watch``.

    Args:
        d_safe: d_s, the clearance to keep [m].
        gamma: γ of the velocity-level barrier [1/time unit].
        k1: k₁ of the acceleration-level barrier [1/time unit].
        k2: k₂ of the acceleration-level barrier [1/time unit²].
        watch: Pairs farther apart than this give no row [m] (must exceed d_s).
        name: Constraint name.
    """

    #: What the fused step reads (:mod:`toolkit.simulation.fused_plan`).
    _watched = frozenset({"d_safe", "gamma", "watch"})

    def __init__(
        self,
        d_safe: float = 0.01,
        gamma: float = 10.0,
        k1: float = 200.0,
        k2: float = 10000.0,
        watch: float = 0.3,
        name: str = "clearance",
    ) -> None:
        self.d_safe = non_negative(d_safe, "d_s", _OWNER)
        self.gamma = non_negative(gamma, "gamma", _OWNER, positive=True)
        self.k1 = non_negative(k1, "k1", _OWNER)
        self.k2 = non_negative(k2, "k2", _OWNER, positive=True)
        self.watch = non_negative(watch, "watch", _OWNER, positive=True)
        if self.watch <= self.d_safe:
            raise InputError(
                f"clearance constraint watch ({self.watch!r} m) must exceed d_s ({self.d_safe!r} m)"
            )
        self.name = name
        self._vertex_cache: dict[int, tuple[Obstacle, np.ndarray]] = {}
        #: Per scene (by id, the scene kept so that the id stays its own): active obstacles.
        self._active: dict[int, tuple[CollisionScene, np.ndarray]] = {}
        #: Per scene, while it lives: :meth:`_corners`.
        self._corner_cache: weakref.WeakKeyDictionary[CollisionScene, tuple[np.ndarray | None]] = (
            weakref.WeakKeyDictionary()
        )

    def _active_mask(self, scene: CollisionScene) -> np.ndarray:
        """Whether each obstacle of ``scene`` is active (one mask per scene)."""
        active = self._active.get(id(scene))
        if active is None or active[0] is not scene:
            active = self._active[id(scene)] = (
                scene,
                np.array([o.active for o in scene.obstacles], dtype=bool),
            )
        return active[1]

    def _pairs(self, state: Configuration) -> tuple[np.ndarray, np.ndarray]:
        """Indices (link, obstacle) of the watched pairs with an active obstacle."""
        return self._watched_pairs(state).pairs

    def _watched_pairs(self, state: Configuration) -> _Watched:
        """The watched pairs, obstacles then self pairs, with what their rows need.

        From :meth:`Configuration.near_distances
        <toolkit.kinematics.Configuration.near_distances>`: the pairs within ``watch`` only,
        with their witness points, as the clearance potential reads them. Obstacle pairs
        link-major.
        """
        scene = _scene(state)
        active = self._active_mask(scene)
        rest = scene.self_rest_distances
        near = state.near_distances(self.watch)
        count = len(scene.obstacles)
        keep = active[near.rows % count] if count else np.zeros(0, dtype=bool)
        links, obstacles = np.divmod(near.rows[keep], max(count, 1))
        if near.row_geometry is None:  # pragma: no cover - near() always reads them
            raise InputError("the near pairs carry no witness points")
        normals, link_points, obstacle_points = (part[keep] for part in near.row_geometry)
        d, gradient = near.row_distance[keep], near.gradient[keep]
        if scene.self_contact:
            keep_self_distances(state, near)
        mine = np.zeros(0, dtype=int)
        self_parts: tuple[np.ndarray, ...] = ()
        if near.self_rows.size and near.self_row_geometry is not None:
            acting = near.self_row_distance < np.minimum(self.watch, rest[near.self_rows])
            mine = near.self_rows[acting]
            self_parts = (
                near.self_row_distance[acting],
                near.self_gradient[acting],
                *(part[acting] for part in near.self_row_geometry),
            )
        return _Watched(
            (links, obstacles), d, gradient, normals, link_points, obstacle_points, mine, self_parts
        )

    def self_rows(self, state: Configuration) -> np.ndarray:
        """Indices of the watched self pairs (none unless the scene avoids self-contact).

        A self pair is watched closer than ``watch`` and than its distance with every joint
        at zero (:attr:`CollisionScene.self_rest_distances
        <toolkit.collision.scene.CollisionScene.self_rest_distances>`): links two apart on
        a straight chain sit at that distance, and a row for them would only load the QP.
        """
        return self._watched_pairs(state).self_rows

    def velocity_rows(self, state: Configuration, t: float) -> tuple[np.ndarray, np.ndarray]:
        """−∂d/∂q q̇ ≤ γ(d − d_s), one row per watched pair (obstacle pairs, then self pairs)."""
        watched = self._watched_pairs(state)
        d, gradient = watched.distance, watched.gradient
        if watched.self_rows.size:
            gradient = np.vstack([gradient, watched.self_parts[1]])
            d = np.concatenate([d, watched.self_parts[0]])
        return -gradient, self.gamma * (d - self.d_safe)

    def acceleration_rows(self, state: Configuration, t: float) -> tuple[np.ndarray, np.ndarray]:
        """−∂d/∂q q̈ ≤ κ + k₁ḋ + k₂(d − d_s), one row per watched pair (then self pairs)."""
        watched = self._watched_pairs(state)
        d, gradient = watched.distance, watched.gradient
        links, obstacles = watched.pairs
        kappa = self._curvatures(
            state, links, obstacles, watched.normals, watched.link_points, watched.obstacle_points
        )
        if watched.self_rows.size:
            distance, own_gradient, normals, first, second = watched.self_parts
            gradient = np.vstack([gradient, own_gradient])
            d = np.concatenate([d, distance])
            pairs = _scene(state).self_pairs[watched.self_rows]
            kappa = np.concatenate([kappa, _self_kappa(state, pairs, normals, first, second)])
        d_dot = gradient @ state.qd
        return -gradient, kappa + self.k1 * d_dot + self.k2 * (d - self.d_safe)

    def self_curvatures(self, state: Configuration, rows: np.ndarray) -> np.ndarray:
        """κ of self pairs ``rows`` [m per time unit²] (module docstring, both links moving).

        From the self pairs of :attr:`Configuration.distances` (the scene must avoid
        self-contact).

        Raises:
            InputError: Indices that are not whole numbers, or no self pairs computed.
        """
        rows = arrays.indices(rows, "rows", error=InputError)
        mine = state.distances.self_contact
        if mine is None:
            raise InputError("the scene does not avoid self-contact: no self pairs computed")
        if rows.size == 0:
            return np.zeros(0)
        return _self_kappa(
            state,
            mine.pairs[rows],
            mine.normals[rows],
            mine.first_points[rows],
            mine.second_points[rows],
        )

    def curvature(self, state: Configuration, link: int, obstacle: int) -> float:
        """κ = d̈ − (∂d/∂q)q̈ of one pair: its second derivative at q̈ = 0 [m per time unit²]."""
        return float(self.curvatures(state, np.array([link]), np.array([obstacle]))[0])

    def curvatures(
        self, state: Configuration, links: np.ndarray, obstacles: np.ndarray
    ) -> np.ndarray:
        """κ of the pairs (links[i], obstacles[i]) [m per time unit²] (module docstring).

        Raises:
            InputError: Indices that are not whole numbers, or of different lengths.
        """
        links = arrays.indices(links, "links", error=InputError)
        obstacles = arrays.indices(obstacles, "obstacles", error=InputError)
        if links.shape != obstacles.shape:
            raise InputError(
                f"links and obstacles pair up: {links.size} links, {obstacles.size} obstacles"
            )
        _scene(state)
        if links.size == 0:
            return np.zeros(0)
        distances = state.distances
        return self._curvatures(
            state,
            links,
            obstacles,
            distances.normals[links, obstacles],
            distances.link_points[links, obstacles],
            distances.obstacle_points[links, obstacles],
        )

    def _curvatures(
        self,
        state: Configuration,
        links: np.ndarray,
        obstacles: np.ndarray,
        n: np.ndarray,
        link_points: np.ndarray,
        obstacle_points: np.ndarray,
    ) -> np.ndarray:
        """κ of pairs (links[i], obstacles[i]) with normals n and witness points given."""
        scene = _scene(state)
        if links.size == 0:
            return np.zeros(0)
        motion = _LinkMotion.of_links(state, np.unique(links))
        radius = _capsules(scene).radius[links]
        b = link_points - radius[:, None] * n
        start, end = motion.start[links], motion.end[links]
        omega = motion.omega[links]
        points, is_point = self._obstacle_points(scene, obstacles, obstacle_points)
        offset = b - motion.origin[links]
        v_b = motion.velocity[links] + omega[:, None] * (offset @ _R90.T)
        # Planar links: the angular acceleration at q̈ = 0 is zero (J_ω is constant).
        a_b = motion.acceleration[links] - (omega**2)[:, None] * offset
        kappa = -np.einsum("pi,pi->p", n, a_b)
        rho = np.einsum("pi,pi->p", points - b, n)
        cap = _on_cap(start, end, b)
        v_n = np.einsum("pi,pi->p", n, v_b)
        tangential = np.einsum("pi,pi->p", v_b, v_b) - v_n**2
        axis = end - start
        length = np.linalg.norm(axis, axis=1)
        u = axis / np.where(length > 0.0, length, 1.0)[:, None]
        sigma = np.einsum("pi,pi->p", n, u @ _R90.T)
        safe_rho = np.where(is_point, rho, 1.0)
        cap_term = tangential / safe_rho
        side_term = 2.0 * sigma * omega * np.einsum("pi,pi->p", u, v_b) - omega**2 * rho
        return kappa + np.where(is_point, np.where(cap, cap_term, side_term), 0.0)

    def _obstacle_points(
        self, scene: CollisionScene, obstacles: np.ndarray, witnesses: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Each pair's obstacle point feature (a corner, a circle's centre), and if it has one."""
        corners = self._corners(scene)
        if corners is not None:  # every obstacle a polygon with as many corners: all at once
            vertices = corners[obstacles]  # (pairs, V, 2)
            gaps = np.linalg.norm(witnesses[:, None, :] - vertices, axis=2)
            nearest = np.argmin(gaps, axis=1)
            pairs = np.arange(obstacles.size)
            return vertices[pairs, nearest], gaps[pairs, nearest] < _AT_CORNER
        points = np.zeros_like(witnesses)
        is_point = np.zeros(obstacles.size, dtype=bool)
        for k in np.unique(obstacles):
            rows = np.flatnonzero(obstacles == k)
            shape = scene.obstacles[int(k)]
            if isinstance(shape, Circle):
                points[rows] = shape.center
                is_point[rows] = True
                continue
            vertices = self._vertices(shape)
            gaps = np.linalg.norm(witnesses[rows, None, :] - vertices[None, :, :], axis=2)
            nearest = np.argmin(gaps, axis=1)
            at_corner = gaps[np.arange(rows.size), nearest] < _AT_CORNER
            points[rows] = vertices[nearest]
            is_point[rows] = at_corner
        return points, is_point

    def _corners(self, scene: CollisionScene) -> np.ndarray | None:
        """(O, V, 2) every obstacle's corners, or None (a circle, or polygons of other sizes)."""
        known = self._corner_cache.get(scene)
        if known is None:
            shapes = scene.obstacles
            if any(isinstance(shape, Circle) for shape in shapes):
                known = (None,)
            else:
                vertices = [self._vertices(shape) for shape in shapes]
                same = len({v.shape for v in vertices}) == 1
                known = (np.array(vertices) if same and vertices else None,)
            self._corner_cache[scene] = known
        return known[0]

    def _vertices(self, shape: Obstacle) -> np.ndarray:
        key = id(shape)
        if key not in self._vertex_cache:
            self._vertex_cache[key] = (shape, np.asarray(shape.vertices(), dtype=float))
        return self._vertex_cache[key][1]

    def features(self, state: Configuration, link: int, obstacle: int) -> tuple[str, str]:
        """Which features the witness points lie on: ("cap" | "side", "edge" | "point")."""
        scene = _scene(state)
        motion = _LinkMotion.of_links(state, np.array([link]))
        distances = state.distances
        n = distances.normals[link, obstacle]
        b = distances.link_points[link, obstacle] - scene.capsules[link].radius * n
        _, is_point = self._obstacle_points(
            scene, np.array([obstacle]), distances.obstacle_points[link, obstacle][None, :]
        )
        cap = _on_cap(motion.start[[link]], motion.end[[link]], b[None, :])
        return ("cap" if cap[0] else "side", "point" if is_point[0] else "edge")


class _Watched(NamedTuple):
    """The watched pairs of one state (:meth:`ClearanceConstraint._watched_pairs`).

    ``pairs`` (links, obstacles), their d, ∂d/∂q, normals and witness points (plane); the
    watched self pairs' indices and (d, ∂d/∂q, normals, points on i, points on j).
    """

    pairs: tuple[np.ndarray, np.ndarray]
    distance: np.ndarray
    gradient: np.ndarray
    normals: np.ndarray
    link_points: np.ndarray
    obstacle_points: np.ndarray
    self_rows: np.ndarray
    self_parts: tuple[np.ndarray, ...]


def _self_kappa(
    state: Configuration,
    pairs: np.ndarray,
    n: np.ndarray,
    first_points: np.ndarray,
    second_points: np.ndarray,
) -> np.ndarray:
    """κ = d̈ − (∂d/∂q)q̈ at q̈ = 0 of self pairs (i, j) (module docstring) [m per time unit²].

    With b_i, b_j the axis points behind the witness points (fixed in their links), V and A
    the difference of their velocities and accelerations (j's less i's) and ρ = nᵀ(b_j − b_i):
    both on end caps, κ = nᵀA + (|V|² − (nᵀV)²)/ρ; an end against the other link's side (or
    two parallel sides, one-sided), κ = nᵀA + 2ω (R₉₀n)ᵀV − ω²ρ with ω that of the link
    whose side it is (the normal turns with it).
    """
    scene = _scene(state)
    i, j = pairs[:, 0], pairs[:, 1]
    motion = _LinkMotion.of_links(state, np.unique(np.concatenate([i, j])))
    radius = _capsules(scene).radius
    b_i = first_points - radius[i][:, None] * n
    b_j = second_points + radius[j][:, None] * n
    v_i, a_i = motion.point_motion(i, b_i)
    v_j, a_j = motion.point_motion(j, b_j)
    rho = np.einsum("pi,pi->p", b_j - b_i, n)
    V, A = v_j - v_i, a_j - a_i
    v_n = np.einsum("pi,pi->p", n, V)
    ends = (np.einsum("pi,pi->p", V, V) - v_n**2) / np.where(rho > 0.0, rho, 1.0)
    cap_i = _on_cap(motion.start[i], motion.end[i], b_i)
    cap_j = _on_cap(motion.start[j], motion.end[j], b_j)
    # The side's link: j's unless only j's point is on an end cap.
    omega = np.where(~cap_i & cap_j, motion.omega[i], motion.omega[j])
    side = -(omega**2) * rho + 2.0 * omega * np.einsum("pi,pi->p", n @ _R90.T, V)
    return np.einsum("pi,pi->p", n, A) + np.where(cap_i & cap_j, ends, side)


def _scene(state: Configuration) -> CollisionScene:
    if state.scene is None:
        raise InputError("the clearance constraint needs a configuration with a scene")
    return state.scene


class _Capsules(NamedTuple):
    """The scene's capsules as arrays, indexed by link (they never change)."""

    joint: np.ndarray  # (L,) Pinocchio joint of each capsule
    radius: np.ndarray  # (L,) [m]
    start: np.ndarray  # (L, 3) segment start in the joint frame [m]
    end: np.ndarray  # (L, 3) segment end in the joint frame [m]


#: Per scene, kept only while the scene lives.
_CAPSULES: weakref.WeakKeyDictionary[CollisionScene, _Capsules] = weakref.WeakKeyDictionary()


def _capsules(scene: CollisionScene) -> _Capsules:
    """:class:`_Capsules` of ``scene``, made once per scene."""
    known = _CAPSULES.get(scene)
    if known is None:
        capsules = scene.capsules
        known = _CAPSULES[scene] = _Capsules(
            np.array([c.joint_id for c in capsules], dtype=int),
            np.array([c.radius for c in capsules], dtype=float),
            np.array([c.start for c in capsules], dtype=float).reshape(-1, 3),
            np.array([c.end for c in capsules], dtype=float).reshape(-1, 3),
        )
    return known


def _on_cap(start: np.ndarray, end: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Whether each axis point b[i] is at an end of its segment (start[i], end[i])."""
    axis = end - start
    length2 = np.einsum("pi,pi->p", axis, axis)
    along = np.einsum("pi,pi->p", b - start, axis) / np.where(length2 > 0.0, length2, 1.0)
    return (length2 == 0.0) | (along <= _AT_END) | (along >= 1.0 - _AT_END)


class _LinkMotion(NamedTuple):
    """Every link's segment and motion at one state, plane coordinates, indexed by link."""

    start: np.ndarray  # (L, 2) segment start [m]
    end: np.ndarray  # (L, 2) segment end [m]
    origin: np.ndarray  # (L, 2) the link frame's origin o [m]
    velocity: np.ndarray  # (L, 2) J_o q̇ [m per time unit]
    acceleration: np.ndarray  # (L, 2) J̇_o q̇ [m per time unit²]
    omega: np.ndarray  # (L,) angular velocity about the normal [rad per time unit]

    def point_motion(self, links: np.ndarray, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(velocity, acceleration at q̈ = 0) of points fixed in ``links`` at ``points``.

        v = v_o + ω R₉₀(p − o), a = a_o − ω²(p − o): planar links, whose angular
        acceleration at q̈ = 0 is zero (J_ω is constant).
        """
        offset = points - self.origin[links]
        omega = self.omega[links]
        velocity = self.velocity[links] + omega[:, None] * (offset @ _R90.T)
        acceleration = self.acceleration[links] - (omega**2)[:, None] * offset
        return velocity, acceleration

    @classmethod
    def of_links(cls, state: Configuration, links: np.ndarray) -> _LinkMotion:
        """The motion of ``links`` (indices into the scene's capsules); other rows are zero.

        Read from Pinocchio's forward kinematics at (q, q̇, q̈ = 0): each joint's placement,
        spatial velocity v and acceleration a (local frame); the origin's classical
        acceleration is R(a_lin + ω × v_lin).
        """
        scene, model, data = _scene(state), state.model, state.data
        count = len(scene.capsules)
        capsules = _capsules(scene)
        joints = capsules.joint[links].tolist()
        placements, velocities = data.oMi, data.v
        accelerations = data.a
        poses = [placements[j] for j in joints]
        twists = [velocities[j] for j in joints]
        rotation = np.array([pose.rotation for pose in poses])
        translation = np.array([pose.translation for pose in poses])
        linear = np.array([twist.linear for twist in twists])
        angular = np.array([twist.angular for twist in twists])
        accel = np.array([accelerations[j].linear for j in joints])
        segment_start = capsules.start[links]
        segment_end = capsules.end[links]
        basis, normal = model.plane.basis, model.plane.normal

        def world(local: np.ndarray) -> np.ndarray:
            return np.einsum("lij,lj->li", rotation, local)

        zeros = [np.zeros((count, 2)) for _ in range(5)]
        motion = cls(zeros[0], zeros[1], zeros[2], zeros[3], zeros[4], np.zeros(count))
        motion.start[links] = (world(segment_start) + translation) @ basis
        motion.end[links] = (world(segment_end) + translation) @ basis
        motion.origin[links] = translation @ basis
        motion.velocity[links] = world(linear) @ basis
        motion.acceleration[links] = world(accel + cross(angular, linear)) @ basis
        motion.omega[links] = world(angular) @ normal
        return motion
