"""Every geometric number is bounded, in the scenario schema and in the library alike.

Obstacle sizes, radii and positions, polygon vertices and widths, path points, an arc's
radius and angles, the steps between waypoints, the link radius, durations and the world's
scales: each at 1e-200, 1e-40, 1e300, ±inf and NaN, through a scenario (one
:class:`ScenarioError` naming the key and the valid range), through the library's
constructors (one :class:`InputError`) and on the command line (one line, exit 2). Lengths
lie in [1e-6, 1e6] m; a coordinate may be as small as it likes (1e-200 m is a point at the
origin) but not beyond ±1e6 m; an angle within ±100 turns. At the bounds the thesis
potential's contour and gradient stay finite.
"""

from __future__ import annotations

import copy
import json
import math
import subprocess
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import toolkit
from toolkit.cli.main import main
from toolkit.collision import CollisionScene, link_capsules
from toolkit.errors import InputError
from toolkit.obstacles import circle, parse_obstacle, polygon, rectangle, shapes
from toolkit.potentials import ThesisObstaclePotential
from toolkit.scenarios import schema_keys, worlds
from toolkit.scenarios.schema import ScenarioError, parse_mapping, parse_scenario
from toolkit.trajectories import CircularArc, Polyline, Spline, bounds, straight_line

TINY = (1e-200, 1e-40)
HUGE = (1e300, -1e300, math.inf, -math.inf, math.nan)
EVERY = TINY + HUGE

# --- the library ----------------------------------------------------------------------------

#: (what, make(value), whether a tiny value is valid — a coordinate or an angle — or not).
LIBRARY: list[tuple[str, Callable[[float], Any], bool]] = [
    ("circle radius", lambda v: circle((0.0, 0.0), v), False),
    ("circle center", lambda v: circle((v, 0.3), 0.1), True),
    ("rectangle side", lambda v: rectangle((0.0, 0.0), (1.0, v)), False),
    ("rectangle center", lambda v: rectangle((0.2, v), (1.0, 1.0)), True),
    ("rectangle angle", lambda v: rectangle((0.0, 0.0), (1.0, 1.0), angle=v), True),
    ("polygon extent", lambda v: polygon([(0.0, 0.0), (v, 0.0), (0.0, v)]), False),
    ("polygon width", lambda v: polygon([(0.0, 0.0), (1.0, 0.0), (0.5, v)]), False),
    ("polygon vertex", lambda v: polygon([(v, 0.0), (1.0, 0.0), (0.0, 1.0)]), True),
    ("arc radius", lambda v: CircularArc(np.zeros(2), v, 0.0, 1.0, 1.0), False),
    ("arc center", lambda v: CircularArc(np.array([v, 0.0]), 1.0, 0.0, 1.0, 1.0), True),
    ("arc start angle", lambda v: CircularArc(np.zeros(2), 1.0, v, 1.0, 1.0), True),
    ("arc end angle", lambda v: CircularArc(np.zeros(2), 1.0, 0.0, v, 1.0), True),
    ("arc duration", lambda v: CircularArc(np.zeros(2), 1.0, 0.0, 1.0, v), False),
    ("line end", lambda v: straight_line((0.0, 0.0), (v, 1.0), 1.0), True),
    ("line duration", lambda v: straight_line((0.0, 0.0), (1.0, 1.0), v), False),
    ("polyline step", lambda v: Polyline(np.array([(0, 0), (1, 0), (1, v)]), 1.0), False),
    ("polyline point", lambda v: Polyline(np.array([(v, 0.0), (1.0, 0.0)]), 1.0), True),
    ("polyline duration", lambda v: Polyline(np.array([(0, 0), (1, 0)]), v), False),
    ("spline step", lambda v: Spline(np.array([(0, 0), (1, 0), (1, v)]), 1.0), False),
    ("spline duration", lambda v: Spline(np.array([(0, 0), (1, 0), (1, 1)]), v), False),
    ("world width_scale", lambda v: worlds.make_world("horn", 10, width_scale=v), False),
    ("world travel", lambda v: worlds.make_world("horn", 10, travel=v), False),
]
#: What every refusal of the library names: one of the ranges.
RANGES = (
    "[1e-06, 1e+06] m",
    "±1e+06 m",
    "628.319 rad",
    "[1e-09, 1e+09]",
    "at least 1e-06 m",
    "[0.001, 1000]",
    "[1e-06, 0.5)",
)


def _one_line(error: BaseException) -> str:
    text = str(error)
    assert "\n" not in text, text
    return text


@pytest.mark.parametrize("value", EVERY)
@pytest.mark.parametrize(("what", "make", "tiny_is_valid"), LIBRARY, ids=[c[0] for c in LIBRARY])
def test_the_library_refuses_a_geometric_number_out_of_range(
    what: str, make: Callable[[float], Any], tiny_is_valid: bool, value: float
) -> None:
    if value in TINY and tiny_is_valid:
        made = make(value)  # a point at the origin, an angle of nothing: valid
        if hasattr(made, "sample"):
            for t in (0.0, 0.3, 1.0):
                assert all(np.all(np.isfinite(part)) for part in made.sample(t))
        return
    with pytest.raises(InputError) as caught:
        make(value)
    text = _one_line(caught.value)
    assert any(words in text for words in RANGES), text


@pytest.mark.parametrize("value", EVERY)
def test_the_link_radius_is_a_bounded_length(value: float) -> None:
    model = toolkit.load_preset("arm4")
    with pytest.raises(InputError, match=r"link radius must be a positive length in \[1e-06"):
        link_capsules(model, value)
    with pytest.raises(InputError, match="link radius"):
        CollisionScene(model, [], link_radius=value)


def test_the_bounds_themselves_are_accepted() -> None:
    low, high = shapes.MIN_SIZE, shapes.MAX_COORDINATE
    for size in (low, high):
        assert circle((high, -high), size).radius == size
        assert rectangle((-high, high), (size, size), angle=shapes.MAX_ANGLE).size[0] == size
    assert polygon([(0.0, 0.0), (1.0, 0.0), (0.5, low)]).vertices().shape == (3, 2)
    arc = CircularArc(np.array([high, high]), low, -bounds.MAX_ANGLE, bounds.MAX_ANGLE, 1e-9)
    for t in np.linspace(0.0, 1e-9, 7):
        assert all(np.all(np.isfinite(part)) for part in arc.sample(float(t)))
    line = straight_line((-high, -high), (high, high), bounds.DURATION_RANGE[0])
    assert all(np.all(np.isfinite(part)) for part in line.sample(0.5e-9))
    assert Polyline(np.array([(0.0, 0.0), (high, 0.0), (high, low)]), 1e9).end[1] == low
    narrow = worlds.make_world("horn", 10, width_scale=worlds.WIDTH_SCALE_RANGE[0])
    assert narrow.width == pytest.approx(2e-3 * math.log(10) / 10)
    short = worlds.make_world("horn", 10, travel=worlds.TRAVEL_RANGE[0])
    assert np.hypot(*(short.path.end - short.path.start)) == pytest.approx(1e-6, rel=1e-3)


def test_a_polyline_step_whose_share_of_the_path_rounds_to_nothing_is_refused() -> None:
    points = [(0.0, 0.0)] + [((-1) ** k * 1e6, 1e6 * (k % 2)) for k in range(1, 2001)]
    points.append((points[-1][0], points[-1][1] + 1e-6))
    with pytest.raises(InputError, match="too short beside the path's whole length"):
        Polyline(np.array(points), 1e9)


def test_the_command_line_spec_refuses_out_of_range_obstacles() -> None:
    for text, words in (
        ("circle:0,0,1e-200", "[1e-06, 1e+06] m"),
        ("circle:0,0,1e-40", "[1e-06, 1e+06] m"),
        ("rect:1e300,0,1,1", "±1e+06 m"),
        ("rect:0,0,1,1,1e300", "628.319 rad"),
        ("polygon:0,0,1e-200,0,0,1e-200", "at least 1e-06 m"),
    ):
        with pytest.raises(InputError) as caught:
            parse_obstacle(text, "O1")
        assert words in _one_line(caught.value)
    with pytest.raises(InputError, match="36000 deg"):
        parse_obstacle("rect:0,0,1,1,1e300", "O1", degrees=True)


# --- the scenario schema --------------------------------------------------------------------

BASE: dict[str, Any] = {
    "name": "bounds",
    "arm": {"preset": "arm4", "q0_deg": [0, 0, 0, 1]},
    "trajectory": {"start": [1.5499, 0.0044], "end": [1.4, 0.3], "duration": 1.0},
    "obstacles": [
        {"shape": "circle", "name": "C", "center": [0.8, 0.8], "radius": 0.1},
        {"shape": "rect", "name": "R", "center": [-0.8, 0.8], "size": [0.2, 0.3]},
        {"shape": "polygon", "name": "P", "vertices": [[0.5, -1.0], [1.0, -1.0], [0.7, -0.6]]},
    ],
    "control": {},
}
ARC = {
    "kind": "arc",
    "center": [0.0, 0.0],
    "radius": 1.2,
    "start_angle_deg": 0.0,
    "end_angle_deg": 30.0,
    "duration": 1.0,
}


def _set(data: dict[str, Any], path: tuple[Any, ...], value: Any) -> dict[str, Any]:
    data = copy.deepcopy(data)
    target = data
    for key in path[:-1]:
        target = target[key]
    target[path[-1]] = value
    return data


def _arc(data: dict[str, Any]) -> dict[str, Any]:
    return data | {"trajectory": dict(ARC)}


def _polyline(data: dict[str, Any]) -> dict[str, Any]:
    waypoints = [[1.5, 0.0], [1.4, 0.1], [1.3, 0.2]]
    return data | {"trajectory": {"kind": "polyline", "waypoints": waypoints, "duration": 1.0}}


def _with_task(data: dict[str, Any]) -> dict[str, Any]:
    return data | {"tasks": [{"frame": "link2", "target": [0.5, 0.5], "point": [0.0, 0.0, 0.0]}]}


def _world(_: dict[str, Any]) -> dict[str, Any]:
    return {
        "name": "world",
        "world": {"kind": "horn", "n": 10},
        "trajectory": {"duration": 1.0},
        "control": {},
    }


#: (the key as the message names it, how to build the mapping, the path to the value, whether
#: a tiny value is valid).
SCHEMA: list[tuple[str, Callable[[dict], dict], tuple[Any, ...], bool]] = [
    ("obstacles[0].radius", lambda d: d, ("obstacles", 0, "radius"), False),
    ("obstacles[0].center[0]", lambda d: d, ("obstacles", 0, "center", 0), True),
    ("obstacles[1].size[1]", lambda d: d, ("obstacles", 1, "size", 1), False),
    ("obstacles[1].center[1]", lambda d: d, ("obstacles", 1, "center", 1), True),
    ("obstacles[1].angle_deg", lambda d: d, ("obstacles", 1, "angle_deg"), True),
    ("obstacles[2].vertices[2][1]", lambda d: d, ("obstacles", 2, "vertices", 2, 1), True),
    ("[trajectory].start[0]", lambda d: d, ("trajectory", "start", 0), True),
    ("[trajectory].end[1]", lambda d: d, ("trajectory", "end", 1), True),
    ("[trajectory].duration", lambda d: d, ("trajectory", "duration"), False),
    (
        "[trajectory].angle_deg[1]",
        lambda d: d | {"trajectory": d["trajectory"] | {"angle_deg": [0.0, 0.0]}},
        ("trajectory", "angle_deg", 1),
        True,
    ),
    ("[trajectory].radius", _arc, ("trajectory", "radius"), False),
    ("[trajectory].center[1]", _arc, ("trajectory", "center", 1), True),
    ("[trajectory].start_angle_deg", _arc, ("trajectory", "start_angle_deg"), True),
    ("[trajectory].end_angle_deg", _arc, ("trajectory", "end_angle_deg"), True),
    ("[trajectory].waypoints[2]", _polyline, ("trajectory", "waypoints", 2, 0), True),
    (
        "[arm].link_radius",
        lambda d: d | {"arm": d["arm"] | {"link_radius": 0.02}},
        ("arm", "link_radius"),
        False,
    ),
    ("tasks[0].target[0]", _with_task, ("tasks", 0, "target", 0), True),
    ("tasks[0].point[2]", _with_task, ("tasks", 0, "point", 2), True),
    ("[world].width_scale", _world, ("world", "width_scale"), False),
    ("[world].travel", _world, ("world", "travel"), False),
]


@pytest.mark.parametrize("value", EVERY)
@pytest.mark.parametrize(
    ("key", "build", "path", "tiny_is_valid"), SCHEMA, ids=[c[0] for c in SCHEMA]
)
def test_the_schema_refuses_a_geometric_number_naming_the_key_and_the_range(
    key: str,
    build: Callable[[dict], dict],
    path: tuple[Any, ...],
    tiny_is_valid: bool,
    value: float,
) -> None:
    data = _set(build(BASE), path, value)
    if value in TINY and tiny_is_valid:
        parse_mapping(data)
        return
    with pytest.raises(ScenarioError) as caught:
        parse_mapping(data)
    text = _one_line(caught.value)
    assert key in text, text
    ranges = ("[1e-06, 1e+06] m", "±1e+06 m", "±36000 deg", "[1e-09, 1e+09]", "[0.001, 1000]")
    ranges += ("[1e-06, 0.5)", "at least 1e-06 m")
    assert any(words in text for words in ranges), text


def test_waypoints_closer_than_a_micrometre_are_refused_naming_them() -> None:
    data = _set(_polyline(BASE), ("trajectory", "waypoints", 2), [1.4, 0.1 + 1e-7])
    with pytest.raises(ScenarioError, match=r"waypoints\[1\] and \[2\] are 1e-07 m apart"):
        parse_mapping(data)


def test_a_polygon_of_no_extent_is_refused_by_the_schema() -> None:
    data = _set(BASE, ("obstacles", 2, "vertices"), [[0.0, 0.0], [1e-200, 0.0], [0.0, 1e-200]])
    with pytest.raises(ScenarioError, match=r"obstacles\[2\].vertices span 1e-200 m"):
        parse_mapping(data)


def test_toml_infinities_and_nans_are_refused_naming_the_range() -> None:
    text = """
name = "t"
[arm]
preset = "arm4"
q0_deg = [0, 0, 0, 1]
[trajectory]
start = [1.5499, 0.0044]
end = [1.4, 0.3]
duration = 1.0
[[obstacles]]
shape = "circle"
center = [0.8, 0.8]
radius = {radius}
[control]
"""
    for literal in ("nan", "inf", "-inf", "1e-200", "1e300"):
        with pytest.raises(ScenarioError, match=r"obstacles\[0\].radius = .* is not in \[1e-06"):
            parse_scenario(text.format(radius=literal))


def test_the_scenario_copies_of_the_bounds_equal_the_library_ones() -> None:
    assert schema_keys.LENGTH_RANGE == (shapes.MIN_SIZE, shapes.MAX_COORDINATE)
    assert schema_keys.LENGTH_RANGE == (bounds.MIN_LENGTH, bounds.MAX_COORDINATE)
    assert schema_keys.MAX_COORDINATE == shapes.MAX_COORDINATE == bounds.MAX_COORDINATE
    assert schema_keys.MAX_ANGLE_DEG == pytest.approx(math.degrees(shapes.MAX_ANGLE))
    assert shapes.MAX_ANGLE == bounds.MAX_ANGLE == 2.0 * math.pi * shapes.MAX_TURNS
    assert schema_keys.TIME_RANGE == bounds.DURATION_RANGE
    assert schema_keys.WORLD_WIDTH_SCALE == worlds.WIDTH_SCALE_RANGE
    assert schema_keys.WORLD_TRAVEL == worlds.TRAVEL_RANGE


def test_the_page_quotes_the_geometric_bounds() -> None:
    root = Path(__file__).resolve().parents[2]
    page = (root / "docs" / "howto" / "inputs-and-limits.md").read_text(encoding="utf-8")
    page = " ".join(page.split())
    quoted = {
        "lie in [1e-6, 1e6] m (`toolkit.obstacles.shapes.MIN_SIZE`": shapes.MIN_SIZE == 1e-6,
        "within ±100 turns (`toolkit.obstacles.shapes.MAX_TURNS`": shapes.MAX_TURNS == 100,
        "(`toolkit.trajectories.bounds.MIN_LENGTH`)": bounds.MIN_LENGTH == 1e-6,
        "within ±36 000°, 100 turns": schema_keys.MAX_ANGLE_DEG == 36_000,
        "`[world].width_scale` lies in [1e-3, 1e3]": worlds.WIDTH_SCALE_RANGE == (1e-3, 1e3),
        "`[world].travel` in [1e-6, 0.5)": worlds.TRAVEL_RANGE == (1e-6, 0.5),
        "a length in [1e-6, 1e6] m": schema_keys.LENGTH_RANGE == (1e-6, 1e6),
    }
    for phrase, matches in quoted.items():
        assert phrase in page, phrase
        assert matches, phrase


# --- the command line -------------------------------------------------------------------------


def _main(capsys: pytest.CaptureFixture[str], *args: str) -> subprocess.CompletedProcess[str]:
    try:
        code = main(list(args))
    except SystemExit as exit_:
        code = int(exit_.code or 0)
    out, err = capsys.readouterr()
    return subprocess.CompletedProcess(args, code, out, err)


def _refused(result: subprocess.CompletedProcess[str], *words: str) -> str:
    assert result.returncode == 2, (result.stdout, result.stderr)
    assert "Traceback" not in result.stderr
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:"), result.stderr
    for word in words:
        assert word in lines[0], lines[0]
    return lines[0]


@pytest.mark.parametrize("value", ["1e-200", "1e-40", "1e300", "inf", "nan"])
def test_run_refuses_a_circle_radius_out_of_range_in_one_line(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, value: str
) -> None:
    toml = _toml(BASE).replace("radius = 0.1", f"radius = {value}")
    path = tmp_path / "bad.toml"
    path.write_text(toml, encoding="utf-8")
    result = _main(capsys, "run", str(path), "--quiet", "--out", str(tmp_path / "out"))
    _refused(result, "obstacles[0].radius", "[1e-06, 1e+06] m")
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("value", ["1e-200", "1e-40", "1e300", "inf", "nan"])
def test_run_refuses_an_arc_out_of_range_in_one_line(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, value: str
) -> None:
    toml = _toml(_arc(BASE))
    for key, words in (
        ("end_angle_deg = 30.0", "±36000 deg"),
        ("radius = 1.2", "[1e-06, 1e+06] m"),
    ):
        name = key.split(" ")[0]
        bad = toml.replace(key, f"{name} = {value}")
        if value in ("1e-200", "1e-40") and name == "end_angle_deg":
            continue  # a tiny angle is a valid one
        path = tmp_path / f"{name}.toml"
        path.write_text(bad, encoding="utf-8")
        result = _main(capsys, "run", str(path), "--quiet", "--out", str(tmp_path / "out"))
        _refused(result, f"[trajectory].{name}", words)


@pytest.mark.parametrize(
    "spec",
    ["circle:0,0,1e-200", "circle:0,0,1e-40", "circle:0,0,1e300", "rect:0,0,1e-200,1"],
)
def test_inspect_refuses_an_obstacle_out_of_range_in_one_line(
    capsys: pytest.CaptureFixture[str], spec: str
) -> None:
    _refused(_main(capsys, "inspect", "arm4", "--obstacle", spec), "O1", "[1e-06, 1e+06] m")


def _toml(data: dict[str, Any]) -> str:
    """A scenario mapping as TOML (tables and arrays of tables, numbers and strings only)."""
    lines = [f"name = {json.dumps(data['name'])}"]
    for table in ("arm", "trajectory", "control"):
        lines.append(f"[{table}]")
        for key, value in data.get(table, {}).items():
            lines.append(f"{key} = {json.dumps(value)}")
    for entry in data.get("obstacles", []):
        lines.append("[[obstacles]]")
        for key, value in entry.items():
            lines.append(f"{key} = {json.dumps(value)}")
    return "\n".join(lines) + "\n"


# --- the thesis potential at the bounds ------------------------------------------------------


def _potential_parts(potential: ThesisObstaclePotential, state: Any) -> tuple[Any, Any, Any]:
    return potential.contours(state), potential.value(state), potential.gradient(state)


def test_the_thesis_potential_is_finite_at_the_bounds() -> None:
    """Obstacles of the least size at the farthest coordinates, and of the largest size: the
    contour C_o, P_o and ∂P_o/∂θ are finite (1e-40 overflowed to a NaN)."""
    model = toolkit.load_preset("arm4")
    far, least = shapes.MAX_COORDINATE, shapes.MIN_SIZE
    obstacles = [
        circle((far, -far), least, name="tiny_disc"),
        rectangle((-far, far), (least, least), angle=shapes.MAX_ANGLE, name="tiny_box"),
        rectangle((far, far), (least, far), name="needle"),
        circle((-far, -far), far, name="huge_disc"),
    ]
    potential = ThesisObstaclePotential(obstacles, gain=50.0)
    q = np.radians([10.0, 25.0, 50.0, -55.0])
    parts = _potential_parts(potential, toolkit.Configuration(model, q))
    for part in parts:
        assert np.all(np.isfinite(part))
    # the tiny disc 1.4e6 m away: C = (1.4e6 / 1e-6)⁸ ≈ 1.6e97, finite
    assert 1e96 < parts[0][:, 0].min() < np.inf


def test_the_thesis_contour_is_finite_at_the_farthest_point_a_chain_reaches() -> None:
    """1e9 m from an obstacle of 1e-6 m (1000 links of 1e6 m): C ≈ 1e120 and (C − 1)² ≈ 1e240,
    what the gradient divides by."""
    least = shapes.MIN_SIZE
    obstacles = [
        circle((0.0, 0.0), least, name="disc"),
        rectangle((0.0, 0.0), (least, least), angle=1.0, name="box"),
    ]
    potential = ThesisObstaclePotential(obstacles, gain=1e6)
    points = np.array([[1e9, 0.0], [-7e8, 7e8], [3.0, -1e9]])
    value, gradient = potential._evaluate(points)
    assert np.all(np.isfinite(value)) and np.all(np.isfinite(gradient))
    assert np.all(np.isfinite((value - 1.0) ** 2))
    assert value.max() < 1e125
    # what a radius of 1e-40 m gives 1 m away: an infinite contour (the old NaN gradient)
    with np.errstate(over="ignore"):
        assert np.isinf(np.float64(1.0 / 1e-40) ** 8)


def test_a_run_with_the_thesis_potential_and_a_micrometre_disc_completes(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    """The issue's case at the bound: an active disc of 1e-6 m (1e-40 m made the contour
    overflow, the gradient NaN and the run fail) avoided with the thesis potential."""
    data = _set(BASE, ("obstacles", 0), {"shape": "circle", "name": "C", "center": [1.0, 0.6]})
    data["obstacles"][0]["radius"] = shapes.MIN_SIZE
    data["obstacles"] = data["obstacles"][:1]
    data["control"] = {"secondary": ["obstacles"], "potential": "thesis"}
    toml = _toml(data) + "[sim]\ndt = 0.01\nsamples = 10\n"
    path = tmp_path / "tiny.toml"
    path.write_text(toml, encoding="utf-8")
    out = tmp_path / "out"
    result = _main(capsys, "run", str(path), "--quiet", "--out", str(out))
    assert result.returncode == 0, result.stderr
    assert "completed" in result.stdout
    metrics = json.loads((out / "metrics.json").read_text(encoding="utf-8"))
    assert metrics["status"] == "completed" and metrics["steps"] == 100
    assert math.isfinite(metrics["max_tracking_error"]) and metrics["max_tracking_error"] < 1e-2
    assert metrics["min_clearance"] > 0.0 and not metrics["collided"]


@pytest.mark.parametrize(
    ("table", "key", "value", "message"),
    [
        ("control", "d0", 1e-300, r"\[control\].d0 = 1e-300 is not in \[1e-06, 1e\+06\] m"),
        ("control", "d0", 1e300, r"\[control\].d0 = 1e\+300 is not in \[1e-06, 1e\+06\] m"),
        ("arm", "q_max_deg", [1e300] * 3, r"\[arm\].q_max_deg\[0\] = 1e\+300 is not within"),
    ],
)
def test_influence_distances_and_joint_limits_are_bounded(
    table: str, key: str, value: object, message: str
) -> None:
    import tomllib
    from importlib import resources

    from toolkit.scenarios.records import ScenarioError
    from toolkit.scenarios.schema import parse_mapping

    base = tomllib.loads(
        resources.files("toolkit.scenarios").joinpath("data", "fig5_3.toml").read_text()
    )
    data = {**base, table: {**base[table], key: value}}
    with pytest.raises(ScenarioError, match=message):
        parse_mapping(data, "t")


@pytest.mark.parametrize(("key", "value"), [("d_s", 1e-300), ("d_watch", 1e300)])
def test_the_hqp_distances_are_bounded(key: str, value: float) -> None:
    import tomllib
    from importlib import resources

    from toolkit.scenarios.records import ScenarioError
    from toolkit.scenarios.schema import parse_mapping

    base = tomllib.loads(
        resources.files("toolkit.scenarios").joinpath("data", "hqp", "fig5_3.toml").read_text()
    )
    data = {**base, "control": {**base["control"], key: value}}
    with pytest.raises(ScenarioError, match=rf"\[control\].{key} = .* is not in \[1e-06"):
        parse_mapping(data, "t")
