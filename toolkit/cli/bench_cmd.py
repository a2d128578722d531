"""``bench``: the cost of one controller evaluation beside the kernel calls it makes."""

from __future__ import annotations

import argparse
import json

from toolkit.errors import InputError


def add_parser(commands: argparse._SubParsersAction) -> None:
    """Register the command."""
    parser = commands.add_parser(
        "bench", help="time one controller evaluation per arm, level and potential"
    )
    parser.add_argument("--repeat", type=int, default=300, help="evaluations per row")
    parser.add_argument("--json", action="store_true", help="print JSON")
    parser.add_argument(
        "--arms",
        default=None,
        help="comma-separated arms (presets or planar<n>); default: the presets and "
        "planar15, planar30, planar60, planar100",
    )
    parser.add_argument(
        "--peers",
        action="store_true",
        help="also time pink's solve_ik and Robotics Toolbox's IK step on arm7 (when installed)",
    )
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Print the table (or JSON)."""
    from toolkit.benchmark import DEFAULT_ARMS, bench_all, scaling_exponents

    if args.repeat < 10:
        raise InputError("--repeat must be at least 10")
    arms = DEFAULT_ARMS if args.arms is None else tuple(a for a in args.arms.split(",") if a)
    if not arms:
        raise InputError("--arms names no arm")
    records = bench_all(args.repeat, arms)
    peers = []
    if args.peers:
        from toolkit.benchmark_peers import bench_peers

        peers = bench_peers(args.repeat)
    if args.json:
        rows = [r.as_dict() for r in records] + [p.as_dict() for p in peers]
        print(json.dumps(rows, indent=2))
        return 0
    print(
        f"{'arm':<10}{'n':>4}  {'level':<13}{'potential':<15}{'eval [µs]':>11}"
        f"{'kernel [µs]':>13}{'ratio':>9}"
    )
    for r in records:
        print(
            f"{r.arm:<10}{r.dof:>4}  {r.level:<13}{r.potential:<15}{r.eval_us:>11.1f}"
            f"{r.kernel_us:>13.1f}{r.ratio:>9.2f}"
        )
    slopes = scaling_exponents(records)
    if slopes:
        print("\nevaluation cost ~ n^k from n = 7 (least squares over the arms run):")
        for (level, potential), slope in sorted(slopes.items()):
            print(f"  {level:<13}{potential:<15}k = {slope:.2f}")
    if peers:
        print(f"\npeers on arm7, same job, same run (ours: {peers[0].ours_us:.1f} µs per step):")
        for p in peers:
            print(f"  {p.peer:<6}{p.variant:<22}{p.peer_us:>9.1f} µs   peer/ours = {p.ratio:.2f}")
    elif args.peers:
        print("\npeers: neither pink nor roboticstoolbox is installed (pip install .[peers])")
    return 0
