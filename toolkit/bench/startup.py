"""The command line's own start: ``--help``, ``list`` and an argument error, in fresh processes.

``python -m toolkit bench --startup``. These commands must answer without loading the
simulation stack (Pinocchio, coal, matplotlib); the wall time of a fresh start includes
waiting for a core on a busy machine, the CPU time of the process does not.
``--run NAME`` also times a whole ``run NAME`` in a fresh process beside its simulation
loop (the loop's wall time, ``wall_time_s`` of its ``metrics.json``): what the run costs
around the loop (imports, building, the files) is the difference.
"""

from __future__ import annotations

import json
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import NamedTuple

#: What ``--startup`` times: commands that must answer without loading the simulation stack
#: (help, the list, an argument argparse refuses and a scenario the command refuses).
STARTUP_COMMANDS = (
    ("--help",),
    ("list",),
    ("run", "--potential", "nonsense", "fig5_3"),
    ("run", "no_such_scenario"),
)


class StartupTime(NamedTuple):
    """Times [s] of one command line over repeated fresh starts.

    Wall time (median, fastest, slowest) and the median CPU time (user + system) of the
    process: on a busy machine the wall time includes waiting for a core, the CPU time not.
    For a ``run``, ``loop_median_s`` is the median wall time of its simulation loop (None
    for the other commands).
    """

    command: str
    median_s: float
    min_s: float
    max_s: float
    cpu_median_s: float
    loop_median_s: float | None = None


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def startup_times(repeat: int) -> list[StartupTime]:
    """Times [s] of ``python -m toolkit ARGS`` for each of :data:`STARTUP_COMMANDS`.

    Each command runs ``repeat`` times in a fresh interpreter (output discarded). The first
    record is the bare interpreter (``python -c pass``), the floor under every other.
    """
    records: list[StartupTime] = []
    commands = [("-c", "pass"), *(("-m", "toolkit", *args) for args in STARTUP_COMMANDS)]
    for command in commands:
        wall, cpu = [], []
        for _ in range(repeat):
            start, start_cpu = time.perf_counter(), _children_cpu()
            subprocess.run([sys.executable, *command], capture_output=True, check=False)
            wall.append(time.perf_counter() - start)
            cpu.append(_children_cpu() - start_cpu)
        name = " ".join(command[2:]) if command[0] == "-m" else "(python -c pass)"
        records.append(
            StartupTime(name, statistics.median(wall), min(wall), max(wall), statistics.median(cpu))
        )
    return records


def run_time(scenario: str, repeat: int) -> StartupTime:
    """Times [s] of ``python -m toolkit run SCENARIO --quiet`` and of its simulation loop.

    Each of ``repeat`` runs starts a fresh interpreter and writes into a temporary folder,
    removed afterwards; the loop's time is the ``wall_time_s`` of the run's ``metrics.json``.

    Raises:
        RuntimeError: When a run fails (its standard error in the message).
    """
    wall, cpu, loop = [], [], []
    with tempfile.TemporaryDirectory(prefix="toolkit-bench-run-") as scratch:
        for attempt in range(repeat):
            out = Path(scratch) / str(attempt)
            command = [sys.executable, "-m", "toolkit", "run", scenario, "--quiet"]
            start, start_cpu = time.perf_counter(), _children_cpu()
            done = subprocess.run([*command, "--out", str(out)], capture_output=True, check=False)
            wall.append(time.perf_counter() - start)
            cpu.append(_children_cpu() - start_cpu)
            if done.returncode not in (0, 3):  # 3: ran, but did not complete (still timed)
                raise RuntimeError(f"run {scenario} failed: {done.stderr.decode(errors='replace')}")
            metrics = json.loads((out / "metrics.json").read_text(encoding="utf-8"))
            loop.append(float(metrics["wall_time_s"]))
    return StartupTime(
        f"run {scenario}",
        statistics.median(wall),
        min(wall),
        max(wall),
        statistics.median(cpu),
        statistics.median(loop),
    )
