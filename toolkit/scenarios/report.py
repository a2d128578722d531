"""``out/REPORT.md``: every figure of chapter 5 as printed, then the project's variants.

Every verdict is computed (:func:`~toolkit.scenarios.metrics.judge`, stored in each run's
``metrics.json``); the report only prints what that function returned.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from toolkit.outputs import check_file, check_folder, write_file
from toolkit.scenarios.demo_plan import PRINTED, PlannedRun, demo_plan
from toolkit.scenarios.hqp_variants import comparison_section
from toolkit.scenarios.labels import potential_label, time_unit

#: The shipped sweeps ``demo`` runs: the thesis potential's k_o, one per case.
GAIN_SWEEP_SUFFIX = "_k_o"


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
    base: str = ""
    changes: tuple[str, ...] = ()
    rationale: str = ""
    gains: str = ""
    k_o: float = math.nan

    @property
    def label(self) -> str:
        """The run's potential as the report shows it.

        The obstacle potential, or what drives the null space of a run without avoidance
        (``"p = −w"``, not ``"none"``).
        """
        return self.null_space if self.potential == "none" and self.null_space else self.potential


def plan() -> list[PlannedRun]:
    """The demo's runs: every scenario as printed first, then the variants (:mod:`demo_plan`)."""
    return demo_plan()[0]


def _run(job: tuple[PlannedRun, str, bool]) -> ReportRow:
    from toolkit.scenarios.runner import run_scenario  # the simulation stack, when running

    planned, out, force = job
    outcome = run_scenario(planned.scenario(), Path(out) / planned.folder, force=force)
    scenario = outcome.setup.scenario
    return ReportRow(
        planned.name,
        planned.kind,
        planned.folder,
        scenario.claim,
        scenario.notes,
        outcome.metrics,
        null_space=potential_label(scenario),
        time_unit=time_unit(scenario),
        base=planned.base,
        changes=tuple(planned.changes()),
        rationale=planned.rationale(),
        gains=_gains(scenario.control),
        k_o=scenario.control["k_o"],
    )


def _cost(run: PlannedRun) -> float:
    """A rough cost of a run, to order the work: steps × joints, × 3 for the HQP."""
    scenario = run.scenario()
    steps = scenario.trajectory["duration"] / scenario.sim["dt"]
    return steps * len(scenario.arm["q0_deg"]) * (3.0 if run.kind == "hqp" else 1.0)


def gain_sweeps() -> list[str]:
    """The shipped sweeps of the thesis potential's k_o (``NAME_k_o``)."""
    from toolkit.studies.spec import shipped_sweeps

    return [name for name in shipped_sweeps() if name.endswith(GAIN_SWEEP_SUFFIX)]


def run_gain_sweeps(out: Path, workers: int, client: Any = None) -> list[str]:
    """Run every sweep of :func:`gain_sweeps` into ``OUT/sweeps/NAME`` on one Dask cluster.

    The sweeps share the cluster's workers, their variants interleaved; each folder is a
    sweep folder as ``sweep`` makes it (resumable: a variant already in its journal is not
    run again). ``client``: a cluster to share (default: one of ``workers`` processes, for
    the sweeps alone). Returns the sweeps' names.
    """
    from concurrent.futures import ThreadPoolExecutor

    from toolkit.studies.engine import open_client, run_sweep
    from toolkit.studies.spec import load_sweep

    names = gain_sweeps()

    def sweep_all(client: Any) -> list[Any]:
        with ThreadPoolExecutor(len(names) or 1) as threads:
            return list(
                threads.map(
                    lambda name: run_sweep(
                        load_sweep(name), Path(out) / "sweeps" / name, client=client
                    ),
                    names,
                )
            )

    if client is None:
        with open_client(None, workers) as own:
            sweep_all(own)
    else:
        sweep_all(client)
    return names


#: Dask priorities of the report's runs beside the sweeps' variants (priority 0, higher
#: first): the costliest third before them, the cheapest third after, so that no long run
#: is left alone at the end.
_FIRST, _LAST = 1, -1


def _run_on_cluster(
    work: list[tuple[PlannedRun, str, bool]],
    planned: list[PlannedRun],
    out: Path,
    jobs: int,
    progress: Callable[[int, int, ReportRow], None] | None,
) -> tuple[list[ReportRow], list[str], float]:
    """The sweeps and the runs on one Dask cluster of ``jobs`` workers, one queue.

    Returns the rows (in plan order), the sweeps' names, and when the sweeps' last run
    ended [s after the start].
    """
    import threading

    from distributed import as_completed as completed

    from toolkit.studies.engine import open_client

    start = time.perf_counter()
    ranked = sorted(range(len(work)), key=lambda i: -_cost(planned[i]))
    third = max(1, len(ranked) // 3)
    priority = {
        i: _FIRST if rank < third else _LAST if rank >= len(ranked) - third else 0
        for rank, i in enumerate(ranked)
    }
    box: dict[str, Any] = {}
    with open_client(None, jobs) as client:

        def sweeps() -> None:
            try:
                box["names"] = run_gain_sweeps(out, jobs, client)
            except BaseException as error:  # re-raised in the caller's thread
                box["error"] = error
            box["seconds"] = time.perf_counter() - start

        thread = threading.Thread(target=sweeps, name="gain-sweeps")
        thread.start()
        futures = {
            client.submit(_run, work[i], key=f"report-run-{i}", priority=priority[i], pure=False): i
            for i in ranked
        }
        done: dict[int, ReportRow] = {}
        try:
            for future in completed(list(futures)):
                index = futures[future]
                done[index] = future.result()
                future.release()
                if progress is not None:
                    progress(len(done), len(work), done[index])
        finally:
            thread.join()
    if "error" in box:
        raise box["error"]
    return [done[i] for i in range(len(work))], box["names"], box["seconds"]


def run_all(
    out: Path,
    jobs: int = 2,
    progress: Callable[[int, int, ReportRow], None] | None = None,
    force: bool = False,
    sweeps: bool = True,
) -> list[ReportRow]:
    """Run the gain sweeps and every run of :func:`plan` (``jobs`` processes); report.

    With more than one job, sweeps and runs share one Dask cluster and one queue (the
    costliest runs first, the cheapest last); with one, the sweeps run first.

    Every run folder and ``REPORT.md`` is checked first (:mod:`toolkit.outputs`): nothing
    runs when one of them may not be written (an earlier demo's need ``force``).
    """
    from toolkit.scenarios.runner import RUN_FILES

    planned = plan()
    check_file(Path(out).resolve() / "REPORT.md", force)
    for run in planned:
        check_folder(Path(out).resolve() / run.folder, force, RUN_FILES)
    start = time.perf_counter()
    work = [(run, str(out), force) for run in planned]
    rows: list[ReportRow] = []
    names: list[str] = []
    sweep_seconds = 0.0
    if sweeps and jobs > 1:  # one cluster, one queue: no phase waits for another's tail
        rows, names, sweep_seconds = _run_on_cluster(work, planned, Path(out), jobs, progress)
    elif sweeps:
        names = run_gain_sweeps(Path(out), jobs)
        sweep_seconds = time.perf_counter() - start
    if rows:
        pass  # run on the cluster beside the sweeps
    elif jobs > 1:
        # the costliest runs first, so that no long run is left alone at the end; the rows
        # come back in plan order
        order = sorted(range(len(work)), key=lambda i: -_cost(planned[i]))
        done: dict[int, ReportRow] = {}
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            futures = {pool.submit(_run, work[i]): i for i in order}
            for future in as_completed(futures):
                done[futures[future]] = future.result()
                if progress is not None:
                    progress(len(done), len(work), done[futures[future]])
        rows = [done[i] for i in range(len(work))]
    else:
        for job in work:
            rows.append(_run(job))
            if progress is not None:
                progress(len(rows), len(work), rows[-1])
    from toolkit.scenarios.report_sections import GainStudy, gain_studies

    shipped = {r.name: r.metrics | {"k_o": r.k_o} for r in rows if r.potential == "thesis"}
    studies: list[GainStudy] = gain_studies(Path(out), names, shipped)
    text = render(rows, time.perf_counter() - start, jobs, studies, sweep_seconds, Path(out))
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


def _status(m: dict[str, Any], unit: str) -> str:
    """The run's status; for a run that stopped: when, and why (the simulator's reason)."""
    if m["status"] == "completed":
        return "completed"
    reason = str(m.get("reason") or "").replace("|", "\\|")
    return f"{m['status']} at t = {m['stopped_at']:.3g} {unit}" + (f": {reason}" if reason else "")


def _claim(m: dict[str, Any]) -> str:
    return "**holds**" if m["reproduced"] else f"no: {m['verdict']}"


def _gains(scenario_control: dict[str, Any]) -> str:
    from toolkit.scenarios.as_printed import used_keys

    skip = {"level", "solver", "secondary", "minimum_norm", "potential"}
    return ", ".join(
        f"{k} {scenario_control[k]:g}"
        for k in used_keys(scenario_control)
        if k not in skip and isinstance(scenario_control.get(k), float)
    )


def _method(m: dict[str, Any]) -> str:
    solver = (
        "hierarchical QP"
        if m["solver"] == "hqp"
        else "null-space (5.10)"
        if m["level"] == "acceleration"
        else "null-space (4.18)"
    )
    return f"{m['level']}, {solver}"


def _printed_row(row: ReportRow) -> str:
    m = row.metrics
    inactive = ", ".join(m["collided_inactive"]) or "—"
    return (
        f"| {row.name} | {m['figure']} | {_method(m)} | {row.null_space} | "
        f"{row.gains} | {_claim(m)} | {_status(m, row.time_unit)} | "
        f"{_mm_small(m['max_tracking_error'])} | {_mm(m['min_clearance'])} | {inactive} | "
        f"{'yes' if m['within_1mm'] else 'no'} |"
    )


def _variant_row(row: ReportRow) -> str:
    m = row.metrics
    changed = "; ".join(row.changes) or "—"
    return (
        f"| {row.name} | {row.potential} | {_method(m)} | {changed} | {row.rationale} | "
        f"{_claim(m)} | {'yes' if m['within_1mm'] else 'no'} | {_status(m, row.time_unit)} | "
        f"{_mm_small(m['max_tracking_error'])} | {_mm(m['min_clearance'])} | "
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
    from toolkit.scenarios.metrics import FIGURE_TOLERANCE, SETTLING_FRACTION
    from toolkit.scenarios.report_sections import gain_lines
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
    lines += _midpoint_lines(rows, studies or [])
    lines += _singularity_lines(rows)
    lines += comparison_section(rows)
    lines += _readings_lines(rows)
    if out is not None:
        lines += _extension_lines(rows, out)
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
            f"{r.null_space}; {_method(r.metrics)}.",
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


def _midpoint_lines(rows: list[ReportRow], studies: list[Any]) -> list[str]:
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
            f"mm ({detail}); status {_status(m, r.time_unit)}; {cause}."
        )
    lines.append("")
    return lines


def _singularity_lines(rows: list[ReportRow]) -> list[str]:
    from toolkit.scenarios.metrics import SETTLING_FRACTION

    singular = [r for r in rows if "manipulability_max_along_line" in r.metrics]
    if not singular:
        return []
    lines = ["## Singularity avoidance (Figs. 5.14, 5.15)", ""]
    for r in singular:
        m = r.metrics
        along = ", ".join(f"{w:.3f}" for w in m["manipulability_max_along_line"].values())
        lines.append(
            f"- **{r.name}** ({r.potential}, {r.null_space}): {_manipulability_course(m)}; after "
            f"the first {100 * SETTLING_FRACTION:g} %, w / (largest w reachable with the tip on "
            f"the line) lies in [{m['manipulability_ratio_min_after_settling']:.2f}, "
            f"{m['manipulability_ratio_max_after_settling']:.2f}]. Largest w on the line: "
            f"{along} m² (start to end); the arm's global maximum is "
            f"{m['manipulability_max_global']:.3f} m². w(t), t in {r.time_unit}: "
            + ", ".join(f"{w:.3f} at {t}" for t, w in m["manipulability_curve"].items())
            + "."
        )
    lines.append("")
    return lines


def _readings_lines(rows: list[ReportRow]) -> list[str]:
    from toolkit.scenarios.demo_plan import demo_plan

    printed = {r.name: r for r in rows if r.potential == PRINTED}
    needed = ("fig5_6a", "fig5_6b", "fig5_6c")
    if not all(name in printed for name in needed):
        return []
    duplicates = demo_plan()[1]

    def verdict(name: str) -> str:
        return _claim(printed[name].metrics)

    caption_b = duplicates.get("fig5_6b_caption")
    caption_c = duplicates.get("fig5_6c_caption")
    lines = [
        "## Fig. 5.6: both readings of the captions",
        "",
        "The text runs one active obstacle at a time, O1, O2, O3 (the shipped 5.6(a)-(c)); the "
        "captions read (a) 'active obstacle1', (b) 'active obstacle1', (c) 'active obstacle2'. "
        "Each reading's runs, as printed:",
        "",
        "| figure | the text's reading | thesis's claim | the captions' reading | thesis's claim |",
        "| --- | --- | --- | --- | --- |",
        f"| 5.6(a) | O1: fig5_6a | {verdict('fig5_6a')} | O1: fig5_6a | {verdict('fig5_6a')} |",
    ]
    for figure, mine, twin in (("5.6(b)", "fig5_6b", caption_b), ("5.6(c)", "fig5_6c", caption_c)):
        other = twin.name if twin is not None else None
        obstacle = {"fig5_6a": "O1", "fig5_6b": "O2", "fig5_6c": "O3"}
        cell = f"{obstacle.get(other, '?')}: {other}" if other else "not run"
        claim = verdict(other) if other in printed else "—"
        lines.append(
            f"| {figure} | {obstacle[mine]}: {mine} | {verdict(mine)} | {cell} (the same "
            f"scenario) | {claim} |"
        )
    lines += ["", "No caption names O3; under the captions' reading 5.6(b) repeats 5.6(a).", ""]
    return lines


def _extension_lines(rows: list[ReportRow], out: Path) -> list[str]:
    from toolkit.scenarios.demo_plan import VARIANTS
    from toolkit.scenarios.registry import load_scenario
    from toolkit.scenarios.report_sections import extension_reach

    runs = {(r.name, r.potential): r for r in rows}
    bases = [r for r in rows if r.name == "fig5_9"]
    if not bases or ("fig5_10", PRINTED) not in runs:
        return []
    base = load_scenario("fig5_9")
    readings = [("down (shipped fig5_10)", load_scenario("fig5_10"), "fig5_10")]
    for name, label in (("fig5_10_up", "up"), ("fig5_10_both", "0.2 m at each end")):
        readings.append((f"{label} ({name})", load_scenario(f"{VARIANTS}/{name}"), name))
    lines = [
        "## Fig. 5.10: where the channel grows",
        "",
        "The thesis says the channel is 0.4 m taller, not where. For each reading: how close "
        "the links of each 5.9 run came to the part the extension adds (replayed from the "
        "run's recorded samples), and whether the 5.10 run differs from the 5.9 run of the "
        "same kind. The clearance potential acts only within d₀ of an obstacle and the HQP "
        "constraints only within d_watch, so an extension farther than that from every link "
        "of the 5.9 run cannot change those runs; the thesis potential (5.12) is felt "
        "everywhere, so any extension changes its runs a little.",
        "",
        "| reading | 5.9 run | links' nearest approach to the added part [mm] | 5.10 run: "
        "thesis's claim | same metrics as 5.9 |",
        "| --- | --- | --- | --- | --- |",
    ]
    for label, extended, name in readings:
        for b in bases:
            reach = extension_reach(out / b.folder / "result.npz", base, extended)
            twin = runs.get((name, b.potential))
            if twin is None:
                claim, same = "— (a variant file runs as printed only)", "—"
            else:
                keys = ("min_clearance", "max_tracking_error", "joint_limit_margin_min")
                same = "yes" if all(twin.metrics[k] == b.metrics[k] for k in keys) else "no"
                claim = _claim(twin.metrics)
            lines.append(f"| {label} | {b.potential} | {_mm(reach)} | {claim} | {same} |")
    lines.append("")
    return lines


def default_jobs() -> int:
    """Processes for the demo: the cores available, at most 2 beyond which it gains little."""
    return max(1, min(2, os.cpu_count() or 1))
