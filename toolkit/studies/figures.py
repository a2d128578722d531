"""The figures of a sweep: a metric against each axis, and a heatmap for a 2-D grid.

Every string drawn (keys such as ``control.k_o``, statuses, names) is plain text: the
figures never hand a name to matplotlib's TeX parser.
"""

from __future__ import annotations

import io
import json
import logging
import re
import threading
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pyarrow as pa

from toolkit.io_utils import write_bytes_atomic
from toolkit.studies.spec import Axis, SweepSpec

_LOG = logging.getLogger(__name__)
#: Held while a sweep's figures are drawn (pyplot is not thread-safe).
_DRAWING = threading.Lock()

#: Colour of each status; any other status is drawn grey.
STATUS_COLOURS = {
    "completed": "#2e7d32",
    "blow_up": "#c62828",
    "barrier_crossed": "#ef6c00",
    "joint_limit": "#6a1b9a",
    "collision": "#ad1457",
    "failed": "#4e342e",
    "invalid": "#757575",
    "error": "#000000",
    "lost": "#0277bd",
    "pending": "#bdbdbd",
}


def slug(text: str) -> str:
    """A file-name-safe form of a key: ``control.k_o`` → ``control.k_o``, ``a b`` → ``a_b``."""
    return re.sub(r"[^A-Za-z0-9._-]+", "_", text).strip("._") or "metric"


def _png(figure: Any) -> bytes:
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=110)
    plt.close(figure)
    return buffer.getvalue()


def _numbers(values: list[Any]) -> np.ndarray | None:
    """The metric as floats (booleans as 0/1, missing as NaN), or ``None`` if not numeric."""
    out = []
    for value in values:
        if value is None:
            out.append(np.nan)
        elif isinstance(value, (bool, int, float)):
            out.append(float(value))
        else:
            return None
    return np.array(out, dtype=float)


def _positions(axis: Axis, values: list[Any]) -> tuple[np.ndarray, list[str] | None]:
    """The x positions of the rows, and tick labels when the axis is not numeric."""
    if axis.numeric:
        return np.array([float(v) for v in values]), None
    labels = [_label(v) for v in axis.values]
    return np.array([labels.index(_label(v)) for v in values], dtype=float), labels


def _label(value: Any) -> str:
    """An axis value as its tick label: text as it is, lists and tables as the table's JSON."""
    if isinstance(value, str):
        return value
    return json.dumps(value, separators=(",", ":"))


def axis_figure(spec: SweepSpec, table: pa.Table, axis: Axis, metric: str) -> bytes:
    """PNG: ``metric`` of every row against ``axis``; points coloured by status.

    Rows without a value of the metric (invalid, failed before measuring) are marked at the
    foot of the plot, in their status's colour.
    """
    y = _numbers(table.column(metric).to_pylist())
    if y is None:
        raise ValueError(f"metric {metric!r} is not numeric")
    x, labels = _positions(axis, table.column(axis.key).to_pylist())
    statuses = table.column("status").to_pylist()
    figure, plot = plt.subplots(figsize=(6.4, 4.2))
    for status in dict.fromkeys(statuses):
        rows = np.array([s == status for s in statuses])
        colour = STATUS_COLOURS.get(status, "#9e9e9e")
        measured = rows & np.isfinite(y)
        if measured.any():
            plot.scatter(x[measured], y[measured], color=colour, label=f"{status} ({rows.sum()})")
        unmeasured = rows & ~np.isfinite(y)
        if unmeasured.any():
            plot.scatter(
                x[unmeasured],
                np.zeros(int(unmeasured.sum())),
                color=colour,
                marker="x",
                transform=plot.get_xaxis_transform(),
                clip_on=False,
                label=None if measured.any() else f"{status} ({rows.sum()})",
            )
    spans_decades = axis.numeric and np.all(x > 0) and x.max() >= 100 * x.min()
    if axis.scale == "log" or (axis.scale == "values" and spans_decades):
        plot.set_xscale("log")
    if labels is not None:
        plot.set_xticks(range(len(labels)), labels, parse_math=False)
    plot.set_xlabel(axis.key, parse_math=False)
    plot.set_ylabel(metric, parse_math=False)
    plot.set_title(f"{spec.name}: {metric} against {axis.key}", parse_math=False)
    plot.grid(True, alpha=0.3)
    plot.legend(title="status", fontsize="small", title_fontsize="small")
    figure.tight_layout()
    return _png(figure)


def heatmap_figure(spec: SweepSpec, table: pa.Table, metric: str) -> bytes:
    """PNG: ``metric`` over a 2-D grid (first axis down the rows, second across).

    Each cell carries its value; a cell without one is grey and names its status.
    """
    first, second = spec.axes
    y = _numbers(table.column(metric).to_pylist())
    if y is None:
        raise ValueError(f"metric {metric!r} is not numeric")
    statuses = table.column("status").to_pylist()
    rows, columns = len(first.values), len(second.values)
    grid = y.reshape(rows, columns)  # grid order: first axis slowest
    figure, plot = plt.subplots(figsize=(1.1 * columns + 2.6, 0.7 * rows + 1.8))
    image = plot.imshow(np.ma.masked_invalid(grid), cmap="viridis", aspect="auto", origin="lower")
    plot.set_facecolor("#d0d0d0")
    for i in range(rows):
        for j in range(columns):
            value = grid[i, j]
            text = f"{value:.3g}" if np.isfinite(value) else statuses[i * columns + j]
            status = statuses[i * columns + j]
            if np.isfinite(value) and status != "completed":
                text += f"\n{status}"
            bright = bool(np.isfinite(value)) and bool(np.asarray(image.norm(value)) > 0.6)
            plot.text(
                j,
                i,
                text,
                ha="center",
                va="center",
                fontsize=7,
                color="black" if bright else "white",
                parse_math=False,
            )
    plot.set_xticks(
        range(columns),
        [f"{v:.3g}" if second.numeric else _label(v) for v in second.values],
        parse_math=False,
    )
    plot.set_yticks(
        range(rows),
        [f"{v:.3g}" if first.numeric else _label(v) for v in first.values],
        parse_math=False,
    )
    plot.set_xlabel(second.key, parse_math=False)
    plot.set_ylabel(first.key, parse_math=False)
    plot.set_title(f"{spec.name}: {metric}", parse_math=False)
    bar = figure.colorbar(image, ax=plot)
    bar.set_label(metric, parse_math=False)
    figure.tight_layout()
    return _png(figure)


def figure_files(spec: SweepSpec, table: pa.Table) -> dict[str, bytes]:
    """The sweep's figures as PNG bytes by file name (drawn, not written).

    One ``METRIC_vs_KEY.png`` per axis, and ``METRIC_heatmap.png`` for a grid of two axes.
    A metric the table lacks or that is not numeric is logged and drawn nowhere. Sweeps
    that end at once in threads of one process (the demo's) draw one after the other:
    pyplot's state is global.
    """
    with _DRAWING:
        return _figure_files(spec, table)


def _figure_files(spec: SweepSpec, table: pa.Table) -> dict[str, bytes]:
    metric = spec.metric
    if metric not in table.column_names:
        _LOG.warning("no figure: the table has no column %r (no variant measured it)", metric)
        return {}
    if _numbers(table.column(metric).to_pylist()) is None:
        _LOG.warning("no figure: metric %r is not numeric", metric)
        return {}
    files = {
        f"{slug(metric)}_vs_{slug(axis.key)}.png": axis_figure(spec, table, axis, metric)
        for axis in spec.axes
    }
    if spec.combine == "grid" and len(spec.axes) == 2:
        files[f"{slug(metric)}_heatmap.png"] = heatmap_figure(spec, table, metric)
    return files


def write_figures(folder: Path, spec: SweepSpec, table: pa.Table) -> list[Path]:
    """Write :func:`figure_files` into a folder of the caller's; return their paths.

    A sweep's own folder gets its figures from :func:`~toolkit.studies.engine.run_sweep`,
    in the same commit as its table; this is for figures of a table read back elsewhere.
    """
    return [
        write_bytes_atomic(Path(folder) / name, data)
        for name, data in figure_files(spec, table).items()
    ]
