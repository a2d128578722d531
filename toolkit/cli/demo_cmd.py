"""``demo``: the k_o sweeps, every scenario as printed and its variants, ``out/REPORT.md``."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from toolkit.demo.orchestration import default_jobs, run_all
from toolkit.demo.rows import ReportRow
from toolkit.text import escape


def add_parser(commands: argparse._SubParsersAction) -> None:
    """Register the command."""
    parser = commands.add_parser(
        "demo", help="run every scenario as printed and its variants, write out/REPORT.md"
    )
    parser.add_argument("--out", type=Path, default=Path("out"), help="output folder")
    parser.add_argument("--jobs", type=int, default=default_jobs(), help="processes")
    parser.add_argument(
        "--force", action="store_true", help="replace an earlier demo's runs and REPORT.md"
    )
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Run all, print progress, write the report."""

    def progress(done: int, total: int, row: ReportRow) -> None:
        m = row.metrics
        mark = "claim holds" if m["reproduced"] else f"claim does not hold ({m['verdict']})"
        line = f"[{done:2d}/{total}] {row.name:<15} {row.potential:<9} {m['status']:<15} {mark}"
        print(escape(line))
        sys.stdout.flush()

    import logging

    import distributed  # noqa: F401  (configures its loggers on import: quiet them after)

    logging.getLogger("distributed").setLevel(logging.ERROR)
    print(
        "the k_o sweeps of every thesis-potential case and every run, on one cluster "
        "(a line per run as it ends; the sweeps' runs are not listed)"
    )
    sys.stdout.flush()
    rows = run_all(args.out, max(1, args.jobs), progress, force=args.force)
    printed = [r for r in rows if r.potential == "printed" and r.name == r.base]
    held = sum(r.metrics["reproduced"] for r in printed)
    done = sum(r.metrics["reproduced"] for r in rows)
    report = escape(args.out / "REPORT.md")
    print(
        f"as printed, {held}/{len(printed)} figures show the thesis's claim; "
        f"{done}/{len(rows)} runs in all; report: {report}"
    )
    return 0
