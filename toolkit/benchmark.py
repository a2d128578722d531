"""The cost of one controller evaluation beside the Pinocchio and coal calls it makes.

One evaluation at acceleration level: the tip task (5.6) and the potential task (5.10) with
the clearance potential, the joint-limit potential and the dissipation, solved by the
exact priority solver. The kernel is the same sequence of Pinocchio and coal calls made
directly (forward kinematics with q̇, joint Jacobians, frame placements, the tip's
Jacobian, velocity and classical acceleration, CRBA, RNEA, geometry placements, all
distances, one joint Jacobian per link). Both are timed interleaved, in the same run, on
the same states; medians are reported.
"""

from __future__ import annotations

import statistics
import time
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from toolkit.collision.scene import CollisionScene
from toolkit.description.presets import preset
from toolkit.description.urdf_writer import arm_urdf_string
from toolkit.model.loader import load
from toolkit.obstacles.shapes import rectangle
from toolkit.potentials import (
    ClearancePotential,
    Dissipation,
    JointLimitPotential,
    Potential,
    symmetric_limits,
)
from toolkit.simulation.controller import TaskPriorityController
from toolkit.tasks import PotentialTask, Task, TipPositionTask
from toolkit.trajectories.straight_line import straight_line

#: Obstacles of the benchmark (Table 5.2), the first k of them for k obstacles.
OBSTACLES = (
    rectangle((0.3, 0.7), (0.2, 0.2), name="O1"),
    rectangle((1.0, 0.4), (0.4, 0.8), name="O2"),
    rectangle((1.5, 0.5), (0.2, 0.4), name="O3"),
)


@dataclass(frozen=True)
class BenchRecord:
    """One benchmark line (times in microseconds)."""

    arm: str
    obstacles: int
    eval_us: float
    kernel_us: float

    @property
    def ratio(self) -> float:
        """Eval / kernel."""
        return self.eval_us / self.kernel_us

    def as_dict(self) -> dict[str, object]:
        """JSON record with keys ``arm``, ``obstacles``, ``eval_us``, ``kernel_us``, ``ratio``."""
        return {
            "arm": self.arm,
            "obstacles": self.obstacles,
            "eval_us": round(self.eval_us, 2),
            "kernel_us": round(self.kernel_us, 2),
            "ratio": round(self.ratio, 2),
        }


def _controller(arm: str, count: int) -> TaskPriorityController:
    model = load(arm_urdf_string(preset(arm)))
    scene = CollisionScene(model, OBSTACLES[:count])
    line = straight_line((1.0, 0.5), (1.0, -0.5), 1.0)
    potentials: list[Potential] = [
        ClearancePotential(1e-3, 1e-3),
        JointLimitPotential(symmetric_limits(model), 1.0),
    ]
    tasks: list[Task] = [TipPositionTask(line), PotentialTask(potentials, [Dissipation(1.0)])]
    return TaskPriorityController(model, tasks, "acceleration", scene=scene)


def _kernel(controller: TaskPriorityController, data: pin.Data, geometry: pin.GeometryData):
    model = controller.model
    pinocchio_model = model.model
    scene = controller.scene
    world = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    zeros = np.zeros(model.dof)
    tip = model.tip_frame_id
    joints = range(1, model.dof + 1)

    def run(q: np.ndarray, qd: np.ndarray) -> None:
        pin.forwardKinematics(pinocchio_model, data, q, qd, zeros)
        pin.computeJointJacobians(pinocchio_model, data)
        pin.updateFramePlacements(pinocchio_model, data)
        pin.getFrameJacobian(pinocchio_model, data, tip, world)
        pin.getFrameClassicalAcceleration(pinocchio_model, data, tip, world)
        pin.getFrameVelocity(pinocchio_model, data, tip, world)
        pin.crba(pinocchio_model, data, q)
        pin.rnea(pinocchio_model, data, q, qd, zeros)
        if scene is not None and scene.obstacles:
            pin.updateGeometryPlacements(pinocchio_model, data, scene.geometry_model, geometry)
            pin.computeDistances(scene.geometry_model, geometry)
            for j in joints:
                pin.getJointJacobian(pinocchio_model, data, j, world)

    return run


def bench_one(arm: str, count: int, repeat: int = 300, seed: int = 0) -> BenchRecord:
    """Median cost of one evaluation and of its kernel, for ``arm`` with ``count`` obstacles."""
    controller = _controller(arm, count)
    model = controller.model
    rng = np.random.default_rng(seed)
    states: list[tuple[np.ndarray, np.ndarray]] = []
    while len(states) < 32:  # states inside every potential's domain
        q = model.random_configuration(rng, span=2.5)
        try:
            controller.evaluate(0.3, q, rng.normal(size=model.dof))
        except Exception:
            continue
        states.append((q, rng.normal(size=model.dof)))
    data = model.model.createData()
    geometry = pin.GeometryData(controller.scene.geometry_model) if controller.scene else None
    kernel = _kernel(controller, data, geometry)
    eval_times, kernel_times = [], []
    for k in range(repeat):
        q, qd = states[k % len(states)]
        start = time.perf_counter()
        controller.evaluate(0.3, q, qd)
        middle = time.perf_counter()
        kernel(q, qd)
        end = time.perf_counter()
        eval_times.append(middle - start)
        kernel_times.append(end - middle)
    return BenchRecord(
        arm, count, 1e6 * statistics.median(eval_times), 1e6 * statistics.median(kernel_times)
    )


def bench_all(repeat: int = 300) -> list[BenchRecord]:
    """Every preset of the thesis's dynamics (3, 4, 6, 7 links) with 0, 1 and 3 obstacles."""
    return [
        bench_one(arm, count, repeat)
        for arm in ("arm3", "arm4", "arm6", "arm7")
        for count in (0, 1, 3)
    ]
