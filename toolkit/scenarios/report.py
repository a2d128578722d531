"""``out/REPORT.md``: every shipped scenario, with both potentials, against the thesis."""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from toolkit.io_utils import write_text_atomic
from toolkit.scenarios.registry import load_scenario, shipped_names
from toolkit.scenarios.runner import run_scenario


@dataclass(frozen=True)
class ReportRow:
    """One run of the report."""

    name: str
    potential: str
    folder: str
    claim: str
    notes: str
    metrics: dict[str, Any]


def plan() -> list[tuple[str, str]]:
    """(scenario, potential) pairs: avoidance scenarios with both potentials, others once."""
    pairs = []
    for name in shipped_names():
        scenario = load_scenario(name)
        for potential in ("thesis", "clearance") if scenario.avoids else ("none",):
            pairs.append((name, potential))
    return pairs


def _run(job: tuple[str, str, str]) -> ReportRow:
    name, potential, out = job
    folder = Path(out) / "runs" / f"{name}-{potential}"
    outcome = run_scenario(name, folder, None if potential == "none" else potential)
    scenario = outcome.setup.scenario
    return ReportRow(
        name, potential, f"runs/{name}-{potential}", scenario.claim, scenario.notes, outcome.metrics
    )


def run_all(
    out: Path, jobs: int = 2, progress: Callable[[int, int, ReportRow], None] | None = None
) -> list[ReportRow]:
    """Run every pair of :func:`plan` (in ``jobs`` processes) and write the report."""
    pairs = plan()
    work = [(name, potential, str(out)) for name, potential in pairs]
    rows: list[ReportRow] = []
    start = time.perf_counter()
    if jobs > 1:
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            for row in pool.map(_run, work):
                rows.append(row)
                if progress is not None:
                    progress(len(rows), len(work), row)
    else:
        for job in work:
            rows.append(_run(job))
            if progress is not None:
                progress(len(rows), len(work), rows[-1])
    from toolkit.studies.report_section import sweeps_section  # studies in OUT/sweeps/, if any

    report = render(rows, time.perf_counter() - start, jobs) + sweeps_section(out)
    write_text_atomic(out / "REPORT.md", report)
    return rows


def _mm(value: float | None) -> str:
    return "—" if value is None or not math.isfinite(value) else f"{1000 * value:.1f}"


def _mm_small(value: float | None) -> str:
    return "—" if value is None or not math.isfinite(value) else f"{1000 * value:.2g}"


def _row(row: ReportRow) -> str:
    m = row.metrics
    verdict = "**yes**" if m["reproduced"] else f"no: {m['verdict']}"
    inactive = ", ".join(m["collided_inactive"]) or "—"
    return (
        f"| {row.name} | {m['figure']} | {row.potential} | {verdict} | {m['status']} | "
        f"{_mm_small(m['max_tracking_error'])} | {_mm(m['min_clearance'])} | "
        f"{'yes' if m['collided'] else 'no'} | {inactive} | "
        f"{math.degrees(m['joint_limit_margin_min']):.1f} | "
        f"{m['manipulability_min']:.3f} / {m['manipulability_final']:.3f} | "
        f"{m['wall_time_s']:.1f} |"
    )


def render(rows: list[ReportRow], seconds: float, jobs: int) -> str:
    """The Markdown report."""
    lines = [
        "# Chapter 5 of the thesis, reproduced",
        "",
        f"{len(rows)} runs in {seconds:.0f} s on {jobs} process(es) (`make demo`). Each "
        "avoidance scenario runs with the thesis's midpoint potential (5.12) and with the "
        "clearance potential on true whole-link distances; scenarios without avoidance run once.",
        "",
        "*Reproduced* means: the run completes, the tip error stays below 1 mm after the first "
        "10 % of the run, the joints stay inside their limits, and what the thesis's figure "
        "shows holds by the true geometry — no link overlaps an active obstacle, the links do "
        "pass through the inactive ones where the figure shows it, and for Figs. 5.14/5.15 the "
        "manipulability stays near (5.14 b) or far below (5.14 a) the largest value reachable "
        "with the tip on the line. Clearances are true signed distances of whole links "
        "(capsules of radius 0.02 m) over every integration step; lengths in mm, angles in deg.",
        "",
        "| scenario | fig. | potential | reproduced | status | max tracking error [mm] | "
        "min clearance, active [mm] | collided (active) | hit (inactive) | joint-limit margin "
        "[deg] | w min / final [m²] | wall [s] |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
        *(_row(r) for r in rows),
        "",
    ]
    thesis_hits = [r for r in rows if r.potential == "thesis" and r.metrics["collided"]]
    if thesis_hits:
        lines += [
            "## What the thesis's midpoint potential does",
            "",
            "With the potential of (5.12), evaluated at the link midpoints only, these runs end "
            "with a link overlapping an active obstacle by the true geometry:",
            "",
        ]
        for r in thesis_hits:
            m = r.metrics
            passive = set(m["collided_inactive"])
            detail = "; ".join(
                f"{name}: link {info['link']} from t = {info['time']:.3g}"
                for name, info in m["collisions"].items()
                if name not in passive
            )
            lines.append(
                f"- **{r.name}**: deepest overlap {-1000 * m['min_clearance']:.0f} mm ({detail}); "
                f"status {m['status']}{': ' + m['reason'] if m['reason'] else ''}."
            )
        lines += [
            "",
            "A status *barrier_crossed* with the thesis potential means a link midpoint reached "
            "an obstacle's superquadric contour (C_o ≤ 1): past it (C_o − 1)⁻¹ changes sign and "
            "would pull the link in, so the simulator stops instead. A *completed* run with an "
            "overlap is the gap of the midpoint method: every midpoint stayed outside every "
            "contour while a link crossed an obstacle's corner or side.",
            "",
        ]
    singular = [r for r in rows if "manipulability_max_along_line" in r.metrics]
    if singular:
        lines += ["## Singularity avoidance (Figs. 5.14, 5.15)", ""]
        for r in singular:
            m = r.metrics
            along = ", ".join(f"{w:.3f}" for w in m["manipulability_max_along_line"].values())
            lines.append(
                f"- **{r.name}**: w starts at {m['manipulability_curve']['0']:.3f}, falls to "
                f"{m['manipulability_min']:.3f} at its lowest and ends at "
                f"{m['manipulability_final']:.3f} m²; after the first 10 %, w / (largest w "
                f"reachable with the tip on the line) lies in "
                f"[{m['manipulability_ratio_min_after_settling']:.2f}, "
                f"{m['manipulability_ratio_max_after_settling']:.2f}]. Largest w on the line: "
                f"{along} m² (start to end); the arm's global maximum is "
                f"{m['manipulability_max_global']:.3f} m², out of reach with the tip this close "
                "to the base. w(t): "
                + ", ".join(f"{w:.3f} at {t}" for t, w in m["manipulability_curve"].items())
                + "."
            )
        lines.append("")
    lines += ["## Runs", ""]
    for r in rows:
        lines += [
            f"### {r.name} — {r.potential}",
            "",
            f"Thesis's claim: {r.claim}",
            "",
            f"Verdict: {'reproduced' if r.metrics['reproduced'] else 'not reproduced'} "
            f"({r.metrics['verdict']}).",
            "",
            f"![{r.name} {r.potential}]({r.folder}/arm.png) "
            f"![{r.name} {r.potential} time series]({r.folder}/timeseries.png)",
            "",
            "<details><summary>choices made for this scenario</summary>",
            "",
            "```",
            r.notes.strip(),
            "```",
            "",
            "</details>",
            "",
        ]
    return "\n".join(lines) + "\n"


def default_jobs() -> int:
    """Processes for the demo: the cores available, at most 2 beyond which it gains little."""
    return max(1, min(2, os.cpu_count() or 1))
