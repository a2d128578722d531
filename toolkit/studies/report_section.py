"""The report's section on parameter studies: every sweep under ``OUT/sweeps/``."""

from __future__ import annotations

import logging
from pathlib import Path

import pyarrow.parquet as pq

from toolkit.studies.table import PARQUET

_LOG = logging.getLogger(__name__)


def sweeps_section(out: Path) -> str:
    """Markdown for ``OUT/REPORT.md``: each sweep's rows per status and its figures.

    Returns ``""`` when ``OUT/sweeps/`` holds no sweep.
    """
    folders = sorted(p.parent for p in (Path(out) / "sweeps").glob(f"*/{PARQUET}"))
    if not folders:
        return ""
    lines = ["## Parameter studies", ""]
    for folder in folders:
        table = pq.read_table(folder / PARQUET, columns=["status"])
        statuses = table.column("status").to_pylist()
        counts = ", ".join(f"{s} {statuses.count(s)}" for s in sorted(set(statuses)))
        relative = folder.relative_to(out).as_posix()
        lines += [
            f"### {folder.name}",
            "",
            f"{len(statuses)} variants ({counts}); table: `{relative}/{PARQUET}` "
            f"(`python -m toolkit sweep {folder.name}`).",
            "",
        ]
        lines += [
            f"![{folder.name} {png.stem}]({relative}/{png.name})"
            for png in sorted(folder.glob("*.png"))
        ]
        lines.append("")
    return "\n".join(lines) + "\n"
