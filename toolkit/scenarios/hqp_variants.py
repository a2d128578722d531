"""The hierarchical-QP variants of the shipped scenarios, and their side of the report.

Each avoidance scenario of chapter 5 has a variant ``toolkit/scenarios/data/hqp/NAME.toml``
(run it as ``python -m toolkit run hqp/NAME``): the same arm, line and obstacles, at the
thesis's level, with ``[control] solver = "hqp"``. The folder also holds scenarios that are
not figures of the thesis (``hqp/blocked_line``: a line through an obstacle).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from importlib import resources
from typing import Any, Protocol

from toolkit.scenarios.registry import load_scenario, shipped_names

#: The variants' folder inside ``toolkit/scenarios/data``.
FOLDER = "hqp"
#: The label of HQP runs in the report (beside "thesis" and "clearance").
LABEL = "hqp"


class _Row(Protocol):
    """A report row (:class:`~toolkit.demo.rows.ReportRow`)."""

    @property
    def name(self) -> str: ...

    @property
    def potential(self) -> str: ...

    @property
    def metrics(self) -> dict[str, Any]: ...


def variant_names() -> list[str]:
    """Names of the files in the variants' folder (``hqp/NAME`` loads one)."""
    folder = resources.files("toolkit.scenarios").joinpath("data").joinpath(FOLDER)
    return sorted(
        p.name.removesuffix(".toml") for p in folder.iterdir() if p.name.endswith(".toml")
    )


def hqp_variant(name: str) -> str:
    """What :func:`~toolkit.scenarios.registry.load_scenario` takes for NAME's HQP variant."""
    return f"{FOLDER}/{name}"


def hqp_plan() -> list[tuple[str, str]]:
    """(scenario, "hqp") for every shipped avoidance scenario that has a variant."""
    variants = set(variant_names())
    return [
        (name, LABEL) for name in shipped_names() if name in variants and load_scenario(name).avoids
    ]


def _mm(value: float | None) -> str:
    return "—" if value is None or not math.isfinite(value) else f"{1000 * value:.2f}"


def _cell(metrics: dict[str, Any]) -> list[str]:
    ranges = metrics.get("joint_range_after_settling") or [math.nan]
    per_step = 1e3 * metrics["wall_time_s"] / max(1, metrics["steps"])
    relaxed = metrics.get("tip_relaxation_max")
    return [
        metrics["status"],
        _mm(metrics["min_clearance"]),
        "yes" if metrics["collided"] else "no",
        _mm(metrics["max_tracking_error"]),
        f"{metrics['manipulability_min']:.3f} / {metrics['manipulability_final']:.3f}",
        f"{math.degrees(max(ranges)):.0f}",
        f"{per_step:.2f}",
        "—" if relaxed is None else _mm(relaxed),
    ]


def comparison_section(rows: Sequence[_Row]) -> list[str]:
    """Markdown lines: every avoidance scenario with both potentials and the HQP side by side."""
    by_name: dict[str, dict[str, dict[str, Any]]] = {}
    for row in rows:
        by_name.setdefault(row.name, {})[row.potential] = row.metrics
    compared = {name: runs for name, runs in by_name.items() if LABEL in runs}
    if not compared:
        return []
    lines = [
        "## Potentials and the hierarchical QP side by side",
        "",
        "The same scenarios at the thesis's level with the hierarchical QP (`data/hqp/NAME.toml`): "
        "clearance d ≥ d_s and joint limits as level-0 constraints, the tip below them, the damped "
        "free dynamics last. Clearance: smallest true signed distance to an active obstacle over "
        "every step [mm]; tracking: largest tip error after the first 10 % [mm]; joint range: the "
        "largest range of one joint after the first 10 % [deg]; time per step: wall time over "
        "accepted RK4 steps (4 controller evaluations each) [ms]; tip relaxed: the largest "
        "tracking error while the tip level had to give way [mm].",
        "",
        "| scenario | method | status | clearance [mm] | collided | tracking [mm] | "
        "w min / final [m²] | joint range [deg] | time per step [ms] | tip relaxed [mm] |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for name, runs in compared.items():
        for method in ("thesis", "clearance", LABEL):
            if method in runs:
                lines.append(f"| {name} | {method} | " + " | ".join(_cell(runs[method])) + " |")
    lines.append("")
    return lines
