"""Parts of ``out/REPORT.md`` computed from more than one run.

- :func:`gain_studies`: per thesis-potential case, what the k_o sweep (``OUT/sweeps/NAME_k_o``)
  shows: which gains avoid every active obstacle with the tip on the line, and how the others
  fail. The midpoint gap is named only where no gain avoids.
- :func:`extension_reach`: how close the links of the 5.9 runs came to the part of the channel
  that 5.10 adds, for each reading of "0.4 m taller".
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

#: Sweep status of a run stopped at the first contact with an active obstacle.
CONTACT = "collision"


@dataclass(frozen=True)
class GainRow:
    """One gain of a sweep, as its table gives it."""

    k_o: float
    status: str
    reason: str
    stopped_at: float | None
    reproduced: bool
    max_tracking_error: float | None
    min_clearance: float | None

    @property
    def avoids(self) -> bool:
        """Completed, no contact with an active obstacle, and the thesis's claim holds."""
        return self.status == "completed" and self.reproduced

    @property
    def failure(self) -> str:
        """How the run failed, in words ("" when it avoids)."""
        if self.avoids:
            return ""
        if self.status == CONTACT:
            return "midpoint gap"  # every midpoint outside every contour when a link touched
        if self.status == "completed":
            return "claim not met: " + self.reason if self.reason else "tracking lost"
        if self.status == "barrier_crossed":
            return "joint-limit barrier" if "joint_limits" in self.reason else "contour reached"
        return self.status


@dataclass(frozen=True)
class GainStudy:
    """One case's k_o sweep."""

    case: str
    rows: tuple[GainRow, ...] = field(default_factory=tuple)

    @property
    def avoiding(self) -> list[float]:
        """The gains with which the run avoids every active obstacle as the thesis claims."""
        return [r.k_o for r in self.rows if r.avoids]

    @property
    def conclusion(self) -> str:
        """Whether any gain avoids; the midpoint gap is blamed only where none does."""
        if not self.rows:
            return "not run"
        if self.avoiding:
            return "avoided with k_o = " + ", ".join(f"{k:g}" for k in self.avoiding)
        gap = [r.k_o for r in self.rows if r.failure == "midpoint gap"]
        kinds = sorted({r.failure for r in self.rows})
        if gap and len(kinds) == 1:
            return "no gain avoids: the midpoint gap at every gain"
        return "no gain avoids: " + "; ".join(
            f"{kind} at k_o = {', '.join(f'{r.k_o:g}' for r in self.rows if r.failure == kind)}"
            for kind in kinds
        )


def _read(folder: Path) -> tuple[GainRow, ...]:
    import pyarrow.parquet as pq

    from toolkit.studies.table import PARQUET

    table = pq.read_table(folder / PARQUET).to_pylist()

    def number(row: dict[str, Any], key: str) -> float | None:
        value = row.get(key)
        return None if value is None or not math.isfinite(value) else float(value)

    return tuple(
        GainRow(
            float(row["control.k_o"]),
            str(row["status"]),
            str(row.get("reason") or ""),
            number(row, "stopped_at"),
            bool(row.get("reproduced")),
            number(row, "max_tracking_error"),
            number(row, "min_clearance"),
        )
        for row in table
    )


def run_as_gain_row(k_o: float, metrics: dict[str, Any]) -> GainRow:
    """A full run at gain ``k_o`` as a sweep row: what stopped it first, as the sweep sees it.

    A sweep run stops at the first contact with an active obstacle; a full run goes on, so
    its first contact (from ``metrics["collisions"]``) counts as that stop when it came
    before the run's own end or failure.
    """
    passive = set(metrics["collided_inactive"])
    contacts = [info["time"] for name, info in metrics["collisions"].items() if name not in passive]
    first = min(contacts, default=None)
    status, stopped = str(metrics["status"]), metrics["stopped_at"]
    if first is not None and (status == "completed" or stopped is None or first <= stopped):
        status, stopped = CONTACT, first
    return GainRow(
        float(k_o),
        status,
        str(metrics.get("reason") or ""),
        stopped,
        bool(metrics["reproduced"]) and status != CONTACT,
        metrics["max_tracking_error"],
        metrics["min_clearance"],
    )


def gain_studies(
    out: Path, names: list[str], shipped: dict[str, dict[str, Any]] | None = None
) -> list[GainStudy]:
    """The studies of the sweeps ``names`` in ``OUT/sweeps/`` (a missing one is "not run").

    ``shipped`` maps a case to the metrics of its full run at the shipped k_o (the report's
    ``thesis`` run), added as one more gain of the study.
    """
    studies = []
    for name in names:
        folder = Path(out) / "sweeps" / name
        case = name.removesuffix("_k_o")
        rows = list(_read(folder)) if (folder / "results.parquet").is_file() else []
        if shipped and case in shipped:
            metrics = shipped[case]
            rows.append(run_as_gain_row(metrics["k_o"], metrics))
        studies.append(GainStudy(case, tuple(sorted(rows, key=lambda r: r.k_o))))
    return studies


def gain_lines(studies: list[GainStudy]) -> list[str]:
    """Markdown: one row per case, the outcome at each k_o, and the conclusion."""
    if not studies:
        return []
    gains = sorted({r.k_o for s in studies for r in s.rows})
    lines = [
        "## Does any k_o make the thesis potential avoid?",
        "",
        "For every case with the thesis's midpoint potential (5.12), the shipped sweep "
        "`NAME_k_o` runs the shipped gains with k_o over six decades (`python -m toolkit "
        "sweep NAME_k_o`; tables in `sweeps/`). Each run stops at the first contact of a link "
        "with an active obstacle by the true geometry. A cell gives the outcome: **avoids** "
        "(completed, no contact, the thesis's claim holds), *gap* (a link touched an obstacle "
        "while every midpoint was outside every contour: the midpoint gap), *contour* (a "
        "midpoint reached an obstacle's contour C_o = 1), *limits* (the joint-limit barrier), "
        "*claim* (completed without contact, but the tip left the line), or the status.",
        "",
        "| case | " + " | ".join(f"k_o = {k:g}" for k in gains) + " | conclusion |",
        "| --- | " + " | ".join("---" for _ in gains) + " | --- |",
    ]
    short = {
        "midpoint gap": "gap",
        "contour reached": "contour",
        "joint-limit barrier": "limits",
    }
    for study in studies:
        by_gain = {r.k_o: r for r in study.rows}
        cells = []
        for k in gains:
            row = by_gain.get(k)
            if row is None:
                cells.append("—")
            elif row.avoids:
                cells.append("**avoids**")
            elif row.failure.startswith("claim") or row.failure == "tracking lost":
                cells.append("claim")
            else:
                when = f" ({row.stopped_at:.3g})" if row.stopped_at is not None else ""
                cells.append(short.get(row.failure, row.failure) + when)
        lines.append(f"| {study.case} | " + " | ".join(cells) + f" | {study.conclusion} |")
    lines += ["", "Times in parentheses: when the run stopped, in the scenario's unit.", ""]
    limited = [s.case for s in studies if any(r.failure == "joint-limit barrier" for r in s.rows)]
    if limited:
        lines += [
            "The joint-limit barrier stopped runs of "
            + ", ".join(limited)
            + ": there k_J (5.13) bears on the verdict as well, and a sweep of k_J is the next "
            "study (`sweep` with `control.k_j` as an axis).",
            "",
        ]
    else:
        lines += [
            "No run of any of these sweeps stopped at the joint-limit barrier (5.13), so k_J "
            "decides none of these verdicts; the demo runs no k_J sweep.",
            "",
        ]
    return lines


def _added_regions(base: Any, extended: Any) -> list[tuple[str, tuple[float, float], float, float]]:
    """(name, (x, width), y_low, y_high) of what each rectangle of ``extended`` adds to ``base``."""
    regions = []
    before = {o.name: o for o in base.obstacles}
    for o in extended.obstacles:
        b = before.get(o.name)
        if b is None or o.shape != "rect" or b.shape != "rect":
            continue
        low, high = o.center[1] - o.size[1] / 2, o.center[1] + o.size[1] / 2
        b_low, b_high = b.center[1] - b.size[1] / 2, b.center[1] + b.size[1] / 2
        if low < b_low - 1e-12:
            regions.append((o.name, (o.center[0], o.size[0]), low, b_low))
        if high > b_high + 1e-12:
            regions.append((o.name, (o.center[0], o.size[0]), b_high, high))
    return regions


def extension_reach(result_file: Path, base: Any, extended: Any) -> float:
    """Smallest distance [m] from the recorded links of a 5.9 run to what ``extended`` adds.

    The run's samples (``result.npz``) are replayed against rectangles covering only the
    added part of each wall; the links' capsules are those of the run.
    """
    import pinocchio as pin

    from toolkit.collision.scene import CollisionScene
    from toolkit.obstacles.shapes import rectangle
    from toolkit.scenarios.build import build
    from toolkit.simulation.result import SimulationResult

    regions = _added_regions(base, extended)
    if not regions:
        return math.inf
    setup = build(base)
    added = [
        rectangle((x, (low + high) / 2), (width, high - low), 0.0, f"{name}+{i}", True)
        for i, (name, (x, width), low, high) in enumerate(regions)
    ]
    scene = CollisionScene(setup.model, added, link_radius=base.arm["link_radius"])
    model = setup.model.model
    data = model.createData()
    result = SimulationResult.load(result_file)
    nearest = math.inf
    for q in np.asarray(result.q):
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        nearest = min(nearest, float(np.min(scene.compute(data, q).distance)))
    return nearest
