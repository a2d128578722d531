r"""True signed distances between every link and every obstacle, and between links, with coal.

A :class:`CollisionScene` holds a Pinocchio geometry model of the link capsules and the
obstacle prisms with one collision pair per (link, obstacle), and a second one of the
capsules alone with one pair per self pair: two links i < j with j − i ≥ 2 (adjacent links
share a joint) whose capsules can touch (their spans along the plane normal, constant at
every q, come within the sum of their radii) and are apart with every joint at zero.
:meth:`CollisionScene.compute` evaluates every pair once for a
:class:`~toolkit.kinematics.Configuration` and returns
:class:`~toolkit.collision.records.LinkObstacleDistances`.

Gradient. coal returns witness points p₁ (on the link) and p₂ (on the obstacle) and the
unit normal n from the link towards the obstacle, with p₂ − p₁ = d n, d < 0 when they
overlap (the penetration depth). Since the obstacle is fixed and the witness points slide
on the surfaces only to second order,

.. math:: \frac{\partial d}{\partial q} = -n^T J_{p_1}(q)

with J_{p₁} the Jacobian of the link point at p₁. This holds for separated and for
overlapping pairs. Where d is not differentiable — a link face-parallel to an obstacle face,
where the nearest points form a segment and d, the minimum over the link's points, has a
kink in q — the gradient is the one of the witness point coal picks on that segment: a
convex combination of the one-sided derivatives, so it lies between them (a subgradient
of the kink). At d = 0 exactly (touching) n is coal's choice of contact normal.

Self pairs. Both links move: with p_i on link i, p_j on link j and n from i to j,

.. math:: \frac{\partial d}{\partial q} = n^T \big(J_{p_j}(q) - J_{p_i}(q)\big)

(the joints before link i move both points alike, n·(ω × (p_j − p_i)) = 0, so only the
joints from i to j contribute).

Deep overlaps. Every answer of coal is checked (finite, bounded, a unit normal in the
plane). A pair that fails — coal's EPA giving up on a deep penetration, or two crossing
capsules (a link through a disc's centre, or through another link) resolved along the plane
normal — is found again in closed form in the plane (:mod:`toolkit.collision.planar_distance`):
a deep overlap is a negative distance like any other, never a refusal. A self pair of
capsules at different heights along the normal is a true 3-D distance, and its normal may
leave the plane.

Broad phase. With a ``cutoff``, only the pairs whose boxes are within it are given to
coal (:mod:`toolkit.collision.broad_phase`: a uniform grid of the obstacles, the links
against each other), the others get a lower bound.

One query. :meth:`~CollisionScene.signed_distances`, :meth:`~CollisionScene.near`,
:meth:`~CollisionScene.compute`, :meth:`~CollisionScene.self_signed_distances` and
:meth:`~CollisionScene.self_compute` are views of one private query, ``_query``: they
choose the pairs (obstacle, self), the rows (the pairs with d below ``within``; every pair
for all but :meth:`~CollisionScene.near`) and whether witness points and gradients are
formed, and check nothing themselves. The query checks, once and in this order:

1. ``model_data`` is Pinocchio data of the scene's model (as many joints), else
   :class:`~toolkit.errors.InputError`; ``within`` a number (:mod:`toolkit.arrays`) above
   zero (``inf``: every pair), ``every`` True or False, else
   :class:`~toolkit.errors.InputError`; ``q`` (:meth:`~CollisionScene.compute`) one number
   per joint (:func:`toolkit.arrays.vector`), else
   :class:`~toolkit.errors.ConfigurationError`;
2. the link placements, after ``updateGeometryPlacements``: every capsule's segment ends
   finite (:func:`toolkit.arrays.floats`), else :class:`~toolkit.errors.ConfigurationError`
   (forward kinematics of a configuration that is not finite), before coal runs;
3. coal's answers, after the broad phase and ``computeDistances``: every d finite and
   bounded; the normal unit and in the plane for every row (every touching or overlapping
   pair is one, whatever ``within``); for the self pairs of one plane, also not crossing.
   An answer that fails is found again in closed form; where even that is not finite,
   :class:`DistanceError`. A computed pair that is not a row keeps coal's d once it is
   finite and bounded (a separated pair: GJK's normal is not read).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Sequence
from operator import attrgetter, itemgetter
from typing import NamedTuple

import coal
import numpy as np
import pinocchio as pin

from toolkit import arrays
from toolkit.collision.broad_phase import Boxes, ObstacleGrid, self_pair_rows
from toolkit.collision.link_capsules import DEFAULT_LINK_RADIUS, LinkCapsule, link_capsules
from toolkit.collision.link_segments import SegmentReader
from toolkit.collision.planar_distance import (
    PlanarDistance,
    capsule_distance,
    capsule_pair_distance,
)
from toolkit.collision.records import LinkObstacleDistances, NearPairs, SelfDistances
from toolkit.errors import ConfigurationError, InputError, ToolkitError
from toolkit.model.planar_model import PlanarModel
from toolkit.obstacles.shapes import Circle, Obstacle
from toolkit.watched import Watched

__all__ = [
    "EPA_TOLERANCE",
    "GJK_TOLERANCE",
    "MAX_OBSTACLES",
    "CollisionScene",
    "DistanceError",
    "LinkObstacleDistances",
    "NearPairs",
    "SelfDistances",
]

#: Convergence tolerance of coal's GJK (separated pairs) [m].
GJK_TOLERANCE = 1e-12
#: Convergence tolerance of coal's EPA (overlapping pairs) [m].
EPA_TOLERANCE = 1e-8
#: A distance this large [m] is coal signalling a failure (it returns −DBL_MAX): no pair is
#: that far apart (obstacles lie within ±1e6 m, a chain has at most 1000 links of 1e6 m).
_IMPLAUSIBLE = 1e12
#: Largest out-of-plane component of a normal that is still in the plane.
_IN_PLANE = 1e-3
#: Most obstacles in one scene. Every step computes links × obstacles distances (about
#: 0.1 ms each, :data:`~toolkit.scenarios.budget.SECONDS_PER_PAIR`); the shipped scenarios
#: use at most 3, the tests a few dozen.
MAX_OBSTACLES = 1000
#: Capsules whose spans along the plane normal differ by less than this are coplanar [m].
_COPLANAR = 1e-9
#: The broad phase's boxes are padded by this fraction of the chain's size (the segments
#: read for it agree with coal's placements to rounding).
_PAD = 1e-9

LOGGER = logging.getLogger(__name__)

#: ``q`` of :meth:`CollisionScene._query` when the caller has none.
_NOT_GIVEN = object()

_DISTANCE = attrgetter("min_distance")
_NORMAL = attrgetter("normal")


def _gather(items: Sequence[coal.DistanceResult], indices: np.ndarray) -> list[coal.DistanceResult]:
    """``[items[k] for k in indices]``, gathered in C (``operator.itemgetter``)."""
    count = indices.size
    if count == 0:
        return []
    if count == 1:
        return [items[int(indices[0])]]
    return list(itemgetter(*indices.tolist())(items))


def _chosen(results: list[coal.DistanceResult], position: np.ndarray) -> list[coal.DistanceResult]:
    """``results`` at ``position`` (ascending, distinct): the list itself where that is all."""
    return results if position.size == len(results) else _gather(results, position)


def _settle_box_support() -> None:
    """Set coal's box support to the true box for the whole process, once, at import.

    coal's support function of a Box scales the negative half-sides by a factor kept in a
    function-local ``static``, set by the first call in the process: 1 + 1e-10 when that
    call's direction has an exact zero component, 1 otherwise. Without this, distances to a
    rectangle would move by up to 1e-10 × its size with whichever query of the process came
    first (a barrier's 1/d² amplifies that). A separated query (GJK) and an overlapping one
    (EPA), from directions with no zero component, set it to 1 before any scene exists. The
    first measures it: a corner at (−1, −1, −1) and a vertex at (−2, −2, −2) are √3 apart.
    """
    request = coal.DistanceRequest()
    request.enable_signed_distance = True
    request.gjk_initial_guess = coal.GJKInitialGuess.CachedGuess
    request.cached_gjk_guess = np.array([0.6, 0.7, 0.8])
    box, identity = coal.Box(2.0, 2.0, 2.0), coal.Transform3s()
    cloud = coal.StdVec_Vec3s()
    for vertex in ([-2.0, -2.0, -2.0], [-3.0, -2.2, -2.4], [-2.3, -3.0, -2.2], [-2.2, -2.4, -3.0]):
        cloud.append(np.array(vertex))
    separated = coal.DistanceResult()
    coal.distance(
        box, identity, coal.Convex.convexHull(cloud, False, None), identity, request, separated
    )
    tilted = pin.SE3(pin.exp3(np.array([0.3, 0.5, 0.7])), np.array([0.1, 0.5, 0.2]))
    overlapping = coal.DistanceResult()
    coal.distance(
        box, identity, coal.Capsule(0.1, 1.0), coal.Transform3s(tilted), request, overlapping
    )
    if abs(separated.min_distance - math.sqrt(3.0)) > 1e-12:
        LOGGER.warning(
            "coal's box support was set by a query made before toolkit.collision was imported: "
            "distances to rectangles carry a relative error of 1e-10 (import the toolkit first)"
        )


_settle_box_support()


class DistanceError(ToolkitError):
    """A pair whose distance neither coal nor the planar closed form could find."""


class _PairAnswer(NamedTuple):
    """One pair's answer in world coordinates, as coal gives it (p₂ − p₁ = d n)."""

    distance: float
    normal: np.ndarray
    link_point: np.ndarray
    obstacle_point: np.ndarray


class _Computed(NamedTuple):
    """The pairs of one family (obstacle or self) that coal computed in one sweep.

    ``rows`` are their indices, ascending (flat link-major obstacle-pair indices, or self-pair
    indices); ``results`` their coal results, in that order; ``distance`` their d as coal
    gives it [m]; ``every`` whether they are every pair of the family.
    """

    rows: np.ndarray
    results: list[coal.DistanceResult]
    distance: np.ndarray
    every: bool


def _computed(rows: np.ndarray, results: list[coal.DistanceResult], every: bool) -> _Computed:
    """The :class:`_Computed` of pairs ``rows`` and their coal ``results``: d read once."""
    distance = np.fromiter(map(_DISTANCE, results), float, len(results))
    return _Computed(rows, results, distance, every)


class _Sweep(NamedTuple):
    """One query's broad and narrow phase: what coal computed, and how to bound the rest.

    ``a``, ``b``: (L, 2) the ends of the capsules' segments in the plane [m].
    """

    obstacles: _Computed
    self_pairs: _Computed
    a: np.ndarray
    b: np.ndarray

    @property
    def centers(self) -> np.ndarray:
        """(L, 2) the capsules' centres in the plane [m]."""
        return 0.5 * (self.a + self.b)


def _bounded(distance: np.ndarray) -> np.ndarray:
    """Whether each d is finite and bounded (< 1e12 m: coal signals a failure with −DBL_MAX)."""
    return np.isfinite(distance) & (np.abs(distance) < _IMPLAUSIBLE)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(k, 3) the row-wise cross products a × b: ``np.cross``'s numbers, without its overhead."""
    a0, a1, a2 = a[:, 0], a[:, 1], a[:, 2]
    b0, b1, b2 = b[:, 0], b[:, 1], b[:, 2]
    product = np.empty(np.broadcast_shapes(a.shape, b.shape))
    product[:, 0] = a1 * b2 - a2 * b1
    product[:, 1] = a2 * b0 - a0 * b2
    product[:, 2] = a0 * b1 - a1 * b0
    return product


def _plausible(distance: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """Whether each answer is plausible: d finite and bounded, the (k, 3) normal unit."""
    norm = np.sqrt(np.einsum("pk,pk->p", normal, normal))
    return _bounded(distance) & (np.abs(norm - 1.0) < 1e-6)


#: Every pair's d of one family: the array, or a function that forms it when read.
_Dense = np.ndarray | Callable[[], np.ndarray]
#: (normals, first, second witness points) of some pairs, each (k, 3) world.
_Geometry = tuple[np.ndarray, np.ndarray, np.ndarray]


def _formed(dense: _Dense) -> np.ndarray:
    """Every pair's d, formed where it is a function."""
    return dense() if callable(dense) else dense


def _reshaped(dense: Callable[[], np.ndarray], shape: tuple[int, int]) -> Callable[[], np.ndarray]:
    """A function that forms every pair's d as an array of ``shape``."""
    return lambda: dense().reshape(shape)


class _Part(NamedTuple):
    """One family of pairs (obstacle or self) of one query: every d, and the rows read.

    ``rows`` are the pairs with d below the query's reach, ascending (flat link-major
    obstacle-pair indices, or self-pair indices); ``distance`` their d. ``normals``,
    ``first`` (the witness point on the link, on link i), ``second`` (on the obstacle, on
    link j), all (k, 3) world, and ``gradient`` (k, n) are ``None`` where the query read d
    only. ``skipped``: the rows the broad phase gave a lower bound (zero gradient).
    """

    dense: _Dense
    rows: np.ndarray
    distance: np.ndarray
    normals: np.ndarray | None
    first: np.ndarray | None
    second: np.ndarray | None
    gradient: np.ndarray | None
    skipped: np.ndarray


class _Answer(NamedTuple):
    """What the one query returns: the obstacle pairs and the self pairs."""

    obstacles: _Part
    self_pairs: _Part


class _Family(NamedTuple):
    """What one family of pairs (obstacle or self) does its own way in the shared course.

    :meth:`CollisionScene._part` runs the same course for both; these say how.

    Attributes:
        failed: (checked rows, their coal d [m], (k, 3) normals) → the positions of the
            answers to find again in closed form.
        resolve: A pair (its row) found in closed form.
        gaps: Every pair's bounding-circle gap of a sweep [m] (a lower bound of d).
        far_geometry: (sweep, skipped rows, their d [m]) → their (normals, first, second
            witness points), (k, 3) world.
        gradients: (model data, rows, skipped, normals, first, second points) → (k, n)
            ∂d/∂q of the rows, zero where skipped.
    """

    failed: Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]
    resolve: Callable[[int], _PairAnswer]
    gaps: Callable[[_Sweep], np.ndarray]
    far_geometry: Callable[[_Sweep, np.ndarray, np.ndarray], _Geometry]
    gradients: Callable[
        [pin.Data, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray], np.ndarray
    ]


class CollisionScene(Watched):
    """The link capsules and obstacle prisms of one arm, ready for distance queries.

    With a ``cutoff``, a broad phase skips the pairs whose bounding boxes (and, for an
    obstacle, whose bounding circle about the link's segment) are more than ``cutoff`` apart
    (:mod:`~toolkit.collision.broad_phase`): such a pair gets a lower bound of its distance
    as its distance — the gap of the bounding circles (a capsule's centre and half-length
    plus radius; an obstacle's centre and farthest vertex), or just above the cutoff where
    that gap is smaller — the normal between the centres and a zero gradient. Whatever reads
    only pairs closer than the cutoff (a clearance potential of influence d₀ ≤ cutoff,
    clearance rows watched within it, the collision check) sees the exact distances; the
    cost then grows with the near pairs, not with all of them.

    Self pairs are always known to the scene (:attr:`self_pairs`,
    :meth:`self_signed_distances`, :meth:`self_compute`); with ``self_contact`` they are
    also computed with the obstacle pairs by :meth:`near` and :meth:`compute` (in their own
    geometry model, :attr:`self_geometry_model`: one more ``computeDistances``), for
    whatever avoids them (the clearance potential and constraint).

    Args:
        model: The arm.
        obstacles: Obstacles in plane coordinates; names must be unique.
        link_radius: Radius of capsules built for links without cylinder geometry [m].
        cutoff: Broad-phase distance [m]; ``None`` computes every pair exactly.
        self_contact: Whether :meth:`near` and :meth:`compute` include the self pairs.
    """

    _watched = frozenset({"cutoff", "self_contact"})  # obstacles: fixed when it is made

    def __init__(
        self,
        model: PlanarModel,
        obstacles: Sequence[Obstacle],
        link_radius: float = DEFAULT_LINK_RADIUS,
        cutoff: float | None = None,
        self_contact: bool = False,
    ) -> None:
        if len(obstacles) > MAX_OBSTACLES:
            raise InputError(
                f"{len(obstacles)} obstacles; a scene holds at most {MAX_OBSTACLES} (every "
                "step computes the distance of every link to every obstacle)"
            )
        names = [o.name for o in obstacles]
        if len(set(names)) != len(names):
            raise InputError(f"obstacle names must be unique, got {names}")
        if cutoff is not None and not (math.isfinite(cutoff) and cutoff > 0.0):
            raise InputError(f"the broad-phase cutoff must be positive [m], got {cutoff!r}")
        if not isinstance(self_contact, bool):
            raise InputError(f"self_contact must be True or False, got {self_contact!r}")
        self.cutoff = cutoff
        self.self_contact = self_contact
        self.model = model
        self.obstacles = tuple(obstacles)
        self.capsules: tuple[LinkCapsule, ...] = link_capsules(model, link_radius)
        self.geometry_model = pin.GeometryModel()
        plane = model.plane
        link_ids = []

        def capsule_object(capsule: LinkCapsule) -> pin.GeometryObject:
            return pin.GeometryObject(
                f"{capsule.link}_capsule",
                capsule.joint_id,
                model.link_frame_ids[capsule.joint_id - 1],
                capsule.placement(),
                capsule.coal_shape(),
            )

        for capsule in self.capsules:
            link_ids.append(self.geometry_model.addGeometryObject(capsule_object(capsule)))
        frame_axes = np.column_stack([plane.basis, plane.normal])
        # Joint origins offset along the normal keep their offsets at every q (the joints
        # turn about it and slide in the plane): the prisms are centred on them and span them.
        frames = model.chain.joint_frames_at_zero()
        tip = (frames[-1] @ model.chain.tip_placement)[:3, 3]
        origins = [*(frame[:3, 3] for frame in frames), tip]
        heights = [float(point @ plane.normal) for point in origins]
        low, high = min(heights), max(heights)
        obstacle_ids = []
        for obstacle in self.obstacles:
            shape, center, angle = obstacle.coal_shape(span=high - low)
            c, s = np.cos(angle), np.sin(angle)
            rotation = frame_axes @ np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
            offset = 0.5 * (low + high) * plane.normal
            placement = pin.SE3(rotation, plane.to_world(center) + offset)
            obstacle_ids.append(
                self.geometry_model.addGeometryObject(
                    pin.GeometryObject(f"obstacle_{obstacle.name}", 0, 0, placement, shape)
                )
            )
        self._pairs = []
        for i in link_ids:
            for k in obstacle_ids:
                self.geometry_model.addCollisionPair(pin.CollisionPair(i, k))
                self._pairs.append((i, k))
        self._link_geometry_ids = tuple(link_ids)
        n_links, n_obstacles = len(self.capsules), len(self.obstacles)
        #: The link capsules alone, with one collision pair per self pair (their own model,
        #: so that :attr:`geometry_model` keeps the link–obstacle pairs only).
        self.self_geometry_model = pin.GeometryModel()
        for capsule in self.capsules:
            self.self_geometry_model.addGeometryObject(capsule_object(capsule))
        self._setup_self_pairs()
        #: (first, second) geometry ids of every obstacle pair, as arrays.
        pair_ids = np.array(self._pairs, dtype=int).reshape(-1, 2)
        self._pair_ids = (pair_ids[:, 0], pair_ids[:, 1])
        #: Bounding radii of the capsules and obstacles [m] (the broad phase's far bound).
        self._link_bounds = np.array([0.5 * c.length + c.radius for c in self.capsules])
        self._link_radii = np.array([c.radius for c in self.capsules])
        centers, bounds, lows, highs = [], [], [], []
        for obstacle in self.obstacles:
            if isinstance(obstacle, Circle):
                center, bound = np.asarray(obstacle.center, float), float(obstacle.radius)
                lows.append(center - bound)
                highs.append(center + bound)
            else:
                vertices = obstacle.vertices()
                center = np.mean(vertices, axis=0)
                bound = float(np.max(np.linalg.norm(vertices - center, axis=1)))
                lows.append(vertices.min(axis=0))
                highs.append(vertices.max(axis=0))
            centers.append(center)
            bounds.append(bound)
        self._obstacle_centers = np.array(centers).reshape(-1, 2)
        self._obstacle_bounds = np.array(bounds)
        self._obstacle_boxes = Boxes(
            np.array(lows, dtype=float).reshape(-1, 2), np.array(highs, dtype=float).reshape(-1, 2)
        )
        #: The obstacles' grid, made on the first query with a cutoff.
        self._grid: ObstacleGrid | None = None
        self._segments = SegmentReader(model, self.capsules, link_ids, self.geometry_model)
        self._pad = _PAD * self._segments.scale
        #: Every capsule's centre height along the plane normal [m] (constant at every q).
        self._heights = self._capsule_heights()
        #: Per geometry data object (by id, kept so that the id stays its own): its result
        #: objects and which pairs are active in it.
        self._data_state: dict[
            int, tuple[pin.GeometryData, list[coal.DistanceResult], np.ndarray]
        ] = {}
        self.geometry_data = self.make_geometry_data()
        #: Geometry data of the self pairs (made on first use).
        self._self_data: pin.GeometryData | None = None
        #: What the obstacle pairs and the self pairs do their own way in :meth:`_part`.
        self._obstacle_family = _Family(
            self._failed_pairs,
            self._resolve,
            self._obstacle_gaps,
            self._far_obstacle_geometry,
            self._pair_gradients,
        )
        self._self_family = _Family(
            self._failed_self,
            self._resolve_self,
            self._self_gaps,
            self._far_self_geometry,
            self._self_gradients,
        )
        self._keep_self_pairs()
        self._link_names = tuple(c.link for c in self.capsules)
        self._obstacle_names = tuple(o.name for o in self.obstacles)
        #: [link, j]: whether joint j moves the link (it comes before the link's joint).
        self._moves = np.arange(model.dof)[None, :] < np.array(
            [c.joint_id for c in self.capsules], dtype=int
        ).reshape(-1, 1)
        #: The link of every flat pair index (link-major).
        self._pair_links = np.repeat(np.arange(n_links), n_obstacles)
        #: The last sweep's counts of pairs given to coal (obstacle pairs, self pairs).
        self.last_pairs: tuple[int, int] = (0, 0)

    # --- construction -------------------------------------------------------------

    def _setup_self_pairs(self) -> None:
        """Candidate self pairs: i < j − 1 whose spans along the normal come within r_i + r_j.

        Added to :attr:`self_geometry_model`; :meth:`_keep_self_pairs` then drops those
        already touching with every joint at zero.
        """
        normal = self.model.plane.normal
        frames = self.model.chain.joint_frames_at_zero()
        spans = []
        for capsule in self.capsules:
            ends = np.array([capsule.start, capsule.end])
            # Heights along the normal at q = 0 (the joint frames at zero), constant at any q.
            frame = frames[capsule.joint_id - 1]
            h = (ends @ frame[:3, :3].T + frame[:3, 3]) @ normal
            spans.append((float(h.min()), float(h.max())))
        pairs, coplanar = [], []
        for i in range(len(self.capsules)):
            for j in range(i + 2, len(self.capsules)):
                gap = max(spans[j][0] - spans[i][1], spans[i][0] - spans[j][1], 0.0)
                if gap >= self.capsules[i].radius + self.capsules[j].radius:
                    continue  # one passes over the other at every q: they never touch
                pairs.append((i, j))
                coplanar.append(
                    abs(spans[i][0] - spans[j][0]) <= _COPLANAR
                    and abs(spans[i][1] - spans[j][1]) <= _COPLANAR
                    and spans[i][1] - spans[i][0] <= _COPLANAR
                )
        for i, j in pairs:
            self.self_geometry_model.addCollisionPair(pin.CollisionPair(i, j))
        #: (P, 2) the self pairs' links (i, j), i-major; their pairs in the self geometry
        #: model; whether both capsules lie in one plane; their distance with every joint at 0.
        self._self_pairs = np.array(pairs, dtype=np.int64).reshape(-1, 2)
        self._self_model = np.arange(len(pairs), dtype=np.int64)
        self._self_coplanar = np.array(coplanar, dtype=bool)
        self._self_rest = np.full(len(pairs), np.inf)

    def _keep_self_pairs(self) -> None:
        """Measure the candidate self pairs with every joint at zero; keep those apart there.

        Two links that already touch at q = 0 (capsules thick against the link between them)
        are treated as adjacent ones are: they are not a self pair.
        """
        if not len(self._self_pairs):
            return
        model = self.model.model
        data = model.createData()
        q = np.zeros(model.nq)
        pin.forwardKinematics(model, data, q)
        pin.computeJointJacobians(model, data, q)
        rest = self.self_signed_distances(data, every=True)
        keep = rest > 0.0
        dropped = int((~keep).sum())
        if dropped:
            LOGGER.info("%d link pairs touch with every joint at zero: not self pairs", dropped)
        self._self_pairs = self._self_pairs[keep]
        self._self_model = self._self_model[keep]
        self._self_coplanar = self._self_coplanar[keep]
        self._self_rest = rest[keep]

    def _capsule_heights(self) -> np.ndarray:
        """The capsules' centre heights along the plane normal [m]."""
        normal = self.model.plane.normal
        frames = self.model.chain.joint_frames_at_zero()
        heights = []
        for capsule in self.capsules:
            frame = frames[capsule.joint_id - 1]
            center = 0.5 * (capsule.start + capsule.end)
            heights.append(float((frame[:3, :3] @ center + frame[:3, 3]) @ normal))
        return np.array(heights)

    def obstacle_pair_bounds(self) -> tuple[tuple[int, int, float, float, float, float], ...]:
        """The link–obstacle collision pairs of the active obstacles, link-major, with bounds.

        Per pair: its index in :attr:`geometry_model`'s collision pairs, the Pinocchio joint
        that carries the link, the link capsule's bounding radius [m] (about its centre),
        and the obstacle's bounding centre (x, y) and radius [m] (the broad phase's far
        bounds; the fused step skips a pair whose bounds are d₀ apart).
        """
        obstacles = len(self.obstacles)
        rows = []
        for link, capsule in enumerate(self.capsules):
            for k, obstacle in enumerate(self.obstacles):
                if obstacle.active:
                    cx, cy = self._obstacle_centers[k].tolist()
                    bound = float(self._obstacle_bounds[k])
                    rows.append(
                        (
                            link * obstacles + k,
                            int(capsule.joint_id),
                            float(self._link_bounds[link]),
                            cx,
                            cy,
                            bound,
                        )
                    )
        return tuple(rows)

    def self_pair_bounds(
        self,
    ) -> tuple[tuple[int, int, int, int, int, float, float, float, int, float], ...]:
        """The self pairs (:attr:`self_pairs`' order, i-major) with their joints and bounds.

        Per pair (i, j): its index in :attr:`self_geometry_model`'s collision pairs, the
        geometry ids of capsules i and j there, the Pinocchio joints that carry links i and
        j, the capsules' bounding radii (half-length plus radius, about their centres) [m],
        the pair's distance with every joint at zero (:attr:`self_rest_distances`) [m],
        whether both capsules lie in one plane (1) or not (0), and the depth r_i + r_j less
        the broad phase's padding [m]: an answer of two coplanar capsules at −that or deeper
        is two crossing links, found again in closed form. The fused step skips a pair
        whose bounding circles are its influence distance apart.
        """
        rows = []
        for k, (i, j) in enumerate(self._self_pairs.tolist()):
            pair = int(self._self_model[k])
            collision = self.self_geometry_model.collisionPairs[pair]
            rows.append(
                (
                    pair,
                    int(collision.first),
                    int(collision.second),
                    int(self.capsules[i].joint_id),
                    int(self.capsules[j].joint_id),
                    float(self._link_bounds[i]),
                    float(self._link_bounds[j]),
                    float(self._self_rest[k]),
                    int(bool(self._self_coplanar[k])),
                    float(self._link_radii[i] + self._link_radii[j] - self._pad),
                )
            )
        return tuple(rows)

    def make_geometry_data(
        self, geometry_model: pin.GeometryModel | None = None
    ) -> pin.GeometryData:
        """Fresh geometry data, every distance request set as :meth:`compute` needs.

        Args:
            geometry_model: :attr:`geometry_model` (default) or :attr:`self_geometry_model`.
        """
        data = pin.GeometryData(self.geometry_model if geometry_model is None else geometry_model)
        for request in data.distanceRequests:
            request.enable_signed_distance = True
            # coal's default (1e-6) leaves errors of that order in d, which finite
            # differences and a smooth barrier both see; 1e-12 costs a few GJK iterations.
            request.gjk_tolerance = GJK_TOLERANCE
            # EPA (penetration) cannot converge that far on curved shapes (a cylinder):
            # it then falls back to a wrong depth along the prism's height.
            request.epa_tolerance = EPA_TOLERANCE
        return data

    # --- properties ---------------------------------------------------------------

    @property
    def link_names(self) -> tuple[str, ...]:
        """Links with a capsule, root to tip."""
        return self._link_names

    @property
    def obstacle_names(self) -> tuple[str, ...]:
        """Obstacle names, in order."""
        return self._obstacle_names

    @property
    def self_pairs(self) -> np.ndarray:
        """(P, 2) the self pairs' links (i, j): i < j − 1, capsules that can touch, i-major."""
        view = self._self_pairs.view()
        view.setflags(write=False)
        return view

    # --- the sweep: broad phase, activation, coal -----------------------------------

    def _data_entry(
        self, data: pin.GeometryData
    ) -> tuple[pin.GeometryData, list[coal.DistanceResult], np.ndarray]:
        """(data, its result objects, its active pairs), listed once per data object.

        The result objects are read in place after every ``computeDistances`` (the vector
        never grows, so the references stay valid). Data this scene did not make, or made
        before it was kept here, starts with every pair deactivated.
        """
        entry = self._data_state.get(id(data))
        if entry is None or entry[0] is not data:
            data.deactivateAllCollisionPairs()
            results = list(data.distanceResults)
            entry = (data, results, np.zeros(len(results), dtype=bool))
            self._data_state[id(data)] = entry
        return entry

    def _result_objects(self) -> list[coal.DistanceResult]:
        """The pairs' result objects of :attr:`geometry_data` (obstacle pairs first)."""
        return self._data_entry(self.geometry_data)[1]

    def _activate(self, data: pin.GeometryData, wanted: np.ndarray) -> list[coal.DistanceResult]:
        """Make exactly the pairs ``wanted`` (model pair indices) active; the result objects."""
        _, results, active = self._data_entry(data)
        target = np.zeros(active.size, dtype=bool)
        target[wanted] = True
        changed = np.flatnonzero(target != active)
        if changed.size:
            on = target[changed]
            list(map(data.activateCollisionPair, changed[on].tolist()))
            list(map(data.deactivateCollisionPair, changed[~on].tolist()))
            active[changed] = on
        return results

    def _obstacle_rows(self, a: np.ndarray, b: np.ndarray, reach: float) -> np.ndarray:
        """Flat indices of the obstacle pairs the broad phase keeps at cutoff ``reach``."""
        grid = self._grid
        if grid is None or grid.reach != reach:
            half = float(np.max(self._link_bounds, initial=0.0)) + self._pad
            grid = self._grid = ObstacleGrid(
                self._obstacle_boxes, self._obstacle_centers, self._obstacle_bounds, reach, half
            )
        link, obstacle = grid.pairs(a, b, self._link_radii + self._pad)
        return link * len(self.obstacles) + obstacle

    def _self_rows(self, a: np.ndarray, b: np.ndarray, reach: float) -> np.ndarray:
        """Indices of the self pairs the broad phase keeps at cutoff ``reach``."""
        radii = self._link_radii + self._pad
        bounds = self._link_bounds + self._pad
        return self_pair_rows(a, b, radii, bounds, self._self_pairs, reach)

    def _sweep(
        self,
        model_data: pin.Data,
        obstacles: bool,
        self_pairs: bool,
        every_self: bool = False,
    ) -> _Sweep:
        """Placements, broad phase, ``computeDistances`` of the kept pairs, their d.

        The obstacle pairs in :attr:`geometry_data`, the self pairs in their own data (one
        coal call each); ``every_self`` computes every self pair whatever the cutoff.
        """
        model = self.model.model
        data = self.geometry_data if obstacles else self._self_geometry()
        geometry_model = self.geometry_model if obstacles else self.self_geometry_model
        a, b = self._placements(model_data, data, geometry_model)
        n_pairs = len(self.capsules) * len(self.obstacles)
        every = self.cutoff is None
        if not obstacles:
            rows = np.zeros(0, dtype=int)
        elif every:
            rows = np.arange(n_pairs)
        else:
            rows = self._obstacle_rows(a, b, float(self.cutoff))  # type: ignore[arg-type]
        if not self_pairs:
            self_rows = np.zeros(0, dtype=int)
        elif every or every_self:
            self_rows = np.arange(len(self._self_pairs))
        else:
            self_rows = self._self_rows(a, b, float(self.cutoff))  # type: ignore[arg-type]
        chosen: list[coal.DistanceResult] = []
        mine: list[coal.DistanceResult] = []
        if obstacles:
            results = self._activate(data, rows)
            pin.computeDistances(self.geometry_model, data)  # the active (kept) pairs only
            chosen = results[:n_pairs] if every else _gather(results, rows)
        if self_pairs:
            own = self._self_geometry()
            if obstacles:
                pin.updateGeometryPlacements(model, model_data, self.self_geometry_model, own)
            results = self._activate(own, np.take(self._self_model, self_rows))
            pin.computeDistances(self.self_geometry_model, own)
            mine = _gather(results, np.take(self._self_model, self_rows))
        self.last_pairs = (int(rows.size), int(self_rows.size))
        return _Sweep(
            _computed(rows, chosen, every), _computed(self_rows, mine, every or every_self), a, b
        )

    # --- bounds of the pairs the broad phase skipped ----------------------------------

    def _far(self, gaps: np.ndarray) -> np.ndarray:
        """Lower bounds of d from bounding-circle ``gaps`` [m]: above the cutoff, as skipped."""
        return np.maximum(gaps, np.nextafter(float(self.cutoff or 0.0), math.inf))

    def _obstacle_offsets(self, sweep: _Sweep) -> tuple[np.ndarray, np.ndarray]:
        """((L, O, 2) offsets from each capsule's centre to each obstacle's, their lengths)."""
        offset = self._obstacle_centers[None, :, :] - sweep.centers[:, None, :]
        return offset, np.sqrt(np.einsum("lok,lok->lo", offset, offset))

    def _obstacle_gaps(self, sweep: _Sweep) -> np.ndarray:
        """(L·O,) the bounding-circle gaps of every obstacle pair [m] (a lower bound of d)."""
        _, between = self._obstacle_offsets(sweep)
        gap = between - self._link_bounds[:, None] - self._obstacle_bounds[None, :]
        return gap.reshape(-1)

    def _self_gaps(self, sweep: _Sweep) -> np.ndarray:
        """(P,) the bounding-circle gaps of every self pair [m] (a lower bound of d)."""
        centers = sweep.centers
        first, second = self._self_pairs[:, 0], self._self_pairs[:, 1]
        offset = centers[second] - centers[first]
        between = np.sqrt(np.einsum("pk,pk->p", offset, offset))
        return between - self._link_bounds[first] - self._link_bounds[second] - self._pad

    def _far_obstacle_geometry(
        self, sweep: _Sweep, rows: np.ndarray, distance: np.ndarray
    ) -> _Geometry:
        """The geometry of skipped obstacle pairs ``rows`` at their bound ``distance`` [m].

        The unit normal between the centres (link to obstacle), the capsule's centre as p₁,
        and p₂ = p₁ + d n.
        """
        offset, between = self._obstacle_offsets(sweep)
        unit = offset / np.maximum(between, 1e-12)[:, :, None]
        normals = (unit.reshape(-1, 2) @ self.model.plane.basis.T).reshape(-1, 3)[rows]
        first = self._centers_world(sweep)[rows // len(self.obstacles)]
        return normals, first, first + distance[:, None] * normals

    def _far_self_geometry(
        self, sweep: _Sweep, rows: np.ndarray, distance: np.ndarray
    ) -> _Geometry:
        """Skipped self pairs ``rows``: the capsules' centres, the unit normal i to j between.

        ``distance``, their bound, is not needed.
        """
        centers = self._centers_world(sweep)
        first = centers[self._self_pairs[rows, 0]]
        second = centers[self._self_pairs[rows, 1]]
        offset = second - first
        normals = offset / np.maximum(np.linalg.norm(offset, axis=1), 1e-12)[:, None]
        return normals, first, second

    def _centers_world(self, sweep: _Sweep) -> np.ndarray:
        """(L, 3) the capsules' centres in world coordinates [m]."""
        plane = self.model.plane
        return sweep.centers @ plane.basis.T + self._heights[:, None] * plane.normal[None, :]

    # --- checks and closed forms ------------------------------------------------------

    def _resolve(self, index: int) -> _PairAnswer:
        """Obstacle pair ``index`` in closed form, where coal's answer failed its checks.

        coal's EPA gives up on some deep penetrations (it returns −DBL_MAX or a zero
        normal), and two crossing capsules (a segment through a disc's centre) come back
        with the normal along their cross product, the plane normal. Every obstacle is a
        prism that spans the links, so the distance is a planar one:
        :func:`~toolkit.collision.planar_distance.capsule_distance` finds it exactly, with
        coal's conventions (p₂ − p₁ = d n, n from the link to the obstacle). The witness
        points keep the capsule centre's offset along the plane normal.

        Raises:
            DistanceError: When even that is not finite (it cannot be, with obstacles and
                links within their bounds).
        """
        link, obstacle = divmod(index, len(self.obstacles))
        capsule = self.capsules[link]
        ends, lift = self._capsule_ends(link, self.geometry_data)
        answer = capsule_distance(ends[0], ends[1], capsule.radius, self.obstacles[obstacle])
        pair = f"link '{capsule.link}' and obstacle '{self.obstacles[obstacle].name}'"
        return self._closed_form(answer, lift, lift, pair)

    def _capsule_ends(self, link: int, data: pin.GeometryData) -> tuple[np.ndarray, np.ndarray]:
        """((2, 2) the ends of capsule ``link`` in the plane, its centre's lift off the plane)."""
        capsule = self.capsules[link]
        placement = data.oMg[self._link_geometry_ids[link]]
        center = np.asarray(placement.translation, dtype=float)
        half = 0.5 * capsule.length * np.asarray(placement.rotation, dtype=float)[:, 2]
        plane = self.model.plane
        if capsule.length <= 1e-12:  # coal's sphere
            half = np.zeros(3)
        ends = np.vstack([center - half, center + half]) @ plane.basis
        return ends, float(center @ plane.normal) * plane.normal

    def _resolve_self(self, pair: int) -> _PairAnswer:
        """Self pair ``pair`` in closed form (:func:`capsule_pair_distance`), as for obstacles.

        Raises:
            DistanceError: When even that is not finite.
        """
        i, j = (int(v) for v in self._self_pairs[pair])
        data = self._self_geometry()
        first, lift_i = self._capsule_ends(i, data)
        second, lift_j = self._capsule_ends(j, data)
        answer = capsule_pair_distance(
            first[0],
            first[1],
            self.capsules[i].radius,
            second[0],
            second[1],
            self.capsules[j].radius,
        )
        links = f"links '{self.capsules[i].link}' and '{self.capsules[j].link}'"
        return self._closed_form(answer, lift_i, lift_j, links)

    def _closed_form(
        self, answer: PlanarDistance, lift_first: np.ndarray, lift_second: np.ndarray, pair: str
    ) -> _PairAnswer:
        """A closed-form ``answer`` in world coordinates, its witness points lifted off the plane.

        Raises:
            DistanceError: When it is not finite (``pair`` names the pair in the message).
        """
        plane = self.model.plane
        p1 = plane.to_world(answer.link_point) + lift_first
        p2 = plane.to_world(answer.obstacle_point) + lift_second
        if not (math.isfinite(answer.distance) and np.all(np.isfinite(p1 + p2))):
            raise DistanceError(f"{pair}: the distance is not finite (d = {answer.distance!r} m)")
        LOGGER.debug("%s resolved in closed form: d = %.6g m", pair, answer.distance)
        return _PairAnswer(answer.distance, plane.to_world(answer.normal), p1, p2)

    def _out_of_plane(self, normal: np.ndarray) -> np.ndarray:
        """Whether each (k, 3) normal leaves the plane (its normal component > 1e-3)."""
        return np.abs(normal @ self.model.plane.normal) > _IN_PLANE

    def _failed_pairs(
        self, rows: np.ndarray, distance: np.ndarray, normal: np.ndarray
    ) -> np.ndarray:
        """Positions (into ``rows``) of the obstacle answers implausible or off the plane.

        ``rows`` is not needed (the self pairs' check, :meth:`_failed_self`, reads it).
        """
        return np.flatnonzero(~_plausible(distance, normal) | self._out_of_plane(normal))

    def _failed_self(
        self, rows: np.ndarray, distance: np.ndarray, normal: np.ndarray
    ) -> np.ndarray:
        """Positions (into ``rows``) of the self answers to find again in closed form.

        Implausible answers; and, where both capsules lie in one plane, normals off the plane
        and depths of r_i + r_j or more: two crossing links, whose axes meet, which coal
        separates along the plane normal (by r_i + r_j, with a normal of its choosing). Off
        the plane is a true 3-D answer for capsules at different heights.
        """
        pairs = self._self_pairs[rows]
        deepest = np.take(self._link_radii, pairs[:, 0]) + np.take(self._link_radii, pairs[:, 1])
        crossing = distance <= -deepest + self._pad
        coplanar = np.take(self._self_coplanar, rows)
        off_plane = self._out_of_plane(normal)
        return np.flatnonzero(~_plausible(distance, normal) | ((off_plane | crossing) & coplanar))

    # --- the one query ------------------------------------------------------------------

    def _query(
        self,
        model_data: pin.Data,
        *,
        obstacles: bool,
        self_pairs: bool,
        read: bool,
        within: float = math.inf,
        q: object = _NOT_GIVEN,
        every: object = False,
        below_rest: bool = False,
    ) -> _Answer:
        """Every distance query of the scene: its checks, broad phase, coal and fall-backs.

        The public queries are views of this one (module docstring, "One query"). It checks,
        in this order: ``model_data`` is the data of the scene's model, ``within`` a
        positive distance, ``q`` one number per joint, ``every`` a bool; the link placements
        are finite (:meth:`_placements`, through :mod:`toolkit.arrays`); then coal's answer
        of every pair it reads (:meth:`_checked`), a failed one found again in closed form.

        Args:
            model_data: Pinocchio data after forward kinematics (and joint Jacobians, for
                gradients) at the configuration.
            obstacles: Whether the link–obstacle pairs are wanted.
            self_pairs: Whether the self pairs are wanted.
            read: Whether the rows' witness points and gradients are formed (otherwise d
                only; the normals are read all the same, for the checks).
            within: The rows are the pairs with d below this [m]; ``inf``: every pair.
            q: The configuration, where the caller passes one (checked; n is the model's).
            every: Compute every self pair exactly, whatever the cutoff.
            below_rest: The self rows are also below their distance with every joint at
                zero (:attr:`self_rest_distances`).

        Raises:
            InputError: ``model_data`` not data of the scene's model, ``within`` not a
                positive distance [m], ``every`` not True or False.
            ConfigurationError: ``q`` not one number per joint; a link placement that is
                not finite.
            DistanceError: A pair that neither coal nor the closed form can find.
        """
        model = self.model.model
        if not isinstance(model_data, pin.Data) or len(model_data.oMi) != model.njoints:
            given = (
                f"data of {len(model_data.oMi)} joints"
                if isinstance(model_data, pin.Data)
                else type(model_data).__name__
            )
            raise InputError(
                "model_data must be the Pinocchio data of the scene's model "
                f"({model.njoints} joints: model.createData()), got {given}"
            )
        value = arrays.floats(
            within, "within", shape=(), error=InputError, expected="a distance [m]"
        )
        reach = float(value)
        if not reach > 0.0:
            raise InputError(f"within must be a positive distance [m], got {within!r}")
        if q is not _NOT_GIVEN:
            arrays.vector(q, "q", self.model.dof, error=ConfigurationError)  # type: ignore[arg-type]
        if not isinstance(every, bool):
            raise InputError(f"every must be True or False, got {every!r}")
        with_obstacles = obstacles and bool(self._pairs)
        with_self = self_pairs and bool(len(self._self_pairs))
        if not (with_obstacles or with_self):
            self._placements(model_data, self.geometry_data, self.geometry_model)
            return _Answer(self._empty_part(len(self._pairs)), self._empty_part(0))
        sweep = self._sweep(model_data, with_obstacles, with_self, every_self=every)
        cutoff = math.inf if self.cutoff is None else float(self.cutoff)
        if with_obstacles:
            family = self._obstacle_family
            mine = self._part(
                model_data, sweep, sweep.obstacles, family, reach, reach > cutoff, read
            )
        else:
            mine = self._empty_part(len(self._pairs))
        if not with_self:
            return _Answer(mine, self._empty_part(0))
        count = len(self._self_pairs)
        self_reach = np.minimum(reach, self._self_rest) if below_rest else np.full(count, reach)
        beyond = float(np.max(self_reach)) > cutoff
        own = self._part(
            model_data, sweep, sweep.self_pairs, self._self_family, self_reach, beyond, read
        )
        return _Answer(mine, own)

    def _placements(
        self, model_data: pin.Data, data: pin.GeometryData, geometry_model: pin.GeometryModel
    ) -> tuple[np.ndarray, np.ndarray]:
        """Place the capsules in ``data``; (a, b) their segments' ends, checked finite.

        Raises:
            ConfigurationError: A placement that is not finite (the forward kinematics of a
                configuration that is not).
        """
        pin.updateGeometryPlacements(self.model.model, model_data, geometry_model, data)
        a, b = self._segments.read(model_data, data)
        for ends in (a, b):
            arrays.floats(
                ends, "the placement of the links [m]", finite=True, error=ConfigurationError
            )
        return a, b

    def _empty_part(self, count: int) -> _Part:
        """The part of a family of ``count`` pairs that is not computed: no rows."""
        empty = np.zeros((0, 3))
        return _Part(
            np.zeros(count),
            np.zeros(0, dtype=int),
            np.zeros(0),
            empty,
            empty.copy(),
            empty.copy(),
            np.zeros((0, self.model.dof)),
            np.zeros(0, dtype=bool),
        )

    @staticmethod
    def _checked(
        results: list[coal.DistanceResult], distance: np.ndarray, reach: np.ndarray | float
    ) -> tuple[np.ndarray, np.ndarray]:
        """(positions, normals): the computed pairs whose answers are read and checked.

        Those with d below their ``reach`` (every touching or overlapping pair among them)
        and those whose d is not finite or not bounded (< 1e12 m), ascending; their coal
        normals (world, (k, 3)).
        """
        if np.ndim(reach) == 0 and reach == math.inf:  # every pair (the views of every d)
            position = np.arange(distance.size)
        else:
            position = np.flatnonzero((distance < reach) | ~_bounded(distance))
        normals = np.array(list(map(_NORMAL, _chosen(results, position)))).reshape(-1, 3)
        return position, normals

    def _part(
        self,
        model_data: pin.Data,
        sweep: _Sweep,
        computed: _Computed,
        family: _Family,
        reach: np.ndarray | float,
        beyond: bool,
        read: bool,
    ) -> _Part:
        """One family of pairs of a sweep: checked, failed ones resolved, rows below ``reach``.

        The same course for the obstacle pairs and the self pairs: they differ in
        ``computed`` (the family's pairs that coal computed in ``sweep``) and ``family`` (which
        answers fail, their closed form, the skipped pairs' bounds and geometry, the
        gradient). ``reach`` [m] is one distance, or one per pair of the family; ``beyond``
        whether it goes beyond the cutoff (skipped pairs can be rows); ``read`` whether the
        rows' witness points and gradients (from ``model_data``'s Jacobians) are formed.
        """
        distance = computed.distance.copy()
        wanted = reach if np.ndim(reach) == 0 else np.take(reach, computed.rows)
        position, normals = self._checked(computed.results, distance, wanted)
        coal_distance = distance[position]
        failed = family.failed(computed.rows[position], coal_distance, normals)
        answers = [family.resolve(int(computed.rows[position[k]])) for k in failed]
        for k, answer in zip(failed, answers, strict=True):
            distance[position[k]] = answer.distance
            normals[k] = answer.normal
        dense, rows, row_distance, skipped, at = self._rows(
            computed.every,
            beyond,
            computed.rows,
            distance,
            position,
            reach,
            lambda: self._far(family.gaps(sweep)),
        )
        if not read:
            return _Part(dense, rows, row_distance, None, None, None, None, skipped)
        first = np.array([r.getNearestPoint1() for r in _chosen(computed.results, position)])
        first = first.reshape(-1, 3)
        # coal's witness points satisfy p₂ = p₁ + d n (for overlapping pairs too).
        second = first + coal_distance[:, None] * normals
        for k, answer in zip(failed, answers, strict=True):
            first[k], second[k] = answer.link_point, answer.obstacle_point
        row_normals, row_first, row_second = normals[at], first[at], second[at]
        if skipped.any():  # the lower bound, the centre line, the capsules' centres
            row_normals, row_first, row_second = (
                self._spread(part, skipped) for part in (row_normals, row_first, row_second)
            )
            row_normals[skipped], row_first[skipped], row_second[skipped] = family.far_geometry(
                sweep, rows[skipped], row_distance[skipped]
            )
        gradient = family.gradients(model_data, rows, skipped, row_normals, row_first, row_second)
        return _Part(
            dense, rows, row_distance, row_normals, row_first, row_second, gradient, skipped
        )

    @staticmethod
    def _spread(computed: np.ndarray, skipped: np.ndarray) -> np.ndarray:
        """The computed rows' values in the rows not ``skipped``, zeros in the others."""
        if not skipped.any():
            return computed
        full = np.zeros((skipped.size, *computed.shape[1:]))
        full[~skipped] = computed
        return full

    @staticmethod
    def _rows(
        every_pair: bool,
        beyond: bool,
        computed_rows: np.ndarray,
        distance: np.ndarray,
        position: np.ndarray,
        reach: np.ndarray | float,
        far: Callable[[], np.ndarray],
    ) -> tuple[_Dense, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(every pair's d, the rows, their d, which the broad phase skipped, positions).

        The rows are the pairs with d below their ``reach``, ascending: among the computed
        pairs, the checked ones (``position``: every computed pair below its reach is one);
        where the reach goes ``beyond`` the cutoff, also the skipped pairs whose lower bound
        (``far``) is below it. Every pair's d is an array, or a function that forms it when
        the rows do not need the skipped pairs' bounds. The positions index ``position``
        (the checked pairs) by computed row, in the rows' order.
        """
        checked_rows = computed_rows[position]
        wanted = reach if np.ndim(reach) == 0 else np.take(reach, checked_rows)
        at = np.flatnonzero(distance[position] < wanted)
        if every_pair or not beyond:
            rows = checked_rows[at]
            none = np.zeros(rows.size, dtype=bool)
            if every_pair:
                return distance, rows, distance[position[at]], none, at

            def form() -> np.ndarray:
                bounds = far()
                bounds[computed_rows] = distance
                return bounds

            return form, rows, distance[position[at]], none, at
        bounds = far()
        bounds[computed_rows] = distance
        rows = np.flatnonzero(bounds < reach)
        computed = np.zeros(bounds.size, dtype=bool)
        computed[computed_rows] = True
        return bounds, rows, bounds[rows], ~computed[rows], at

    # --- the public queries: views of the one query -------------------------------------

    def signed_distances(self, model_data: pin.Data) -> np.ndarray:
        """(L, O) the signed distances d of :meth:`compute` [m], and nothing else.

        The same query, checks and fall-backs (module docstring, "One query"), without
        witness points and gradients: for what needs only d, such as the simulator's
        per-step minima and its records.

        Args:
            model_data: Pinocchio data after forward kinematics at the configuration.
        """
        part = self._query(model_data, obstacles=True, self_pairs=False, read=False).obstacles
        return _formed(part.dense).reshape(len(self.capsules), len(self.obstacles))

    def near(self, model_data: pin.Data, within: float) -> NearPairs:
        """Every pair's d, and ∂d/∂q of the pairs with d < ``within`` (:class:`NearPairs`).

        The query of :meth:`compute` (module docstring, "One query") with the rows below
        ``within``: the normal and witness point p₁ are read and checked only for them
        (every touching or overlapping pair among them; every d is checked), and
        ∂d/∂q = −nᵀ J_{p₁} formed for them. With :attr:`self_contact`, the self pairs
        likewise, below ``within`` and their distance with every joint at zero (gradients
        nᵀ(J_{p_j} − J_{p_i})).

        Args:
            model_data: Pinocchio data after forward kinematics and joint Jacobians at q.
            within: The distance below which a pair's gradient is wanted [m], positive.
        """
        with_self = self.self_contact and bool(len(self._self_pairs))
        answer = self._query(
            model_data,
            obstacles=True,
            self_pairs=with_self,
            read=True,
            within=within,
            below_rest=True,
        )
        shape = (len(self.capsules), len(self.obstacles))
        part, mine = answer.obstacles, answer.self_pairs
        if not (self._pairs or with_self):  # nothing computed, nothing read
            return NearPairs(np.zeros(shape), part.rows, part.gradient, within)  # type: ignore[arg-type]
        dense = part.dense
        distance = (
            dense.reshape(shape) if isinstance(dense, np.ndarray) else _reshaped(dense, shape)
        )
        self_args: dict[str, object] = {}
        if with_self:
            self_args = {
                "self_distance": mine.dense,
                "self_rows": mine.rows,
                "self_gradient": mine.gradient,
                "self_row_distance": mine.distance,
                "self_row_geometry": self._plane_geometry(mine),
            }
        return NearPairs(
            distance,
            part.rows,
            part.gradient,  # type: ignore[arg-type]
            within,
            row_distance=part.distance,
            row_geometry=self._plane_geometry(part),
            **self_args,  # type: ignore[arg-type]
        )

    def compute(self, model_data: pin.Data, q: np.ndarray) -> LinkObstacleDistances:
        """All pairs at the configuration whose forward kinematics ``model_data`` holds.

        With :attr:`self_contact`, the record's ``self_contact`` holds the self pairs
        (:meth:`self_compute`), from the same query.

        Args:
            model_data: Pinocchio data after forward kinematics and joint Jacobians at q.
            q: The configuration (checked, and used only for the array sizes).
        """
        with_self = self.self_contact and bool(len(self._self_pairs))
        answer = self._query(model_data, obstacles=True, self_pairs=with_self, read=True, q=q)
        part = answer.obstacles
        basis = self.model.plane.basis
        shape = (len(self.capsules), len(self.obstacles))
        return LinkObstacleDistances(
            distance=part.distance.reshape(shape),
            link_points=(part.first @ basis).reshape(*shape, 2),
            obstacle_points=(part.second @ basis).reshape(*shape, 2),
            normals=(part.normals @ basis).reshape(*shape, 2),
            gradient=part.gradient.reshape(*shape, self.model.dof),  # type: ignore[union-attr]
            link_names=self._link_names,
            obstacle_names=self._obstacle_names,
            self_contact=self._self_distances(answer.self_pairs) if with_self else None,
        )

    def self_signed_distances(self, model_data: pin.Data, every: bool = False) -> np.ndarray:
        """(P,) the signed distance d of every self pair [m] (:attr:`self_pairs`' order).

        Whatever :attr:`self_contact` says: what the monitor reads to tell whether two links
        cross. Exact below the cutoff, a lower bound above it (as for the obstacles).

        Args:
            model_data: Pinocchio data after forward kinematics and joint Jacobians at q.
            every: Compute every pair exactly, whatever the cutoff.
        """
        answer = self._query(model_data, obstacles=False, self_pairs=True, read=False, every=every)
        return _formed(answer.self_pairs.dense)

    def self_compute(self, model_data: pin.Data) -> SelfDistances:
        """Every self pair at the configuration: d, witness points, normals and ∂d/∂q.

        Pairs the broad phase skipped keep a lower bound of d, the normal between the
        capsules' centres, those centres as witness points and a zero gradient.

        Args:
            model_data: Pinocchio data after forward kinematics and joint Jacobians at q.
        """
        answer = self._query(model_data, obstacles=False, self_pairs=True, read=True)
        return self._self_distances(answer.self_pairs)

    def _plane_geometry(self, part: _Part) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(normals, first points, second points) of a part's rows, plane coordinates."""
        basis = self.model.plane.basis
        return (part.normals @ basis, part.first @ basis, part.second @ basis)

    def _self_distances(self, part: _Part) -> SelfDistances:
        """The :class:`SelfDistances` of the self part of a query of every pair."""
        basis = self.model.plane.basis
        return SelfDistances(
            pairs=self.self_pairs,
            distance=part.distance,
            first_points=part.first @ basis,
            second_points=part.second @ basis,
            normals=part.normals @ basis,
            gradient=part.gradient,  # type: ignore[arg-type]
            link_names=self._link_names,
        )

    # --- gradients ------------------------------------------------------------------------

    def _point_gradients(
        self, J: np.ndarray, points: np.ndarray, normals: np.ndarray, links: np.ndarray
    ) -> np.ndarray:
        """(k, n) −nᵀ J_p of world points ``points`` on ``links``, along world ``normals``.

        ``J`` (6, n) the joint Jacobians in the world (linear rows first): the point's
        velocity is v + ω × p, so −nᵀJ_p = −(nᵀ J_v + (p × n)ᵀ J_ω), zero in the columns of
        the joints that do not move the link.
        """
        return -(normals @ J[:3] + _cross(points, normals) @ J[3:]) * self._moves[links]

    def _pair_gradients(
        self,
        model_data: pin.Data,
        rows: np.ndarray,
        skipped: np.ndarray,
        normals: np.ndarray,
        first: np.ndarray,
        second: np.ndarray,
    ) -> np.ndarray:
        """(k, n) ∂d/∂q = −nᵀ J_{p₁} of obstacle pairs ``rows`` (world n, p₁ = ``first``).

        Zero where ``skipped``; ``second`` (p₂, on the fixed obstacle) is not needed.
        """
        J = np.asarray(model_data.J).reshape(6, -1)
        gradient = self._point_gradients(J, first, normals, self._pair_links[rows])
        gradient[skipped] = 0.0
        return gradient

    def _self_gradients(
        self,
        model_data: pin.Data,
        rows: np.ndarray,
        skipped: np.ndarray,
        normals: np.ndarray,
        first: np.ndarray,
        second: np.ndarray,
    ) -> np.ndarray:
        """(k, n) ∂d/∂q = nᵀ(J_{p_j} − J_{p_i}) of self pairs ``rows`` (world n, p_i, p_j).

        Each term is an obstacle pair's −nᵀJ_p: the one of p_i on link i less the one of p_j
        on link j. Formed for the rows not ``skipped`` only, zero in the others.
        """
        if skipped.any():
            kept = ~skipped
            rows, normals, first, second = rows[kept], normals[kept], first[kept], second[kept]
        J = np.asarray(model_data.J).reshape(6, -1)
        lower = self._point_gradients(J, first, normals, self._self_pairs[rows, 0])
        upper = self._point_gradients(J, second, normals, self._self_pairs[rows, 1])
        return self._spread(lower - upper, skipped)

    # --- self pairs ----------------------------------------------------------------

    def _self_geometry(self) -> pin.GeometryData:
        """The geometry data of the self pairs (made on first use)."""
        if self._self_data is None:
            self._self_data = self.make_geometry_data(self.self_geometry_model)
        return self._self_data

    @property
    def self_rest_distances(self) -> np.ndarray:
        """(P,) each self pair's distance with every joint at zero [m] (all positive).

        A barrier on a self pair acts only closer than this (and than its own influence
        distance): two links two apart on a straight chain are one link length apart, less
        their radii, and no closer than that until the chain folds between them; a barrier
        reaching farther would stiffen every joint instead of keeping the links apart.
        """
        view = self._self_rest.view()
        view.setflags(write=False)
        return view
