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
"""

from __future__ import annotations

import weakref
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from toolkit import compiled
from toolkit.errors import InputError
from toolkit.kinematics.spatial import cross
from toolkit.obstacles.shapes import Circle, Obstacle

if TYPE_CHECKING:
    from toolkit.collision.scene import CollisionScene
    from toolkit.kinematics.configuration import Configuration

#: In-plane rotation by +90° about the normal (e1 → e2).
_R90 = np.array([[0.0, -1.0], [1.0, 0.0]])
#: A witness point closer than this to a corner is at the corner [m].
_AT_CORNER = 1e-7
#: A witness point closer than this fraction of the link to its end is on the end cap.
_AT_END = 1e-7


def _check(value: float, what: str, positive: bool = False) -> float:
    value = float(value)
    if not np.isfinite(value) or value < 0.0 or (positive and value == 0.0):
        bound = "> 0" if positive else ">= 0"
        raise InputError(f"clearance constraint {what} must be finite and {bound}, got {value!r}")
    return value


class ClearanceConstraint:
    """d ≥ d_s for every link and every active obstacle within ``watch``.

    Args:
        d_safe: d_s, the clearance to keep [m].
        gamma: γ of the velocity-level barrier [1/time unit].
        k1: k₁ of the acceleration-level barrier [1/time unit].
        k2: k₂ of the acceleration-level barrier [1/time unit²].
        watch: Pairs farther apart than this give no row [m] (must exceed d_s).
        name: Constraint name.
    """

    def __init__(
        self,
        d_safe: float = 0.01,
        gamma: float = 10.0,
        k1: float = 200.0,
        k2: float = 10000.0,
        watch: float = 0.3,
        name: str = "clearance",
    ) -> None:
        self.d_safe = _check(d_safe, "d_s")
        self.gamma = _check(gamma, "gamma", positive=True)
        self.k1 = _check(k1, "k1")
        self.k2 = _check(k2, "k2", positive=True)
        self.watch = _check(watch, "watch", positive=True)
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

    def _pairs(self, state: Configuration) -> tuple[np.ndarray, np.ndarray]:
        """Indices (link, obstacle) of the watched pairs with an active obstacle."""
        scene = state.scene
        if scene is None:
            raise InputError("the clearance constraint needs a configuration with a scene")
        distances = state.distances
        active = self._active.get(id(scene))
        if active is None or active[0] is not scene:
            active = self._active[id(scene)] = (
                scene,
                np.array([o.active for o in scene.obstacles], dtype=bool),
            )
        mask = (distances.distance < self.watch) & active[1][None, :]
        links, obstacles = np.nonzero(mask)
        return links, obstacles

    def velocity_rows(self, state: Configuration, t: float) -> tuple[np.ndarray, np.ndarray]:
        """−∂d/∂q q̇ ≤ γ(d − d_s), one row per watched pair."""
        links, obstacles = self._pairs(state)
        distances = state.distances
        gradient = distances.gradient[links, obstacles]
        d = distances.distance[links, obstacles]
        return -gradient, self.gamma * (d - self.d_safe)

    def acceleration_rows(self, state: Configuration, t: float) -> tuple[np.ndarray, np.ndarray]:
        """−∂d/∂q q̈ ≤ κ + k₁ḋ + k₂(d − d_s), one row per watched pair."""
        links, obstacles = self._pairs(state)
        distances = state.distances
        gradient = distances.gradient[links, obstacles]
        d = distances.distance[links, obstacles]
        d_dot = gradient @ state.qd
        kappa = self.curvatures(state, links, obstacles)
        return -gradient, kappa + self.k1 * d_dot + self.k2 * (d - self.d_safe)

    def curvature(self, state: Configuration, link: int, obstacle: int) -> float:
        """κ = d̈ − (∂d/∂q)q̈ of one pair: its second derivative at q̈ = 0 [m per time unit²]."""
        return float(self.curvatures(state, np.array([link]), np.array([obstacle]))[0])

    def curvatures(
        self, state: Configuration, links: np.ndarray, obstacles: np.ndarray
    ) -> np.ndarray:
        """κ of the pairs (links[i], obstacles[i]) [m per time unit²] (module docstring)."""
        scene = _scene(state)
        if links.size == 0:
            return np.zeros(0)
        motion = _LinkMotion.of_links(state, np.unique(links))
        distances = state.distances
        n = distances.normals[links, obstacles]
        radius = _capsules(scene).radius[links]
        b = distances.link_points[links, obstacles] - radius[:, None] * n
        start, end = motion.start[links], motion.end[links]
        omega = motion.omega[links]
        points, is_point = self._obstacle_points(
            scene, obstacles, distances.obstacle_points[links, obstacles]
        )
        kernels = compiled.kernels()
        if kernels is not None:
            return kernels.clearance_curvatures(
                n,
                b,
                start,
                end,
                motion.origin[links],
                motion.velocity[links],
                motion.acceleration[links],
                omega,
                points,
                is_point,
                _AT_END,
            )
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
