"""Helpers for the output-safety tests: a tiny scenario, tree snapshots, run completeness."""

from __future__ import annotations

import hashlib
import json
import os
import stat
from pathlib import Path

from toolkit.outputs import MARKER, STAGING_PREFIX

ROOT = Path(__file__).resolve().parents[1]

#: A scenario of 10 RK4 steps (3-link arm, one circle, clearance potential).
TINY = """
name = "tiny"
[arm]
preset = "arm3"
q0_deg = [50, 20, -110]
[trajectory]
start = [1.69, 1.4]
end = [1.69, 1.0]
duration = 0.2
[[obstacles]]
shape = "circle"
center = [0.0, 1.5]
radius = 0.1
[control]
secondary = ["obstacles", "joint_limits"]
potential = "clearance"
[sim]
dt = 0.02
samples = 10
"""


def tiny(folder: Path, name: str = "tiny", dt: float = 0.02, file: str = "tiny.toml") -> Path:
    """Write the tiny scenario (with another name or dt) into ``folder``."""
    text = TINY.replace('name = "tiny"', f"name = {json.dumps(name)}").replace(
        "dt = 0.02", f"dt = {dt!r}"
    )
    path = folder / file
    path.write_text(text, encoding="utf-8")
    return path


def snapshot(root: Path) -> dict[str, tuple[str, bytes | str, int]]:
    """Every entry under ``root``: kind, content (bytes, or a link's target) and mode."""
    found: dict[str, tuple[str, bytes | str, int]] = {}
    for folder, dirs, files in os.walk(root):
        for name in dirs + files:
            path = Path(folder) / name
            info = path.lstat()
            key = path.relative_to(root).as_posix()
            if stat.S_ISLNK(info.st_mode):
                found[key] = ("link", os.readlink(path), 0)
            elif stat.S_ISDIR(info.st_mode):
                found[key] = ("dir", b"", stat.S_IMODE(info.st_mode))
            else:
                found[key] = ("file", path.read_bytes(), stat.S_IMODE(info.st_mode))
    return found


def run_files(folder: Path) -> dict[str, str] | None:
    """The files a complete run in ``folder`` lists (name → sha256), or None when none.

    Raises AssertionError when the folder holds a partial run: a marker whose files are
    missing or differ, or a staging folder left behind.
    """
    leftovers = [e for e in os.listdir(folder) if e.startswith(STAGING_PREFIX)]
    assert not leftovers, f"staging left in {folder}: {leftovers}"
    marker = folder / MARKER
    if not marker.exists():
        return None
    files = {
        name: entry["sha256"] for name, entry in json.loads(marker.read_text())["files"].items()
    }
    for name, digest in files.items():
        assert hashlib.sha256((folder / name).read_bytes()).hexdigest() == digest, name
    return files
