"""The hyper-redundant sweeps summed up: success, smallest clearance and cost per step against n.

Reads the tables of the shipped sweeps ``hyper_<world>`` (``results.parquet`` in
``FOLDER/hyper_<world>/``, as ``python -m toolkit sweep hyper_<world> --out
FOLDER/hyper_<world>`` writes them) and writes into ``FOLDER``:

- ``hyper_summary.md``: one row per variant (world, n, width scale, status, success, the
  smallest clearance, the largest tip error after the first 10 %, the wall time per
  accepted integration step), and the largest n solved in each world at OMPL's width;
- ``hyper_cost_per_step.png``: the wall time per step against n, per world, log-log.

A variant succeeds when it completes, no link touches a wall and the tip stays within
:data:`TIP_TOLERANCE`. Run ``python -m toolkit.studies.hyper_summary FOLDER``.
"""

from __future__ import annotations

import argparse
import io
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from toolkit.errors import InputError
from toolkit.io_utils import write_bytes_atomic, write_text_atomic

#: The worlds of the shipped sweeps, in order.
WORLDS = ("horn", "corridor", "constricted", "pipe")
#: Largest tip error after the first 10 % of a successful run [m].
TIP_TOLERANCE = 1e-3


def success(row: dict[str, Any]) -> bool:
    """Completed, no contact, and the tip within :data:`TIP_TOLERANCE`."""
    error = row.get("max_tracking_error")
    return bool(
        row.get("status") == "completed"
        and not row.get("collided")
        and error is not None
        and error < TIP_TOLERANCE
    )


def step_cost(row: dict[str, Any]) -> float | None:
    """Wall time per accepted step [s], or ``None`` for a run without steps."""
    steps, wall = row.get("steps"), row.get("wall_time_s")
    return wall / steps if steps and wall is not None else None


def _number(value: Any, digits: str) -> str:
    return "—" if value is None else format(value, digits)


def markdown(rows_by_world: dict[str, list[dict[str, Any]]]) -> str:
    """The summary as Markdown: the largest n solved, then every variant."""
    lines = ["| world | largest n solved (width × 1) |", "| --- | --- |"]
    for world, rows in rows_by_world.items():
        solved = [r["world.n"] for r in rows if r["world.width_scale"] == 1.0 and success(r)]
        lines.append(f"| {world} | {max(solved) if solved else 'none'} |")
    lines += [
        "",
        "| world | n | width × | status | success | min clearance [m] | max tip error [m] "
        "| wall time per step [ms] |",
        "| --- | ---: | ---: | --- | --- | ---: | ---: | ---: |",
    ]
    for world, rows in rows_by_world.items():
        for r in sorted(rows, key=lambda r: (r["world.n"], r["world.width_scale"])):
            cost = step_cost(r)
            lines.append(
                f"| {world} | {r['world.n']} | {r['world.width_scale']:g} | {r['status']} "
                f"| {'yes' if success(r) else 'no'} | {_number(r.get('min_clearance'), '.2e')} "
                f"| {_number(r.get('max_tracking_error'), '.1e')} "
                f"| {_number(None if cost is None else 1e3 * cost, '.1f')} |"
            )
    return "\n".join(lines) + "\n"


def cost_figure(rows_by_world: dict[str, list[dict[str, Any]]]) -> bytes:
    """PNG: wall time per step against n at OMPL's width, per world, with n and n^1.5 guides.

    The guides start at the smallest n's cheapest step and run over a decade of n.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(figsize=(6.0, 4.2))
    firsts: list[tuple[int, float]] = []
    for world, rows in rows_by_world.items():
        points = sorted(
            (r["world.n"], 1e3 * cost)
            for r in rows
            if r["world.width_scale"] == 1.0 and (cost := step_cost(r)) is not None
        )
        if points:
            x, y = zip(*points, strict=True)
            axes.loglog(x, y, "o-", label=world)
            firsts.append(points[0])
    if firsts:
        low, base = min(firsts)
        ref = [low, 10 * low]
        for power, style in ((1.0, ":"), (1.5, "--")):
            axes.loglog(
                ref,
                [base * (v / low) ** power for v in ref],
                "k" + style,
                lw=0.8,
                label=f"n^{power:g}",
            )
    axes.set_xlabel("links n")
    axes.set_ylabel("wall time per step [ms]")
    axes.set_title("Cost of a step, priority solver, velocity level")
    axes.legend(fontsize=8)
    figure.tight_layout()
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=110)
    plt.close(figure)
    return buffer.getvalue()


def read_sweeps(folder: Path) -> dict[str, list[dict[str, Any]]]:
    """The rows of every ``hyper_<world>`` table found in ``folder``.

    Raises:
        InputError: None found.
    """
    import pyarrow.parquet as pq

    found = {}
    for world in WORLDS:
        table = Path(folder) / f"hyper_{world}" / "results.parquet"
        if table.is_file():
            found[world] = pq.read_table(table).to_pylist()
    if not found:
        raise InputError(f"no hyper_<world>/results.parquet in {folder}")
    return found


def write_summary(folder: Path) -> list[Path]:
    """Write ``hyper_summary.md`` and ``hyper_cost_per_step.png`` into ``folder``."""
    rows = read_sweeps(folder)
    return [
        write_text_atomic(Path(folder) / "hyper_summary.md", markdown(rows)),
        write_bytes_atomic(Path(folder) / "hyper_cost_per_step.png", cost_figure(rows)),
    ]


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m toolkit.studies.hyper_summary FOLDER``."""
    parser = argparse.ArgumentParser(prog="python -m toolkit.studies.hyper_summary")
    parser.add_argument("folder", type=Path, help="the folder holding hyper_<world>/ sweeps")
    args = parser.parse_args(argv)
    try:
        for path in write_summary(args.folder):
            print(path)
    except InputError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())


__all__ = ["cost_figure", "markdown", "read_sweeps", "step_cost", "success", "write_summary"]
