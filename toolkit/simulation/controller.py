"""The task-priority controller: a stack of tasks, a solver, one cached state.

At velocity level it returns θ̇ (eqs. 4.17, 4.18); at acceleration level θ̈ (5.7, 5.10).
:meth:`TaskPriorityController.solve` returns it in a :class:`ControllerSolution`, with what
the solver found for each level; :meth:`TaskPriorityController.evaluate` returns the command
alone.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Literal

import numpy as np
import numpy.typing as npt

from toolkit.collision.scene import CollisionScene
from toolkit.compiled.switch import reference_active
from toolkit.errors import InputError
from toolkit.kinematics.configuration import Configuration
from toolkit.model.planar_model import PlanarModel
from toolkit.simulation.fused_plan import FusedPlan
from toolkit.solver.priority import PrioritySolution, PrioritySolver
from toolkit.solver.rows import TaskRows
from toolkit.tasks.base import Task
from toolkit.watched import Watched

if TYPE_CHECKING:
    from toolkit.solver.hqp import HQPSolution

Level = Literal["velocity", "acceleration"]


@dataclass(frozen=True)
class ControllerSolution:
    """One evaluation of a controller: the command and the solver's own record of it.

    Attributes:
        x: θ̇ [rad per time unit] at velocity level, θ̈ [rad per time unit²] at
            acceleration level.
        level: ``"velocity"`` or ``"acceleration"``.
        details: The solver's record: a
            :class:`~toolkit.solver.priority.PrioritySolution` (inversions, projector) or a
            :class:`~toolkit.solver.hqp.HQPSolution` (slacks, QP solves, proof).
    """

    x: np.ndarray
    level: Level
    details: PrioritySolution | HQPSolution = field(repr=False)

    @property
    def names(self) -> tuple[str, ...]:
        """The levels' names, highest priority first (the HQP's constraint level first)."""
        return tuple(level.name for level in self.details.levels)

    @property
    def residuals(self) -> tuple[float, ...]:
        """What each level misses, highest priority first [task units].

        ‖J_k x − b_k‖ for the priority solver; ‖slack‖ of
        :class:`~toolkit.solver.hqp.LevelSlack` (equality residual and inequality
        violation) for the HQP.
        """
        details = self.details
        if isinstance(details, PrioritySolution):
            return details.residuals
        return tuple(slack.norm for slack in details.slacks)


class TaskPriorityController(Watched):
    """Tasks in strict priority order (highest first), solved at one level.

    Args:
        model: The arm.
        tasks: The priority stack, highest first.
        level: ``"velocity"`` (output θ̇) or ``"acceleration"`` (output θ̈).
        solver: The priority solver (default: exact, SVD pseudoinverse).
        scene: Obstacles for true distances (needed by the clearance potential, and used
            by the simulator's collision monitor).
    """

    _watched = frozenset({"tasks", "level", "solver", "scene", "state"})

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
        self.tasks = tasks
        self.level: Level = level
        self.solver = solver or PrioritySolver()
        self.scene = scene
        self.state = Configuration(model, np.zeros(model.dof), scene=scene)
        self._n = model.dof
        #: The priority solver's record of the last :meth:`solve` (None before the first, and
        #: after an :meth:`evaluate` by the fused step).
        self.last_solution: PrioritySolution | None = None
        #: The fused step, made for the tasks and solver as they are (again when they change).
        self._fused = FusedPlan()

    @property
    def tasks(self) -> tuple[Task, ...]:
        """The tasks, highest priority first (a tuple: set a new sequence to change them)."""
        return self._tasks

    @tasks.setter
    def tasks(self, tasks: Sequence[Task]) -> None:
        self._tasks = tuple(tasks)

    def task_levels(self, t: float) -> list[TaskRows]:
        """One level per task at the current state and time t, highest priority first.

        Each holds the task's Jacobian J and its target, the task velocity ẋ* of (4.17)
        at velocity level or the task acceleration of (5.7) at acceleration level, by the
        fast path of :class:`~toolkit.solver.rows.TaskRows` (no copies; shapes compared,
        entries checked finite).
        """
        state = self.state
        if self.level == "velocity":
            return [
                TaskRows(task.jacobian(state), task.velocity_target(state, t), task.name)
                for task in self.tasks
            ]
        return [
            TaskRows(task.jacobian(state), task.acceleration_target(state, t), task.name)
            for task in self.tasks
        ]

    def evaluate(self, t: float, q: npt.ArrayLike, qd: npt.ArrayLike | None = None) -> np.ndarray:
        """θ̇ (velocity level) or θ̈ (acceleration level) at time t and state (q, q̇).

        The command of :meth:`solve`, in one compiled call where the fused step covers this
        controller and state (:mod:`toolkit.compiled.fused`; :attr:`fused_reason` says why
        not); then :attr:`last_solution` is None, and :attr:`state` is at (q, q̇) as after
        :meth:`solve`.
        """
        fused = self._fused
        if not reference_active():
            if not fused.current(self):
                fused.plan(self)
            step = fused.step
            if step is not None:
                x = step.evaluate(t, q, qd)
                if x is not None:
                    self._fused_evaluation(t, x)
                    return x
        return self.solve(t, q, qd).x

    def _fused_evaluation(self, t: float, x: np.ndarray) -> None:
        """After the fused step gave x at time t: no record of the levels is kept."""
        self.last_solution = None

    @property
    def fused_reason(self) -> str:
        """Why :meth:`evaluate` does not take the fused step ("" where it does)."""
        if not self._fused.current(self):
            self._fused.plan(self)
        return self._fused.reason

    def solve(
        self, t: float, q: npt.ArrayLike, qd: npt.ArrayLike | None = None
    ) -> ControllerSolution:
        """The command at time t and state (q, q̇), and the solver's record of each level.

        The state is updated once; every task reads its kinematics and dynamics from it.
        The solver's record is also kept as :attr:`last_solution` (the priority solver's).
        """
        self.state.update(q, qd)
        solution = self.solver.solve(self.task_levels(t), self._n)
        self.last_solution = solution
        return ControllerSolution(solution.x, self.level, solution)
