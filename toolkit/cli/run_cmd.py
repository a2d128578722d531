"""``run``: simulate one scenario and write its outputs."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

#: Exit status of a run that did not complete (a status other than "completed").
EXIT_RUN_FAILED = 3


def add_parser(commands: argparse._SubParsersAction) -> None:
    """Register the command."""
    parser = commands.add_parser("run", help="simulate a scenario (shipped name or TOML file)")
    parser.add_argument("scenario", help="shipped scenario name (see `list`) or a .toml file")
    parser.add_argument("--out", type=Path, help="output folder (default out/NAME)")
    parser.add_argument(
        "--potential",
        choices=("thesis", "clearance"),
        help="obstacle potential (default: the scenario's own)",
    )
    parser.add_argument("--no-avoid", action="store_true", help="obstacles passive, not avoided")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.set_defaults(run=run)


class _Bar:
    def __init__(self) -> None:
        self.shown = -1

    def __call__(self, fraction: float) -> None:
        percent = int(100 * fraction)
        if percent != self.shown:
            self.shown = percent
            filled = percent // 4
            sys.stderr.write(f"\r[{'#' * filled}{'.' * (25 - filled)}] {percent:3d}%")
            sys.stderr.flush()


def run(args: argparse.Namespace) -> int:
    """Run, write, summarise; exit 3 with a one-line reason when the run did not complete."""
    from toolkit.scenarios.runner import run_scenario  # heavy: imported when the command runs

    bar = None if args.quiet or not sys.stderr.isatty() else _Bar()
    outcome = run_scenario(args.scenario, args.out, args.potential, args.no_avoid, progress=bar)
    if bar is not None:
        sys.stderr.write("\n")
    m = outcome.metrics
    error = m["max_tracking_error"]
    clearance = m["min_clearance"]
    print(
        f"{m['scenario']}: {m['status']} ({m['potential']}); max tracking error "
        f"{'—' if error is None else f'{error:.3g} m'}; min clearance (active) "
        f"{'—' if clearance is None else f'{clearance:.4g} m'}; collided {m['collided']}; "
        f"verdict: {m['verdict']}; outputs in {outcome.folder}"
    )
    if m["status"] != "completed":
        sys.stderr.write(f"error: {outcome.result.status}\n")
        return EXIT_RUN_FAILED
    return 0
