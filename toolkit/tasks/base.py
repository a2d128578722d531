"""What a task gives the solver: a Jacobian and a target, at velocity or acceleration level.

The solver never knows which task it solves (pink ``Task.compute_error`` /
``compute_jacobian``): a task answers, at a :class:`~toolkit.kinematics.Configuration` and
time t, with its Jacobian J and the right-hand side of J q̇ = v (velocity level) or
J q̈ = h (acceleration level). A new task needs no change in the solver.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol, runtime_checkable

import numpy as np

if TYPE_CHECKING:
    from toolkit.kinematics.configuration import Configuration


@runtime_checkable
class Task(Protocol):
    """A task of the priority stack."""

    name: str

    def error(self, state: Configuration, t: float) -> np.ndarray:
        """The task error e (for a tracking task, r_d − r, eq. 5.5)."""
        ...

    def jacobian(self, state: Configuration) -> np.ndarray:
        """J of the task variable, (m, n)."""
        ...

    def velocity_target(self, state: Configuration, t: float) -> np.ndarray:
        """V in J q̇ = v."""
        ...

    def acceleration_target(self, state: Configuration, t: float) -> np.ndarray:
        """H in J q̈ = h."""
        ...


@runtime_checkable
class Constraint(Protocol):
    """An inequality task: rows G x ≤ h at velocity (x = q̇) or acceleration level (x = q̈).

    Solved by the hierarchical QP (:mod:`toolkit.solver.hqp`), which holds them at their
    optimal slack for every lower level; like a :class:`Task`, it never names the solver.
    """

    name: str

    def velocity_rows(self, state: Configuration, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(G, h) of G q̇ ≤ h; G is (m, n), h is (m,)."""
        ...

    def acceleration_rows(self, state: Configuration, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(G, h) of G q̈ ≤ h."""
        ...
