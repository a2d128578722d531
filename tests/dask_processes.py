"""Start a real ``dask scheduler`` and ``dask worker`` processes on 127.0.0.1 for a test."""

from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

from distributed import Client

DASK = str(Path(sys.executable).with_name("dask"))
#: Longest wait for a process to start, answer, or stop [s].
TIMEOUT = 90.0
#: One thread of numerical libraries per worker (a nanny would set these).
ENVIRONMENT = {
    "OMP_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
    "DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES": "3",
}


def stop(process: subprocess.Popen[bytes]) -> None:
    """Terminate a process, then kill it if it has not ended within the timeout."""
    if process.poll() is not None:
        return
    with contextlib.suppress(ProcessLookupError):
        os.kill(process.pid, signal.SIGCONT)  # a stopped process cannot handle SIGTERM
        process.terminate()
    try:
        process.wait(timeout=20)
    except subprocess.TimeoutExpired:
        process.kill()
        process.wait(timeout=20)


@dataclass
class DaskProcesses:
    """A scheduler and its workers, as subprocesses."""

    address: str
    scheduler: subprocess.Popen[bytes]
    workers: dict[str, subprocess.Popen[bytes]] = field(default_factory=dict)


@contextlib.contextmanager
def dask_processes(folder: Path, workers: int = 2) -> Iterator[DaskProcesses]:
    """A ``dask scheduler`` on a free port and ``workers`` single-thread ``dask worker``s.

    Workers run without a nanny (a killed worker stays dead) and are named ``w0``, ``w1``….
    Everything is stopped on exit, whatever happened.
    """
    folder.mkdir(parents=True, exist_ok=True)
    env = os.environ | ENVIRONMENT
    # The scheduler picks its own port and writes its address to a file: a port chosen
    # here could be taken by another process (another test worker) before it binds.
    scheduler_file = folder / "scheduler.json"
    logs = []

    def start(arguments: list[str], log: str) -> subprocess.Popen[bytes]:
        stream = (folder / log).open("wb")
        logs.append(stream)
        return subprocess.Popen(
            [DASK, *arguments], stdout=stream, stderr=subprocess.STDOUT, env=env
        )

    scheduler = start(
        [
            "scheduler",
            "--host",
            "127.0.0.1",
            "--port",
            "0",
            "--scheduler-file",
            str(scheduler_file),
            "--no-dashboard",
        ],
        "scheduler.log",
    )
    processes = DaskProcesses("", scheduler)
    try:
        deadline = time.monotonic() + TIMEOUT
        while not scheduler_file.is_file() or "address" not in scheduler_file.read_text():
            if time.monotonic() > deadline or scheduler.poll() is not None:
                raise RuntimeError(f"the dask scheduler did not start (see {folder})")
            time.sleep(0.05)
        address = processes.address = json.loads(scheduler_file.read_text())["address"]
        for i in range(workers):
            processes.workers[f"w{i}"] = start(
                [
                    "worker",
                    address,
                    "--nthreads",
                    "1",
                    "--no-nanny",
                    "--no-dashboard",
                    "--name",
                    f"w{i}",
                    "--host",
                    "127.0.0.1",
                    "--death-timeout",
                    str(int(TIMEOUT)),
                ],
                f"worker{i}.log",
            )
        with Client(address, timeout=TIMEOUT) as client:
            client.wait_for_workers(workers, timeout=max(1.0, deadline - time.monotonic()))
        yield processes
    finally:
        for process in processes.workers.values():
            stop(process)
        stop(scheduler)
        for stream in logs:
            stream.close()
