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

from toolkit.outputs import check_file, check_folder, write_file
from toolkit.scenarios.hqp_variants import LABEL as HQP
from toolkit.scenarios.hqp_variants import comparison_section, hqp_plan, hqp_variant
from toolkit.scenarios.labels import potential_label, time_unit
from toolkit.scenarios.registry import load_scenario, shipped_names


@dataclass(frozen=True)
class ReportRow:
    """One run of the report.

    ``potential`` is the obstacle potential of the run (``"none"`` without avoidance, as in
    its folder name); ``null_space`` says what drives the null space (``"p = −w"``), and
    ``time_unit`` is the scenario's.
    """

    name: str
    potential: str
    folder: str
    claim: str
    notes: str
    metrics: dict[str, Any]
    null_space: str = ""
    time_unit: str = "min"

    @property
    def label(self) -> str:
        """The run's potential as the report shows it.

        The obstacle potential, or what drives the null space of a run without avoidance
        (``"p = −w"``, not ``"none"``).
        """
        return self.null_space if self.potential == "none" and self.null_space else self.potential


def plan() -> list[tuple[str, str]]:
    """(scenario, potential) pairs: avoidance scenarios with both potentials, others once."""
    pairs = []
    for name in shipped_names():
        scenario = load_scenario(name)
        for potential in ("thesis", "clearance") if scenario.avoids else ("none",):
            pairs.append((name, potential))
    return pairs


def _run(job: tuple[str, str, str, bool]) -> ReportRow:
    from toolkit.scenarios.runner import run_scenario  # the simulation stack, when running

    name, potential, out, force = job
    folder = Path(out) / "runs" / f"{name}-{potential}"
    if potential == HQP:
        outcome = run_scenario(hqp_variant(name), folder, force=force)
    else:
        outcome = run_scenario(
            name, folder, None if potential == "none" else potential, force=force
        )
    scenario = outcome.setup.scenario
    return ReportRow(
        name,
        potential,
        f"runs/{name}-{potential}",
        scenario.claim,
        scenario.notes,
        outcome.metrics,
        null_space=potential_label(scenario),
        time_unit=time_unit(scenario),
    )


def run_all(
    out: Path,
    jobs: int = 2,
    progress: Callable[[int, int, ReportRow], None] | None = None,
    force: bool = False,
) -> list[ReportRow]:
    """Run every pair of :func:`plan` (in ``jobs`` processes) and write the report.

    Every run folder and ``REPORT.md`` is checked first (:mod:`toolkit.outputs`): nothing
    runs when one of them may not be written (an earlier demo's need ``force``).
    """
    from toolkit.scenarios.runner import RUN_FILES

    pairs = plan() + hqp_plan()
    check_file(Path(out).resolve() / "REPORT.md", force)
    for name, potential in pairs:
        check_folder(Path(out).resolve() / "runs" / f"{name}-{potential}", force, RUN_FILES)
    work = [(name, potential, str(out), force) for name, potential in pairs]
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

    text = render(rows, time.perf_counter() - start, jobs) + sweeps_section(out)
    write_file(Path(out) / "REPORT.md", text.encode("utf-8"), force)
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
        f"| {row.name} | {m['figure']} | {row.label} | {verdict} | {m['status']} | "
        f"{_mm_small(m['max_tracking_error'])} | {_mm(m['min_clearance'])} | "
        f"{'yes' if m['collided'] else 'no'} | {inactive} | "
        f"{math.degrees(m['joint_limit_margin_min']):.1f} | "
        f"{m['manipulability_min']:.3f} / {m['manipulability_final']:.3f} | "
        f"{m['wall_time_s']:.1f} |"
    )


def _manipulability_course(m: dict[str, Any]) -> str:
    """How w went, in words: where it started, its lowest value (if below the start), its end.

    Values are compared as printed (3 decimals), so the text never says w fell to the value
    it started at.
    """
    start, lowest, final = (
        f"{m['manipulability_curve']['0']:.3f}",
        f"{m['manipulability_min']:.3f}",
        f"{m['manipulability_final']:.3f}",
    )
    if lowest == start:
        return f"w starts at {start} m², its lowest value, and ends at {final} m²"
    return f"w starts at {start} m², falls to {lowest} m² at its lowest and ends at {final} m²"


def render(rows: list[ReportRow], seconds: float, jobs: int) -> str:
    """The Markdown report."""
    from toolkit.scenarios.metrics import SETTLING_FRACTION  # metrics loads the simulation

    lines = [
        "# Chapter 5 of the thesis, reproduced",
        "",
        f"{len(rows)} runs in {seconds:.0f} s on {jobs} process(es) (`make demo`). Each "
        "avoidance scenario runs with the thesis's midpoint potential (5.12) and with the "
        "clearance potential on true whole-link distances; scenarios without avoidance run once.",
        "",
        "*Reproduced* means: the run completes, the tip error stays below 1 mm after the first "
        f"{100 * SETTLING_FRACTION:g} % of the run (the settling time the tracking error column "
        "leaves out), the joints stay inside their limits, and what the thesis's figure "
        "shows holds by the true geometry — no link overlaps an active obstacle, the links do "
        "pass through the inactive ones where the figure shows it, and for Figs. 5.14/5.15 the "
        "manipulability stays near (5.14 b) or far below (5.14 a) the largest value reachable "
        "with the tip on the line. Clearances are true signed distances of whole links "
        "(capsules of radius 0.02 m) over every integration step; lengths in mm, angles in deg.",
        "",
        "| scenario | fig. | potential | reproduced | status | max tracking error after the "
        f"first {100 * SETTLING_FRACTION:g} % [mm] | "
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
                f"{name}: {info['link']} from t = {info['time']:.3g} {r.time_unit}"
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
                f"- **{r.name}** ({r.label}): {_manipulability_course(m)}; after the first "
                f"{100 * SETTLING_FRACTION:g} %, w / (largest w "
                f"reachable with the tip on the line) lies in "
                f"[{m['manipulability_ratio_min_after_settling']:.2f}, "
                f"{m['manipulability_ratio_max_after_settling']:.2f}]. Largest w on the line: "
                f"{along} m² (start to end); the arm's global maximum is "
                f"{m['manipulability_max_global']:.3f} m², out of reach with the tip this close "
                f"to the base. w(t), t in {r.time_unit}: "
                + ", ".join(f"{w:.3f} at {t}" for t, w in m["manipulability_curve"].items())
                + "."
            )
        lines.append("")
    lines += comparison_section(rows)
    lines += ["## Runs", ""]
    for r in rows:
        lines += [
            f"### {r.name} — {r.label}",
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
