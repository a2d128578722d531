r"""The cost of one controller evaluation beside the Pinocchio and coal calls it makes.

A row is an arm (a preset, or a planar arm of n equal links), a level and an obstacle
potential, always with the tip task (5.6 / CLIK) first and the potential task second
(with the joint-limit potential, and the dissipation at acceleration level), solved by the
exact priority solver, with three obstacles placed relative to the arm's reach R:

- ``clearance``: the clearance potential with d₀ = 0.2 R, on states that each have a link
  inside d₀ of an obstacle (the gradient is exercised);
- ``thesis``: the thesis's P_o of (5.12) at the link midpoints;
- ``manipulability``: p = −w of (5.16).

The kernel is the sequence of Pinocchio and coal calls an evaluation needs, made from
Python directly on fresh data: forward kinematics with q̇, joint Jacobians, frame
placements; at acceleration level also the tip's classical acceleration and ABA (the
potential task's free acceleration, 5.9); with the clearance potential also the geometry
placements and all distances (with the scene's distance requests: signed, GJK to 1e-12).
(The fused step forms the tip Jacobian from the joint Jacobians, so Pinocchio's frame
Jacobian is not counted; the rows measured before the step was compiled counted it, and CRBA
and RNEA in place of ABA.) The evaluation of every row is the fused step
(:mod:`toolkit.compiled.fused`), which makes these calls in C++ (and computes only the
distances of pairs that can act), so it can take less than its kernel. Each row times three
calls interleaved, on the same states: the evaluation, the same evaluation by the Python
implementation (:func:`toolkit.compiled.reference_path`) and the kernel; medians are
reported, and their ratios are what a busy machine leaves comparable.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from toolkit import compiled
from toolkit.bench.timing import interleaved, median_us
from toolkit.collision.scene import CollisionScene
from toolkit.description.arm_spec import planar_arm
from toolkit.description.presets import PRESETS, preset
from toolkit.description.urdf_writer import arm_urdf_string
from toolkit.errors import InputError, ToolkitError
from toolkit.model.loader import load
from toolkit.model.planar_model import PlanarModel
from toolkit.obstacles.shapes import Obstacle, circle, rectangle
from toolkit.potentials import (
    ClearancePotential,
    Dissipation,
    JointLimitPotential,
    ManipulabilityPotential,
    Potential,
    ThesisObstaclePotential,
    symmetric_limits,
)
from toolkit.simulation.controller import Level, TaskPriorityController
from toolkit.simulation.threads import single_threaded_blas
from toolkit.tasks import PotentialTask, Task, TipPositionTask
from toolkit.trajectories.straight_line import straight_line

#: The thesis's arms with dynamics and the planar arms of the scaling rows.
PRESET_ARMS = ("arm3", "arm3s", "arm4", "arm6", "arm7")
PLANAR_SIZES = (15, 30, 60, 100)
DEFAULT_ARMS = (*PRESET_ARMS, *(f"planar{n}" for n in PLANAR_SIZES))
LEVELS: tuple[Level, ...] = ("acceleration", "velocity")
POTENTIALS = ("clearance", "thesis", "manipulability")
#: Influence distance of the clearance potential, as a fraction of the reach.
INFLUENCE = 0.2
#: Number of distinct states a row cycles through.
STATES = 32
#: Time at which the controller is evaluated [s].
TIME = 0.3


@dataclass(frozen=True)
class BenchRecord:
    """One benchmark row (times in microseconds)."""

    arm: str
    dof: int
    level: str
    potential: str
    obstacles: int
    eval_us: float
    kernel_us: float
    reference_us: float

    @property
    def ratio(self) -> float:
        """Eval / kernel (the fused step)."""
        return self.eval_us / self.kernel_us

    @property
    def reference_ratio(self) -> float:
        """Eval / kernel of the Python implementation."""
        return self.reference_us / self.kernel_us

    @property
    def speedup(self) -> float:
        """Reference / compiled evaluation time."""
        return self.reference_us / self.eval_us

    def as_dict(self) -> dict[str, object]:
        """JSON record: ``arm``, ``dof``, ``level``, ``potential``, ``obstacles``, times, ratios."""
        return {
            "arm": self.arm,
            "dof": self.dof,
            "level": self.level,
            "potential": self.potential,
            "obstacles": self.obstacles,
            "eval_us": round(self.eval_us, 2),
            "kernel_us": round(self.kernel_us, 2),
            "ratio": round(self.ratio, 2),
            "reference_us": round(self.reference_us, 2),
            "reference_ratio": round(self.reference_ratio, 2),
            "speedup": round(self.speedup, 2),
        }


def arm_model(arm: str) -> PlanarModel:
    """A preset by name, or ``planar<n>``: n links of 2/n m and 10/n kg, limits ±170°.

    Raises:
        InputError: An unknown name.
    """
    if arm in PRESETS:
        return load(arm_urdf_string(preset(arm)))
    if arm.startswith("planar") and arm[6:].isdigit() and int(arm[6:]) >= 1:
        n = int(arm[6:])
        spec = planar_arm(arm, [2.0 / n] * n, [10.0 / n] * n, math.radians(170.0))
        return load(arm_urdf_string(spec))
    raise InputError(
        f"unknown benchmark arm '{arm}'; valid: {', '.join(sorted(PRESETS))} or planar<n>"
    )


def reach(model: PlanarModel) -> float:
    """R, the sum of the link lengths [m]."""
    return float(np.sum(model.link_lengths))


def obstacles_for(model: PlanarModel) -> tuple[Obstacle, ...]:
    """Two rotated rectangles and a circle, placed relative to the reach R."""
    R = reach(model)
    return (
        rectangle((0.5 * R, 0.35 * R), (0.15 * R, 0.1 * R), 0.3, name="A"),
        rectangle((-0.3 * R, 0.55 * R), (0.1 * R, 0.2 * R), -0.5, name="B"),
        circle((0.2 * R, -0.5 * R), 0.08 * R, name="C"),
    )


def build_controller(
    model: PlanarModel, level: Level, potential: str, obstacles: Sequence[Obstacle] | None = None
) -> TaskPriorityController:
    """The benchmark's controller for one row (see the module docstring)."""
    obstacles = obstacles_for(model) if obstacles is None else tuple(obstacles)
    scene = CollisionScene(model, obstacles)
    R = reach(model)
    line = straight_line((0.45 * R, 0.2 * R), (0.3 * R, -0.3 * R), 1.0)
    potentials: list[Potential] = []
    if potential == "clearance":
        potentials.append(ClearancePotential(1e-3 * R**2, INFLUENCE * R))
    elif potential == "thesis":
        potentials.append(ThesisObstaclePotential(obstacles, 1e-3 * R**2))
    elif potential == "manipulability":
        potentials.append(ManipulabilityPotential(1.0))
    else:
        raise InputError(f"unknown benchmark potential '{potential}'; valid: {POTENTIALS}")
    potentials.append(JointLimitPotential(symmetric_limits(model), 0.5))
    dissipation = [Dissipation(0.5)] if level == "acceleration" else []
    tasks: list[Task] = [TipPositionTask(line), PotentialTask(potentials, dissipation)]
    return TaskPriorityController(model, tasks, level, scene=scene)


def _controller(arm: str, count: int) -> TaskPriorityController:
    """Acceleration level, clearance potential, the first ``count`` obstacles (for tests)."""
    model = arm_model(arm)
    return build_controller(model, "acceleration", "clearance", obstacles_for(model)[:count])


def kernel(controller: TaskPriorityController) -> Callable[[np.ndarray, np.ndarray], None]:
    """The Pinocchio and coal calls of one evaluation, made directly on fresh data."""
    model = controller.model
    pinocchio_model = model.model
    data = pinocchio_model.createData()
    scene = controller.scene
    distances = any(
        isinstance(p, ClearancePotential)
        for task in controller.tasks
        for p in getattr(task, "potentials", ())
    )
    geometry = scene.make_geometry_data() if scene is not None else None
    acceleration = controller.level == "acceleration"
    world = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    zeros = np.zeros(model.dof)
    tip = model.tip_frame_id

    dynamics = pinocchio_model.createData()

    def run(q: np.ndarray, qd: np.ndarray) -> None:
        pin.forwardKinematics(pinocchio_model, data, q, qd, zeros)
        pin.computeJointJacobians(pinocchio_model, data)
        pin.updateFramePlacements(pinocchio_model, data)
        if acceleration:
            pin.getFrameClassicalAcceleration(pinocchio_model, data, tip, world)
            pin.aba(pinocchio_model, dynamics, q, qd, zeros)
        if distances and scene is not None and geometry is not None:
            pin.updateGeometryPlacements(pinocchio_model, data, scene.geometry_model, geometry)
            pin.computeDistances(scene.geometry_model, geometry)

    return run


def sample_states(
    controller: TaskPriorityController, count: int, seed: int, near: bool
) -> list[tuple[np.ndarray, np.ndarray]]:
    """``count`` states the controller evaluates without error (inside every domain).

    Presets draw q within their limits (clipped to ±2.5 rad); a planar arm of n links draws
    its first joint in ±π and the others in ±8/n rad, a gently curved arm. With ``near``,
    only states with a link inside the clearance potential's d₀ are kept.

    Raises:
        InputError: When no such states are found in 200 draws per state.
    """
    model = controller.model
    scene = controller.scene
    rng = np.random.default_rng(seed)
    n = model.dof
    span = np.full(n, 2.5) if model.name in PRESETS else np.r_[np.pi, np.full(n - 1, 8.0 / n)]
    influence = INFLUENCE * reach(model)
    states: list[tuple[np.ndarray, np.ndarray]] = []
    for _ in range(200 * count):
        if len(states) == count:
            return states
        q = np.clip(rng.uniform(-span, span), 0.95 * model.lower, 0.95 * model.upper)
        qd = rng.normal(size=n)
        try:
            controller.evaluate(TIME, q, qd)
            if near and scene is not None:
                if not np.any(controller.state.distances.distance < influence):
                    continue
        except ToolkitError:
            continue
        states.append((q, qd))
    raise InputError(f"no {count} valid benchmark states found for '{model.name}'")


def bench_one(
    arm: str, level: Level, potential: str, repeat: int = 300, seed: int = 0
) -> BenchRecord:
    """Median cost of one evaluation and of its kernel for one row."""
    model = arm_model(arm)
    controller = build_controller(model, level, potential)
    states = sample_states(controller, STATES, seed, near=potential == "clearance")
    run_kernel = kernel(controller)

    def evaluation(k: int) -> object:
        q, qd = states[k % len(states)]
        return controller.evaluate(TIME, q, qd)

    def reference(k: int) -> object:
        with compiled.reference_path():
            return evaluation(k)

    def kernel_calls(k: int) -> None:
        q, qd = states[k % len(states)]
        run_kernel(q, qd)

    calls = {"eval": evaluation, "reference": reference, "kernel": kernel_calls}
    times = interleaved(calls, repeat, warmup=3)
    return BenchRecord(
        arm,
        model.dof,
        level,
        potential,
        len(controller.scene.obstacles) if controller.scene is not None else 0,
        median_us(times["eval"]),
        median_us(times["kernel"]),
        median_us(times["reference"]),
    )


def bench_all(repeat: int = 300, arms: Sequence[str] = DEFAULT_ARMS) -> list[BenchRecord]:
    """Every row: each arm at both levels with each potential.

    BLAS runs on one thread, as in :meth:`~toolkit.simulation.Simulator.run`.
    """
    with single_threaded_blas():
        return [
            bench_one(arm, level, potential, repeat)
            for arm in arms
            for level in LEVELS
            for potential in POTENTIALS
        ]


def scaling_exponents(
    records: Sequence[BenchRecord], smallest: int = 7
) -> dict[tuple[str, str], float]:
    """Least-squares slope of log(eval) against log(n), per (level, potential), n >= smallest.

    Only levels and potentials with at least two arm sizes are reported.
    """
    slopes: dict[tuple[str, str], float] = {}
    for level in {r.level for r in records}:
        for potential in {r.potential for r in records}:
            rows = [
                r
                for r in records
                if r.level == level and r.potential == potential and r.dof >= smallest
            ]
            if len({r.dof for r in rows}) < 2:
                continue
            x = np.log([r.dof for r in rows])
            y = np.log([r.eval_us for r in rows])
            slopes[(level, potential)] = float(np.polyfit(x, y, 1)[0])
    return slopes
