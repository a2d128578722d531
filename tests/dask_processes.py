"""Start a real ``dask scheduler`` and ``dask worker`` processes on 127.0.0.1 for a test."""

from __future__ import annotations

import contextlib
import os
import signal
import socket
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


def free_port() -> int:
    """A TCP port on 127.0.0.1 that nothing listens on now."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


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
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    logs = []

    def start(arguments: list[str], log: str) -> subprocess.Popen[bytes]:
        stream = (folder / log).open("wb")
        logs.append(stream)
        return subprocess.Popen(
            [DASK, *arguments], stdout=stream, stderr=subprocess.STDOUT, env=env
        )

    scheduler = start(
        ["scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"], "scheduler.log"
    )
    processes = DaskProcesses(address, scheduler)
    try:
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
        deadline = time.monotonic() + TIMEOUT
        with Client(address, timeout=TIMEOUT) as client:
            client.wait_for_workers(workers, timeout=max(1.0, deadline - time.monotonic()))
        yield processes
    finally:
        for process in processes.workers.values():
            stop(process)
        stop(scheduler)
        for stream in logs:
            stream.close()
