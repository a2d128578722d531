"""The meshcat scene of a planar arm: its visual geometry, obstacles, paths and a camera.

Commands are built as meshcat's own command objects and lowered to dicts, ready for
:func:`toolkit.viewer.static_html.render_html`. Names from a URDF never reach the page as
text: every scene node is named from a sanitised, indexed form of the name.
"""

from __future__ import annotations

import logging
import math
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import coal
import meshcat.geometry as mg
import numpy as np
import pinocchio as pin
from meshcat.animation import Animation
from meshcat.commands import SetAnimation, SetObject, SetProperty, SetTransform
from meshcat.path import Path as ScenePath

from toolkit.model.planar_model import PlanarModel
from toolkit.obstacles.shapes import Circle, Obstacle, Polygon, Rectangle

LOGGER = logging.getLogger(__name__)

#: Colours of the obstacles, as in the thesis's figures: active green, inactive red.
ACTIVE_RGB = 0x2E9D4A
INACTIVE_RGB = 0xD64541
#: Thickness of the obstacle slabs drawn along the plane normal [m].
OBSTACLE_THICKNESS = 0.06

_UNSAFE = re.compile(r"[^A-Za-z0-9_.-]")
_CYLINDER_TO_Y = np.array([[1, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 1.0]])


def safe_name(name: str, index: int) -> str:
    """A scene-node name: only ``[A-Za-z0-9_.-]``, prefixed by its index so it is unique."""
    return f"{index:02d}_{_UNSAFE.sub('_', name)[:40]}"


def _rgb(rgba: np.ndarray) -> tuple[int, float]:
    r, g, b = (round(255 * float(np.clip(c, 0.0, 1.0))) for c in rgba[:3])
    return (r << 16) + (g << 8) + b, float(np.clip(rgba[3], 0.0, 1.0))


def _material(rgba: np.ndarray) -> mg.MeshPhongMaterial:
    color, opacity = _rgb(rgba)
    return mg.MeshPhongMaterial(color=color, opacity=opacity, transparent=opacity < 1.0)


def _mesh_geometry(geometry: pin.GeometryObject) -> mg.Geometry | None:
    path = Path(str(geometry.meshPath))
    loaders = {".stl": mg.StlMeshGeometry, ".obj": mg.ObjMeshGeometry, ".dae": mg.DaeMeshGeometry}
    loader = loaders.get(path.suffix.lower())
    if loader is None or not path.is_file():
        return None
    return loader.from_file(str(path))


def _geometry(geometry: pin.GeometryObject) -> tuple[mg.Geometry | None, np.ndarray]:
    """The meshcat geometry of a Pinocchio geometry object, and its extra local transform."""
    shape = geometry.geometry
    local = np.eye(4)
    if isinstance(shape, coal.Box):
        return mg.Box(list(2.0 * np.asarray(shape.halfSide))), local
    if isinstance(shape, coal.Sphere):
        return mg.Sphere(float(shape.radius)), local
    if isinstance(shape, coal.Capsule):
        return _capsule(float(shape.radius), float(shape.halfLength)), local
    if isinstance(shape, coal.Cylinder):
        # meshcat's cylinders lie along y, coal's along z.
        return mg.Cylinder(2.0 * float(shape.halfLength), float(shape.radius)), _CYLINDER_TO_Y
    mesh = _mesh_geometry(geometry)
    if mesh is not None:
        local = np.diag([*np.asarray(geometry.meshScale, dtype=float), 1.0])
        return mesh, local
    LOGGER.warning("no display for geometry '%s' (%s)", geometry.name, type(shape).__name__)
    return None, local


def _capsule(radius: float, half_length: float, segments: int = 24, rings: int = 6) -> mg.Geometry:
    """A capsule along z (coal's convention): a cylinder of length 2 h capped by hemispheres.

    meshcat has no capsule primitive, so it is a triangle mesh: ``2 (rings + 1)`` circles
    of ``segments`` vertices from the top pole to the bottom one, faces wound outwards.
    """
    polar = np.linspace(0.0, 0.5 * np.pi, rings + 1)
    profile = [(radius * np.sin(p), half_length + radius * np.cos(p)) for p in polar]
    profile += [(rho, -z) for rho, z in reversed(profile)]
    theta = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    vertices = np.array(
        [[rho * np.cos(t), rho * np.sin(t), z] for rho, z in profile for t in theta]
    )
    faces = []
    for k in range(len(profile) - 1):
        for j in range(segments):
            a, d = k * segments + j, k * segments + (j + 1) % segments
            b, c = a + segments, d + segments
            faces += [[a, b, c], [a, c, d]]
    return mg.TriangularMeshGeometry(vertices, np.array(faces))


class SceneBuilder:
    """Accumulates meshcat commands for one arm.

    Args:
        model: The arm; its visual model is drawn (the collision model if it has none).
    """

    def __init__(self, model: PlanarModel) -> None:
        self.model = model
        self.commands: list[dict[str, Any]] = []
        self.geometry_model = model.visual_model or model.collision_model
        self.geometry_data = (
            pin.GeometryData(self.geometry_model) if self.geometry_model is not None else None
        )
        self.data = model.model.createData()
        # (scene path, extra local transform, geometry index) of every drawn geometry
        self._nodes: list[tuple[str, np.ndarray, int]] = []
        self._extent: list[np.ndarray] = []

    # --- the arm -------------------------------------------------------------------

    def add_arm(self, q: np.ndarray) -> None:
        """The arm's visual geometry at configuration q [rad]."""
        self.commands.append(SetProperty("visible", False, ScenePath(("Grid",))).lower())
        self.commands.append(SetProperty("visible", False, ScenePath(("Axes",))).lower())
        if self.geometry_model is None:
            LOGGER.warning("%s has no visual or collision geometry to draw", self.model.name)
            return
        for index, geometry in enumerate(self.geometry_model.geometryObjects):
            shape, local = _geometry(geometry)
            if shape is None:
                continue
            path = ScenePath(("scene", "arm", safe_name(geometry.name, index)))
            self.commands.append(
                SetObject(shape, _material(np.asarray(geometry.meshColor)), path).lower()
            )
            self._nodes.append((path.lower(), local, index))
        for path, matrix in self.poses(q):
            self.commands.append(SetTransform(matrix, _scene_path(path)).lower())
        self._extend_with_arm(q)

    def _extend_with_arm(self, q: np.ndarray) -> None:
        """Make the camera's view include the arm's joints and tip at q."""
        model = self.model
        pin.framesForwardKinematics(model.model, self.data, np.asarray(q, dtype=float))
        frames = (*model.link_frame_ids, model.tip_frame_id)
        points = np.array([model.plane.to_plane(self.data.oMf[f].translation) for f in frames])
        self._extent += [points.min(axis=0), points.max(axis=0)]

    def poses(self, q: np.ndarray) -> list[tuple[str, np.ndarray]]:
        """World pose of every drawn geometry at configuration q."""
        if self.geometry_model is None or self.geometry_data is None:
            return []
        pin.forwardKinematics(self.model.model, self.data, np.asarray(q, dtype=float))
        pin.updateGeometryPlacements(
            self.model.model, self.data, self.geometry_model, self.geometry_data
        )
        placements = self.geometry_data.oMg
        return [(path, placements[index].homogeneous @ local) for path, local, index in self._nodes]

    # --- obstacles and paths -------------------------------------------------------

    def _plane_pose(self, center: np.ndarray, angle: float = 0.0) -> np.ndarray:
        plane = self.model.plane
        c, s = math.cos(angle), math.sin(angle)
        axes = np.column_stack([plane.basis, plane.normal])
        pose = np.eye(4)
        pose[:3, :3] = axes @ np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
        pose[:3, 3] = plane.to_world(np.asarray(center, dtype=float))
        return pose

    def add_obstacles(self, obstacles: Sequence[Obstacle]) -> None:
        """Obstacles as slabs in the plane, green when active, red when not."""
        for index, obstacle in enumerate(obstacles):
            colour = ACTIVE_RGB if obstacle.active else INACTIVE_RGB
            material = mg.MeshPhongMaterial(color=colour, opacity=0.55, transparent=True)
            path = ScenePath(("scene", "obstacles", safe_name(obstacle.name, index)))
            if isinstance(obstacle, Rectangle):
                shape: mg.Geometry = mg.Box([*obstacle.size, OBSTACLE_THICKNESS])
                pose = self._plane_pose(obstacle.center, obstacle.angle)
            elif isinstance(obstacle, Circle):
                shape = mg.Cylinder(OBSTACLE_THICKNESS, obstacle.radius)
                pose = self._plane_pose(obstacle.center) @ _CYLINDER_TO_Y
            elif isinstance(obstacle, Polygon):
                shape = _prism(obstacle.vertices() - obstacle.center)
                pose = self._plane_pose(obstacle.center)
            else:  # pragma: no cover - the Obstacle union is closed
                continue
            self.commands.append(SetObject(shape, material, path).lower())
            self.commands.append(SetTransform(pose, path).lower())
            self._extent += [obstacle.vertices().min(axis=0), obstacle.vertices().max(axis=0)]

    def add_path(self, name: str, points: np.ndarray, colour: int) -> None:
        """A polyline through plane points (N, 2) [m]."""
        if len(points) < 2:
            return
        self._extent += [np.min(points, axis=0), np.max(points, axis=0)]
        world = self.model.plane.to_world(np.asarray(points, dtype=float).T)
        line = mg.Line(
            mg.PointsGeometry(world.astype(np.float32)), mg.LineBasicMaterial(color=colour)
        )
        self.commands.append(
            SetObject(line, path=ScenePath(("scene", "paths", _UNSAFE.sub("_", name)))).lower()
        )

    # --- camera and animation ------------------------------------------------------

    def add_camera(self) -> None:
        """Face the plane: the scene is turned so that e₁ is right, e₂ up, n towards the eye.

        The viewer's orbit controls always look at the world origin, so the scene (under
        ``/scene``) is moved instead of the camera: its centre to the origin, the plane
        normal to world x, e₁ to world y, e₂ to world z; the camera sits on world +x.
        """
        plane = self.model.plane
        corners = np.array(self._extent) if self._extent else np.zeros((1, 2))
        low, high = corners.min(axis=0), corners.max(axis=0)
        centre = plane.to_world(0.5 * (low + high))
        size = float(max(np.max(high - low), 0.3)) * 1.15
        turn = np.vstack([plane.normal, plane.basis[:, 0], plane.basis[:, 1]])
        pose = np.eye(4)
        pose[:3, :3] = turn
        pose[:3, 3] = -turn @ centre
        self.commands.append(SetTransform(pose, ScenePath(("scene",))).lower())
        camera = ScenePath(("Cameras", "default", "rotated", "<object>"))
        # The default camera's field of view is 75°: a distance of 0.7 × size frames it.
        self.commands.append(SetProperty("position", [0.7 * size, 0.0, 0.0], camera).lower())

    def add_animation(self, configurations: np.ndarray, fps: int) -> None:
        """Play ``configurations`` (frames, n) at ``fps`` frames per second."""
        animation = Animation(default_framerate=fps)
        for frame, q in enumerate(configurations):
            if frame % 10 == 0:
                self._extend_with_arm(q)
            with animation.at_frame(_Root(), frame) as at:
                for path, matrix in self.poses(q):
                    _at(at, path).set_transform(matrix)
        self.commands.append(SetAnimation(animation, play=True, repetitions=1).lower())


class _Root:
    """Stands in for a Visualizer: meshcat's animation frames need only a ``path``."""

    path = ScenePath()


def _scene_path(path: str) -> ScenePath:
    return ScenePath(tuple(path.strip("/").split("/")))


def _at(frame_visualizer: Any, path: str) -> Any:
    target = frame_visualizer
    for part in path.strip("/").split("/"):
        target = target[part]
    return target


def _prism(vertices: np.ndarray) -> mg.TriangularMeshGeometry:
    """A convex polygon extruded along z by :data:`OBSTACLE_THICKNESS`."""
    k = len(vertices)
    h = 0.5 * OBSTACLE_THICKNESS
    points = np.vstack(
        [np.column_stack([vertices, np.full(k, -h)]), np.column_stack([vertices, np.full(k, h)])]
    )
    faces = [[0, i + 1, i] for i in range(1, k - 1)] + [
        [k, k + i, k + i + 1] for i in range(1, k - 1)
    ]
    for i in range(k):
        j = (i + 1) % k
        faces += [[i, j, k + j], [i, k + j, k + i]]
    return mg.TriangularMeshGeometry(points, np.array(faces))
