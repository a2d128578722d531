r"""The exact lexicographic solution of a hierarchy from a guess of its active rows, and its proof.

A guess x̃ (from DAQP's hierarchical mode, or from the sequential level QPs, which meet their
rows to a tolerance only) says which inequality rows of each level are *tight*
(|g_i x̃ − h_i| ≤ τ max(1, |h_i|)) and which are *violated* (g_i x̃ − h_i above that).
With those fixed, the hierarchy is one of equality rows only, solved exactly by recursive
null-space least squares [Kanoun et al. 2011, sec. III]: at level k, first its tight rows
as hard equalities, then its equality rows and violated rows in the least-squares sense,

.. math::
    x \leftarrow x + Z (M Z)^{+}(t - M x), \qquad Z \leftarrow Z\,\mathcal{N}(M Z)

(M the rows, t their targets, Z an orthonormal basis of what the levels above leave free);
whatever is left goes to the smallest ‖x‖.

:func:`certify` then proves, from x alone, that x is the lexicographic optimum: level k's
cost f_k(x) = ½‖A_k x − b_k‖² + ½‖max(G_k x − h_k, 0)‖² is stationary on the set the levels
above leave optimal, i.e. its gradient is −(Eᵀν + Tᵀμ) with μ ≥ 0 (KKT of a convex QP with
linear constraints), where E holds the rows above that must keep their values (equality
rows, violated rows) and T the tight inequality rows above. By induction over the levels
x is then optimal for each in turn: its slacks are the exact ones, whatever made the guess.
A wrong guess fails the proof (a row it calls inactive is broken, a multiplier of a tight row
is negative, the gradient is not in the span), and the caller falls back.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from toolkit.linalg import is_shared_identity
from toolkit.linalg import svd as linalg_svd

#: Relative tolerance of a tight row in the guess (the level QPs hold the rows above with a
#: room of 1e-9 and a regularisation that moves a row by up to ~1e-6; DAQP meets its rows to
#: its ``primal_tol``, 1e-6). A row the guess misreads fails the proof, never the answer.
GUESS_TOLERANCE = 1e-5
#: Relative tolerance of the proof: a row the solution breaks, a stationarity residual, a
#: negative multiplier of a tight row (each relative to the size of what it is compared to).
PROOF_TOLERANCE = 1e-9


@dataclass(frozen=True)
class LevelRows:
    """One level's rows, as the proof and the exact pass read them.

    Attributes:
        A: (m_eq, n) equality rows.
        b: (m_eq,) their targets.
        G: (m_in, n) inequality rows, bounds included.
        h: (m_in,) their limits.
    """

    A: np.ndarray
    b: np.ndarray
    G: np.ndarray
    h: np.ndarray


@dataclass(frozen=True)
class ActiveRows:
    """Which inequality rows of one level are tight and which are violated.

    Attributes:
        tight: Boolean mask of the tight rows.
        violated: Boolean mask of the violated rows.
        any_tight: Whether some row is tight.
        any_violated: Whether some row is violated.
    """

    tight: np.ndarray
    violated: np.ndarray
    any_tight: bool
    any_violated: bool


_NONE = ActiveRows(np.zeros(0, dtype=bool), np.zeros(0, dtype=bool), False, False)


def classify(
    levels: Sequence[LevelRows], x: np.ndarray, tolerance: float = GUESS_TOLERANCE
) -> list[ActiveRows]:
    """Each level's tight and violated rows at a guess x (relative ``tolerance``)."""
    out = []
    for level in levels:
        if level.h.size:
            residual = level.G @ x - level.h
            room = tolerance * np.maximum(1.0, np.abs(level.h))
            tight, violated = np.abs(residual) <= room, residual > room
            out.append(ActiveRows(tight, violated, bool(tight.any()), bool(violated.any())))
        else:
            out.append(_NONE)
    return out


def _svd(matrix: np.ndarray, full: int = 1) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """U, σ, Vᵀ of ``matrix``, :func:`toolkit.linalg.svd` (full or thin)."""
    return linalg_svd(matrix, bool(full))


def _impose(
    rows: np.ndarray,
    targets: np.ndarray,
    x: np.ndarray,
    Z: np.ndarray | None,
    rcond: float,
) -> tuple[np.ndarray, np.ndarray]:
    """The new x = x + Z (M Z)⁺(t − M x), and the basis Z 𝒩(M Z) of what the rows leave free."""
    if Z is not None and is_shared_identity(rows):  # M Z = Z: orthonormal, sees everything
        return x + Z @ (Z.T @ (targets - x)), Z[:, :0]
    MZ = rows if Z is None else rows @ Z
    U, sigma, Vt = _svd(MZ)
    top = float(sigma[0]) if sigma.size else 0.0
    rank = int(np.count_nonzero(sigma > rcond * top)) if top > 0.0 else 0
    z = Vt[:rank].T @ ((U[:, :rank].T @ (targets - rows @ x)) / sigma[:rank])
    if Z is None:
        return x + z, Vt[rank:].T
    return x + Z @ z, Z @ Vt[rank:].T


def exact_pass(
    levels: Sequence[LevelRows], active: Sequence[ActiveRows], n: int, rcond: float = 1e-10
) -> tuple[np.ndarray, bool]:
    """The lexicographic solution of the equality hierarchy that ``active`` makes.

    Returns:
        x, and whether some freedom was left for the smallest ‖x‖ (then the proof has one
        more stage: ½‖x‖² stationary on what every level holds).
    """
    x = np.zeros(n)
    Z: np.ndarray | None = None
    for level, rows in zip(levels, active, strict=True):
        if Z is not None and Z.shape[1] == 0:
            return x, False
        if rows.any_tight:
            x, Z = _impose(level.G[rows.tight], level.h[rows.tight], x, Z, rcond)
            if Z.shape[1] == 0:
                return x, False
        if rows.any_violated:
            M = np.vstack([level.A, level.G[rows.violated]])
            t = np.concatenate([level.b, level.h[rows.violated]])
        else:
            M, t = level.A, level.b
        if t.size:
            if Z is None and is_shared_identity(M):
                x, Z = t.copy(), M[:, :0]
            else:
                x, Z = _impose(M, t, x, Z, rcond)
    if Z is None:
        return np.zeros(n), True
    if Z.shape[1] == 0:
        return x, False
    return x - Z @ (Z.T @ x), True


def certify(
    levels: Sequence[LevelRows],
    active: Sequence[ActiveRows],
    x: np.ndarray,
    smallest: bool,
    tolerance: float = PROOF_TOLERANCE,
) -> bool:
    """Whether x is provably the lexicographic optimum (KKT of every level; module doc).

    Args:
        levels: The levels, highest priority first.
        active: Each level's tight and violated rows, as the exact pass took them.
        x: The candidate.
        smallest: Whether the smallest ‖x‖ took some freedom (its stage is checked too).
        tolerance: Relative tolerance of every test.
    """
    held_eq: list[np.ndarray] = []  # rows above that keep their values
    held_in: list[np.ndarray] = []  # tight rows above (multiplier ≥ 0)
    for level, rows in zip(levels, active, strict=True):
        gradient = None
        if level.b.size:
            gradient = (
                (x - level.b)
                if is_shared_identity(level.A)
                else level.A.T @ (level.A @ x - level.b)
            )
        if level.h.size:
            residual = level.G @ x - level.h
            room = tolerance * np.maximum(1.0, np.abs(level.h))
            broken = np.where(
                rows.tight,
                np.abs(residual) > room,
                np.where(rows.violated, residual <= 0.0, residual > room),
            )
            if broken.any():
                return False
            if rows.any_violated:
                pull = level.G[rows.violated].T @ residual[rows.violated]
                gradient = pull if gradient is None else gradient + pull
        if gradient is not None and not _stationary(gradient, held_eq, held_in, tolerance):
            return False
        if level.b.size:
            held_eq.append(level.A)
        if rows.any_violated:
            held_eq.append(level.G[rows.violated])
        if rows.any_tight:
            held_in.append(level.G[rows.tight])
    return not smallest or _stationary(x.copy(), held_eq, held_in, tolerance)


def _stationary(
    gradient: np.ndarray,
    held_eq: list[np.ndarray],
    held_in: list[np.ndarray],
    tolerance: float,
) -> bool:
    """Whether −gradient = Eᵀν + Tᵀμ with μ ≥ 0, to ``tolerance`` relative to ‖gradient‖.

    E is projected out (an orthonormal basis of its row space, by SVD); the rest is
    non-negative least squares (Lawson–Hanson) in μ, whose misfit decides. The multipliers of
    tight rows are not unique where the rows above are dependent (more tight rows than
    freedom, often): NNLS finds non-negative ones whenever they exist.
    """
    size = math.sqrt(float(gradient @ gradient))
    if size == 0.0:
        return True
    scale = tolerance * max(1.0, size)
    target = -gradient
    rows = None
    if held_in:
        rows = (np.vstack(held_in) if len(held_in) > 1 else held_in[0]).T
    if held_eq:
        E = np.vstack(held_eq) if len(held_eq) > 1 else held_eq[0]
        U, sigma, _ = _svd(E.T, 0)
        top = float(sigma[0]) if sigma.size else 0.0
        Q = U[:, : int(np.count_nonzero(sigma > 1e-12 * top))] if top > 0.0 else U[:, :0]
        target = target - Q @ (Q.T @ target)
        if rows is not None:
            rows = rows - Q @ (Q.T @ rows)
    if rows is None:
        return math.sqrt(float(target @ target)) <= scale
    from scipy.optimize import nnls  # about 0.2 s to import: only where a proof needs it

    _, misfit = nnls(rows, target)
    return bool(misfit <= scale)


def prove(
    levels: Sequence[LevelRows], guess: np.ndarray, rcond: float = 1e-10
) -> np.ndarray | None:
    """The exact lexicographic x from ``guess``'s active rows, or None if it is not proven.

    :func:`classify`, :func:`exact_pass`, then :func:`certify`.
    """
    # Rows near the largest magnitudes (1e150) may overflow the pass: such an x is not
    # finite and is not proven (NaN would pass the comparisons of the proof unseen).
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        active = classify(levels, guess)
        x, smallest = exact_pass(levels, active, guess.size, rcond)
        if not math.isfinite(float(x @ x)):
            return None
        return x if certify(levels, active, x, smallest) else None
