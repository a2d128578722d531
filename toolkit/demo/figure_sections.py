"""Sections of ``out/REPORT.md`` about one figure: Figs. 5.6, 5.10, 5.14 and 5.15.

- :func:`readings_lines`: both readings of Fig. 5.6's captions;
- :func:`extension_lines` and :func:`extension_reach`: where Fig. 5.10's channel grows, and
  how close the links of the 5.9 runs came to the part it adds;
- :func:`singularity_lines`: w along the runs of Figs. 5.14 and 5.15.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from toolkit.demo.cells import claim_text, manipulability_course, mm
from toolkit.demo.plan import PRINTED
from toolkit.demo.rows import ReportRow


def singularity_lines(rows: list[ReportRow]) -> list[str]:
    """Markdown: how w went in each run that records it (Figs. 5.14, 5.15)."""
    from toolkit.scenarios.metrics import SETTLING_FRACTION

    singular = [r for r in rows if "manipulability_max_along_line" in r.metrics]
    if not singular:
        return []
    lines = ["## Singularity avoidance (Figs. 5.14, 5.15)", ""]
    for r in singular:
        m = r.metrics
        along = ", ".join(f"{w:.3f}" for w in m["manipulability_max_along_line"].values())
        lines.append(
            f"- **{r.name}** ({r.potential}, {r.null_space}): {manipulability_course(m)}; after "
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


def readings_lines(rows: list[ReportRow]) -> list[str]:
    """Markdown: Fig. 5.6 under the text's reading and under the captions' reading."""
    from toolkit.demo.plan import demo_plan

    printed = {r.name: r for r in rows if r.potential == PRINTED}
    needed = ("fig5_6a", "fig5_6b", "fig5_6c")
    if not all(name in printed for name in needed):
        return []
    duplicates = demo_plan()[1]

    def verdict(name: str) -> str:
        return claim_text(printed[name].metrics)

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


def extension_lines(rows: list[ReportRow], out: Path) -> list[str]:
    """Markdown: for each reading of Fig. 5.10's taller channel, what it changes."""
    from toolkit.demo.plan import VARIANTS
    from toolkit.scenarios.registry import load_scenario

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
                claim = claim_text(twin.metrics)
            lines.append(f"| {label} | {b.potential} | {mm(reach)} | {claim} | {same} |")
    lines.append("")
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
