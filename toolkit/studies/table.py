"""The sweep's table: a journal of finished variants, consolidated into Parquet and CSV.

Each finished variant is appended to ``DIR/.sweep/journal.jsonl`` as one checksummed JSON
line, flushed to disk before the next is taken, so a sweep killed mid-way loses only its
in-flight variants, and a line torn by the kill is detected and run again.
``DIR/results.parquet`` and ``DIR/results.csv`` are rebuilt from the journal and written
atomically (whole or not at all).
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import stat
from collections import Counter
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.csv as pa_csv
import pyarrow.parquet as pq

from toolkit.errors import OutputError
from toolkit.io_utils import write_bytes_atomic
from toolkit.studies.evaluate import INVALID
from toolkit.studies.variants import Variant

_LOG = logging.getLogger(__name__)

#: The sweep's own state inside its output folder.
STATE_FOLDER = ".sweep"
JOURNAL = "journal.jsonl"
PARQUET = "results.parquet"
CSV = "results.csv"
#: Status of a variant not run yet (the table of an interrupted sweep).
PENDING = "pending"
#: Status of a variant whose task Dask gave up on after losing workers.
LOST = "lost"
#: The columns every table has after the axes.
FIXED_COLUMNS = ("variant", "status", "reason")


class Journal:
    """``DIR/.sweep/journal.jsonl``: one whole record per finished variant, appended.

    Each line is ``HEX JSON`` where ``HEX`` is the first 16 hex digits of the SHA-256 of
    ``JSON``: a line cut short (a kill or a full disk during the write) or altered fails
    its check and is ignored, so that variant runs again. :meth:`repair` (called by the
    sweep under its lock, before appending) cuts a torn last line off the file, so the
    next record starts a line of its own instead of being glued onto the torn one.
    The journal is never followed through a symbolic link.
    """

    def __init__(self, folder: Path) -> None:
        self.path = Path(folder) / STATE_FOLDER / JOURNAL

    def _read(self) -> bytes:
        try:
            descriptor = os.open(self.path, os.O_RDONLY | os.O_NOFOLLOW)
        except FileNotFoundError:
            return b""
        except OSError as error:
            raise OutputError(
                f"{self.path}: cannot read the sweep's journal ({error.strerror or error}); "
                "it must be a regular file, not a link",
                self.path,
            ) from None
        with os.fdopen(descriptor, "rb") as stream:
            if not stat.S_ISREG(os.fstat(stream.fileno()).st_mode):
                raise OutputError(f"{self.path}: the journal is not a regular file", self.path)
            return stream.read()

    def _lines(self) -> list[dict[str, Any]]:
        entries = []
        for number, line in enumerate(self._read().split(b"\n"), 1):
            if not line:
                continue
            entry = _decode(line)
            if entry is None:
                _LOG.warning("%s:%d is torn or altered; its variant runs again", self.path, number)
                continue
            entries.append(entry)
        return entries

    def records(self) -> dict[str, dict[str, Any]]:
        """Finished variants: identity → record (the first line of an identity wins)."""
        found: dict[str, dict[str, Any]] = {}
        for entry in self._lines():
            found.setdefault(entry["identity"], entry)
        return found

    def counts(self) -> Counter[str]:
        """How many times each identity was journaled (each is one finished run)."""
        return Counter(entry["identity"] for entry in self._lines())

    def repair(self) -> int:
        """Cut a torn last line (one without its newline) off the journal.

        Returns:
            How many bytes were dropped (0: the journal ends with a whole line).
        """
        data = self._read()
        if not data or data.endswith(b"\n"):
            return 0
        keep = data.rfind(b"\n") + 1
        descriptor = os.open(self.path, os.O_WRONLY | os.O_NOFOLLOW)
        try:
            os.ftruncate(descriptor, keep)
            os.fsync(descriptor)
        finally:
            os.close(descriptor)
        _LOG.warning("%s: dropped a torn last record (%d bytes)", self.path, len(data) - keep)
        return len(data) - keep

    def append(self, record: dict[str, Any]) -> None:
        """Append one record as one checksummed line and flush it to disk.

        Raises:
            OutputError: The journal cannot be written (a full disk names the file).
        """
        text = json.dumps(record, separators=(",", ":"), allow_nan=False)
        line = f"{_checksum(text.encode())} {text}\n".encode()
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            descriptor = os.open(
                self.path, os.O_WRONLY | os.O_APPEND | os.O_CREAT | os.O_NOFOLLOW, 0o666
            )
            try:
                os.write(descriptor, line)
                os.fsync(descriptor)
            finally:
                os.close(descriptor)
        except OSError as error:
            raise OutputError(
                f"cannot write {self.path} ({error.strerror or error}); the sweep stopped, "
                "rerun it to go on",
                self.path,
            ) from None


def _checksum(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()[:16]


def _decode(line: bytes) -> dict[str, Any] | None:
    """The record of one journal line, or ``None`` when it is torn or fails its checksum."""
    digest, _, text = line.partition(b" ")
    if len(digest) != 16 or _checksum(text) != digest.decode("ascii", "replace"):
        return None
    try:
        entry = json.loads(text)
    except ValueError:
        return None
    if not (isinstance(entry, dict) and isinstance(entry.get("identity"), str)):
        return None
    return entry


def make_rows(
    variants: Sequence[Variant],
    records: dict[str, dict[str, Any]],
    lost: dict[str, str] | None = None,
) -> list[dict[str, Any]]:
    """One row per variant, in sweep order: its axis values, identity, status, reason, metrics.

    Args:
        variants: The sweep's variants.
        records: Finished variants by identity (from the journal).
        lost: Identity → why Dask gave up on its task (status :data:`LOST`).
    """
    lost = lost or {}
    rows = []
    for variant in variants:
        row: dict[str, Any] = dict(variant.parameters)
        row["variant"] = variant.identity
        record = records.get(variant.identity)
        if variant.scenario is None:
            row["status"], row["reason"] = INVALID, variant.error
        elif record is not None:
            row["status"], row["reason"] = record["status"], record["reason"]
            for name, value in record["metrics"].items():
                if name not in row:
                    row[name] = value
        elif variant.identity in lost:
            row["status"], row["reason"] = LOST, lost[variant.identity]
        else:
            row["status"], row["reason"] = PENDING, "not run yet"
        rows.append(row)
    return rows


def _column(values: list[Any]) -> pa.Array:
    """One column: bool, int64, float64 or string; lists, tables and mixed types as JSON text."""
    present = [v for v in values if v is not None]
    if present and all(isinstance(v, bool) for v in present):
        return pa.array(values, type=pa.bool_())
    if present and all(isinstance(v, int) and not isinstance(v, bool) for v in present):
        return pa.array(values, type=pa.int64())
    if present and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in present):
        return pa.array([None if v is None else float(v) for v in values], type=pa.float64())
    if all(isinstance(v, str) for v in present):
        return pa.array(values, type=pa.string())
    return pa.array(
        [None if v is None else json.dumps(v, separators=(",", ":")) for v in values],
        type=pa.string(),
    )


def to_arrow(rows: Sequence[dict[str, Any]], axis_keys: Sequence[str]) -> pa.Table:
    """The rows as a table: axis columns, then ``variant``, ``status``, ``reason``, metrics."""
    names = list(axis_keys) + [c for c in FIXED_COLUMNS if c not in axis_keys]
    for row in rows:
        names += [name for name in row if name not in names]
    return pa.table({name: _column([row.get(name) for row in rows]) for name in names})


def table_bytes(table: pa.Table) -> tuple[bytes, bytes]:
    """The table as ``results.parquet`` and ``results.csv`` bytes."""
    parquet = pa.BufferOutputStream()
    pq.write_table(table, parquet)
    csv = pa.BufferOutputStream()
    pa_csv.write_csv(table, csv)
    return parquet.getvalue().to_pybytes(), csv.getvalue().to_pybytes()


def write_table(folder: Path, table: pa.Table) -> tuple[Path, Path]:
    """Write ``results.parquet`` and ``results.csv`` into a folder of the caller's, atomically.

    A sweep's own folder gets its table from :func:`~toolkit.studies.engine.run_sweep`.
    """
    parquet, csv = table_bytes(table)
    folder = Path(folder)
    return write_bytes_atomic(folder / PARQUET, parquet), write_bytes_atomic(folder / CSV, csv)


def read_table(folder: Path) -> pa.Table:
    """``results.parquet`` of a sweep folder."""
    return pq.read_table(Path(folder) / PARQUET)
