"""An exact lexicographic reference for the tests, written apart from the solver's code.

From a guess x̃ it reads each level's tight and violated inequality rows, solves the equality
hierarchy they make with scipy (``lstsq``, ``null_space``), and proves the result optimal
level by level: the gradient of f_k = ½‖A_k x − b_k‖² + ½‖max(G_k x − h_k, 0)‖² must be
−(Eᵀν + Tᵀμ) with μ ≥ 0 (E: rows above that keep their values, T: tight rows above), which
is checked by non-negative least squares on the part of the gradient E does not span. A
proven x has the exact lexicographic slacks, whatever guess it came from.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import lstsq, null_space, orth
from scipy.optimize import nnls


def _rows(levels):
    return [(level.A, level.b, *level.inequality_rows()) for level in levels]


def _kkt(gradient, held_eq, held_in, tolerance):
    scale = max(1.0, float(np.linalg.norm(gradient)))
    if held_eq:
        Q = orth(np.vstack(held_eq).T)
        gradient = gradient - Q @ (Q.T @ gradient)
    if not held_in:
        return float(np.linalg.norm(gradient)) <= tolerance * scale
    T = np.vstack(held_in).T
    if held_eq:
        T = T - Q @ (Q.T @ T)
    _, misfit = nnls(T, -gradient)
    return misfit <= tolerance * scale


def exact_reference(levels, n, guess, room=1e-5, tolerance=1e-9):
    """The proven lexicographic optimum from ``guess``'s active rows, or None."""
    rows = _rows(levels)
    active = []
    for _, _, G, h in rows:
        r = G @ guess - h
        scale = room * np.maximum(1.0, np.abs(h))
        active.append((np.abs(r) <= scale, r > scale))
    x, Z = np.zeros(n), np.eye(n)
    for (A, b, G, h), (tight, violated) in zip(rows, active, strict=True):
        for M, t in (
            (G[tight], h[tight]),
            (np.vstack([A, G[violated]]), np.concatenate([b, h[violated]])),
        ):
            if t.size and Z.shape[1]:
                z = lstsq(M @ Z, t - M @ x)[0]
                x = x + Z @ z
                N = null_space(M @ Z, rcond=1e-10)
                Z = Z @ N
    smallest = Z.shape[1] > 0
    if smallest:
        x = x - Z @ (Z.T @ x)
    held_eq, held_in = [], []
    for (A, b, G, h), (tight, violated) in zip(rows, active, strict=True):
        r = G @ x - h
        scale = tolerance * np.maximum(1.0, np.abs(h))
        inactive = ~(tight | violated)
        if np.any(np.abs(r[tight]) > scale[tight]) or np.any(r[violated] <= 0):
            return None
        if np.any(r[inactive] > scale[inactive]):
            return None
        gradient = A.T @ (A @ x - b) + G[violated].T @ r[violated]
        if not _kkt(gradient, held_eq, held_in, tolerance):
            return None
        held_eq += [A, G[violated]]
        held_in.append(G[tight])
    if smallest and not _kkt(x, held_eq, held_in, tolerance):
        return None
    return x
