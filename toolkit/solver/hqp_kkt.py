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
from scipy.linalg.lapack import dgesdd as _dgesdd
from scipy.optimize import nnls as _nnls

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
    """Which inequality rows of one level are tight and which are violated (boolean masks)."""

    tight: np.ndarray
    violated: np.ndarray


def classify(
    levels: Sequence[LevelRows], x: np.ndarray, tolerance: float = GUESS_TOLERANCE
) -> list[ActiveRows]:
    """Each level's tight and violated rows at a guess x (relative ``tolerance``)."""
    out = []
    for level in levels:
        if level.h.size:
            residual = level.G @ x - level.h
            room = tolerance * np.maximum(1.0, np.abs(level.h))
            out.append(ActiveRows(np.abs(residual) <= room, residual > room))
        else:
            empty = np.zeros(0, dtype=bool)
            out.append(ActiveRows(empty, empty))
    return out


def _svd(matrix: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    U, sigma, Vt, info = _dgesdd(matrix, full_matrices=1)
    if info != 0:
        return np.linalg.svd(matrix, full_matrices=True)
    return U, sigma, Vt


def _impose(
    rows: np.ndarray,
    targets: np.ndarray,
    x: np.ndarray,
    Z: np.ndarray | None,
    rcond: float,
) -> tuple[np.ndarray, np.ndarray]:
    """The new x = x + Z (M Z)⁺(t − M x), and the basis Z 𝒩(M Z) of what the rows leave free."""
    MZ = rows if Z is None else rows @ Z
    U, sigma, Vt = _svd(MZ)
    rank = int(np.count_nonzero(sigma > rcond * sigma[0])) if sigma.size and sigma[0] > 0 else 0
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
        if rows.tight.any():
            x, Z = _impose(level.G[rows.tight], level.h[rows.tight], x, Z, rcond)
            if Z.shape[1] == 0:
                return x, False
        if rows.violated.any():
            M = np.vstack([level.A, level.G[rows.violated]])
            t = np.concatenate([level.b, level.h[rows.violated]])
        else:
            M, t = level.A, level.b
        if t.size:
            x, Z = _impose(M, t, x, Z, rcond)
    if Z is None:
        return np.zeros(n), True
    if Z.shape[1] == 0:
        return x, False
    return x - Z @ (Z.T @ x), True


def prove(
    levels: Sequence[LevelRows], guess: np.ndarray, rcond: float = 1e-10
) -> np.ndarray | None:
    """The exact lexicographic x from ``guess``'s active rows, or None if it is not proven.

    :func:`classify`, :func:`exact_pass`, then :func:`certify`.
    """
    active = classify(levels, guess)
    x, smallest = exact_pass(levels, active, guess.size, rcond)
    return x if certify(levels, active, x, smallest) else None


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
        gradient = level.A.T @ (level.A @ x - level.b) if level.b.size else None
        if level.h.size:
            residual = level.G @ x - level.h
            room = tolerance * np.maximum(1.0, np.abs(level.h))
            tight, violated = rows.tight, rows.violated
            broken = np.where(
                tight, np.abs(residual) > room, np.where(violated, residual <= 0.0, residual > room)
            )
            if broken.any():
                return False
            if violated.any():
                pull = level.G[violated].T @ residual[violated]
                gradient = pull if gradient is None else gradient + pull
        if gradient is not None and not _stationary(gradient, held_eq, held_in, tolerance):
            return False
        if level.b.size:
            held_eq.append(level.A)
        if level.h.size:
            if rows.violated.any():
                held_eq.append(level.G[rows.violated])
            if rows.tight.any():
                held_in.append(level.G[rows.tight])
    return not smallest or _stationary(x.copy(), held_eq, held_in, tolerance)


def _stationary(
    gradient: np.ndarray,
    held_eq: list[np.ndarray],
    held_in: list[np.ndarray],
    tolerance: float,
) -> bool:
    """Whether −gradient = Eᵀν + Tᵀμ with μ ≥ 0 (least-squares multipliers)."""
    size = math.sqrt(float(gradient @ gradient))
    if size == 0.0:
        return True
    if not held_eq and not held_in:
        return size <= tolerance
    blocks = held_eq + held_in
    C = np.vstack(blocks) if len(blocks) > 1 else blocks[0]
    U, sigma, Vt, info = _dgesdd(C.T, full_matrices=0)
    if info != 0:
        U, sigma, Vt = np.linalg.svd(C.T, full_matrices=False)
    rank = int(np.count_nonzero(sigma > 1e-12 * sigma[0])) if sigma.size and sigma[0] > 0 else 0
    projected = U[:, :rank].T @ gradient
    scale = max(1.0, size)
    misfit = gradient - U[:, :rank] @ projected  # (I − U Uᵀ) g
    if float(misfit @ misfit) > (tolerance * scale) ** 2:
        return False
    multipliers = -(Vt[:rank].T @ (projected / sigma[:rank]))
    m_eq = sum(block.shape[0] for block in held_eq)
    mu = multipliers[m_eq:]
    bound = -tolerance * max(1.0, float(np.abs(multipliers).max()))
    if not mu.size or float(mu.min()) >= bound:
        return True
    # Rows above that are dependent (more tight rows than freedom) leave the multipliers
    # non-unique: the least-squares ones may be negative where non-negative ones exist.
    # Project E out and solve for μ ≥ 0 (Lawson–Hanson NNLS).
    T = np.vstack(held_in) if len(held_in) > 1 else held_in[0]
    target, rows = -gradient, T.T
    if held_eq:
        E = np.vstack(held_eq) if len(held_eq) > 1 else held_eq[0]
        U, sigma, _ = _svd(E.T)
        rank = int(np.count_nonzero(sigma > 1e-12 * sigma[0])) if sigma.size else 0
        Q = U[:, :rank]
        target = target - Q @ (Q.T @ target)
        rows = rows - Q @ (Q.T @ rows)
    _, misfit_norm = _nnls(rows, target)
    return bool(misfit_norm <= tolerance * scale)
