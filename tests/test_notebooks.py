"""The notebooks run headless, top to bottom; a failing cell fails the test.

Their exports (HTML views, runs) go to a temporary folder, not ``out/notebooks``.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = ROOT / "notebooks"
sys.path.insert(0, str(NOTEBOOKS))

from run_notebooks import execute  # noqa: E402


def _listing(folder: Path) -> dict[str, int]:
    """Files under ``folder`` with their sizes (empty when there is no such folder)."""
    if not folder.is_dir():
        return {}
    return {str(p.relative_to(folder)): p.stat().st_size for p in folder.rglob("*") if p.is_file()}


@pytest.mark.parametrize("path", sorted(NOTEBOOKS.glob("*.ipynb")), ids=lambda p: p.stem)
def test_notebook_runs(path: Path, tmp_path: Path) -> None:
    before = _listing(ROOT / "out" / "notebooks")
    notebook = execute(path, out=tmp_path)
    errors = [
        o
        for c in notebook.cells
        if c.cell_type == "code"
        for o in c.get("outputs", [])
        if o.get("output_type") == "error"
    ]
    assert not errors
    assert any(c.get("outputs") for c in notebook.cells if c.cell_type == "code")
    if "OUT /" in path.read_text(encoding="utf-8"):  # a notebook that exports a page
        assert any(tmp_path.iterdir())  # wrote it here
    assert _listing(ROOT / "out" / "notebooks") == before  # and nothing into the checkout


def test_four_studies_are_shipped_without_outputs() -> None:
    import nbformat

    paths = sorted(NOTEBOOKS.glob("*.ipynb"))
    assert [p.stem[:2] for p in paths] == ["01", "02", "03", "04"]
    for path in paths:
        notebook = nbformat.read(path, as_version=4)
        assert all(not c.get("outputs") for c in notebook.cells if c.cell_type == "code")
