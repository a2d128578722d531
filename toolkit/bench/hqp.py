"""Timing of one hierarchical-QP control step, and of pink's ``solve_ik`` beside it.

The case: the 7-link arm (Table 3.4) at its reference configuration with random joint
velocities, three rectangles placed 2–4 cm from links 2, 4 and 6 (so their clearance rows
are in the QP and some bind), the tip asked to move towards them. One step is
:meth:`~toolkit.simulation.hqp_controller.HierarchicalController.evaluate`: the state
update (forward kinematics, coal distances), the constraint rows, the tasks and the
lexicographic solve. Velocity level: clearance (γ = 20) and joint bounds, then the tip;
acceleration level: the second-order barriers, then the tip, then the damped free dynamics.

pink's comparable jobs (``--peers``, needs ``pip install pin-pink``): ``Configuration`` update
and ``solve_ik`` with a tip ``FrameTask`` (position only) and a ``PostureTask`` weighted in
one QP, pink's joint-position limit, the same quadprog backend; once without obstacles and
once with the same three as pink's ``SelfCollisionBarrier`` on the same 21 coal pairs (pink
has no acceleration level, so the acceleration row has no pink counterpart).

Run ``python -m toolkit bench --hqp [--repeat N] [--peers] [--json]`` (or
``python -m toolkit.bench.hqp``); nothing here is timed in the tests. Each median is of the
CPU time of the calling thread (:func:`~toolkit.bench.timing.median_call_us`).
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import asdict, dataclass

import numpy as np

from toolkit.bench.hqp_stacks import bench_stacks
from toolkit.bench.timing import median_call_us
from toolkit.collision.scene import CollisionScene
from toolkit.description.presets import PRESETS
from toolkit.description.urdf_writer import arm_urdf_string
from toolkit.errors import InputError
from toolkit.kinematics.configuration import Configuration
from toolkit.model.loader import load
from toolkit.model.planar_model import PlanarModel
from toolkit.obstacles.shapes import Obstacle, rectangle
from toolkit.potentials import Dissipation, PosturePotential
from toolkit.simulation.hqp_controller import HierarchicalController
from toolkit.tasks import ClearanceConstraint, JointBounds, PotentialTask, TipPositionTask
from toolkit.trajectories.straight_line import straight_line

#: Integration step the joint bounds are consistent with [time unit].
_DT = 5e-4


@dataclass(frozen=True)
class BenchRow:
    """One timed case: the median over ``repeat`` calls [µs], and what the QPs held."""

    case: str
    level: str
    median_us: float
    rows: int
    qp_solves: float

    def as_dict(self) -> dict[str, object]:
        """JSON-ready."""
        return asdict(self)


def _obstacles(model: PlanarModel, q: np.ndarray) -> tuple[Obstacle, ...]:
    """0.1 m squares 2, 3 and 4 cm off the midpoints of links 2, 4 and 6 (to their left)."""
    state = Configuration(model, q)
    joints = state.joint_positions
    boxes = []
    for index, (link, gap) in enumerate(((1, 0.02), (3, 0.03), (5, 0.04))):
        a, b = joints[link], joints[link + 1]
        direction = (b - a) / np.linalg.norm(b - a)
        left = np.array([-direction[1], direction[0]])
        center = 0.5 * (a + b) + left * (0.02 + gap + 0.05)
        angle = float(np.arctan2(direction[1], direction[0]))
        boxes.append(rectangle(center, (0.1, 0.1), angle, f"O{index + 1}"))
    return tuple(boxes)


def _controller(level: str, obstacles: bool = True) -> tuple[HierarchicalController, np.ndarray]:
    """The benchmark's controller, with three obstacles or with pink's job.

    Without ``obstacles``: joint bounds, the tip, then a posture (velocity level: −k ∂P/∂θ of
    ½ k ‖q − q₀‖², k = 10⁻³ as pink's posture cost).
    """
    model = load(arm_urdf_string(PRESETS["arm7"]))
    q0 = PRESETS["arm7"].q0_array
    scene = CollisionScene(model, _obstacles(model, q0) if obstacles else ())
    tip = Configuration(model, q0).tip_position
    line = straight_line(tip, tip + np.array([0.0, 0.3]), 1.0, "linear")
    tasks: list = [TipPositionTask(line, gain=100.0, c1=200.0, c2=10000.0)]
    if level == "acceleration":
        tasks.append(PotentialTask([], [Dissipation(2.0)], name="posture"))
    elif not obstacles:
        tasks.append(PotentialTask([PosturePotential(q0, 1e-3)], name="posture"))
    constraints: list = [JointBounds(-np.full(7, 2 * np.pi), np.full(7, 2 * np.pi), _DT)]
    if obstacles:
        constraints.insert(0, ClearanceConstraint(0.01, 20.0, 200.0, 10000.0, 0.3))
    return HierarchicalController(model, tasks, constraints, level, scene=scene), q0  # type: ignore[arg-type]


def bench_hqp(repeat: int = 300, seed: int = 0) -> list[BenchRow]:
    """Median time of one HQP step [µs].

    Velocity and acceleration level with three obstacles, and pink's job (joint bounds, tip,
    posture; no obstacle) at velocity level.
    """
    if repeat < 10:
        raise InputError(f"repeat must be at least 10, got {repeat}")
    rng = np.random.default_rng(seed)
    rows = []
    cases = (
        ("velocity", True, "hqp, arm7, 3 obstacles"),
        ("acceleration", True, "hqp, arm7, 3 obstacles"),
        ("velocity", False, "hqp, arm7, pink's job"),
    )
    for level, obstacles, case in cases:
        controller, q0 = _controller(level, obstacles)
        states = [(q0 + 0.01 * rng.normal(size=7), rng.normal(size=7)) for _ in range(16)]
        solves: list[int] = []

        def step(
            i: int,
            controller: HierarchicalController = controller,
            states: list[tuple[np.ndarray, np.ndarray]] = states,
            solves: list[int] = solves,
        ) -> object:
            q, qd = states[i % len(states)]
            x = controller.evaluate(0.1, q, qd if controller.level == "acceleration" else None)
            solution = controller.last_hqp
            if solution is not None:
                solves.append(solution.qp_solves)
            return x

        median = median_call_us(step, repeat)
        n_rows = sum(len(c.velocity_rows(controller.state, 0.0)[1]) for c in controller.constraints)
        rows.append(BenchRow(case, level, median, n_rows, float(np.mean(solves))))
    return rows


def bench_pink(repeat: int = 300, seed: int = 0) -> list[BenchRow]:
    """Median time of pink's configuration update and ``solve_ik`` on the 7-link arm [µs].

    Two jobs: the tip and a posture (pink's job, no obstacle), and the same with the three
    obstacles of :func:`bench_hqp` as pink's ``SelfCollisionBarrier`` on the same 21
    link–obstacle pairs of the same coal geometry (ḣ ≥ −γ h with h = d − d_min, γ = 20,
    d_min = 0.01 m: the clearance rows of the HQP's velocity level). pink's configuration
    update then also computes the distances, as our state update does.

    Raises:
        InputError: pink is not installed.
    """
    try:
        import pink
        from pink.barriers import SelfCollisionBarrier
        from pink.tasks import FrameTask, PostureTask
    except ImportError:
        raise InputError("pink is not installed (pip install pin-pink)") from None

    model = load(arm_urdf_string(PRESETS["arm7"]))
    q0 = PRESETS["arm7"].q0_array
    rng = np.random.default_rng(seed)
    states = [q0 + 0.01 * rng.normal(size=7) for _ in range(16)]
    scene = CollisionScene(model, _obstacles(model, q0))
    rows = []
    for case, obstacles in (("pink solve_ik, arm7", False), ("pink solve_ik, 3 obstacles", True)):
        if obstacles:
            configuration = pink.Configuration(
                model.model,
                model.model.createData(),
                q0,
                collision_model=scene.geometry_model,
                collision_data=scene.make_geometry_data(),
            )
            pairs = len(scene.geometry_model.collisionPairs)
            barriers = [SelfCollisionBarrier(pairs, gain=20.0, d_min=0.01)]
        else:
            configuration = pink.Configuration(model.model, model.model.createData(), q0)
            barriers, pairs = [], 0
        tip = FrameTask("tip", position_cost=1.0, orientation_cost=0.0)
        target = configuration.get_transform_frame_to_world("tip").copy()
        target.translation = target.translation + np.array([0.0, 0.3, 0.0])
        tip.set_target(target)
        posture = PostureTask(cost=1e-3)
        posture.set_target(q0)

        def step(
            i: int,
            configuration: pink.Configuration = configuration,
            tasks: tuple = (tip, posture),
            barriers: list = barriers,
        ) -> object:
            configuration.update(states[i % len(states)])
            return pink.solve_ik(
                configuration, list(tasks), _DT, solver="quadprog", barriers=barriers
            )

        rows.append(BenchRow(case, "velocity", median_call_us(step, repeat), pairs, 1.0))
    return rows


def main(argv: list[str] | None = None) -> int:
    """Print the table (or JSON)."""
    parser = argparse.ArgumentParser(prog="python -m toolkit.bench.hqp")
    parser.add_argument("--repeat", type=int, default=300, help="calls per case")
    parser.add_argument(
        "--peers",
        action="store_true",
        help="also time pink's solve_ik, and DAQP's hierarchical mode on random stacks",
    )
    parser.add_argument("--json", action="store_true", help="print JSON")
    args = parser.parse_args(argv)
    return print_bench(args.repeat, args.peers, args.json)


def print_bench(repeat: int, peers: bool, as_json: bool) -> int:
    """Time :func:`bench_hqp` and print the table (with ``peers``, more tables).

    With ``peers`` also :func:`bench_pink` and DAQP's hierarchical mode on the seeded random
    stacks (:func:`~toolkit.bench.hqp_stacks.bench_stacks`).

    ``python -m toolkit bench --hqp`` and ``python -m toolkit.bench.hqp`` call this.
    """
    rows = bench_hqp(repeat)
    stacks = []
    if peers:
        stacks = bench_stacks(300, 3 * repeat)
        try:
            rows += bench_pink(repeat)
        except InputError as error:  # pink missing: the DAQP rows still stand
            print(f"pink rows left out: {error}", file=sys.stderr)
    if as_json:
        table: dict[str, object] = {"steps": [r.as_dict() for r in rows]}
        if peers:
            table["random_stacks"] = [r.as_dict() for r in stacks]
        print(json.dumps(table if peers else table["steps"], indent=2))
        return 0
    print(f"{'case':<26}{'level':<14}{'median [µs]':>12}{'rows':>6}{'QPs':>6}")
    for r in rows:
        print(f"{r.case:<26}{r.level:<14}{r.median_us:>12.1f}{r.rows:>6}{r.qp_solves:>6.2f}")
    if stacks:
        print()
        print("300 seeded random 7-DOF stacks (bounds + 6 rows, 2-row tip, 7-row posture);")
        print("slacks against DAQP's, lexicographically (better / equal / worse):")
        print(
            f"{'solver':<26}{'median [µs]':>12}{'better':>8}{'equal':>7}{'worse':>7}{'proven':>8}"
        )
        for s in stacks:
            print(
                f"{s.case:<26}{s.median_us:>12.1f}{s.better:>8}{s.equal:>7}{s.worse:>7}"
                f"{s.proven:>8}"
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
