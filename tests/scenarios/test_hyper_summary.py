"""The summary of the hyper-redundant sweeps: success, largest n solved, the table and figure."""

from __future__ import annotations

from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from toolkit.errors import InputError
from toolkit.studies.hyper_summary import main, markdown, step_cost, success, write_summary


def _row(n: int, width: float, status: str = "completed", error: float = 1e-6) -> dict:
    return {
        "world.n": n,
        "world.width_scale": width,
        "status": status,
        "collided": False,
        "max_tracking_error": error,
        "min_clearance": 0.01,
        "steps": 20,
        "wall_time_s": 0.002 * n,
    }


def test_success_needs_completion_no_contact_and_the_tip_on_its_path() -> None:
    assert success(_row(10, 1.0))
    assert not success(_row(10, 1.0, "barrier_crossed"))
    assert not success(_row(10, 1.0, error=2e-3))
    assert not success(_row(10, 1.0) | {"collided": True})
    assert step_cost(_row(10, 1.0)) == pytest.approx(0.001)
    assert step_cost(_row(10, 1.0) | {"steps": 0}) is None


def test_largest_n_solved_is_read_at_ompls_width() -> None:
    rows = {
        "horn": [_row(10, 1.0), _row(50, 1.0), _row(100, 1.0, "barrier_crossed"), _row(100, 1.5)],
        "corridor": [_row(10, 1.0, "blow_up")],
    }
    text = markdown(rows)
    assert "| horn | 50 |" in text and "| corridor | none |" in text
    assert text.count("\n| horn |") == 1 + 4


def test_the_command_writes_the_table_and_the_figure(tmp_path: Path) -> None:
    (tmp_path / "hyper_pipe").mkdir()
    table = pa.Table.from_pylist([_row(10, 1.0), _row(20, 1.0), _row(20, 0.5, "invalid")])
    pq.write_table(table, tmp_path / "hyper_pipe" / "results.parquet")
    assert main([str(tmp_path)]) == 0
    assert "| pipe | 20 |" in (tmp_path / "hyper_summary.md").read_text()
    assert (tmp_path / "hyper_cost_per_step.png").read_bytes()[:4] == b"\x89PNG"
    with pytest.raises(InputError, match="no hyper"):
        write_summary(tmp_path / "hyper_pipe")
