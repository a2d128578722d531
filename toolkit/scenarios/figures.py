"""The figures of a run: stroboscopic arm poses (as the thesis draws them) and time series."""

from __future__ import annotations

import io

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Polygon as PolygonPatch

from toolkit.kinematics.configuration import Configuration
from toolkit.scenarios.build import RunSetup
from toolkit.simulation.result import SimulationResult

#: Colours of the thesis's figures: active obstacles green, inactive red.
ACTIVE_COLOUR = "#2e9d4a"
INACTIVE_COLOUR = "#d64541"
ARM_COLOUR = "#e07020"


def _png(figure: plt.Figure) -> bytes:
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=110)
    plt.close(figure)
    return buffer.getvalue()


def arm_figure(setup: RunSetup, result: SimulationResult, poses: int = 14) -> bytes:
    """PNG: obstacles, the desired and traced tip paths, and arm poses over the run."""
    figure, axes = plt.subplots(figsize=(6.4, 5.6))
    for obstacle in setup.obstacles:
        colour = ACTIVE_COLOUR if obstacle.active else INACTIVE_COLOUR
        axes.add_patch(
            PolygonPatch(
                obstacle.vertices(),
                closed=True,
                facecolor=colour,
                alpha=0.35,
                edgecolor=colour,
                label=None,
            )
        )
        centre = np.mean(obstacle.vertices(), axis=0)
        axes.annotate(obstacle.name, centre, ha="center", va="center", fontsize=8)
    state = Configuration(setup.model, setup.q0)
    indices = np.unique(np.linspace(0, len(result.t) - 1, poses).astype(int))
    for rank, index in enumerate(indices):
        state.update(result.q[index])
        points = state.joint_positions
        shade = 0.25 + 0.75 * rank / max(len(indices) - 1, 1)
        axes.plot(
            points[:, 0],
            points[:, 1],
            "-o",
            color=ARM_COLOUR,
            alpha=shade,
            lw=1.6,
            ms=2.5,
            zorder=3,
        )
    desired = np.array(
        [setup.trajectory.position(t) for t in np.linspace(0, setup.trajectory.duration, 50)]
    )
    axes.plot(desired[:, 0], desired[:, 1], "k--", lw=1.0, label="desired path", zorder=4)
    axes.plot(
        result.tip[:, 0], result.tip[:, 1], color="#1f5fbf", lw=1.2, label="traced tip", zorder=5
    )
    axes.plot([0], [0], "ks", ms=6, zorder=6)
    axes.set_aspect("equal")
    axes.grid(alpha=0.3)
    axes.set_xlabel("x [m]")
    axes.set_ylabel("y [m]")
    scenario = setup.scenario
    potential = scenario.control["potential"] if scenario.avoids else "no avoidance"
    axes.set_title(
        f"{scenario.name} (Fig. {scenario.figure}) — {potential}\n{result.status}", fontsize=9
    )
    axes.legend(loc="best", fontsize=8)
    return _png(figure)


def timeseries_figure(setup: RunSetup, result: SimulationResult) -> bytes:
    """PNG: tracking error, clearance per obstacle, manipulability and joint angles vs time."""
    figure, axes = plt.subplots(4, 1, figsize=(6.4, 8.0), sharex=True)
    axes[0].semilogy(result.t, np.maximum(result.tracking_error, 1e-12))
    axes[0].axhline(1e-3, color="grey", ls=":", lw=0.8)
    axes[0].set_ylabel("tracking error [m]")
    for k, name in enumerate(result.obstacle_names):
        active = setup.obstacles[k].active
        axes[1].plot(
            result.t,
            result.min_distance_by_obstacle[:, k],
            color=ACTIVE_COLOUR if active else INACTIVE_COLOUR,
            ls="-" if active else "--",
            label=f"{name} ({'active' if active else 'inactive'})",
        )
    axes[1].axhline(0.0, color="k", lw=0.8)
    axes[1].set_ylabel("min clearance [m]")
    if result.obstacle_names:
        axes[1].legend(fontsize=7, loc="best")
    axes[2].plot(result.t, result.manipulability)
    axes[2].set_ylabel("manipulability w [m²]")
    axes[3].plot(result.t, np.degrees(result.q))
    axes[3].set_ylabel("joint angles [deg]")
    axes[3].set_xlabel("time [scenario unit]")
    for axis in axes:
        axis.grid(alpha=0.3)
    axes[0].set_title(f"{setup.scenario.name}: {result.status}", fontsize=9)
    figure.tight_layout()
    return _png(figure)
