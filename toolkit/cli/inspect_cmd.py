"""``inspect``: what the toolkit reads from a URDF, and its dynamics at one state."""

from __future__ import annotations

import argparse
import json
from collections.abc import Sequence
from typing import TYPE_CHECKING

from toolkit.cli.arguments import finite_or_none, joint_values, load_model, number_list

if TYPE_CHECKING:
    import numpy as np

    from toolkit.model.planar_model import PlanarModel
    from toolkit.obstacles import Obstacle


def add_parser(commands: argparse._SubParsersAction) -> None:
    """Register the command."""
    parser = commands.add_parser(
        "inspect", help="joints, plane, masses, and M, c, J, w of a planar URDF at q"
    )
    parser.add_argument("urdf", help="URDF file (or a preset name: arm3, arm3s, arm4, arm6, arm7)")
    parser.add_argument("--tip", help="end-effector link (default: the unique leaf)")
    parser.add_argument(
        "--package-dir", action="append", default=[], help="folder for package:// URIs"
    )
    parser.add_argument("--q", help="joint positions a,b,... (default zero)")
    parser.add_argument("--qd", help="joint velocities a,b,... (default zero)")
    parser.add_argument(
        "--obstacle",
        action="append",
        default=[],
        help="rect:cx,cy,L,H[,angle] | circle:cx,cy,r | polygon:x1,y1,...; repeatable",
    )
    parser.add_argument(
        "--gravity-world",
        metavar="GX,GY,GZ",
        help="gravity in world coordinates [m/s²], e.g. 0,0,-9.81 (default: none)",
    )
    parser.add_argument("--deg", action="store_true", help="angles in degrees (in and out)")
    parser.add_argument("--json", action="store_true", help="print JSON")
    parser.set_defaults(run=run)


def _angle_scale(model: PlanarModel, degrees: bool) -> np.ndarray:
    """Per-joint factor from SI to output units (degrees for revolute joints with --deg)."""
    import numpy as np

    revolute = np.array([kind == "revolute" for kind in model.chain.joint_types])
    return np.where(revolute & degrees, 180.0 / np.pi, 1.0)


def report(
    model: PlanarModel,
    q: np.ndarray,
    qd: np.ndarray,
    degrees: bool,
    obstacles: Sequence[Obstacle] = (),
) -> dict:
    """The JSON-ready description of ``model`` at (q, q̇), with distances to ``obstacles``."""
    from toolkit.collision.scene import CollisionScene
    from toolkit.kinematics.configuration import Configuration

    scene = CollisionScene(model, obstacles) if obstacles else None
    state = Configuration(model, q, qd, scene=scene)
    scale = _angle_scale(model, degrees)
    joints = []
    for i, name in enumerate(model.joint_names):
        joints.append(
            {
                "name": name,
                "type": model.chain.joint_types[i],
                "link": model.link_names[i],
                "length": float(model.link_lengths[i]),
                "mass": float(model.masses[i]),
                "lower": finite_or_none(model.lower[i] * scale[i]),
                "upper": finite_or_none(model.upper[i] * scale[i]),
            }
        )
    data = {
        "name": model.name,
        "source": model.source,
        "dof": model.dof,
        "joints": joints,
        "angle_unit": "deg" if degrees else "rad",
        "plane_normal": model.plane.normal.tolist(),
        "plane_basis": model.plane.basis.T.tolist(),
        "tip": model.tip_link,
        "q": (q * scale).tolist(),
        "qd": (qd * scale).tolist(),
        "tip_position": state.tip_position.tolist(),
        "mass_matrix": state.mass_matrix.tolist(),
        "nonlinear_effects": state.nonlinear_effects.tolist(),
        "gravity": model.gravity.tolist(),
        "gravity_torques": state.gravity_torques.tolist(),
        "jacobian": state.tip_jacobian.tolist(),
        "manipulability": state.manipulability,
        "geometry": {
            "collision": model.collision_model is not None,
            "visual": model.visual_model is not None,
        },
    }
    if scene is not None:
        data["distances"] = state.distances.report()
        data["collides"] = state.distances.collides
    return data


def _clean(values: object) -> list:
    """Rounded to 6 decimals for printing, without ``-0.0``."""
    import numpy as np

    return (np.round(np.asarray(values, dtype=float), 6) + 0.0).tolist()


def _matrix(rows: list[list[float]], indent: str = "    ") -> str:
    return "\n".join(indent + " ".join(f"{v:12.6f}" for v in _clean(row)) for row in rows)


def format_report(data: dict) -> str:
    """The human-readable form of :func:`report`."""
    unit = data["angle_unit"]
    e1, e2 = data["plane_basis"]
    lines = [
        f"robot      {data['name']}  ({data['source']})",
        f"dof        {data['dof']}",
        f"tip        {data['tip']}",
        f"plane      normal {_clean(data['plane_normal'])}, e1 {_clean(e1)}, e2 {_clean(e2)}",
        "joints     name            type       link            length [m]  mass [kg]"
        f"  limits [{unit}]",
    ]
    for joint in data["joints"]:
        low = "-inf" if joint["lower"] is None else f"{joint['lower'] + 0.0:.4g}"
        high = "inf" if joint["upper"] is None else f"{joint['upper'] + 0.0:.4g}"
        lines.append(
            f"           {joint['name']:<15} {joint['type']:<10} {joint['link']:<15} "
            f"{joint['length']:>10.4f} {joint['mass']:>10.4f}  [{low}, {high}]"
        )
    lines += [
        f"q  [{unit}]    {_clean(data['q'])}",
        f"qd [{unit}/s]  {_clean(data['qd'])}",
        f"tip position [m]  {_clean(data['tip_position'])}",
        "mass matrix M [kg m²]",
        _matrix(data["mass_matrix"]),
        "nonlinear effects c [N m]",
        _matrix([data["nonlinear_effects"]]),
        f"gravity in the plane (e1, e2) [m/s²]  {_clean(data['gravity'])}",
        "gravity torques g [N m]",
        _matrix([data["gravity_torques"]]),
        "tip Jacobian (2×n) [m/rad]",
        _matrix(data["jacobian"]),
        f"manipulability w = sqrt(det(J Jᵀ)) = {data['manipulability']:.6g} m²",
    ]
    if "distances" in data:
        lines.append("signed distances (true geometry, whole links) [m]")
        for pair in data["distances"]:
            mark = "  COLLIDES" if pair["collides"] else ""
            lines.append(
                f"    {pair['link']:<15} {pair['obstacle']:<10} {pair['distance']:>10.6f}{mark}"
            )
        lines.append(f"collides   {'yes' if data['collides'] else 'no'}")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    """Load, evaluate at the given state, print."""
    from toolkit.obstacles import parse_obstacles

    gravity = (
        None
        if args.gravity_world is None
        else number_list(args.gravity_world, "--gravity-world", 3, each="x, y, z")
    )
    model = load_model(args.urdf, args.tip, args.package_dir, gravity)
    q = joint_values(args.q, "--q", model, args.deg)
    qd = joint_values(args.qd, "--qd", model, args.deg)
    obstacles = parse_obstacles(args.obstacle, args.deg)
    data = report(model, q, qd, args.deg, obstacles)
    print(json.dumps(data, indent=2) if args.json else format_report(data))
    return 0
