r"""True signed distances between every link and every obstacle, with coal.

A :class:`CollisionScene` holds a Pinocchio geometry model of the link capsules and the
obstacle prisms and one collision pair per (link, obstacle). :meth:`CollisionScene.compute`
evaluates every pair once for a :class:`~toolkit.kinematics.Configuration` and returns
:class:`LinkObstacleDistances`.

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
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import coal
import numpy as np
import pinocchio as pin

from toolkit.collision.link_capsules import DEFAULT_LINK_RADIUS, LinkCapsule, link_capsules
from toolkit.errors import InputError, ToolkitError
from toolkit.kinematics.spatial import cross
from toolkit.model.planar_model import PlanarModel
from toolkit.obstacles.shapes import Obstacle

#: Convergence tolerance of coal's GJK (separated pairs) [m].
GJK_TOLERANCE = 1e-12
#: Convergence tolerance of coal's EPA (overlapping pairs) [m].
EPA_TOLERANCE = 1e-8
#: A distance this large [m] is coal signalling a failure (it returns −DBL_MAX).
_IMPLAUSIBLE = 1e3
#: Largest out-of-plane component of a normal that is still in the plane.
_IN_PLANE = 1e-3


def _plausible(result: coal.DistanceResult) -> bool:
    """Whether coal's answer is a real distance (finite, bounded, unit normal)."""
    d = float(result.min_distance)
    unit = abs(float(np.linalg.norm(result.normal)) - 1.0) < 1e-6
    return bool(math.isfinite(d) and abs(d) < _IMPLAUSIBLE and unit)


class DistanceError(ToolkitError):
    """coal returned a distance that is not in the plane (a failed penetration query)."""


@dataclass(frozen=True)
class LinkObstacleDistances:
    """Every link–obstacle pair at one configuration; arrays indexed [link, obstacle].

    Attributes:
        distance: Signed distance d [m], negative when overlapping.
        link_points: Witness points on the links, plane coordinates [m], (L, O, 2).
        obstacle_points: Witness points on the obstacles, plane coordinates [m], (L, O, 2).
        normals: Unit normals from link to obstacle, plane coordinates, (L, O, 2).
        gradient: ∂d/∂q [m/rad], (L, O, n).
        link_names: The links, in order.
        obstacle_names: The obstacles, in order.
    """

    distance: np.ndarray
    link_points: np.ndarray
    obstacle_points: np.ndarray
    normals: np.ndarray
    gradient: np.ndarray
    link_names: tuple[str, ...]
    obstacle_names: tuple[str, ...]

    @property
    def collides(self) -> bool:
        """Whether any link overlaps any obstacle (d < 0)."""
        return bool(np.any(self.distance < 0.0))

    def minimum_by_obstacle(self) -> np.ndarray:
        """The smallest distance over the links, for each obstacle [m]."""
        if self.distance.size == 0:
            return np.zeros(0)
        return self.distance.min(axis=0)

    def report(self) -> list[dict[str, object]]:
        """One record per pair: ``link``, ``obstacle``, ``distance`` [m], ``collides``."""
        return [
            {
                "link": link,
                "obstacle": obstacle,
                "distance": float(self.distance[i, k]),
                "collides": bool(self.distance[i, k] < 0.0),
            }
            for i, link in enumerate(self.link_names)
            for k, obstacle in enumerate(self.obstacle_names)
        ]


class CollisionScene:
    """The link capsules and obstacle prisms of one arm, ready for distance queries.

    Args:
        model: The arm.
        obstacles: Obstacles in plane coordinates; names must be unique.
        link_radius: Radius of capsules built for links without cylinder geometry [m].
    """

    def __init__(
        self,
        model: PlanarModel,
        obstacles: Sequence[Obstacle],
        link_radius: float = DEFAULT_LINK_RADIUS,
    ) -> None:
        names = [o.name for o in obstacles]
        if len(set(names)) != len(names):
            raise InputError(f"obstacle names must be unique, got {names}")
        self.model = model
        self.obstacles = tuple(obstacles)
        self.capsules: tuple[LinkCapsule, ...] = link_capsules(model, link_radius)
        self.geometry_model = pin.GeometryModel()
        plane = model.plane
        link_ids = []
        for capsule in self.capsules:
            frame = model.link_frame_ids[capsule.joint_id - 1]
            link_ids.append(
                self.geometry_model.addGeometryObject(
                    pin.GeometryObject(
                        f"{capsule.link}_capsule",
                        capsule.joint_id,
                        frame,
                        capsule.placement(),
                        capsule.coal_shape(),
                    )
                )
            )
        frame_axes = np.column_stack([plane.basis, plane.normal])
        obstacle_ids = []
        for obstacle in self.obstacles:
            shape, center, angle = obstacle.coal_shape()
            c, s = np.cos(angle), np.sin(angle)
            rotation = frame_axes @ np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
            placement = pin.SE3(rotation, plane.to_world(center))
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
        self.geometry_data = pin.GeometryData(self.geometry_model)
        for request in self.geometry_data.distanceRequests:
            request.enable_signed_distance = True
            # coal's default (1e-6) leaves errors of that order in d, which finite
            # differences and a smooth barrier both see; 1e-12 costs a few GJK iterations.
            request.gjk_tolerance = GJK_TOLERANCE
            # EPA (penetration) cannot converge that far on curved shapes (a cylinder):
            # it then falls back to a wrong depth along the prism's height.
            request.epa_tolerance = EPA_TOLERANCE

    def _retry(self, index: int) -> coal.DistanceResult:
        """Recompute pair ``index`` with a looser EPA, when coal's first answer failed.

        coal's EPA occasionally gives up on a deep penetration (it returns −DBL_MAX or a
        zero normal); a looser tolerance with more iterations then converges.

        Raises:
            DistanceError: When the retry fails too.
        """
        first, second = self._pairs[index]
        placements = self.geometry_data.oMg
        objects = self.geometry_model.geometryObjects
        request = coal.DistanceRequest()
        request.enable_signed_distance = True
        request.epa_tolerance = 1e-6
        request.epa_max_iterations = 1000
        result = coal.DistanceResult()
        coal.distance(
            objects[first].geometry,
            coal.Transform3s(placements[first].rotation, placements[first].translation),
            objects[second].geometry,
            coal.Transform3s(placements[second].rotation, placements[second].translation),
            request,
            result,
        )
        if not _plausible(result):
            raise DistanceError(
                f"coal could not resolve '{objects[first].name}' and '{objects[second].name}' "
                f"(distance {result.min_distance:.6g} m)"
            )
        return result

    @property
    def link_names(self) -> tuple[str, ...]:
        """Links with a capsule, root to tip."""
        return tuple(c.link for c in self.capsules)

    @property
    def obstacle_names(self) -> tuple[str, ...]:
        """Obstacle names, in order."""
        return tuple(o.name for o in self.obstacles)

    def compute(self, model_data: pin.Data, q: np.ndarray) -> LinkObstacleDistances:
        """All pairs at the configuration whose forward kinematics ``model_data`` holds.

        Args:
            model_data: Pinocchio data after forward kinematics and joint Jacobians at q.
            q: The configuration (used only for the array sizes).
        """
        model = self.model.model
        plane = self.model.plane
        n_links, n_obstacles, n = len(self.capsules), len(self.obstacles), q.size
        distance = np.zeros((n_links, n_obstacles))
        p1 = np.zeros((n_links, n_obstacles, 3))
        p2 = np.zeros((n_links, n_obstacles, 3))
        normal = np.zeros((n_links, n_obstacles, 3))
        if n_obstacles:
            pin.updateGeometryPlacements(model, model_data, self.geometry_model, self.geometry_data)
            pin.computeDistances(self.geometry_model, self.geometry_data)
            for index, result in enumerate(self.geometry_data.distanceResults):
                i, k = divmod(index, n_obstacles)
                if not _plausible(result):
                    result = self._retry(index)
                distance[i, k] = result.min_distance
                p1[i, k] = result.getNearestPoint1()
                p2[i, k] = result.getNearestPoint2()
                normal[i, k] = result.normal
            out_of_plane = np.abs(normal @ plane.normal)
            if np.any(out_of_plane > _IN_PLANE):
                bad = np.unravel_index(int(np.argmax(out_of_plane)), out_of_plane.shape)
                raise DistanceError(
                    f"coal resolved link '{self.capsules[int(bad[0])].link}' and obstacle "
                    f"'{self.obstacles[int(bad[1])].name}' along the plane normal (normal "
                    f"{np.round(normal[bad], 6).tolist()}, d = {distance[bad]:.6g} m); "
                    "the distance is not an in-plane one"
                )
        # ∂d/∂q = −nᵀ (J_v + J_ω × r) = −nᵀJ_v − (r × n)ᵀJ_ω, r = p₁ − joint origin.
        if n_obstacles:
            world = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
            J6 = np.array(
                [
                    pin.getJointJacobian(model, model_data, c.joint_id, world).reshape(6, -1)
                    for c in self.capsules
                ]  # reshape: a 1-D array when nv = 1
            )
            origins = np.array([model_data.oMi[c.joint_id].translation for c in self.capsules])
            moment = cross(p1 - origins[:, None, :], normal)
            gradient = -(
                np.einsum("lok,lkn->lon", normal, J6[:, :3])
                + np.einsum("lok,lkn->lon", moment, J6[:, 3:])
            )
        else:
            gradient = np.zeros((n_links, 0, n))
        link_points = plane.to_plane(p1.reshape(-1, 3).T).T.reshape(n_links, n_obstacles, 2)
        obstacle_points = plane.to_plane(p2.reshape(-1, 3).T).T.reshape(n_links, n_obstacles, 2)
        normals = plane.to_plane(normal.reshape(-1, 3).T).T.reshape(n_links, n_obstacles, 2)
        return LinkObstacleDistances(
            distance=distance,
            link_points=link_points,
            obstacle_points=obstacle_points,
            normals=normals,
            gradient=gradient,
            link_names=self.link_names,
            obstacle_names=self.obstacle_names,
        )
