"""``out/REPORT.md``: every figure of chapter 5 as printed, then the project's variants.

Every verdict is computed (:func:`~toolkit.scenarios.metrics.judge`, stored in each run's
``metrics.json``); the report only prints what that function returned. This module lays
out the page and its main tables; the sections that read more than one run live in
:mod:`~toolkit.demo.gain_studies` and :mod:`~toolkit.demo.figure_sections`.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from toolkit.demo.cells import claim_text, method_text, mm, mm_small, status_text
from toolkit.demo.plan import PRINTED
from toolkit.demo.rows import ReportRow
from toolkit.scenarios.hqp_variants import comparison_section


def _printed_row(row: ReportRow) -> str:
    m = row.metrics
    inactive = ", ".join(m["collided_inactive"]) or "—"
    return (
        f"| {row.name} | {m['figure']} | {method_text(m)} | {row.null_space} | "
        f"{row.gains} | {claim_text(m)} | {status_text(m, row.time_unit)} | "
        f"{mm_small(m['max_tracking_error'])} | {mm(m['min_clearance'])} | {inactive} | "
        f"{'yes' if m['within_1mm'] else 'no'} |"
    )


def _variant_row(row: ReportRow) -> str:
    m = row.metrics
    changed = "; ".join(row.changes) or "—"
    return (
        f"| {row.name} | {row.potential} | {method_text(m)} | {changed} | {row.rationale} | "
        f"{claim_text(m)} | {'yes' if m['within_1mm'] else 'no'} | "
        f"{status_text(m, row.time_unit)} | "
        f"{mm_small(m['max_tracking_error'])} | {mm(m['min_clearance'])} | "
        f"{math.degrees(m['joint_limit_margin_min']):.1f} | {m['wall_time_s']:.1f} |"
    )


def _summary(rows: list[ReportRow]) -> list[str]:
    printed = [r for r in rows if r.potential == PRINTED and r.name == r.base]
    held = [r.name for r in printed if r.metrics["reproduced"]]
    lines = [
        f"**As printed** (the thesis's gains, level, potential and solution; where it prints "
        f"none, the values it gives for the same arm, each source named in the file): "
        f"**{len(held)} of {len(printed)}** figures show what the thesis claims"
        + (f" ({', '.join(held)})" if held else "")
        + ".",
        "",
    ]
    kinds = {
        "thesis": "thesis potential, shipped gains",
        "clearance": "clearance potential",
        "hqp": "hierarchical QP",
        "none": "no avoidance, shipped gains",
    }
    for kind, label in kinds.items():
        runs = [r for r in rows if r.potential == kind]
        if runs:
            ok = [r.name for r in runs if r.metrics["reproduced"]]
            strict = sum(r.metrics["within_1mm"] for r in runs)
            lines.append(
                f"- {label}: the claim holds in {len(ok)} of {len(runs)} runs; {strict} of "
                f"{len(runs)} also keep the tip within 1 mm."
            )
    lines.append("")
    return lines


def render(
    rows: list[ReportRow],
    seconds: float,
    jobs: int,
    studies: list[Any] | None = None,
    sweep_seconds: float = 0.0,
    out: Path | None = None,
) -> str:
    """The Markdown report: as printed, variants, gain studies, errata, every run."""
    from toolkit.demo.figure_sections import extension_lines, readings_lines, singularity_lines
    from toolkit.demo.gain_studies import gain_lines, midpoint_lines
    from toolkit.scenarios.metrics import FIGURE_TOLERANCE, SETTLING_FRACTION
    from toolkit.validation.errata import errata_table

    settle = f"{100 * SETTLING_FRACTION:g} %"
    printed = [r for r in rows if r.potential == PRINTED]
    variants = [r for r in rows if r.potential != PRINTED]
    lines = [
        "# Chapter 5 of the thesis: each figure as printed, then the project's variants",
        "",
        f"{len(rows)} runs and the k_o sweeps in {seconds:.0f} s on {jobs} process(es) "
        f"(`make demo`; the sweeps' last run ended after {sweep_seconds:.0f} s).",
        "",
        *_summary(rows),
        "**How a verdict is decided** (computed from each run's `metrics.json` by one "
        "function, `toolkit.scenarios.metrics.judge`; none is written by hand). *The thesis's "
        "claim holds* when the run completes, stays inside its joint limits, keeps the tip on "
        f"the line at the figure's scale (within {100 * FIGURE_TOLERANCE:g} % of the line's "
        f"length after the first {settle}: about a line width in the thesis's figures), and "
        "shows what the figure shows by the true geometry: no link overlapping an active "
        "obstacle, the links crossing the passive ones the text says they cross, w near "
        "(5.14 b) or far below (5.14 a) the largest w reachable with the tip on the line. "
        "*1 mm* is the project's stricter bar: the same with the tip within 1 mm. Clearances "
        "are true signed distances of whole links (capsules of radius 0.02 m) over every "
        "integration step; lengths in mm, angles in deg.",
        "",
        "## As printed",
        "",
        "| scenario | fig. | level, solver | null space | gains | thesis's claim | status | "
        f"tracking after {settle} [mm] | min clearance, active [mm] | hit (passive) | 1 mm |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
        *(_printed_row(r) for r in printed),
        "",
        "## The project's variants",
        "",
        "Each run names what it changes with respect to the printed run (computed from the two "
        "scenarios) and why.",
        "",
        "| scenario | run | level, solver | changes from the printed run | why | thesis's "
        f"claim | 1 mm | status | tracking after {settle} [mm] | min clearance [mm] | "
        "joint-limit margin [deg] | wall [s] |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
        *(_variant_row(r) for r in variants),
        "",
    ]
    lines += gain_lines(studies or [])
    lines += midpoint_lines(rows, studies or [])
    lines += singularity_lines(rows)
    lines += comparison_section(rows)
    lines += readings_lines(rows)
    if out is not None:
        lines += extension_lines(rows, out)
    lines += [
        "## Errata: what the thesis prints that its own inputs contradict",
        "",
        errata_table(),
        "",
    ]
    lines += ["## Runs", ""]
    for r in rows:
        lines += [
            f"### {r.name} — {r.potential}",
            "",
            f"Thesis's claim: {r.claim}",
            "",
            f"Verdict: the claim {'holds' if r.metrics['reproduced'] else 'does not hold'} "
            f"({r.metrics['verdict']}); 1 mm bar: {r.metrics['verdict_1mm']}. Null space: "
            f"{r.null_space}; {method_text(r.metrics)}.",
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
