"""One-call exports: a planar URDF at a configuration, and an animated run, as static HTML."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from toolkit.model.planar_model import PlanarModel
from toolkit.obstacles.shapes import Obstacle
from toolkit.simulation.result import SimulationResult
from toolkit.viewer.scene import SceneBuilder
from toolkit.viewer.static_html import write_html

#: Colour of the desired path and of the traced tip path.
DESIRED_RGB = 0x222222
TRACED_RGB = 0x1F5FBF
#: Playback length of an animation [s] and its frame rate [1/s].
PLAYBACK_SECONDS = 10.0
FRAME_RATE = 30


def export_view(
    model: PlanarModel,
    path: str | Path,
    q: npt.ArrayLike | None = None,
    obstacles: Sequence[Obstacle] = (),
    title: str | None = None,
) -> Path:
    """Write a static HTML view of ``model`` at ``q`` [rad] among ``obstacles``."""
    configuration = model.neutral() if q is None else np.asarray(q, dtype=float)
    return write_html(view_commands(model, configuration, obstacles), title or model.name, path)


def view_commands(
    model: PlanarModel, q: np.ndarray, obstacles: Sequence[Obstacle] = ()
) -> list[dict[str, Any]]:
    """The meshcat commands of ``model`` at ``q`` [rad] among ``obstacles``, with a camera."""
    builder = SceneBuilder(model)
    builder.add_arm(q)
    builder.add_obstacles(obstacles)
    builder.add_camera()
    return builder.commands


def export_animation(
    model: PlanarModel,
    result: SimulationResult,
    path: str | Path,
    obstacles: Sequence[Obstacle] = (),
    title: str | None = None,
    seconds: float = PLAYBACK_SECONDS,
    fps: int = FRAME_RATE,
) -> Path:
    """Write a run as a meshcat animation (play, pause, scrub in the viewer's controls).

    The run is resampled to ``seconds × fps`` frames (at most one per recorded sample), so
    every shipped scenario's file stays small whatever its duration. The page opened as
    ``animation.html#t=2.5`` shows the frame at playback time 2.5 s (of ``seconds``), paused.
    """
    commands = animation_commands(model, result, obstacles, seconds, fps)
    return write_html(commands, title or model.name, path)


def animation_commands(
    model: PlanarModel,
    result: SimulationResult,
    obstacles: Sequence[Obstacle] = (),
    seconds: float = PLAYBACK_SECONDS,
    fps: int = FRAME_RATE,
) -> list[dict[str, Any]]:
    """The meshcat commands of a run: the arm, obstacles, both tip paths, the animation.

    The run is resampled to ``seconds × fps`` frames (at most one per recorded sample).
    """
    builder = SceneBuilder(model)
    builder.add_arm(result.q[0])
    builder.add_obstacles(obstacles)
    builder.add_path("desired", result.tip_desired, DESIRED_RGB)
    builder.add_path("traced", result.tip, TRACED_RGB)
    frames = int(min(len(result.t), max(2, round(seconds * fps))))
    times = np.linspace(result.t[0], result.t[-1], frames)
    configurations = np.column_stack(
        [np.interp(times, result.t, result.q[:, j]) for j in range(result.q.shape[1])]
    )
    builder.add_animation(configurations, fps)
    builder.add_camera()
    return builder.commands
