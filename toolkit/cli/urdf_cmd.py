"""``urdf``: write (or check) the URDF of every preset."""

from __future__ import annotations

import argparse
from pathlib import Path

from toolkit.errors import ToolkitError


class StaleUrdfError(ToolkitError):
    """A committed URDF differs from what its preset generates, or is missing."""


def add_parser(commands: argparse._SubParsersAction) -> None:
    """Register the command."""
    parser = commands.add_parser("urdf", help="generate the URDF of every thesis preset")
    parser.add_argument("--out", type=Path, default=Path("urdf"), help="folder (default: urdf)")
    parser.add_argument(
        "--check", action="store_true", help="write nothing; fail if a file is stale"
    )
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Write ``<out>/<preset>.urdf`` for every preset, or check them with ``--check``."""
    from toolkit.description.presets import PRESETS
    from toolkit.description.urdf_writer import arm_urdf_string
    from toolkit.io_utils import write_text_atomic

    stale: list[str] = []
    missing: list[str] = []
    for name in sorted(PRESETS):
        path = args.out / f"{name}.urdf"
        text = arm_urdf_string(PRESETS[name])
        if args.check:
            if not path.is_file():
                missing.append(path.name)
            elif path.read_text(encoding="utf-8") != text:
                stale.append(str(path))
            continue
        write_text_atomic(path, text)
        print(f"wrote {path}")
    if missing or stale:
        problems = []
        if missing:
            problems.append(f"missing from {args.out}: {', '.join(missing)}")
        if stale:
            problems.append(f"stale (differ from their presets): {', '.join(stale)}")
        raise StaleUrdfError(
            f"URDF files {'; '.join(problems)} (`urdf --out {args.out}` writes them)"
        )
    if args.check:
        print(f"{len(PRESETS)} URDF files up to date in {args.out}")
    return 0
