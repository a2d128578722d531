r"""The hierarchical QP: levels of equality and inequality rows, solved lexicographically.

Level k asks for A_k x = b_k and G_k x ≤ h_k (and bounds l_k ≤ x ≤ u_k, which are
inequality rows too). Levels are solved in strict priority order [Kanoun et al. 2011]: level
k minimises its own slack subject to every higher level held at its optimal slack,

.. math::
    \min_{x, w} \tfrac12\|A_k x - b_k\|^2 + \tfrac12\|w\|^2 \quad \text{s.t.} \quad
    G_k x - w \le h_k, \qquad A_j x = A_j x^*_j,\;
    G_j x \le \max(h_j, G_j x^*_j) \quad (j < k)

The held equalities are eliminated: x = x₀ + Z z with Z an orthonormal basis of the null
space of every higher level's equality rows, so each level's QP is in (z, w) only, and the
range/null split of A_k Z (by SVD) tells which directions the level's cost sees. A direction
the cost does not see is regularised by a tiny weight (``regularization``) so that the QP is
strictly convex; it moves the level's optimal slack only to the order of that weight.

Where the unconstrained least-squares step (A_k Z)⁺(b_k − A_k x₀) already satisfies every
inequality row of this and the higher levels it is the level's optimum, and no QP is solved.
With equality rows only this is exactly the recursive null-space solution of
:class:`~toolkit.solver.priority.PrioritySolver` (eq. 4.17 for two levels), so the two agree
to rounding. After the last level, whatever freedom is left goes to the smallest ‖x‖.

A level whose A is the solver's shared identity (:func:`~toolkit.linalg.identity`,
a posture or potential task, J₂ = I) needs no SVD: A Z = Z has orthonormal columns, so its
step is Z Zᵀ(b − x) and it leaves nothing free. Every level's inequality rows are stacked
once per solve, so a level's feasibility test is one product over its own rows and those it
holds. Each level's slack is computed from x when first asked for (:attr:`HQPSolution.slacks`).

The formulation never calls a QP library: each QP is a
:class:`~toolkit.solver.qp_backends.QuadraticProgram` record handed to a
:class:`~toolkit.solver.qp_backends.QPBackend`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from toolkit.errors import InputError
from toolkit.linalg import identity
from toolkit.linalg import svd as linalg_svd
from toolkit.solver.daqp_hierarchy import DaqpHierarchy
from toolkit.solver.hqp_kkt import LevelRows, prove
from toolkit.solver.qp_backends import (
    QPBackend,
    QPBackendError,
    QPError,
    QuadraticProgram,
    backend,
)
from toolkit.solver.rows import MAX_ENTRY, TaskRows
from toolkit.watched import Watched

#: The smallest positive normal float (np.finfo is slow to ask on every call).
_TINY = float(np.finfo(float).tiny)


def _norm(vector: np.ndarray) -> float:
    """‖v‖ as ``np.linalg.norm`` computes it for a real vector, √(v·v)."""
    return math.sqrt(float(vector @ vector))


@dataclass(frozen=True)
class LevelSlack:
    """What one level achieves at the solution.

    Attributes:
        name: The level's name.
        equality: A x − b, per row.
        inequality: max(G x − h, 0), per inequality row (bounds included, after G).
        scale: max(1, ‖b‖, ‖h‖), the size of what the level asks for.
    """

    name: str
    equality: np.ndarray
    inequality: np.ndarray
    scale: float = 1.0

    @property
    def norm(self) -> float:
        """‖(A x − b, max(G x − h, 0))‖, the level's slack."""
        return float(np.sqrt(self.equality @ self.equality + self.inequality @ self.inequality))

    @property
    def relative(self) -> float:
        """The slack relative to what the level asks for, ‖slack‖ / max(1, ‖b‖, ‖h‖)."""
        return self.norm / self.scale


@dataclass(frozen=True)
class HQPSolution:
    """The solution, and each level's slack (computed when first asked for).

    Attributes:
        x: The joint velocities or accelerations.
        levels: The levels solved, highest priority first.
        qp_solves: How many QPs the backend solved (0 when no inequality bound any level).
        proven: Whether x was proven the exact lexicographic optimum by the KKT conditions of
            every level (:mod:`toolkit.solver.hqp_kkt`); False where no QP was needed (the
            least-squares steps are exact) or where the proof failed.
    """

    x: np.ndarray
    levels: tuple[TaskRows, ...]
    qp_solves: int = field(default=0)
    proven: bool = field(default=False)

    @cached_property
    def slacks(self) -> tuple[LevelSlack, ...]:
        """One :class:`LevelSlack` per level, highest priority first."""
        x, slacks = self.x, []
        for level in self.levels:
            G, h = level.inequality_rows()
            equality = x - level.b if level.A is identity(x.size) else level.A @ x - level.b
            slacks.append(
                LevelSlack(
                    level.name,
                    equality,
                    np.maximum(G @ x - h, 0.0),
                    max(1.0, _norm(level.b), _norm(h)),
                )
            )
        return tuple(slacks)

    def slack(self, name: str) -> LevelSlack:
        """The slack of the level called ``name``.

        Raises:
            InputError: No level has that name.
        """
        for level in self.slacks:
            if level.name == name:
                return level
        raise InputError(
            f"no level named {name!r}; levels: {', '.join(s.name for s in self.slacks)}"
        )


class HierarchicalQP(Watched):
    """Solve levels (:class:`~toolkit.solver.rows.TaskRows`) in strict priority order.

    Args:
        qp: The QP backend, or its name (see :mod:`toolkit.solver.qp_backends`).
        rcond: Relative tolerance of the rank of each level's projected equality rows
            (as :class:`~toolkit.solver.pseudoinverse.PseudoInverse`).
        regularization: Weight of ½‖z‖² on the directions a level's cost does not see,
            relative to the level's largest squared singular value (dimensionless).
        tolerance: Feasibility tolerance of inequality rows, relative to max(1, |h|).
        polish: After level QPs, solve the equality hierarchy their active rows make
            exactly and keep it where it is proven optimal (:mod:`toolkit.solver.hqp_kkt`):
            the level QPs meet the rows above to ``tolerance`` (rows of level 0 broken by up
            to 5·10⁻⁹ on the random stacks of :mod:`toolkit.bench.hqp_stacks`) and their
            regularisation moves the slacks (by up to 7·10⁻⁷ there); the polished x is exact
            to rounding.
        guess: ``"daqp"``: first take the active rows of DAQP's hierarchical mode
            (:class:`~toolkit.solver.daqp_hierarchy.DaqpHierarchy`, one call), polished
            and proven as above; where the proof fails (DAQP's answer is lexicographic only
            up to its soft weight, and about a third of its active sets on random stacks are
            not the optimum's), the level QPs solve the stack. None: the level QPs only.
    """

    #: What the fused step reads (:mod:`toolkit.simulation.fused_plan`).
    _watched = frozenset({"rcond", "tolerance"})

    def __init__(
        self,
        qp: QPBackend | str = "daqp",
        rcond: float = 1e-10,
        regularization: float = 1e-9,
        tolerance: float = 1e-9,
        polish: bool = True,
        guess: str | None = None,
    ) -> None:
        for what, value in (
            ("rcond", rcond),
            ("regularization", regularization),
            ("tolerance", tolerance),
        ):
            if not (np.isfinite(value) and 0.0 < value < 1.0):
                raise InputError(f"{what} must be in (0, 1), got {value!r}")
        self.qp: QPBackend = backend(qp) if isinstance(qp, str) else qp
        self.rcond = float(rcond)
        self.regularization = float(regularization)
        self.tolerance = float(tolerance)
        self.polish = bool(polish)
        if guess not in (None, "daqp"):
            raise InputError(f"guess must be None or 'daqp', got {guess!r}")
        self.guess: DaqpHierarchy | None = DaqpHierarchy() if guess == "daqp" else None

    def solve(self, levels: Sequence[TaskRows], n: int) -> HQPSolution:
        """Solve ``levels`` (highest priority first) for x ∈ Rⁿ.

        Every level's inequality rows are stacked once; level k's feasibility test reads the
        rows of levels 0…k in one product, against the held limits of the levels above and
        its own h + room.

        Raises:
            InputError: A level built for another n, or rows too large to square.
            QPBackendError: The backend failed on a level's QP (which always has a
                solution).
        """
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise InputError(f"n must be a whole number >= 1, got {n!r}")
        for level in levels:
            if level.n != n:
                raise InputError(f"level '{level.name}' has {level.n} columns, expected {n}")
        rows = [level.inequality_rows() for level in levels]
        G_all, h_all = _stack(rows, n)
        room = self.tolerance * np.maximum(1.0, np.abs(h_all))
        #: Row limits: the held ones (levels above) and, for the level at hand, h + room.
        limit = h_all + room
        x = np.zeros(n)
        Z: np.ndarray | None = None  # None: the identity (nothing held yet)
        solves = 0
        end = 0
        guessed = self.guess is None  # DAQP's guess is tried at the first QP, once
        for level, (G, h) in zip(levels, rows, strict=True):
            start, end = end, end + h.size
            if Z is None or Z.shape[1] > 0:
                step = self._level(level, h, x, Z, G_all[:end], limit[:end], guessed)
                if step is None:  # a QP is needed: first the guess, proven
                    guessed = True
                    exact = self._from_guess(levels, rows, n)
                    if exact is not None:
                        return HQPSolution(exact, tuple(levels), 0, True)
                    step = self._level(level, h, x, Z, G_all[:end], limit[:end], True)
                x, Z, solved = step  # type: ignore[misc]
                if solved:
                    solves += 1
                    # A backend meets the held rows to its own tolerance: hold what it
                    # reached, with room, so that a row is never exactly tight below.
                    if start:
                        reached = G_all[:start] @ x
                        limit[:start] = np.maximum(
                            limit[:start],
                            reached + self.tolerance * np.maximum(1.0, np.abs(limit[:start])),
                        )
            if end > start:
                limit[start:end] = np.maximum(h, G @ x) + room[start:end]
        if Z is None or Z.shape[1] > 0:
            smallest = self._smallest(x, Z, G_all, limit, guessed)
            if smallest is None:
                exact = self._from_guess(levels, rows, n)
                if exact is not None:
                    return HQPSolution(exact, tuple(levels), 0, True)
                smallest = self._smallest(x, Z, G_all, limit, True)
            x, solved = smallest  # type: ignore[misc]
            solves += solved
        if solves and self.polish:
            exact = prove(_kkt_rows(levels, rows), x, self.rcond)
            if exact is not None:
                return HQPSolution(exact, tuple(levels), solves, True)
        return HQPSolution(x, tuple(levels), solves)

    def _from_guess(
        self, levels: Sequence[TaskRows], rows: list[tuple[np.ndarray, np.ndarray]], n: int
    ) -> np.ndarray | None:
        """The exact x from DAQP's guess, or None where DAQP fails or the proof does.

        DAQP gets each level's equality rows at equal norms, and every level soft.
        """
        if self.guess is None:
            return None
        try:
            guess = self.guess.solve_x(levels, n, equalize=True, soft_first=True)
        except (QPError, ValueError):  # DAQP's failure, or arrays it refused: no guess
            return None
        return prove(_kkt_rows(levels, rows), guess, self.rcond)

    # --- one level -----------------------------------------------------------------

    def _level(
        self,
        level: TaskRows,
        own_h: np.ndarray,
        x: np.ndarray,
        Z: np.ndarray | None,
        G: np.ndarray,
        limit: np.ndarray,
        qp: bool = True,
    ) -> tuple[np.ndarray, np.ndarray, int] | None:
        """One level: the new x, the basis Z of what it leaves free, and the QPs solved.

        ``G`` and ``limit`` are the inequality rows of every higher level and then this
        one's own (the last ``own_h.size``), whose limit is h + room. Without ``qp``, a
        level that needs its QP returns None.
        """
        A, b = level.A, level.b
        n = x.size
        if A.shape[0] and A is identity(n):
            # A = I: A Z = Z has orthonormal columns, so (A Z)⁺ = Zᵀ and it sees every one.
            residual = b - x
            if Z is None:
                AZ, unseen, free, candidate = (
                    identity(n),
                    np.zeros((0, n)),
                    np.zeros((n, 0)),
                    b.copy(),
                )
            else:
                AZ, unseen, free = Z, np.zeros((0, Z.shape[1])), Z[:, :0]
                candidate = x + Z @ (Z.T @ residual)
            scale = 1.0
        elif A.shape[0]:
            AZ, residual = (A if Z is None else A @ Z), b - A @ x
            U, sigma, Vt = _svd(AZ)
            top = max(float(sigma[0]), _TINY) if sigma.size else _TINY
            rank = int(np.count_nonzero(sigma > self.rcond * top))
            if top > MAX_ENTRY:  # the fast TaskRows() does not look at magnitudes: here, once
                raise InputError(
                    f"level '{level.name}': A has a singular value of {top:.3g}; at most "
                    f"{MAX_ENTRY:g} (the level's QP squares it)"
                )
            z = Vt[:rank].T @ ((U[:, :rank].T @ residual) / sigma[:rank])
            unseen = Vt[rank:]
            free = unseen.T if Z is None else Z @ unseen.T
            candidate = x + (z if Z is None else Z @ z)
            scale = top * top
        else:
            AZ, residual, unseen, candidate, scale = A, b, None, x, 1.0
            free = np.eye(n) if Z is None else Z
        if not G.shape[0] or bool((G @ candidate <= limit).all()):
            return candidate, free, 0
        if not qp:
            return None
        # The least-squares step breaks a row: the level's QP in (z, w).
        basis = np.eye(n) if Z is None else Z
        r, m = basis.shape[1], own_h.size
        P = np.zeros((r + m, r + m))
        regularised = np.eye(r) if unseen is None else unseen.T @ unseen
        P[:r, :r] = AZ.T @ AZ + self.regularization * scale * regularised
        P[r:, r:] = np.eye(m)
        c = np.zeros(r + m)
        c[:r] = -(AZ.T @ residual)
        rows = np.zeros((G.shape[0], r + m))
        rows[:, :r] = G @ basis
        held = G.shape[0] - m
        rows[held:, r:] = -np.eye(m)
        bound = limit - G @ x
        bound[held:] = own_h - G[held:] @ x  # its own rows ask for h itself
        y = self._solve_qp(QuadraticProgram(P, c, rows, bound), level.name)
        return x + basis @ y[:r], free, 1

    def _solve_qp(self, problem: QuadraticProgram, level: str) -> np.ndarray:
        """The backend's minimiser; its failure is reported as the backend's.

        Raises:
            QPBackendError: The backend failed on the QP (feasible by construction).
        """
        try:
            return self.qp.solve(problem)
        except QPError as error:
            name = getattr(self.qp, "name", type(self.qp).__name__)
            raise QPBackendError(
                f"QP backend '{name}' failed on level '{level}' ({error.status}); the "
                "level's QP keeps a slack on its own rows and holds the rows above at what "
                "they reached, so it has a solution: this is the backend's failure, not an "
                "infeasible stack (the active-set backends 'quadprog' and 'daqp' are exact)",
                problem,
                error.status,
                name,
                level,
            ) from None

    def _smallest(
        self,
        x: np.ndarray,
        Z: np.ndarray | None,
        G: np.ndarray,
        limit: np.ndarray,
        qp: bool = True,
    ) -> tuple[np.ndarray, int] | None:
        """The x that leaves the smallest ‖x‖ in what every level left free.

        Without ``qp``, None where a QP is needed.
        """
        if Z is None:
            candidate = np.zeros_like(x)
            basis = np.eye(x.size)
        else:
            candidate = x - Z @ (Z.T @ x)
            basis = Z
        if not G.shape[0] or bool((G @ candidate <= limit).all()):
            return candidate, 0
        if not qp:
            return None
        r = basis.shape[1]
        problem = QuadraticProgram(np.eye(r), basis.T @ x, G @ basis, limit - G @ x)
        return x + basis @ self._solve_qp(problem, "smallest x"), 1


def _kkt_rows(
    levels: Sequence[TaskRows], rows: list[tuple[np.ndarray, np.ndarray]]
) -> list[LevelRows]:
    """Each level's equality rows and its inequality rows (bounds included), for the proof."""
    return [LevelRows(lv.A, lv.b, G, h) for lv, (G, h) in zip(levels, rows, strict=True)]


def _stack(rows: list[tuple[np.ndarray, np.ndarray]], n: int) -> tuple[np.ndarray, np.ndarray]:
    """Every level's (G, h) stacked (one array each; no copy when one level has rows)."""
    filled = [(G, h) for G, h in rows if h.size]
    if not filled:
        return np.zeros((0, n)), np.zeros(0)
    if len(filled) == 1:
        return filled[0][0], filled[0][1]
    return np.vstack([G for G, _ in filled]), np.concatenate([h for _, h in filled])


def _svd(matrix: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """U, σ, Vᵀ of ``matrix`` (full), :func:`toolkit.linalg.svd`."""
    return linalg_svd(matrix, True)
