"""The k_o studies of ``out/REPORT.md``: what each case's gain sweep shows.

- :func:`gain_studies`: per thesis-potential case, what the k_o sweep (``OUT/sweeps/NAME_k_o``)
  shows: which gains avoid every active obstacle with the tip on the line, and how the others
  fail. The midpoint gap is named only where no gain avoids.
- :func:`midpoint_lines`: the runs with the midpoint potential that end with a link
  overlapping an obstacle, and what the k_o sweep of the case says about the cause.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from toolkit.demo.cells import status_text

if TYPE_CHECKING:
    from toolkit.demo.rows import ReportRow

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


def midpoint_lines(rows: list[ReportRow], studies: list[GainStudy]) -> list[str]:
    """Markdown: each thesis-potential run that hit an obstacle, and its sweep's conclusion."""
    hits = [r for r in rows if r.metrics["potential"] == "thesis" and r.metrics["collided"]]
    if not hits:
        return []
    by_case = {s.case: s for s in studies}
    lines = [
        "## Where the thesis potential lets a link overlap an obstacle",
        "",
        "Runs with the midpoint potential (5.12) that end with a link overlapping an active "
        "obstacle by the true geometry, and what the k_o sweep of the case says about the "
        "cause: a gain choice where some k_o avoids, the midpoint gap only where none does.",
        "",
    ]
    for r in hits:
        m = r.metrics
        passive = set(m["collided_inactive"])
        detail = "; ".join(
            f"{name}: {info['link']} from t = {info['time']:.3g} {r.time_unit}"
            for name, info in m["collisions"].items()
            if name not in passive
        )
        study = by_case.get(r.name)
        cause = (
            f"sweep of k_o at the shipped gains: {study.conclusion}"
            if study is not None
            else "no sweep of this scenario"
        )
        lines.append(
            f"- **{r.name}** ({r.potential}): deepest overlap {-1000 * m['min_clearance']:.0f} "
            f"mm ({detail}); status {status_text(m, r.time_unit)}; {cause}."
        )
    lines.append("")
    return lines
