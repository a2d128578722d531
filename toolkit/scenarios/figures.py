"""The figures of a run: stroboscopic arm poses (as the thesis draws them) and time series.

Every title names the scenario, the solver, what drives the null space and the control
level; names from scenario and URDF files are drawn as plain text
(:func:`~toolkit.scenarios.labels.plain_text`).
"""

from __future__ import annotations

import io

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Polygon as PolygonPatch

from toolkit.kinematics.configuration import Configuration
from toolkit.scenarios.build import RunSetup
from toolkit.scenarios.labels import (
    control_label,
    plain_text,
    potential_label,
    solver_label,
    time_unit,
)
from toolkit.scenarios.metrics import SETTLING_FRACTION
from toolkit.simulation.result import SimulationResult

#: Colours of the thesis's figures: active obstacles green, inactive red.
ACTIVE_COLOUR = "#2e9d4a"
INACTIVE_COLOUR = "#d64541"
ARM_COLOUR = "#e07020"
#: One colour per obstacle in the time series (matplotlib's "tab10" without orange and green,
#: which the arm and the active obstacles use in the arm figure).
OBSTACLE_COLOURS = (
    "#1f77b4",
    "#d62728",
    "#9467bd",
    "#8c564b",
    "#e377c2",
    "#7f7f7f",
    "#bcbd22",
    "#17becf",
)


def _title(setup: RunSetup, result: SimulationResult) -> str:
    """The title: scenario, solver, what drives the null space, level, and the status.

    ``fig5_5 (Fig. 5.5) — null-space solver: clearance potential + P_J, acceleration level``
    """
    scenario = setup.scenario
    figure = f" (Fig. {scenario.figure})" if scenario.figure else ""
    status = result.status
    reason = f": {status.reason}" if status.reason else ""
    return plain_text(
        f"{scenario.name}{figure} — {solver_label(scenario)}: {potential_label(scenario)}, "
        f"{control_label(scenario)}\n"
        f"{status.code} at t = {status.time:.4g} {time_unit(scenario)}{reason}"
    )


def _png(figure: plt.Figure) -> bytes:
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=110)
    plt.close(figure)
    return buffer.getvalue()


def arm_figure(setup: RunSetup, result: SimulationResult, poses: int = 14) -> bytes:
    """PNG of :func:`arm_plot`."""
    return _png(arm_plot(setup, result, poses))


def timeseries_figure(setup: RunSetup, result: SimulationResult) -> bytes:
    """PNG of :func:`timeseries_plot`."""
    return _png(timeseries_plot(setup, result))


def _obstacle_colour(index: int) -> str:
    return OBSTACLE_COLOURS[index % len(OBSTACLE_COLOURS)]


def arm_plot(setup: RunSetup, result: SimulationResult, poses: int = 14) -> plt.Figure:
    """Obstacles, the desired and traced tip paths, and arm poses over the run.

    Obstacles are filled green when active and red when inactive, as in the thesis; each
    name is written in the obstacle's colour of the time series.
    """
    figure, axes = plt.subplots(figsize=(6.4, 5.6))
    for k, obstacle in enumerate(setup.obstacles):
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
        axes.annotate(
            plain_text(obstacle.name),
            centre,
            ha="center",
            va="center",
            fontsize=8,
            fontweight="bold",
            color=_obstacle_colour(k),
        )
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
    axes.set_title(_title(setup, result), fontsize=9)
    axes.legend(loc="best", fontsize=8)
    return figure


def timeseries_plot(setup: RunSetup, result: SimulationResult) -> plt.Figure:
    """Tracking error, clearance per obstacle, manipulability and joint angles vs time.

    One colour per obstacle (solid when active, dashed when inactive); no clearance panel
    when the scenario has no obstacles. The time axis is in the scenario's unit; the shaded
    start is the settling time the report's tracking error leaves out.
    """
    scenario = setup.scenario
    unit = time_unit(scenario)
    has_obstacles = len(result.obstacle_names) > 0
    rows = 4 if has_obstacles else 3
    figure, axes = plt.subplots(rows, 1, figsize=(6.4, 2.0 * rows + 0.6), sharex=True)
    error_axis, manipulability_axis, joints_axis = axes[0], axes[-2], axes[-1]
    settling = SETTLING_FRACTION * scenario.trajectory["duration"]
    error_axis.axvspan(
        result.t[0],
        settling,
        color="grey",
        alpha=0.15,
        label=f"first {100 * SETTLING_FRACTION:g} % (settling, not scored)",
    )
    error_axis.semilogy(result.t, np.maximum(result.tracking_error, 1e-12), label="|e|")
    error_axis.axhline(1e-3, color="grey", ls=":", lw=0.8, label="1 mm")
    error_axis.set_ylabel("tracking error [m]")
    error_axis.legend(fontsize=7, loc="best")
    if has_obstacles:
        clearance_axis = axes[1]
        for k, name in enumerate(result.obstacle_names):
            active = setup.obstacles[k].active
            clearance_axis.plot(
                result.t,
                result.min_distance_by_obstacle[:, k],
                color=_obstacle_colour(k),
                ls="-" if active else "--",
                label=plain_text(f"{name} ({'active' if active else 'inactive'})"),
            )
        clearance_axis.axhline(0.0, color="k", lw=0.8)
        clearance_axis.set_ylabel("min clearance [m]")
        clearance_axis.legend(fontsize=7, loc="best", ncol=min(3, len(result.obstacle_names)))
    manipulability_axis.plot(result.t, result.manipulability)
    manipulability_axis.set_ylabel("manipulability w [m²]")
    angles = np.degrees(result.q)
    for j in range(angles.shape[1]):
        joints_axis.plot(result.t, angles[:, j], label=f"q{j + 1}")
    joints_axis.set_ylabel("joint angles [deg]")
    joints_axis.set_xlabel(f"time [{unit}]")
    joints_axis.legend(fontsize=7, loc="best", ncol=min(4, angles.shape[1]))
    for axis in axes:
        axis.grid(alpha=0.3)
    error_axis.set_title(_title(setup, result), fontsize=9)
    # Fixed margins in inches (what tight_layout finds for these labels), without the
    # extra draw tight_layout makes to measure them: half the cost of the figure.
    height = 2.0 * rows + 0.6
    figure.subplots_adjust(
        left=0.13, right=0.975, top=1.0 - 0.5 / height, bottom=0.45 / height, hspace=0.12
    )
    return figure
