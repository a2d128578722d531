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

from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from toolkit.errors import InputError
from toolkit.obstacles.shapes import Circle, Obstacle

if TYPE_CHECKING:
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

    def _pairs(self, state: Configuration) -> tuple[np.ndarray, np.ndarray]:
        """Indices (link, obstacle) of the watched pairs with an active obstacle."""
        scene = state.scene
        if scene is None:
            raise InputError("the clearance constraint needs a configuration with a scene")
        distances = state.distances
        active = np.array([o.active for o in scene.obstacles], dtype=bool)
        mask = (distances.distance < self.watch) & active[None, :]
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
        motion: dict[int, _LinkMotion] = {}
        kappa = np.array(
            [
                self.curvature(state, int(i), int(k), motion)
                for i, k in zip(links, obstacles, strict=True)
            ]
        )
        return -gradient, kappa + self.k1 * d_dot + self.k2 * (d - self.d_safe)

    def curvature(
        self,
        state: Configuration,
        link: int,
        obstacle: int,
        motion: dict[int, _LinkMotion] | None = None,
    ) -> float:
        """κ = d̈ − (∂d/∂q)q̈ of one pair: its second derivative at q̈ = 0 [m per time unit²].

        ``motion`` caches each link's motion between the pairs of one state.
        """
        scene = state.scene
        if scene is None:
            raise InputError("the clearance constraint needs a configuration with a scene")
        motion = {} if motion is None else motion
        if link not in motion:
            motion[link] = _LinkMotion.of(state, link)
        start, end, origin, velocity, acceleration, omega = motion[link]
        distances = state.distances
        capsule = scene.capsules[link]
        shape = scene.obstacles[obstacle]
        n = distances.normals[link, obstacle]
        p1 = distances.link_points[link, obstacle]
        p2 = distances.obstacle_points[link, obstacle]
        b = p1 - capsule.radius * n
        offset = b - origin
        v_b = velocity + omega * (_R90 @ offset)
        # Planar links: the angular acceleration at q̈ = 0 is zero (J_ω is constant).
        a_b = acceleration - omega**2 * offset
        kappa = -float(n @ a_b)
        point = _obstacle_point(shape, p2)
        if point is None:
            return kappa  # an edge with a fixed normal
        rho = float((point - b) @ n)
        if _on_cap(start, end, b):
            tangential = v_b - float(n @ v_b) * n
            return kappa + float(tangential @ tangential) / rho
        axis = end - start
        u = axis / float(np.linalg.norm(axis))
        sigma = float(n @ (_R90 @ u))
        return kappa + 2.0 * sigma * omega * float(u @ v_b) - omega**2 * rho

    def features(self, state: Configuration, link: int, obstacle: int) -> tuple[str, str]:
        """Which features the witness points lie on: ("cap" | "side", "edge" | "point")."""
        scene = state.scene
        if scene is None:
            raise InputError("the clearance constraint needs a configuration with a scene")
        motion = _LinkMotion.of(state, link)
        distances = state.distances
        n = distances.normals[link, obstacle]
        b = distances.link_points[link, obstacle] - scene.capsules[link].radius * n
        point = _obstacle_point(
            scene.obstacles[obstacle], distances.obstacle_points[link, obstacle]
        )
        return (
            "cap" if _on_cap(motion.start, motion.end, b) else "side",
            "edge" if point is None else "point",
        )


def _on_cap(start: np.ndarray, end: np.ndarray, b: np.ndarray) -> bool:
    """Whether the axis point b is at an end of the segment (start, end)."""
    axis = end - start
    length = float(np.linalg.norm(axis))
    if length == 0.0:
        return True
    along = float((b - start) @ axis) / length**2
    return along <= _AT_END or along >= 1.0 - _AT_END


class _LinkMotion(NamedTuple):
    """A link's segment and motion at one state, plane coordinates."""

    start: np.ndarray  # segment start [m]
    end: np.ndarray  # segment end [m]
    origin: np.ndarray  # the link frame's origin o [m]
    velocity: np.ndarray  # J_o q̇ [m per time unit]
    acceleration: np.ndarray  # J̇_o q̇ [m per time unit²]
    omega: float  # angular velocity about the normal [rad per time unit]

    @classmethod
    def of(cls, state: Configuration, link: int) -> _LinkMotion:
        """The motion of ``link`` (an index into the scene's capsules)."""
        scene, model = state.scene, state.model
        if scene is None:
            raise InputError("the clearance constraint needs a configuration with a scene")
        capsule = scene.capsules[link]
        frame = model.link_frame_ids[capsule.joint_id - 1]
        pose = state.data.oMi[capsule.joint_id]  # the capsule's segment is in its joint's frame
        J = state.point_jacobian(frame, orientation=True)
        return cls(
            model.plane.to_plane(pose.rotation @ capsule.start + pose.translation),
            model.plane.to_plane(pose.rotation @ capsule.end + pose.translation),
            state.frame_position(frame),
            J[:2] @ state.qd,
            state.point_jdot_qdot(frame),
            float(J[2] @ state.qd),
        )


def _obstacle_point(shape: Obstacle, witness: np.ndarray) -> np.ndarray | None:
    """The obstacle's point feature at ``witness`` (a corner or a circle's centre), or None."""
    if isinstance(shape, Circle):
        return np.asarray(shape.center, dtype=float)
    vertices = shape.vertices()
    gaps = np.linalg.norm(vertices - witness, axis=1)
    nearest = int(np.argmin(gaps))
    return vertices[nearest] if gaps[nearest] < _AT_CORNER else None
