r"""The task-priority controller with the hierarchical QP: constraints first, then the tasks.

Level 0 holds every :class:`~toolkit.tasks.base.Constraint` (clearance, joint limits) as
inequality rows; levels 1, 2, … are the tasks in their priority order (the tip trajectory,
then a posture or potential task) as equality rows. A lower level never changes what a
higher one achieves (:mod:`toolkit.solver.hqp`), so when the tip cannot follow its line
without breaking a constraint the tip level's slack absorbs it — the constraint holds, the
tip is relaxed, and :attr:`HierarchicalController.last_hqp` says by how much.

Same interface as :class:`~toolkit.simulation.controller.TaskPriorityController`
(``solve``, ``evaluate``, ``state``, ``level``), so the simulator does not change. At velocity
level, ``evaluate`` takes the fused step (:mod:`toolkit.simulation.fused_plan`) where none of
the constraints' rows binds: the levels' least-squares steps in closed form, no QP.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Literal

import numpy as np
import numpy.typing as npt

from toolkit.collision.scene import CollisionScene
from toolkit.errors import InputError
from toolkit.model.planar_model import PlanarModel
from toolkit.potentials.base import Violation
from toolkit.simulation.controller import ControllerSolution, Level, TaskPriorityController
from toolkit.solver.hqp import HierarchicalQP, HQPSolution
from toolkit.solver.rows import TaskRows, empty
from toolkit.tasks.base import Constraint, Task
from toolkit.watched import generation

if TYPE_CHECKING:
    from toolkit.kinematics.configuration import Configuration

#: Name of the constraint level in :attr:`HQPSolution.slacks`.
CONSTRAINT_LEVEL = "constraints"


class HierarchicalController(TaskPriorityController):
    """Constraints, then tasks in strict priority order, solved by the hierarchical QP.

    Args:
        model: The arm.
        tasks: The equality tasks, highest priority first.
        constraints: The inequality tasks, all held above every task.
        level: ``"velocity"`` (output θ̇) or ``"acceleration"`` (output θ̈).
        hqp: The solver (default: the daqp backend).
        scene: Obstacles for true distances.
    """

    _watched = TaskPriorityController._watched | {"constraints", "hqp"}

    def __init__(
        self,
        model: PlanarModel,
        tasks: Sequence[Task],
        constraints: Sequence[Constraint] = (),
        level: Level = "acceleration",
        hqp: HierarchicalQP | None = None,
        scene: CollisionScene | None = None,
    ) -> None:
        super().__init__(model, tasks, level, None, scene)
        self.constraints = constraints
        self.hqp = hqp or HierarchicalQP()
        self._last_hqp: HQPSolution | None = None
        #: (t, x, q, q̇, generation) of the last evaluation by the fused step, whose record
        #: is not made yet: the state's q and q̇ (the fused step's read-only copies) and the
        #: watched generation (:mod:`toolkit.watched`) it was made at.
        self._fused_command: tuple[float, np.ndarray, np.ndarray, np.ndarray | None, int] | None = (
            None
        )

    @property
    def constraints(self) -> tuple[Constraint, ...]:
        """The constraints, all held above every task (a tuple: set a new sequence).

        Raises:
            InputError: An item that is not a constraint (on setting).
        """
        return self._constraints

    @constraints.setter
    def constraints(self, constraints: Sequence[Constraint]) -> None:
        for constraint in constraints:
            if not isinstance(constraint, Constraint):
                raise InputError(f"{constraint!r} is not a constraint (no velocity_rows ...)")
        self._constraints = tuple(constraints)

    @property
    def last_hqp(self) -> HQPSolution | None:
        """The HQP's record of the last evaluation (None before the first).

        After :meth:`solve`, its record. After an :meth:`evaluate` by the fused step (which
        takes only the least-squares steps, where no row binds: no QP), the record of that
        command at the same state, made when first asked for: the levels of :meth:`levels`
        and x, with no QP solved, as :meth:`solve` records it there (at that state: one
        moved since is moved there and back for it). None where a watched constant was set
        since (:mod:`toolkit.watched`): the record of the constants of then cannot be made.
        """
        if self._fused_command is not None:
            t, x, q, qd, made = self._fused_command
            self._fused_command = None
            if generation() == made:
                state = self.state
                if state.q is q and state.qd is qd:
                    self._last_hqp = HQPSolution(x, tuple(self.levels(t)))
                else:
                    now = (state.q, state.qd)
                    state.update(q, qd)
                    self._last_hqp = HQPSolution(x, tuple(self.levels(t)))
                    state.update(*now)
        return self._last_hqp

    @last_hqp.setter
    def last_hqp(self, solution: HQPSolution | None) -> None:
        self._fused_command = None
        self._last_hqp = solution

    def _fused_evaluation(self, t: float, x: np.ndarray) -> None:
        """After the fused step: its record is made from (t, x) when asked for."""
        super()._fused_evaluation(t, x)
        self._last_hqp = None
        self._fused_command = (t, x, self.state.q, self.state.qd, generation())

    def levels(self, t: float) -> list[TaskRows]:
        """The HQP levels at the current state and time t.

        Level 0 holds every constraint's inequality rows (:data:`CONSTRAINT_LEVEL`); the tasks
        follow, from :meth:`~toolkit.simulation.controller.TaskPriorityController.task_levels`.
        """
        state, n = self.state, self.model.dof
        velocity = self.level == "velocity"
        G_rows, h_rows = [], []
        for constraint in self.constraints:
            G, h = (
                constraint.velocity_rows(state, t)
                if velocity
                else constraint.acceleration_rows(state, t)
            )
            G_rows.append(G)
            h_rows.append(h)
        no_rows, no_targets = empty(n)
        if len(G_rows) == 1:
            G_all, h_all = G_rows[0], h_rows[0]
        elif G_rows:
            G_all, h_all = np.vstack(G_rows), np.concatenate(h_rows)
        else:
            G_all, h_all = no_rows, no_targets
        constraints = TaskRows(no_rows, no_targets, CONSTRAINT_LEVEL, G=G_all, h=h_all)
        return [constraints, *self.task_levels(t)]

    def solve(
        self, t: float, q: npt.ArrayLike, qd: npt.ArrayLike | None = None
    ) -> ControllerSolution:
        """θ̇ or θ̈ at (t, q, q̇) and each level's slack: the HQP of :meth:`levels`.

        The HQP's record is also kept as :attr:`last_hqp`.
        """
        self.state.update(q, qd)
        solution = self.hqp.solve(self.levels(t), self.model.dof)
        self.last_hqp = solution
        return ControllerSolution(solution.x, self.level, solution)


class SlackRecord:
    """A level's slack at each recorded state, recorded as if it were a potential.

    The simulator records ``value(state)`` of every potential it is given at every sample;
    this one reads the slack of the controller's last solution (the simulator evaluates the
    controller at each accepted state before recording it). It has no gradient and no
    domain: nothing acts on it.

    Args:
        controller: The HQP controller.
        level: The level whose slack norm is recorded (default: the first task).
        name: The record's name in ``result.npz``.
        relative: Record ‖slack‖ / max(1, ‖b‖, ‖h‖) instead of ‖slack‖.
    """

    #: As a potential of q only its (empty) violations are ever checked.
    variable: Literal["q", "qd"] = "q"

    def __init__(
        self,
        controller: HierarchicalController,
        level: str | None = None,
        name: str = "",
        relative: bool = False,
    ) -> None:
        self.controller = controller
        self.level = level or controller.tasks[0].name
        self.name = name or f"{self.level}_slack"
        self.relative = relative

    def value(self, state: Configuration) -> float:
        """‖slack‖ of the level at the controller's last solution [task units], or relative."""
        solution = self.controller.last_hqp
        if solution is None:
            return 0.0
        slack = solution.slack(self.level)
        return slack.relative if self.relative else slack.norm

    def gradient(self, state: Configuration) -> np.ndarray:
        """A record has no gradient.

        Raises:
            InputError: Always.
        """
        raise InputError(f"'{self.name}' is a record, not a potential: it has no gradient")

    def violations(self, state: Configuration) -> tuple[Violation, ...]:
        """None: a record has no domain."""
        return ()
