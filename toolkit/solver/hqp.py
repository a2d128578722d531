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

The formulation never calls a QP library: each QP is a
:class:`~toolkit.solver.qp_backends.QuadraticProgram` record handed to a
:class:`~toolkit.solver.qp_backends.QPBackend`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from toolkit.errors import InputError
from toolkit.solver.qp_backends import QPBackend, QuadraticProgram, backend

#: The smallest positive normal float (np.finfo is slow to ask on every call).
_TINY = float(np.finfo(float).tiny)


def _finite(array: np.ndarray) -> bool:
    """Whether every entry is finite (a finite sum says so, unless the sum overflowed)."""
    return math.isfinite(array.sum()) or bool(np.isfinite(array).all())


def _norm(vector: np.ndarray) -> float:
    """‖v‖ as ``np.linalg.norm`` computes it for a real vector, √(v·v)."""
    return math.sqrt(float(vector @ vector))


def _matrix(values: npt.ArrayLike | None, n: int, what: str) -> np.ndarray:
    if values is None:
        return np.zeros((0, n))
    array = np.array(values, dtype=float)
    if array.ndim == 1 and array.size == n:
        array = array.reshape(1, n)
    if array.ndim != 2 or array.shape[1] != n:
        raise InputError(f"{what} has shape {array.shape}, expected (rows, {n})")
    return array


def _vector(values: npt.ArrayLike | None, size: int, what: str) -> np.ndarray:
    if values is None:
        return np.zeros(size)
    array = np.array(values, dtype=float).reshape(-1)
    if array.size != size:
        raise InputError(f"{what} has {array.size} entries, expected {size}")
    return array


@dataclass(frozen=True)
class HQPLevel:
    """One level: A x = b, G x ≤ h and lower ≤ x ≤ upper, all in the least-squares sense.

    Attributes:
        A: (m_eq, n) equality rows.
        b: (m_eq,) their targets.
        G: (m_in, n) inequality rows.
        h: (m_in,) their bounds.
        lower: (n,) lower bounds on x (−inf where none), or None.
        upper: (n,) upper bounds on x (+inf where none), or None.
        name: What the level is, for the record.
    """

    A: np.ndarray
    b: np.ndarray
    G: np.ndarray
    h: np.ndarray
    lower: np.ndarray | None = None
    upper: np.ndarray | None = None
    name: str = ""

    @classmethod
    def build(
        cls,
        n: int,
        A: npt.ArrayLike | None = None,
        b: npt.ArrayLike | None = None,
        G: npt.ArrayLike | None = None,
        h: npt.ArrayLike | None = None,
        lower: npt.ArrayLike | None = None,
        upper: npt.ArrayLike | None = None,
        name: str = "",
    ) -> HQPLevel:
        """A checked level for x ∈ Rⁿ (any part may be omitted).

        Raises:
            InputError: Shapes that do not fit n, non-finite rows or targets, NaN bounds,
                or a lower bound above an upper one.
        """
        A_ = _matrix(A, n, f"level '{name}' A")
        G_ = _matrix(G, n, f"level '{name}' G")
        b_ = _vector(b, A_.shape[0], f"level '{name}' b")
        h_ = _vector(h, G_.shape[0], f"level '{name}' h")
        for what, array in (("A", A_), ("b", b_), ("G", G_), ("h", h_)):
            if not _finite(array):
                raise InputError(f"level '{name}': {what} has non-finite entries")
        lo = None if lower is None else _vector(lower, n, f"level '{name}' lower")
        up = None if upper is None else _vector(upper, n, f"level '{name}' upper")
        for what, bound in (("lower", lo), ("upper", up)):
            if bound is not None and np.any(np.isnan(bound)):
                raise InputError(f"level '{name}': {what} bound has NaN entries")
        if lo is not None and up is not None and np.any(lo > up):
            i = int(np.flatnonzero(lo > up)[0])
            raise InputError(
                f"level '{name}': lower bound {lo[i]!r} > upper bound {up[i]!r} for x[{i}]"
            )
        return cls(A_, b_, G_, h_, lo, up, name)

    @property
    def n(self) -> int:
        """Number of variables."""
        return int(self.A.shape[1])

    def inequality_rows(self) -> tuple[np.ndarray, np.ndarray]:
        """G and h with the finite bounds appended as rows (x ≤ u and −x ≤ −l)."""
        if self.lower is None and self.upper is None:
            return self.G, self.h
        rows, limits = [self.G], [self.h]
        eye = np.eye(self.n)
        if self.upper is not None:
            keep = np.isfinite(self.upper)
            rows.append(eye[keep])
            limits.append(self.upper[keep])
        if self.lower is not None:
            keep = np.isfinite(self.lower)
            rows.append(-eye[keep])
            limits.append(-self.lower[keep])
        return np.vstack(rows), np.concatenate(limits)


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
    """The solution and each level's slack.

    Attributes:
        x: The joint velocities or accelerations.
        slacks: One :class:`LevelSlack` per level, highest priority first.
        qp_solves: How many QPs the backend solved (0 when no inequality bound any level).
    """

    x: np.ndarray
    slacks: tuple[LevelSlack, ...]
    qp_solves: int = field(default=0)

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


class HierarchicalQP:
    """Solve :class:`HQPLevel` s in strict priority order.

    Args:
        qp: The QP backend, or its name (see :mod:`toolkit.solver.qp_backends`).
        rcond: Relative tolerance of the rank of each level's projected equality rows
            (as :class:`~toolkit.solver.pseudoinverse.PseudoInverse`).
        regularization: Weight of ½‖z‖² on the directions a level's cost does not see,
            relative to the level's largest squared singular value (dimensionless).
        tolerance: Feasibility tolerance of inequality rows, relative to max(1, |h|).
    """

    def __init__(
        self,
        qp: QPBackend | str = "quadprog",
        rcond: float = 1e-10,
        regularization: float = 1e-9,
        tolerance: float = 1e-9,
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

    def solve(self, levels: Sequence[HQPLevel], n: int) -> HQPSolution:
        """Solve ``levels`` (highest priority first) for x ∈ Rⁿ.

        Raises:
            InputError: A level built for another n.
            QPError: The backend failed on a level's QP.
        """
        for level in levels:
            if level.n != n:
                raise InputError(f"level '{level.name}' has {level.n} columns, expected {n}")
        x = np.zeros(n)
        Z = np.eye(n)
        held_G = np.zeros((0, n))
        held_h = np.zeros(0)
        solves = 0
        rows = [level.inequality_rows() for level in levels]
        for level, (G, h) in zip(levels, rows, strict=True):
            if Z.shape[1] > 0:
                step, Z, solved = self._level(level.A, level.b, G, h, x, Z, held_G, held_h)
                solves += solved
                x = x + step
                # A backend meets the held rows to its own tolerance: hold what it reached,
                # with room, so that a row is never exactly tight (degenerate) below.
                held_h = np.maximum(held_h, held_G @ x + self._slack_room(held_h))
            achieved = G @ x
            held_G = np.vstack([held_G, G])
            held_h = np.concatenate([held_h, np.maximum(h, achieved) + self._slack_room(h)])
        if Z.shape[1] > 0:
            z, solved = self._smallest(x, Z, held_G, held_h)
            solves += solved
            x = x + Z @ z
        slacks = tuple(
            LevelSlack(
                level.name,
                level.A @ x - level.b,
                np.maximum(G @ x - h, 0.0),
                max(1.0, _norm(level.b), _norm(h)),
            )
            for level, (G, h) in zip(levels, rows, strict=True)
        )
        return HQPSolution(x, slacks, solves)

    # --- one level -----------------------------------------------------------------

    def _slack_room(self, h: np.ndarray) -> np.ndarray:
        return self.tolerance * np.maximum(1.0, np.abs(h))

    def _feasible(self, G: np.ndarray, h: np.ndarray, x: np.ndarray) -> bool:
        if h.size == 0:
            return True
        return bool((G @ x <= h + self._slack_room(h)).all())

    def _level(
        self,
        A: np.ndarray,
        b: np.ndarray,
        G: np.ndarray,
        h: np.ndarray,
        x: np.ndarray,
        Z: np.ndarray,
        held_G: np.ndarray,
        held_h: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray, int]:
        """One level: the step in x, the basis Z of what it leaves free, and the QPs solved."""
        r = Z.shape[1]
        AZ = A @ Z
        residual = b - A @ x
        if AZ.shape[0]:
            U, sigma, Vt = np.linalg.svd(AZ, full_matrices=True)
            top = max(float(sigma[0]), _TINY)
            rank = int(np.count_nonzero(sigma > self.rcond * top))
            inverse = 1.0 / sigma[:rank]
            z = Vt[:rank].T @ (inverse * (U[:, :rank].T @ residual))
            scale = top**2
        else:
            Vt, rank, z, scale = np.eye(r), 0, np.zeros(r), 1.0
        unseen = Vt[rank:]
        free = Z @ unseen.T if rank else Z
        step = Z @ z
        candidate = x + step
        if self._feasible(G, h, candidate) and self._feasible(held_G, held_h, candidate):
            return step, free, 0
        m = h.size
        P = np.zeros((r + m, r + m))
        P[:r, :r] = AZ.T @ AZ + self.regularization * scale * (unseen.T @ unseen)
        P[r:, r:] = np.eye(m)
        c = np.concatenate([-(AZ.T @ residual), np.zeros(m)])
        own = np.hstack([G @ Z, -np.eye(m)])
        held = np.hstack([held_G @ Z, np.zeros((held_G.shape[0], m))])
        problem = QuadraticProgram(
            P, c, np.vstack([own, held]), np.concatenate([h - G @ x, held_h - held_G @ x])
        )
        y = self.qp.solve(problem)
        return Z @ y[:r], free, 1

    def _smallest(
        self, x: np.ndarray, Z: np.ndarray, held_G: np.ndarray, held_h: np.ndarray
    ) -> tuple[np.ndarray, int]:
        """The step that leaves the smallest ‖x‖ in what every level left free."""
        z = -(Z.T @ x)
        if self._feasible(held_G, held_h, x + Z @ z):
            return z, 0
        r = Z.shape[1]
        problem = QuadraticProgram(np.eye(r), Z.T @ x, held_G @ Z, held_h - held_G @ x)
        return self.qp.solve(problem), 1
