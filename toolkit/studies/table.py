"""The sweep's table: a journal of finished variants, consolidated into Parquet and CSV.

Each finished variant is appended to ``DIR/.sweep/journal.jsonl`` as one JSON line, flushed
to disk before the next is taken, so a sweep killed mid-way loses only its in-flight
variants. ``DIR/results.parquet`` and ``DIR/results.csv`` are rebuilt from the journal and
written atomically (whole or not at all).
"""

from __future__ import annotations

import json
import logging
import os
from collections import Counter
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.csv as pa_csv
import pyarrow.parquet as pq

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
    """``DIR/.sweep/journal.jsonl``: one line per finished variant, appended, never rewritten."""

    def __init__(self, folder: Path) -> None:
        self.path = Path(folder) / STATE_FOLDER / JOURNAL

    def _lines(self) -> list[dict[str, Any]]:
        if not self.path.exists():
            return []
        entries = []
        with self.path.open(encoding="utf-8") as stream:
            for number, line in enumerate(stream, 1):
                try:
                    entry = json.loads(line)
                except json.JSONDecodeError:  # a line cut short by a kill: that run is lost
                    _LOG.warning("%s:%d is incomplete; ignored", self.path, number)
                    continue
                if isinstance(entry, dict) and isinstance(entry.get("identity"), str):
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

    def append(self, record: dict[str, Any]) -> None:
        """Append one record as one line and flush it to disk."""
        self.path.parent.mkdir(parents=True, exist_ok=True)
        line = (json.dumps(record, separators=(",", ":")) + "\n").encode("utf-8")
        descriptor = os.open(self.path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o666)
        try:
            os.write(descriptor, line)
            os.fsync(descriptor)
        finally:
            os.close(descriptor)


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


def write_table(folder: Path, table: pa.Table) -> tuple[Path, Path]:
    """Write ``results.parquet`` and ``results.csv`` into ``folder``, each atomically."""
    parquet = pa.BufferOutputStream()
    pq.write_table(table, parquet)
    csv = pa.BufferOutputStream()
    pa_csv.write_csv(table, csv)
    folder = Path(folder)
    return (
        write_bytes_atomic(folder / PARQUET, parquet.getvalue().to_pybytes()),
        write_bytes_atomic(folder / CSV, csv.getvalue().to_pybytes()),
    )


def read_table(folder: Path) -> pa.Table:
    """``results.parquet`` of a sweep folder."""
    return pq.read_table(Path(folder) / PARQUET)
