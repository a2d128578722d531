"""Scenario files (TOML): the schema, read strictly, every error naming its key.

A scenario is data: the arm, the desired line, the obstacles, the control law and the
integration settings. See the README ("Scenario files") for every key.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from toolkit.errors import InputError
from toolkit.io_utils import read_input_text


class ScenarioError(InputError):
    """A scenario file that cannot be used; the message names the key."""


_TOP = {
    "name",
    "description",
    "figure",
    "claim",
    "expect",
    "expect_hits",
    "notes",
    "arm",
    "trajectory",
    "obstacles",
    "control",
    "sim",
    "printed",
    "rationale",
    "variant_of",
}
#: Keys of ``[printed]`` beside the control keys it overrides.
_PRINTED_EXTRA = {"source", "without_obstacles", "expect"}
#: What a run should show, for the report's verdict.
EXPECTATIONS = ("track", "avoid", "pass_through", "escape_singularity", "stay_singular")
_ARM = {"preset", "urdf", "tip", "q0_deg", "q_max_deg", "qd0_deg", "link_radius"}
_TRAJECTORY = {"start", "end", "duration", "profile", "time_unit"}
#: Time units a scenario may name (a label for figures and reports; the numbers are unitless).
TIME_UNITS = ("s", "min", "h")
_OBSTACLE = {
    "rect": {"shape", "name", "center", "size", "angle_deg", "active"},
    "circle": {"shape", "name", "center", "radius", "active"},
    "polygon": {"shape", "name", "vertices", "active"},
}
_CONTROL = {
    "level",
    "secondary",
    "potential",
    "c1",
    "c2",
    "gain",
    "k_o",
    "k_j",
    "k_d",
    "k_m",
    "eta",
    "d0",
    "solver",
    "damping_epsilon",
    "damping_max",
    # the hierarchical QP (solver = "hqp"), see _hqp_control
    "d_s",
    "d_watch",
    "gamma",
    "k1",
    "k2",
    "qd_max_deg",
    "tau_max",
    "qp",
    "minimum_norm",
}
#: QP libraries the hierarchical QP can use (toolkit.solver.qp_backends).
QP_BACKENDS = ("quadprog", "daqp", "proxsuite", "osqp")
_SIM = {
    "integrator",
    "dt",
    "samples",
    "method",
    "rtol",
    "atol",
    "max_joint_speed",
    "stop_on_collision",
    "dt_as_printed",
}
SECONDARY = ("obstacles", "joint_limits", "manipulability")


@dataclass(frozen=True)
class ObstacleSpec:
    """One ``[[obstacles]]`` entry, checked."""

    shape: str
    name: str
    active: bool
    center: tuple[float, ...] = (0.0, 0.0)
    size: tuple[float, ...] = (0.0, 0.0)
    angle_deg: float = 0.0
    radius: float = 0.0
    vertices: tuple[tuple[float, ...], ...] = ()


@dataclass(frozen=True)
class Scenario:
    """A checked scenario (see the module docstring and the README for the keys)."""

    name: str
    description: str
    source: str
    figure: str
    claim: str
    expect: str
    expect_hits: tuple[str, ...]
    notes: str
    arm: dict[str, Any]
    trajectory: dict[str, Any]
    obstacles: tuple[ObstacleSpec, ...]
    control: dict[str, Any]
    sim: dict[str, Any]
    printed: dict[str, Any] = field(default_factory=dict)
    printed_control: dict[str, Any] | None = None
    printed_sources: dict[str, str] = field(default_factory=dict)
    printed_without_obstacles: bool = False
    printed_expect: str | None = None
    rationale: str = ""
    variant_of: str = ""

    @property
    def avoids(self) -> bool:
        """Whether obstacles are in the second priority."""
        return "obstacles" in self.control["secondary"]


def _unknown(table: dict[str, Any], allowed: set[str], where: str) -> None:
    extra = sorted(set(table) - allowed)
    if extra:
        raise ScenarioError(
            f"{where}: unknown key '{extra[0]}'; valid keys: {', '.join(sorted(allowed))}"
        )


def _number(
    table: dict[str, Any],
    key: str,
    where: str,
    positive: bool = False,
    default: float | None = None,
) -> float:
    if key not in table:
        if default is None:
            raise ScenarioError(f"{where}.{key} is missing")
        return default
    value = table[key]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ScenarioError(f"{where}.{key} must be a finite number, got {value!r}")
    if positive and value <= 0:
        raise ScenarioError(f"{where}.{key} must be positive, got {value!r}")
    if not positive and value < 0:
        raise ScenarioError(f"{where}.{key} must be >= 0, got {value!r}")
    return float(value)


#: Largest number of recorded samples a scenario may ask for.
MAX_SAMPLES = 100_000

#: Range of ``[trajectory].duration`` and ``[sim].dt`` [time unit]: outside it, T² and 1/T²
#: of the cubic profile (4.24) leave the range of double precision (OverflowError, 1/0).
TIME_RANGE = (1e-9, 1e9)


def _time(table: dict[str, Any], key: str, where: str, default: float | None = None) -> float:
    value = _number(table, key, where, True, default)
    low, high = TIME_RANGE
    if not low <= value <= high:
        raise ScenarioError(f"{where}.{key} = {value!r} is outside [{low:g}, {high:g}]")
    return value


def _count(table: dict[str, Any], key: str, where: str, default: int) -> int:
    value = table.get(key, default)
    if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= MAX_SAMPLES:
        raise ScenarioError(
            f"{where}.{key} must be a whole number in [1, {MAX_SAMPLES}], got {value!r}"
        )
    return value


def _numbers(
    table: dict[str, Any], key: str, where: str, length: int | None = None
) -> tuple[float, ...]:
    value = table.get(key)
    if not isinstance(value, list) or not all(
        isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in value
    ):
        raise ScenarioError(f"{where}.{key} must be a list of finite numbers, got {value!r}")
    if length is not None and len(value) != length:
        raise ScenarioError(f"{where}.{key} has {len(value)} values, expected {length}")
    return tuple(float(v) for v in value)


def _text(table: dict[str, Any], key: str, where: str, default: str | None = None) -> str:
    value = table.get(key, default)
    if not isinstance(value, str):
        raise ScenarioError(f"{where}.{key} must be a string, got {value!r}")
    return value


def _choice(
    table: dict[str, Any], key: str, where: str, options: tuple[str, ...], default: str
) -> str:
    value = _text(table, key, where, default)
    if value not in options:
        raise ScenarioError(f"{where}.{key} is {value!r}; valid: {', '.join(options)}")
    return value


def _table(data: dict[str, Any], key: str, required: bool = True) -> dict[str, Any]:
    value = data.get(key, None if required else {})
    if not isinstance(value, dict):
        raise ScenarioError(f"[{key}] is {'missing' if value is None else 'not a table'}")
    return value


def _obstacle(entry: Any, index: int) -> ObstacleSpec:
    where = f"obstacles[{index}]"
    if not isinstance(entry, dict):
        raise ScenarioError(f"{where} must be a table")
    shape = _choice(entry, "shape", where, ("rect", "circle", "polygon"), "rect")
    _unknown(entry, _OBSTACLE[shape], f"{where} ({shape})")
    name = _text(entry, "name", where, f"O{index + 1}")
    active = entry.get("active", True)
    if not isinstance(active, bool):
        raise ScenarioError(f"{where}.active must be true or false")
    if shape == "rect":
        center = _numbers(entry, "center", where, 2)
        size = _numbers(entry, "size", where, 2)
        if min(size) <= 0:
            raise ScenarioError(f"{where}.size must be positive")
        angle = entry.get("angle_deg", 0.0)
        if (
            isinstance(angle, bool)
            or not isinstance(angle, (int, float))
            or not math.isfinite(angle)
        ):
            raise ScenarioError(f"{where}.angle_deg must be a finite number")
        return ObstacleSpec(shape, name, active, center=center, size=size, angle_deg=float(angle))
    if shape == "circle":
        center = _numbers(entry, "center", where, 2)
        return ObstacleSpec(
            shape, name, active, center=center, radius=_number(entry, "radius", where, True)
        )
    vertices = entry.get("vertices")
    if not isinstance(vertices, list) or len(vertices) < 3:
        raise ScenarioError(f"{where}.vertices must be a list of at least 3 [x, y] points")
    points = tuple(
        _numbers({"v": v}, "v", f"{where}.vertices[{i}]", 2) for i, v in enumerate(vertices)
    )
    return ObstacleSpec(shape, name, active, vertices=points)


#: The keys of the hierarchical QP.
_HQP_KEYS = ("d_s", "d_watch", "gamma", "k1", "k2", "qd_max_deg", "tau_max", "qp")


def _hqp_control(control: dict[str, Any], solver: str, where: str = "[control]") -> dict[str, Any]:
    """The keys of the hierarchical QP (``solver = "hqp"``), checked; refused otherwise."""
    keys = _HQP_KEYS
    if solver != "hqp":
        given = [key for key in keys if key in control]
        if given:
            raise ScenarioError(f'{where}.{given[0]} needs solver = "hqp"')
        return {}
    checked: dict[str, Any] = {
        "d_s": _number(control, "d_s", "[control]", False, 0.01),
        "d_watch": _number(control, "d_watch", "[control]", True, 0.3),
        "gamma": _number(control, "gamma", "[control]", True, 20.0),
        "k1": _number(control, "k1", "[control]", False, 200.0),
        "k2": _number(control, "k2", "[control]", True, 10000.0),
        "qp": _choice(control, "qp", "[control]", QP_BACKENDS, "quadprog"),
    }
    if checked["d_watch"] <= checked["d_s"]:
        raise ScenarioError(
            f"[control].d_watch ({checked['d_watch']}) must exceed d_s ({checked['d_s']})"
        )
    for key in ("qd_max_deg", "tau_max"):
        if key in control:
            values = _numbers(control, key, "[control]")
            if not values or min(values) <= 0:
                raise ScenarioError(f"[control].{key} must be positive values, got {values!r}")
            checked[key] = values
    return checked


def _control(control: dict[str, Any], where: str) -> dict[str, Any]:
    """``[control]`` (or ``[control]`` with ``[printed]`` laid over it), checked."""
    _unknown(control, _CONTROL, where)
    secondary = control.get("secondary", [])
    if not isinstance(secondary, list | tuple) or any(s not in SECONDARY for s in secondary):
        raise ScenarioError(
            f"{where}.secondary must be a list of {', '.join(SECONDARY)}; got {secondary!r}"
        )
    minimum_norm = control.get("minimum_norm", False)
    if not isinstance(minimum_norm, bool):
        raise ScenarioError(f"{where}.minimum_norm must be true or false, got {minimum_norm!r}")
    if minimum_norm and secondary:
        raise ScenarioError(
            f"{where}.minimum_norm: the second task is not considered, so secondary must be "
            f"empty; got {list(secondary)!r}"
        )
    control_checked: dict[str, Any] = {
        "level": _choice(control, "level", where, ("acceleration", "velocity"), "acceleration"),
        "secondary": tuple(secondary),
        "potential": _choice(control, "potential", where, ("thesis", "clearance"), "thesis"),
        "solver": _choice(control, "solver", where, ("exact", "chiaverini", "hqp"), "exact"),
        "minimum_norm": minimum_norm,
    }
    control_checked |= _hqp_control(control, control_checked["solver"], where)
    defaults = {
        "c1": 50.0,
        "c2": 100.0,
        "gain": 10.0,
        "k_o": 50.0,
        "k_j": 6.0,
        "k_d": 1.0,
        "k_m": 1.0,
        "eta": 1e-3,
        "d0": 0.1,
    }
    for key, default in defaults.items():
        control_checked[key] = _number(control, key, where, key == "d0", default)
    damping = [key for key in ("damping_epsilon", "damping_max") if key in control]
    if len(damping) == 1:
        raise ScenarioError(
            f"{where}.{damping[0]} needs its partner: give both damping_epsilon and damping_max"
        )
    for key in damping:
        control_checked[key] = _number(control, key, where, True)
    return control_checked


def _printed(
    data: dict[str, Any], raw_control: dict[str, Any]
) -> tuple[dict[str, Any], dict[str, Any] | None, dict[str, str], bool]:
    """``[printed]``: the thesis's values where the file uses others.

    Returns the table as written, the control of the as-printed run (``[control]`` with the
    printed keys laid over it, checked like ``[control]``; ``None`` without ``[printed]``),
    where each printed value comes from (``[printed.source]``), and whether the as-printed run
    has no obstacles (``without_obstacles``).
    """
    printed = data.get("printed", {})
    if not isinstance(printed, dict):
        raise ScenarioError("[printed] must be a table")
    if not printed:
        return {}, None, {}, False
    _unknown(printed, _CONTROL | _PRINTED_EXTRA, "[printed]")
    sources = printed.get("source", {})
    if not isinstance(sources, dict) or not all(isinstance(v, str) for v in sources.values()):
        raise ScenarioError("[printed.source] must be a table of strings")
    unknown = sorted(set(sources) - (set(printed) - {"source"}))
    if unknown:
        raise ScenarioError(f"[printed.source].{unknown[0]} names no key of [printed]")
    without = printed.get("without_obstacles", False)
    if not isinstance(without, bool):
        raise ScenarioError("[printed].without_obstacles must be true or false")
    overrides = {k: v for k, v in printed.items() if k in _CONTROL}
    if "solver" not in overrides and raw_control.get("solver") == "hqp":
        overrides["solver"] = "exact"  # the thesis has no QP: its method is the null-space one
    merged = {
        k: v
        for k, v in raw_control.items()
        if not (overrides.get("solver", raw_control.get("solver")) != "hqp" and k in _HQP_KEYS)
    } | overrides
    return dict(printed), _control(merged, "[printed]"), dict(sources), without


def parse_scenario(text: str, source: str = "<string>") -> Scenario:
    """Read and check a scenario from TOML text.

    Raises:
        ScenarioError: Malformed TOML, unknown keys, wrong types or lengths.
    """
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise ScenarioError(f"{source}: not valid TOML ({error})") from None
    try:
        return _parse(data, source)
    except ScenarioError as error:
        raise ScenarioError(f"{source}: {error}") from None


def parse_mapping(data: dict[str, Any], source: str = "<mapping>") -> Scenario:
    """Check a scenario already read from TOML (a mapping), as :func:`parse_scenario` does.

    Raises:
        ScenarioError: Unknown keys, wrong types or lengths.
    """
    try:
        return _parse(data, source)
    except ScenarioError as error:
        raise ScenarioError(f"{source}: {error}") from None


def _hits(data: dict[str, Any], obstacles: tuple[ObstacleSpec, ...]) -> tuple[str, ...]:
    """``expect_hits``: inactive obstacles the thesis says the links cross."""
    hits = data.get("expect_hits", [])
    passive = {o.name for o in obstacles if not o.active}
    if not isinstance(hits, list) or any(not isinstance(h, str) or h not in passive for h in hits):
        raise ScenarioError(
            f"expect_hits must list inactive obstacles ({', '.join(sorted(passive)) or 'none'}); "
            f"got {hits!r}"
        )
    return tuple(hits)


def _parse(data: dict[str, Any], source: str) -> Scenario:
    _unknown(data, _TOP, "scenario")
    name = _text(data, "name", "scenario")
    arm = _table(data, "arm")
    _unknown(arm, _ARM, "[arm]")
    if ("preset" in arm) == ("urdf" in arm):
        raise ScenarioError("[arm] needs exactly one of 'preset' or 'urdf'")
    if "preset" in arm and "tip" in arm:
        raise ScenarioError("[arm].tip goes with 'urdf'; a preset's tip is its 'tip' link")
    arm_checked: dict[str, Any] = {
        key: _text(arm, key, "[arm]") for key in ("preset", "urdf", "tip") if key in arm
    }
    arm_checked["q0_deg"] = _numbers(arm, "q0_deg", "[arm]")
    for key in ("q_max_deg", "qd0_deg"):
        if key in arm:
            arm_checked[key] = _numbers(arm, key, "[arm]", len(arm_checked["q0_deg"]))
    arm_checked["link_radius"] = _number(arm, "link_radius", "[arm]", True, 0.02)
    trajectory = _table(data, "trajectory")
    _unknown(trajectory, _TRAJECTORY, "[trajectory]")
    duration = _time(trajectory, "duration", "[trajectory]")
    trajectory_checked = {
        "start": _numbers(trajectory, "start", "[trajectory]", 2),
        "end": _numbers(trajectory, "end", "[trajectory]", 2),
        "duration": duration,
        "profile": _choice(trajectory, "profile", "[trajectory]", ("cubic", "linear"), "cubic"),
        "time_unit": _choice(trajectory, "time_unit", "[trajectory]", TIME_UNITS, "min"),
    }
    entries = data.get("obstacles", [])
    if not isinstance(entries, list):
        raise ScenarioError("obstacles must be an array of tables ([[obstacles]])")
    obstacles = tuple(_obstacle(entry, i) for i, entry in enumerate(entries))
    names = [o.name for o in obstacles]
    if len(set(names)) != len(names):
        raise ScenarioError(f"obstacle names must be unique, got {names}")
    raw_control = _table(data, "control")
    control_checked = _control(raw_control, "[control]")
    sim = _table(data, "sim", required=False)
    _unknown(sim, _SIM, "[sim]")
    dt = _time(sim, "dt", "[sim]", 1e-3)
    if dt > duration:
        raise ScenarioError(
            f"[sim].dt = {dt!r} is longer than [trajectory].duration = {duration!r}"
        )
    sim_checked = {
        "integrator": _choice(sim, "integrator", "[sim]", ("rk4", "adaptive"), "rk4"),
        "method": _choice(sim, "method", "[sim]", ("RK45", "DOP853", "RK23"), "RK45"),
        "dt": dt,
        "samples": _count(sim, "samples", "[sim]", 400),
        "rtol": _number(sim, "rtol", "[sim]", True, 1e-7),
        "atol": _number(sim, "atol", "[sim]", True, 1e-9),
        "max_joint_speed": _number(sim, "max_joint_speed", "[sim]", True, 1e4),
        "stop_on_collision": sim.get("stop_on_collision", False),
        "dt_as_printed": _time(sim, "dt_as_printed", "[sim]") if "dt_as_printed" in sim else None,
    }
    if not isinstance(sim_checked["stop_on_collision"], bool):
        raise ScenarioError("[sim].stop_on_collision must be true or false")
    if sim_checked["dt_as_printed"] is not None and sim_checked["dt_as_printed"] > duration:
        raise ScenarioError(
            f"[sim].dt_as_printed = {sim_checked['dt_as_printed']!r} is longer than "
            f"[trajectory].duration = {duration!r}"
        )
    printed, printed_control, sources, without = _printed(data, raw_control)
    printed_expect = None
    if "expect" in printed:
        printed_expect = _choice(printed, "expect", "[printed]", EXPECTATIONS, "track")
    return Scenario(
        name=name,
        description=_text(data, "description", "scenario", ""),
        source=source,
        figure=_text(data, "figure", "scenario", ""),
        claim=_text(data, "claim", "scenario", ""),
        expect=_choice(data, "expect", "scenario", EXPECTATIONS, "track"),
        expect_hits=_hits(data, obstacles),
        notes=_text(data, "notes", "scenario", ""),
        arm=arm_checked,
        trajectory=trajectory_checked,
        obstacles=obstacles,
        control=control_checked,
        sim=sim_checked,
        printed=printed,
        printed_control=printed_control,
        printed_sources=sources,
        printed_without_obstacles=without,
        printed_expect=printed_expect,
        rationale=_text(data, "rationale", "scenario", ""),
        variant_of=_text(data, "variant_of", "scenario", ""),
    )


def read_scenario(path: str | Path) -> Scenario:
    """Read and check a scenario file.

    Raises:
        ScenarioError: Unreadable file, or any error :func:`parse_scenario` finds.
    """
    path = Path(path)
    try:
        text = read_input_text(path)
    except OSError as error:
        reason = error.strerror or str(error)
        raise ScenarioError(f"{path}: cannot read the scenario ({reason})") from None
    except ValueError as error:
        raise ScenarioError(f"{path}: cannot read the scenario ({error})") from None
    return parse_scenario(text, str(path))
