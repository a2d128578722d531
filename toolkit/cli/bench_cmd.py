"""``bench``: the cost of one controller evaluation beside the kernel calls it makes."""

from __future__ import annotations

import argparse
import json

from toolkit.benchmark import bench_all
from toolkit.errors import InputError


def add_parser(commands: argparse._SubParsersAction) -> None:
    """Register the command."""
    parser = commands.add_parser("bench", help="time one controller evaluation per preset")
    parser.add_argument("--repeat", type=int, default=300, help="evaluations per case")
    parser.add_argument("--json", action="store_true", help="print JSON")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Print the table (or JSON)."""
    if args.repeat < 10:
        raise InputError("--repeat must be at least 10")
    records = bench_all(args.repeat)
    if args.json:
        print(json.dumps([r.as_dict() for r in records], indent=2))
        return 0
    print(f"{'arm':<6}{'obstacles':>10}{'eval [µs]':>12}{'kernel [µs]':>13}{'ratio':>8}")
    for r in records:
        print(f"{r.arm:<6}{r.obstacles:>10}{r.eval_us:>12.1f}{r.kernel_us:>13.1f}{r.ratio:>8.1f}")
    return 0
