r"""The strict task-priority solver, at velocity or acceleration level alike.

Each level k asks for J_k x = b_k (x = q̇ with b = a task velocity, or x = q̈ with b = a
task acceleration). Two strategies:

``"exact"`` — the recursive solution [Siciliano–Slotine 1991], which for two levels is
Nakamura's eq. (4.17) of the thesis and for J₂ = I reduces to (4.18):

.. math::
    x_1 = J_1^{\#} b_1, \quad N_1 = I - J_1^{\#} J_1, \qquad
    x_k = x_{k-1} + (J_k N_{k-1})^{\#} (b_k - J_k x_{k-1}), \quad
    N_k = N_{k-1} - (J_k N_{k-1})^{\#} (J_k N_{k-1})

A lower level never changes what a higher one achieves: (J_k N_{k-1})^# has its range in
the null space of every higher Jacobian.

``"chiaverini"`` — the singularity-robust form [Chiaverini 1997]: each level is solved on
its own and projected, x = Σ_k N^A_{k-1} J_k^{#} (b_k − J_k x_{k-1}) with N^A the
projector onto the null space of the stacked higher Jacobians. It never inverts J_k N_{k-1},
so it stays well behaved at algorithmic singularities (where J_k N_{k-1} loses rank though
J_k does not), at the price of a lower level being met only approximately when the levels
interact. With J_k = I the two strategies coincide.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from toolkit import linalg
from toolkit.errors import InputError
from toolkit.solver.pseudoinverse import DampedPseudoInverse, Inversion, Inverter, PseudoInverse
from toolkit.solver.rows import TaskRows
from toolkit.watched import Watched


class InequalityLevelError(InputError):
    """A level with inequality rows or bounds, given to a solver of equality rows only.

    Attributes:
        level: The level refused.
        index: Its place in the stack (0 the highest).
    """

    def __init__(self, message: str, level: TaskRows, index: int) -> None:
        super().__init__(message)
        self.level = level
        self.index = index


@dataclass(frozen=True)
class PrioritySolution:
    """The solution and, per level, what it achieves.

    Attributes:
        x: The joint velocities or accelerations.
        levels: The levels solved.
        inversions: The inversion of each level's (projected) Jacobian.
        projector: The null-space projector left after the last level.
    """

    x: np.ndarray
    levels: tuple[TaskRows, ...] = field(repr=False)
    inversions: tuple[Inversion, ...] = field(repr=False)
    projector: np.ndarray = field(repr=False)

    @property
    def residuals(self) -> tuple[float, ...]:
        """‖J_k x − b_k‖ per level (J_k = A, b_k = b of :class:`~toolkit.solver.rows.TaskRows`)."""
        return tuple(float(np.linalg.norm(lv.A @ self.x - lv.b)) for lv in self.levels)


class PrioritySolver(Watched):
    """Solve levels in strict priority order.

    Args:
        strategy: ``"exact"`` or ``"chiaverini"`` (see the module docstring).
        inverse: How to invert each level's matrix (default: SVD pseudoinverse).
        first_inverse: A different inverter for the first level (for example damped
            least squares for the tip while the null-space levels stay exact).
    """

    _watched = frozenset({"strategy", "inverse", "first_inverse"})

    def __init__(
        self,
        strategy: Literal["exact", "chiaverini"] = "exact",
        inverse: Inverter | None = None,
        first_inverse: Inverter | None = None,
    ) -> None:
        if strategy not in ("exact", "chiaverini"):
            raise InputError(f"strategy must be 'exact' or 'chiaverini', got {strategy!r}")
        self.strategy = strategy
        self.inverse: Inverter = inverse or PseudoInverse()
        self.first_inverse: Inverter = first_inverse or self.inverse

    def solve(self, levels: Sequence[TaskRows], n: int) -> PrioritySolution:
        """Solve ``levels`` (highest priority first) for x ∈ Rⁿ, J_k = A and b_k = b of each.

        The levels' rows were converted and checked finite when they were made
        (:class:`~toolkit.solver.rows.TaskRows`); here they are checked against n.

        Raises:
            InequalityLevelError: A level with inequality rows or bounds (solve it with
                :class:`~toolkit.solver.hqp.HierarchicalQP`).
            InputError: Rows that do not fit n, or a solution that overflows double
                precision.
        """
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise InputError(f"n must be a whole number >= 1, got {n!r}")
        rows = [_rows(level, index, n) for index, level in enumerate(levels)]
        x = np.zeros(n)
        projector: np.ndarray | None = None  # None: the identity, before any level
        orthogonal = (
            True  # the projector is I − J⁺J of exact pseudoinverses (symmetric, idempotent)
        )
        inversions = []
        # Overflow (rows so small or targets so large that x leaves double precision) is
        # reported below as one error, not as RuntimeWarnings and an inf/nan answer.
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            for index, (J, b) in enumerate(rows):
                known_identity = linalg.is_shared_identity(J)
                inverter = self.first_inverse if index == 0 else self.inverse
                if projector is not None and orthogonal and (known_identity or _is_identity(J)):
                    # J = I below exact levels: (I N)⁺ = N⁺ = N for an orthogonal projector N, and
                    # nothing is left of the null space, in either strategy.
                    inversion, x = _identity_level(projector, b, x, inverter, self.strategy)
                    if inversion is not None:
                        inversions.append(inversion)
                        projector = np.zeros((n, n))
                        continue
                residual = b - J @ x
                if self.strategy == "exact":
                    projected = J if projector is None else J @ projector
                    inversion = inverter(projected)
                    x = x + inversion.inverse @ residual
                    left = linalg.identity(n) if projector is None else projector
                    projector = left - inversion.inverse @ projected
                    orthogonal = orthogonal and inversion.damping == 0.0
                else:
                    inversion = inverter(J)
                    step = inversion.inverse @ residual
                    x = x + (step if projector is None else projector @ step)
                    projector = _shrink(np.eye(n) if projector is None else projector, J)
                if projector is not None and np.abs(projector).max() < 1e-10:
                    # No null space left (n ≤ rank, e.g. n = 1): what remains is round-off, which
                    # the next level's relative pseudoinverse tolerance would blow up.
                    projector = np.zeros((n, n))
                inversions.append(inversion)
        if not linalg.all_finite(x):
            raise InputError(
                f"the solution of {len(levels)} level(s) is not finite ({x.tolist()}): rows "
                "too close to singular for their targets leave double precision; scale them"
            )
        if projector is None:
            projector = np.eye(n)
        return PrioritySolution(x, tuple(levels), tuple(inversions), projector)


def closed_form_damping(inverter: Inverter) -> tuple[float, float, float] | None:
    """(rcond, ε, λ_max) of a first level's inverter, for the fused step's two-level solve.

    The fused control step solves (4.17) with J₂ = I (4.18) in closed form:
    ``(rcond, -1, 0)`` for the SVD pseudoinverse (no damping), ``(rcond, ε, λ_max)`` of a
    :class:`~toolkit.solver.pseudoinverse.DampedPseudoInverse`; None for another inverter,
    which that closed form does not reproduce.
    """
    if type(inverter) is PseudoInverse:
        return inverter.rcond, -1.0, 0.0
    if type(inverter) is DampedPseudoInverse:
        return inverter.rcond, inverter.epsilon, inverter.max_damping
    return None


def _rows(level: TaskRows, index: int, n: int) -> tuple[np.ndarray, np.ndarray]:
    """(J, b) = (A, b) of a level of equality rows that fit n.

    Raises:
        InequalityLevelError: The level has inequality rows or bounds.
        InputError: Its rows do not have n columns.
    """
    if not level.equality_only:
        parts = [f"{level.G.shape[0]} inequality row(s) G x <= h"] if level.G.shape[0] else []
        bounds = [what for what in ("lower", "upper") if getattr(level, what) is not None]
        if bounds:
            parts.append(f"{' and '.join(bounds)} bounds on x")
        has = " and ".join(parts)
        raise InequalityLevelError(
            f"level {index} ('{level.name}') has {has}: the priority solver solves equality "
            "rows A x = b only; solve the stack with toolkit.solver.HierarchicalQP, or make "
            "the level without G, h, lower and upper",
            level,
            index,
        )
    J, b = level.A, level.b
    if J.shape[1] != n:
        raise InputError(
            f"level {index} ('{level.name}'): Jacobian {J.shape} and target {b.shape} do not "
            f"fit n = {n}"
        )
    return J, b


def _is_identity(J: np.ndarray) -> bool:
    """Whether the square matrix J is exactly the identity."""
    n = J.shape[0]
    if J.shape != (n, n):
        return False
    if linalg.is_shared_identity(J):
        return True
    return np.count_nonzero(J) == n and bool((J.diagonal() == 1.0).all())


def _identity_level(
    projector: np.ndarray, b: np.ndarray, x: np.ndarray, inverter: Inverter, strategy: str
) -> tuple[Inversion | None, np.ndarray]:
    """A level J = I under the orthogonal projector N of the levels above it.

    Both strategies give x ← x + N (b − x). Exact: the pseudoinverse of the projected
    Jacobian I N = N is N itself, with singular values 1 (rank N times) and 0. Chiaverini:
    I⁺ = I, projected by N. Only for an exact pseudoinverse (damped least squares would
    shrink N or I); otherwise (None, x) and the general path.
    """
    if not isinstance(inverter, PseudoInverse):
        return None, x
    n = projector.shape[0]
    if strategy == "exact":
        rank = round(float(projector.trace()))
        sigma = np.zeros(n)
        sigma[:rank] = 1.0
        inversion = Inversion(projector, sigma, 0.0, rank)
    else:
        inversion = Inversion(np.eye(n), np.ones(n), 0.0, n)
    return inversion, x + projector @ (b - x)


def _shrink(projector: np.ndarray, J: np.ndarray) -> np.ndarray:
    """Projector onto null(higher) ∩ null(J): N − (J N)⁺ (J N), exact pseudoinverse."""
    projected = J @ projector
    return projector - PseudoInverse(1e-10)(projected).inverse @ projected
