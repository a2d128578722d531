"""Run a sweep on Dask distributed: an embedded ``LocalCluster``, or a cluster by address.

``client.map`` sends the one pure function :func:`~toolkit.studies.evaluate.run_variant`
over the variants not yet done; results are taken as they finish (``as_completed``),
journaled, and the table is rebuilt from the journal at the end. A worker that dies has its
tasks rescheduled by Dask (the scheduler's ``allowed-failures``); those retries are counted
and reported, and a task Dask gives up on becomes a row with status ``lost``.
"""

from __future__ import annotations

import logging
import os
import shutil
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager, nullcontext
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import dask
import pyarrow as pa
from distributed import Client, LocalCluster, as_completed

from toolkit.scenarios.schema import Scenario
from toolkit.studies.evaluate import run_variant
from toolkit.studies.spec import SweepError, SweepSpec
from toolkit.studies.table import STATE_FOLDER, Journal, make_rows, to_arrow, write_table
from toolkit.studies.variants import Variant, resolve

_LOG = logging.getLogger(__name__)

#: How many times a task may be on a worker that dies before Dask gives up on it.
ALLOWED_FAILURES = 3
#: How long to wait for a scheduler to answer and to have a worker [s].
CONNECT_TIMEOUT = 60.0
#: Prefix of the Dask keys of a sweep's tasks.
KEY_PREFIX = "toolkit-variant-"


@dataclass(frozen=True)
class Progress:
    """Where a sweep stands: counts of variants and the estimated time left [s]."""

    total: int
    done: int
    failed: int
    remaining: int
    elapsed_s: float
    eta_s: float | None


@dataclass(frozen=True)
class SweepOutcome:
    """A finished (or interrupted) sweep.

    Attributes:
        spec: The sweep.
        variants: Every variant, in order.
        table: The table written to ``results.parquet`` / ``results.csv``.
        folder: The sweep's output folder.
        ran: Variants simulated by this call.
        skipped: Variants already in the journal (a rerun skips them).
        retried: Identity → how many times its task was rescheduled after a worker died.
        lost: Identity → why Dask gave up on it.
        elapsed_s: Wall time of the call [s].
        workers: Workers the cluster had when the sweep started.
    """

    spec: SweepSpec
    variants: tuple[Variant, ...]
    table: pa.Table
    folder: Path
    ran: int
    skipped: int
    retried: dict[str, int] = field(default_factory=dict)
    lost: dict[str, str] = field(default_factory=dict)
    elapsed_s: float = 0.0
    workers: int = 0

    def status_counts(self) -> dict[str, int]:
        """Rows per status."""
        counts: dict[str, int] = {}
        for status in self.table.column("status").to_pylist():
            counts[status] = counts.get(status, 0) + 1
        return counts


def default_workers() -> int:
    """One worker process per core this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def check_folder(folder: Path) -> Path:
    """The resolved sweep folder; refused when it holds files that are not a sweep's.

    Raises:
        SweepError: ``folder`` is a file, or a non-empty folder without ``.sweep/``.
    """
    folder = Path(folder).resolve()
    if folder.exists() and not folder.is_dir():
        raise SweepError(f"output folder {folder} exists and is not a folder")
    if folder.is_dir() and any(folder.iterdir()) and not (folder / STATE_FOLDER).is_dir():
        raise SweepError(
            f"output folder {folder} holds files that are not a sweep's; choose another --out"
        )
    return folder


@contextmanager
def open_client(scheduler: str | None, workers: int | None) -> Iterator[Client]:
    """A Dask client: on a new ``LocalCluster`` of ``workers`` processes, or on ``scheduler``.

    Raises:
        SweepError: ``--workers`` with an address, a bad worker count, or a scheduler that
            cannot be reached or has no worker.
    """
    if scheduler is not None:
        if workers is not None:
            raise SweepError(
                "--workers sizes the embedded cluster; with --scheduler, start workers"
            )
        try:
            client = Client(scheduler, timeout=CONNECT_TIMEOUT)
        except (OSError, TimeoutError, ValueError) as error:
            raise SweepError(f"cannot reach the Dask scheduler at {scheduler} ({error})") from None
        try:
            try:
                client.wait_for_workers(1, timeout=CONNECT_TIMEOUT)
            except (OSError, TimeoutError) as error:
                raise SweepError(
                    f"the Dask scheduler at {scheduler} has no worker after "
                    f"{CONNECT_TIMEOUT:.0f} s ({error or 'timed out'}); "
                    f"start `dask worker {scheduler}`"
                ) from None
            yield client
        finally:
            client.close()
        return
    count = default_workers() if workers is None else workers
    if isinstance(count, bool) or not isinstance(count, int) or count < 1:
        raise SweepError(f"--workers must be a whole number >= 1, got {workers!r}")
    with dask.config.set({"distributed.scheduler.allowed-failures": ALLOWED_FAILURES}):
        cluster = LocalCluster(
            n_workers=count,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            silence_logs=logging.CRITICAL,
            scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},
        )
        try:
            with Client(cluster) as client:
                yield client
        finally:
            cluster.close()


def _retry_counts(keys: list[str], dask_scheduler: Any = None) -> dict[str, int]:
    """On the scheduler: how many times each task was on a worker that died."""
    tasks = dask_scheduler.tasks
    return {key: int(tasks[key].suspicious) for key in keys if key in tasks}


def _move_run(folder: Path, staged: str, identity: str) -> None:
    """Move a variant's staged run into ``folder/runs/IDENTITY``, replacing an older one."""
    target = folder / "runs" / identity
    target.parent.mkdir(parents=True, exist_ok=True)
    if target.exists():
        shutil.rmtree(target)
    Path(staged).rename(target)


def _gather(
    client: Client, todo: dict[str, Scenario], staging: Path | None
) -> Iterator[tuple[str, dict[str, Any] | int | str]]:
    """Map :func:`run_variant` over ``todo`` and yield what comes back, as it finishes.

    Yields ``(identity, record)`` for a finished variant, ``(identity, retries)`` before it
    when its task was rescheduled after a worker died, and ``(identity, reason)`` for a task
    Dask gave up on. Each future is released once read, so a result is never recomputed
    because the worker that held it died later.
    """
    identities = list(todo)
    futures = client.map(
        run_variant,
        [todo[i] for i in identities],
        identities,
        staging=None if staging is None else str(staging),
        key=[KEY_PREFIX + i for i in identities],
    )
    for batch in as_completed(futures).batches():
        counts = client.run_on_scheduler(_retry_counts, [future.key for future in batch])
        for future in batch:
            identity = str(future.key).removeprefix(KEY_PREFIX)
            if counts.get(future.key, 0):
                yield identity, int(counts[future.key])
            try:
                record = future.result()
            except Exception as error:  # KilledWorker, or a task Dask could not run
                yield identity, f"{type(error).__name__}: {error}"
            else:
                yield identity, record
            finally:
                future.release()


def run_sweep(
    spec: SweepSpec,
    out: Path,
    scheduler: str | None = None,
    workers: int | None = None,
    keep_runs: bool = False,
    progress: Callable[[Progress], None] | None = None,
    client: Client | None = None,
) -> SweepOutcome:
    """Run every variant of ``spec`` not yet in ``out``'s journal and write the table.

    Args:
        spec: The sweep.
        out: Its folder: ``results.parquet``, ``results.csv``, ``.sweep/`` (the journal),
            and ``runs/IDENTITY/`` with ``keep_runs``.
        scheduler: A Dask scheduler's address (``tcp://HOST:8786``); ``None`` starts a
            ``LocalCluster`` for the sweep.
        workers: Worker processes of the embedded cluster (default: one per core).
        keep_runs: Keep each variant's run files (those of ``run``) in ``runs/``.
        progress: Called after each finished variant.
        client: A Dask client to use as it is (``scheduler`` and ``workers`` are then unused).

    Returns:
        The outcome; its table has one row per variant, whatever happened to it.

    Raises:
        SweepError: A folder that is not a sweep's, or a cluster that cannot be used.
    """
    start = time.perf_counter()
    folder = check_folder(out)
    variants = resolve(spec)
    journal = Journal(folder)
    records = journal.records()
    todo: dict[str, Scenario] = {}
    for variant in variants:
        if variant.scenario is not None and variant.identity not in records:
            todo.setdefault(variant.identity, variant.scenario)
    runnable = {v.identity for v in variants if v.scenario is not None}
    skipped = len(runnable) - len(todo)
    (folder / STATE_FOLDER).mkdir(parents=True, exist_ok=True)
    retried: dict[str, int] = {}
    lost: dict[str, str] = {}
    total = len(variants)
    finished = {
        v.identity: records[v.identity]["status"] for v in variants if v.identity in records
    }
    invalid = sum(v.scenario is None for v in variants)

    def report() -> None:
        if progress is None:
            return
        statuses = [finished.get(v.identity) for v in variants if v.scenario is not None]
        done = sum(s == "completed" for s in statuses)
        failed = invalid + sum(s is not None and s != "completed" for s in statuses)
        elapsed = time.perf_counter() - start
        ran_now = len(finished) - skipped
        remaining = total - done - failed
        eta = elapsed / ran_now * remaining if ran_now > 0 else None
        progress(Progress(total, done, failed, remaining, elapsed, eta))

    ran, cluster_workers = 0, 0
    try:
        report()
        if todo:
            staging = folder / STATE_FOLDER / "staging"
            if keep_runs:
                staging.mkdir(parents=True, exist_ok=True)
            clients = nullcontext(client) if client is not None else open_client(scheduler, workers)
            with clients as active:
                cluster_workers = len(active.scheduler_info()["workers"])
                for identity, record in _gather(active, todo, staging if keep_runs else None):
                    if isinstance(record, str):
                        lost[identity] = record
                        _LOG.warning("variant %s lost: %s", identity, record)
                        continue
                    if isinstance(record, int):
                        retried[identity] = record
                        continue
                    if record.get("folder"):
                        _move_run(folder, record["folder"], identity)
                        record["folder"] = f"runs/{identity}"
                    journal.append(record)
                    finished[identity] = record["status"]
                    ran += 1
                    report()
            if retried:
                _LOG.warning(
                    "%d task(s) rescheduled after a worker died: %s",
                    len(retried),
                    ", ".join(f"{i} ({n}×)" for i, n in sorted(retried.items())),
                )
    finally:
        table = to_arrow(
            make_rows(variants, journal.records(), lost), [axis.key for axis in spec.axes]
        )
        write_table(folder, table)
        shutil.rmtree(folder / STATE_FOLDER / "staging", ignore_errors=True)
    return SweepOutcome(
        spec,
        tuple(variants),
        table,
        folder,
        ran,
        skipped,
        retried,
        lost,
        time.perf_counter() - start,
        cluster_workers,
    )
