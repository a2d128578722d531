"""``view``: any planar URDF, at a configuration, among obstacles, as a static HTML page."""

from __future__ import annotations

import argparse
from pathlib import Path

from toolkit.cli.arguments import joint_values, load_model


def add_parser(commands: argparse._SubParsersAction) -> None:
    """Register the command."""
    parser = commands.add_parser("view", help="write a self-contained meshcat HTML of a URDF")
    parser.add_argument("urdf", help="URDF file (or a preset name)")
    parser.add_argument("--tip", help="end-effector link (default: the unique leaf)")
    parser.add_argument("--package-dir", action="append", default=[], help="package:// folder")
    parser.add_argument("--q", help="joint positions a,b,... (default zero)")
    parser.add_argument("--deg", action="store_true", help="angles in degrees")
    parser.add_argument(
        "--obstacle",
        action="append",
        default=[],
        help="rect:cx,cy,L,H[,angle] | circle:cx,cy,r | polygon:x1,y1,...; repeatable",
    )
    parser.add_argument("--out", type=Path, required=True, help="the .html file to write")
    parser.add_argument(
        "--force", action="store_true", help="replace a page this command wrote earlier"
    )
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Load, build the scene, write the page whole or not at all, only where we may."""
    from toolkit.obstacles import parse_obstacles
    from toolkit.outputs import OutputFile
    from toolkit.text import escape
    from toolkit.viewer.export import export_view

    model = load_model(args.urdf, args.tip, args.package_dir)
    q = joint_values(args.q, "--q", model, args.deg)
    obstacles = parse_obstacles(args.obstacle, args.deg)
    with OutputFile(args.out, args.force) as output:
        export_view(model, output.staging, q, obstacles)
        path = output.commit()
    print(escape(f"wrote {path} ({path.stat().st_size / 1e6:.2f} MB)"))
    return 0
