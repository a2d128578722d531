"""``bench``: the one command of the benchmarks in :mod:`toolkit.bench`.

By default the cost of one controller evaluation beside the kernel calls it makes
(:mod:`toolkit.bench.evaluation`, with ``--peers`` also :mod:`toolkit.bench.peers`).
``--hqp``: one hierarchical-QP step (:mod:`toolkit.bench.hqp`). ``--sweep``: the sweep
engine's overhead and speed-up (:mod:`toolkit.bench.sweep`, also ``sweep --bench``).
``--startup``: the command line's own start (:mod:`toolkit.bench.startup`). ``--analysis``:
batched closed-form kinematics beside a loop over ``Configuration.update``
(:mod:`toolkit.bench.analysis`).
"""

from __future__ import annotations

import argparse
import json

from toolkit.errors import InputError


def add_parser(commands: argparse._SubParsersAction) -> None:
    """Register the command."""
    parser = commands.add_parser(
        "bench", help="time one controller evaluation per arm, level and potential"
    )
    parser.add_argument(
        "--repeat",
        type=int,
        default=300,
        help="evaluations per row (with --startup: starts per command, at most 20)",
    )
    parser.add_argument(
        "--startup",
        action="store_true",
        help="time the start of --help, list and two argument errors instead (fresh processes)",
    )
    parser.add_argument(
        "--run",
        dest="run_scenario",
        metavar="SCENARIO",
        help="with --startup: also time `run SCENARIO` in a fresh process beside its "
        "simulation loop (default: no run)",
    )
    parser.add_argument("--json", action="store_true", help="print JSON")
    parser.add_argument(
        "--hqp",
        action="store_true",
        help="time one hierarchical-QP step instead (7 links, 3 obstacles, both levels; "
        "with --peers also pink's solve_ik)",
    )
    parser.add_argument(
        "--hyper",
        action="store_true",
        help="time one control step of the hyper-redundant horn at n = 10, 20, 50, 100, "
        "both levels, and check its growth against n^1.5",
    )
    parser.add_argument(
        "--planning",
        action="store_true",
        help="plan OMPL's horn at n = 10 with RRTConnect (five seeds; the ompl extra) and "
        "track the median plan six ways: planning time beside tracking time (about 80 s)",
    )
    parser.add_argument(
        "--sweep",
        action="store_true",
        help="measure the sweep engine's overhead per variant and its speed-up instead "
        "(the same as sweep --bench)",
    )
    parser.add_argument(
        "--analysis",
        action="store_true",
        help="time the batched tip kinematics, w and σ_min of 10^5 configurations beside a "
        "loop over Configuration.update instead (--arms: default arm3, arm7, planar20)",
    )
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


def _run_startup(args: argparse.Namespace) -> int:
    """Print the start-up times (or JSON)."""
    from toolkit.bench.startup import run_time, startup_times

    repeat = max(1, min(args.repeat, 20))
    records = startup_times(repeat)
    if args.run_scenario is not None:
        records.append(run_time(args.run_scenario, repeat))
    if args.json:
        print(json.dumps([r._asdict() for r in records], indent=2))
        return 0
    print(
        f"{'python -m toolkit …':<34}{'wall median [s]':>16}{'min [s]':>9}{'max [s]':>9}"
        f"{'CPU median [s]':>16}{'loop median [s]':>17}{'wall / loop':>12}"
    )
    for r in records:
        loop = "" if r.loop_median_s is None else f"{r.loop_median_s:>17.3f}"
        ratio = "" if r.loop_median_s is None else f"{r.median_s / r.loop_median_s:>12.2f}"
        print(
            f"{r.command:<34}{r.median_s:>16.3f}{r.min_s:>9.3f}{r.max_s:>9.3f}"
            f"{r.cpu_median_s:>16.3f}{loop}{ratio}"
        )
    return 0


#: Most evaluations per row (the default is 300): a larger count only makes a run longer.
MAX_REPEAT = 100_000


def _check_repeat(repeat: int) -> None:
    """Refuse a ``--repeat`` outside [10, :data:`MAX_REPEAT`].

    Raises:
        InputError: Naming the valid range.
    """
    if not 10 <= repeat <= MAX_REPEAT:
        raise InputError(f"--repeat must be in [10, {MAX_REPEAT}], got {repeat}")


def run(args: argparse.Namespace) -> int:
    """Print the table (or JSON)."""
    if args.startup:
        return _run_startup(args)
    if args.hyper:
        from toolkit.bench.hyper import bench_hyper, format_hyper

        if args.repeat < 3:
            raise InputError("--repeat must be at least 3")
        steps = bench_hyper(min(args.repeat, 100))
        if args.json:
            print(json.dumps([vars(r) for r in steps], indent=2))
        else:
            print(format_hyper(steps))
        return 0
    if args.planning:
        from toolkit.bench.planning import bench_planning, format_planning

        plans, tracks = bench_planning()
        if args.json:
            print(
                json.dumps(
                    {"planning": [vars(r) for r in plans], "tracking": [vars(t) for t in tracks]},
                    indent=2,
                )
            )
        else:
            print(format_planning(plans, tracks))
        return 0
    if args.sweep:
        import logging

        import distributed  # noqa: F401  (configures its loggers on import: quiet them after)

        from toolkit.bench.sweep import format_bench, run_bench

        logging.getLogger("distributed").setLevel(logging.ERROR)

        print(format_bench(run_bench()))
        return 0
    if args.analysis:
        from toolkit.bench.analysis import DEFAULT_ARMS as ANALYSIS_ARMS
        from toolkit.bench.analysis import print_bench as print_analysis

        names = ANALYSIS_ARMS if args.arms is None else tuple(a for a in args.arms.split(",") if a)
        if not names:
            raise InputError("--arms names no arm")
        return print_analysis(names, args.json)
    if args.hqp:
        from toolkit.bench.hqp import print_bench

        _check_repeat(args.repeat)
        return print_bench(args.repeat, args.peers, args.json)
    from toolkit.bench.evaluation import DEFAULT_ARMS, bench_all, scaling_exponents

    _check_repeat(args.repeat)
    arms = DEFAULT_ARMS if args.arms is None else tuple(a for a in args.arms.split(",") if a)
    if not arms:
        raise InputError("--arms names no arm")
    records = bench_all(args.repeat, arms)
    peers = []
    if args.peers:
        from toolkit.bench.peers import bench_peers

        peers = bench_peers(args.repeat)
    if args.json:
        rows = [r.as_dict() for r in records] + [p.as_dict() for p in peers]
        print(json.dumps(rows, indent=2))
        return 0
    print(
        f"{'arm':<10}{'n':>4}  {'level':<13}{'potential':<15}{'eval [µs]':>11}"
        f"{'kernel [µs]':>13}{'ratio':>8}{'numpy [µs]':>12}{'ratio':>8}{'speed-up':>10}"
    )
    for r in records:
        print(
            f"{r.arm:<10}{r.dof:>4}  {r.level:<13}{r.potential:<15}{r.eval_us:>11.1f}"
            f"{r.kernel_us:>13.1f}{r.ratio:>8.2f}{r.reference_us:>12.1f}"
            f"{r.reference_ratio:>8.2f}{r.speedup:>10.2f}"
        )
    print(
        "\neval: the fused C++ step (the default); numpy: the same "
        "evaluation by the Python implementation;\nratio: evaluation / kernel (its Pinocchio "
        "and coal calls, made from Python), all three timed interleaved"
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
