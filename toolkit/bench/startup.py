"""The command line's own start: ``--help``, ``list`` and an argument error, in fresh processes.

``python -m toolkit bench --startup``. These commands must answer without loading the
simulation stack (Pinocchio, coal, matplotlib); the wall time of a fresh start includes
waiting for a core on a busy machine, the CPU time of the process does not.
"""

from __future__ import annotations

import resource
import statistics
import subprocess
import sys
import time
from typing import NamedTuple

#: What ``--startup`` times: commands that must answer without loading the simulation stack.
STARTUP_COMMANDS = (("--help",), ("list",), ("run", "--potential", "nonsense", "fig5_3"))


class StartupTime(NamedTuple):
    """Times [s] of one command line over repeated fresh starts.

    Wall time (median, fastest, slowest) and the median CPU time (user + system) of the
    process: on a busy machine the wall time includes waiting for a core, the CPU time not.
    """

    command: str
    median_s: float
    min_s: float
    max_s: float
    cpu_median_s: float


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
