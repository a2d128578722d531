"""The task-priority controller: a stack of tasks, a solver, one cached state.

At velocity level it returns θ̇ (eqs. 4.17, 4.18); at acceleration level θ̈ (5.7, 5.10).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Literal

import numpy as np
import numpy.typing as npt

from toolkit.collision.scene import CollisionScene
from toolkit.errors import InputError
from toolkit.kinematics.configuration import Configuration
from toolkit.model.planar_model import PlanarModel
from toolkit.solver.priority import PriorityLevel, PrioritySolution, PrioritySolver
from toolkit.tasks.base import Task

Level = Literal["velocity", "acceleration"]


class TaskPriorityController:
    """Tasks in strict priority order (highest first), solved at one level.

    Args:
        model: The arm.
        tasks: The priority stack, highest first.
        level: ``"velocity"`` (output θ̇) or ``"acceleration"`` (output θ̈).
        solver: The priority solver (default: exact, SVD pseudoinverse).
        scene: Obstacles for true distances (needed by the clearance potential, and used
            by the simulator's collision monitor).
    """

    def __init__(
        self,
        model: PlanarModel,
        tasks: Sequence[Task],
        level: Level = "acceleration",
        solver: PrioritySolver | None = None,
        scene: CollisionScene | None = None,
    ) -> None:
        if level not in ("velocity", "acceleration"):
            raise InputError(f"level must be 'velocity' or 'acceleration', got {level!r}")
        if not tasks:
            raise InputError("the controller needs at least one task")
        self.model = model
        self.tasks = tuple(tasks)
        self.level: Level = level
        self.solver = solver or PrioritySolver()
        self.scene = scene
        self.state = Configuration(model, np.zeros(model.dof), scene=scene)
        self._n = model.dof
        self.last_solution: PrioritySolution | None = None

    def evaluate(self, t: float, q: npt.ArrayLike, qd: npt.ArrayLike | None = None) -> np.ndarray:
        """θ̇ (velocity level) or θ̈ (acceleration level) at time t and state (q, q̇).

        The state is updated once; every task reads its kinematics and dynamics from it.
        """
        state = self.state
        state.update(q, qd)
        if self.level == "velocity":
            levels = [
                PriorityLevel(task.jacobian(state), task.velocity_target(state, t), task.name)
                for task in self.tasks
            ]
        else:
            levels = [
                PriorityLevel(task.jacobian(state), task.acceleration_target(state, t), task.name)
                for task in self.tasks
            ]
        solution = self.solver.solve(levels, self._n)
        self.last_solution = solution
        return solution.x
