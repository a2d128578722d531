"""The tables of a scenario that go beyond a straight line: paths, worlds and point tasks.

- ``[trajectory]``: ``kind`` = ``"line"`` (``start``, ``end``), ``"arc"`` (``center``,
  ``radius``, ``start_angle_deg``, ``end_angle_deg``), ``"polyline"`` or ``"spline"``
  (``waypoints``); ``profile`` = ``"cubic"``, ``"linear"`` or ``"trapezoidal"``;
  ``angle_deg = [φ₀, φ₁]`` makes the tip task the pose task (x, y, φ).
- ``[world]``: ``kind`` (horn, corridor, constricted, pipe), ``n``, ``width_scale``,
  ``travel``, ``gains`` (``"relative"``: the clearance gains follow the passage, see
  :func:`toolkit.scenarios.build_paths.relative_gains`): the arm, obstacles, start and
  path are generated when the scenario is built (:mod:`toolkit.scenarios.worlds`), so
  ``[arm]`` and ``[[obstacles]]`` are left out.
- ``[[tasks]]``: point tasks (``kind = "point"``, ``frame``, ``point``, ``target``,
  ``axes``, ``priority``: 0 above the tip task, 1 right below it).

Reading stays in plain Python (no numerical library): ``list`` reads every shipped file.
"""

from __future__ import annotations

import itertools
import math
from typing import Any

from toolkit.scenarios.fields import (
    read_choice,
    read_number,
    read_numbers,
    read_text,
    read_time,
    refuse_unknown,
)
from toolkit.scenarios.records import ScenarioError
from toolkit.scenarios.schema_keys import (
    PATH_KINDS,
    PROFILES,
    TASK_KEYS,
    TIME_UNITS,
    TRAJECTORY_KEYS,
    WORLD_GAINS,
    WORLD_KEYS,
    WORLD_KINDS,
    WORLD_LINKS,
    WORLD_TRAJECTORY_KEYS,
)

_PATH_KEYS = {
    "line": {"start", "end"},
    "arc": {"center", "radius", "start_angle_deg", "end_angle_deg"},
    "polyline": {"waypoints"},
    "spline": {"waypoints"},
}
_COMMON = {"kind", "duration", "profile", "time_unit", "angle_deg"}


def _waypoints(table: dict[str, Any], where: str, least: int) -> tuple[tuple[float, ...], ...]:
    points = table.get("waypoints")
    if not isinstance(points, list) or len(points) < least:
        raise ScenarioError(f"{where}.waypoints must be a list of at least {least} [x, y] points")
    checked = tuple(
        read_numbers({"p": p}, "p", f"{where}.waypoints[{i}]", 2) for i, p in enumerate(points)
    )
    if any(a == b for a, b in itertools.pairwise(checked)):
        raise ScenarioError(f"{where}.waypoints: consecutive points must differ")
    return checked


def read_trajectory(trajectory: dict[str, Any], where: str = "[trajectory]") -> dict[str, Any]:
    """``[trajectory]`` of any path kind, checked; ``start`` and ``end`` always filled in.

    The record keeps ``kind`` only for a path other than a line (a line's record is the
    one a straight-line scenario has always had).

    Raises:
        ScenarioError: Unknown keys, a key of another kind, bad values.
    """
    refuse_unknown(trajectory, TRAJECTORY_KEYS, where)
    kind = read_choice(trajectory, "kind", where, PATH_KINDS, "line")
    refuse_unknown(trajectory, _COMMON | _PATH_KEYS[kind], f"{where} (kind = {kind!r})")
    checked: dict[str, Any] = {}
    if kind == "line":
        checked["start"] = read_numbers(trajectory, "start", where, 2)
        checked["end"] = read_numbers(trajectory, "end", where, 2)
    elif kind == "arc":
        center = read_numbers(trajectory, "center", where, 2)
        radius = read_number(trajectory, "radius", where, True)
        angles = []
        for key in ("start_angle_deg", "end_angle_deg"):
            value = trajectory.get(key)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ScenarioError(f"{where}.{key} must be a finite number [deg]")
            if not math.isfinite(value):
                raise ScenarioError(f"{where}.{key} must be a finite number [deg]")
            angles.append(float(value))
        if angles[0] == angles[1]:
            raise ScenarioError(f"{where}: start_angle_deg and end_angle_deg must differ")
        checked |= {
            "kind": kind,
            "center": center,
            "radius": radius,
            "start_angle_deg": angles[0],
            "end_angle_deg": angles[1],
        }
        for key, angle in (("start", angles[0]), ("end", angles[1])):
            phi = math.radians(angle)
            checked[key] = (center[0] + radius * math.cos(phi), center[1] + radius * math.sin(phi))
    else:
        points = _waypoints(trajectory, where, 2 if kind == "polyline" else 3)
        checked |= {"kind": kind, "waypoints": points, "start": points[0], "end": points[-1]}
    checked |= read_timing(trajectory, where)
    return checked


def read_timing(trajectory: dict[str, Any], where: str) -> dict[str, Any]:
    """``duration``, ``profile``, ``time_unit`` and (when given) ``angle_deg``."""
    checked: dict[str, Any] = {
        "duration": read_time(trajectory, "duration", where),
        "profile": read_choice(trajectory, "profile", where, PROFILES, "cubic"),
        "time_unit": read_choice(trajectory, "time_unit", where, TIME_UNITS, "min"),
    }
    if "angle_deg" in trajectory:
        checked["angle_deg"] = read_numbers(trajectory, "angle_deg", where, 2)
    return checked


def read_world(data: dict[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """``[world]``: the arm record (``{"world": …}``) and the trajectory's timing record.

    Raises:
        ScenarioError: ``[arm]`` or ``[[obstacles]]`` beside ``[world]``, unknown keys, bad
            values.
    """
    world = data["world"]
    if not isinstance(world, dict):
        raise ScenarioError("[world] must be a table")
    for key in ("arm", "obstacles"):
        if key in data:
            raise ScenarioError(f"[world] makes the {key}: leave [{key}] out")
    refuse_unknown(world, WORLD_KEYS, "[world]")
    kind = read_choice(world, "kind", "[world]", WORLD_KINDS, "")
    n = world.get("n")
    low, high = WORLD_LINKS
    if isinstance(n, bool) or not isinstance(n, int) or not low <= n <= high:
        raise ScenarioError(f"[world].n must be a whole number in [{low}, {high}], got {n!r}")
    travel = read_number(world, "travel", "[world]", True, 0.05)
    if travel >= 0.5:
        raise ScenarioError(f"[world].travel must be below 0.5 of the body's length, got {travel}")
    spec = {
        "kind": kind,
        "n": n,
        "width_scale": read_number(world, "width_scale", "[world]", True, 1.0),
        "travel": travel,
        "gains": read_choice(world, "gains", "[world]", WORLD_GAINS, "relative"),
    }
    trajectory = data.get("trajectory", {})
    if not isinstance(trajectory, dict):
        raise ScenarioError("[trajectory] is not a table")
    refuse_unknown(trajectory, WORLD_TRAJECTORY_KEYS, "[trajectory] (with [world])")
    unit = {"time_unit": trajectory.get("time_unit", "s")}
    timing = read_timing(trajectory | unit, "[trajectory]")
    return {"world": spec, "q0_deg": (), "link_radius": 0.0}, {"kind": "world"} | timing


def read_tasks(data: dict[str, Any]) -> tuple[dict[str, Any], ...]:
    """``[[tasks]]``: point tasks beside the tip task, checked.

    Raises:
        ScenarioError: Unknown keys, bad values, repeated names.
    """
    entries = data.get("tasks", [])
    if not isinstance(entries, list):
        raise ScenarioError("tasks must be an array of tables ([[tasks]])")
    tasks = []
    for index, entry in enumerate(entries):
        where = f"tasks[{index}]"
        if not isinstance(entry, dict):
            raise ScenarioError(f"{where} must be a table")
        refuse_unknown(entry, TASK_KEYS, where)
        read_choice(entry, "kind", where, ("point",), "point")
        frame = read_text(entry, "frame", where)
        axes = entry.get("axes", ["x", "y"])
        if (
            not isinstance(axes, list)
            or not axes
            or len(set(axes)) != len(axes)
            or any(a not in ("x", "y") for a in axes)
        ):
            raise ScenarioError(f'{where}.axes must be ["x"], ["y"] or ["x", "y"]')
        priority = entry.get("priority", 1)
        if priority not in (0, 1) or isinstance(priority, bool):
            raise ScenarioError(f"{where}.priority must be 0 (above the tip task) or 1 (below)")
        tasks.append(
            {
                "kind": "point",
                "name": read_text(entry, "name", where, f"point_{frame}"),
                "frame": frame,
                "point": read_numbers(entry, "point", where, 3) if "point" in entry else (0.0,) * 3,
                "target": read_numbers(entry, "target", where, 2),
                "axes": tuple(axes),
                "priority": priority,
            }
        )
    names = [t["name"] for t in tasks]
    if len(set(names)) != len(names):
        raise ScenarioError(f"task names must be unique, got {names}")
    return tuple(tasks)
