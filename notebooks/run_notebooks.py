"""Execute the notebooks headless (a failing cell fails), optionally writing HTML copies.

python notebooks/run_notebooks.py [--html DIR] notebooks/*.ipynb
"""

from __future__ import annotations

import argparse
import os
import resource
import sys
import time
from pathlib import Path

import nbformat
from nbclient import NotebookClient

#: Where a notebook writes its exports (HTML views, runs); default ``../out/notebooks``.
OUT_VARIABLE = "PLANAR_TOOLKIT_NOTEBOOK_OUT"


def execute(path: Path, timeout: int = 600, out: Path | None = None) -> nbformat.NotebookNode:
    """Run every cell of ``path`` in a fresh kernel, in the notebook's folder.

    With ``out``, the notebook writes its exports there instead of ``out/notebooks``.
    """
    notebook = nbformat.read(path, as_version=4)
    client = NotebookClient(
        notebook,
        timeout=timeout,
        kernel_name="python3",
        resources={"metadata": {"path": str(path.parent)}},
    )
    env = dict(os.environ)
    if out is not None:
        env[OUT_VARIABLE] = str(Path(out).resolve())
    client.execute(env=env)
    return notebook


def _kernel_cpu() -> float:
    """CPU time [s] of the finished child processes (each notebook's kernel, once it exits)."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def main(argv: list[str] | None = None) -> int:
    """Execute the notebooks given; with --html, write DIR/<name>.html for each."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("notebooks", nargs="+", type=Path)
    parser.add_argument("--html", type=Path, help="folder for HTML copies")
    args = parser.parse_args(argv)
    for path in args.notebooks:
        start, cpu = time.perf_counter(), _kernel_cpu()
        notebook = execute(path)
        if args.html is not None:
            from nbconvert import HTMLExporter

            args.html.mkdir(parents=True, exist_ok=True)
            body, _ = HTMLExporter().from_notebook_node(notebook)
            target = args.html / f"{path.stem}.html"
            temporary = target.with_suffix(".html.tmp")
            temporary.write_text(body, encoding="utf-8")
            temporary.replace(target)
        print(
            f"{path.name}: ok in {time.perf_counter() - start:.1f} s "
            f"(kernel CPU {_kernel_cpu() - cpu:.1f} s)",
            flush=True,
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
