r"""Yoshikawa's manipulability w = sqrt(det(J₁J₁ᵀ)) of a 2×n tip Jacobian and its gradient.

Eq. (5.16) of the thesis. :func:`planar_manipulability` is the one implementation of w of
a planar (2-row) Jacobian:
:attr:`~toolkit.kinematics.configuration.Configuration.manipulability`, the batch
(:func:`~toolkit.analysis.planar_singular_values`), the measures of
:mod:`toolkit.analysis.measures` for position rows and the potential p = −w all read it,
and the fused control step (:mod:`toolkit.compiled.fused`) repeats its operations in the
same order, so every one gives the same bits from the same J₁.

The gradient needs more than w: the Gram matrix of J₁ (:func:`tip_gram`), the weights W
with ∂w/∂q_k = Σ W ⊙ ∂J₁/∂q_k (:func:`manipulability_weights`), and that contraction in
O(n) for a chain of revolute joints (:func:`revolute_contraction`).
"""

from __future__ import annotations

import functools

import numpy as np

#: 2²⁷ + 1: Veltkamp's splitting constant for float64 (53-bit significands).
_SPLIT = 134217729.0

#: Batches of at least this many Jacobians with at least this many columns take the pairs
#: one row i at a time (the same operations in the same order, in less memory).
_ROWS_FROM, _ROWS_FROM_COLUMNS = 64, 8

#: W = adj(J₁J₁ᵀ)J₁/w from the Gram matrix where w > 10⁻⁶ (a + c) (σ₂/σ₁ ≳ 10⁻⁶), the SVD below.
GRAM_THRESHOLD = 1e-6


def _split(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(hi, lo) with a = hi + lo, each of at most 26 significant bits (Veltkamp)."""
    t = _SPLIT * a
    hi = t - (t - a)
    return hi, a - hi


def _error(
    p: np.ndarray, a: tuple[np.ndarray, np.ndarray], b: tuple[np.ndarray, np.ndarray]
) -> np.ndarray:
    """The error e with p + e = a b exactly, p = fl(a b), a and b split by :func:`_split`.

    Dekker's TwoProduct without FMA: exact for |a|, |b| < 2⁹⁹⁶ whose product and error do not
    underflow (|a b| > 2⁻⁹⁶⁹).
    """
    a_hi, a_lo = a
    b_hi, b_lo = b
    return (((a_hi * b_hi - p) + a_hi * b_lo) + a_lo * b_hi) + a_lo * b_lo


@functools.lru_cache(maxsize=64)
def _pairs(n: int) -> tuple[np.ndarray, np.ndarray]:
    """(i, j) of every column pair i < j, in the order (0, 1), (0, 2), …, (1, 2), … of the sum."""
    first, second = np.triu_indices(n, 1)
    first.setflags(write=False)
    second.setflags(write=False)
    return first, second


def planar_manipulability(J: np.ndarray) -> np.ndarray:
    r"""Yoshikawa's w = √det(J Jᵀ) of (..., 2, n) Jacobians (eq. 5.16), its one implementation.

    Lagrange's identity (Cauchy–Binet for two rows x, y), each 2×2 minor from error-free
    products (Dekker's TwoProduct, so no cancellation at a singularity):

    .. math:: w = \sqrt{\textstyle\sum_{i<j} m_{ij}^2}, \qquad
        m_{ij} = x_i y_j - x_j y_i = (p_{ij} - p_{ji}) + (e_{ij} - e_{ji})

    with p + e = x_i y_j exactly. Each m_ij carries a relative error of about 2ε (plus
    ε² |x_i y_j| absolute), so w has a relative error of a few ε whatever σ₂/σ₁ (measured
    ≤ 1.5 ε against exact rational arithmetic for 10⁻¹⁴ ≤ σ₂/σ₁ ≤ 1, and at exactly
    parallel rows w = 0). The uncompensated sum, Gram–Schmidt and the SVD product all
    err by about ε σ₁/σ₂ relative; ac − b² by ε (σ₁/σ₂)².

    The terms are summed in order of the pairs (0, 1), (0, 2), …, (n−2, n−1), one after
    the other, so the fused step (:mod:`toolkit.compiled.fused`) repeats the computation
    bit for bit (it is compiled with ``-ffp-contract=off``).

    Args:
        J: (..., 2, n) Jacobians, entries below 1e290 in magnitude [m/rad].

    Returns:
        (...) w [m²]; zero for n < 2.
    """
    n = J.shape[-1]
    if n < 2:
        return np.zeros(J.shape[:-2])
    # (n, ...) columns first: each column's entries are contiguous over the batch.
    x = np.ascontiguousarray(np.moveaxis(J[..., 0, :], -1, 0))
    y = np.ascontiguousarray(np.moveaxis(J[..., 1, :], -1, 0))
    xs, ys = _split(x), _split(y)
    if x[0].size < _ROWS_FROM or n < _ROWS_FROM_COLUMNS:
        first, second = _pairs(n)  # every pair at once: few numpy calls
        blocks = [(first, second)]
    else:  # pairs (i, j > i) for one i at a time: temporaries that stay in cache
        blocks = [(np.full(n - 1 - i, i), np.arange(i + 1, n)) for i in range(n - 1)]
    det = np.zeros(x.shape[1:])
    single = det.ndim == 0  # one Jacobian: its terms summed as Python floats (IEEE doubles)
    total = 0.0
    for first, second in blocks:
        p1 = x[first] * y[second]
        p2 = x[second] * y[first]
        e1 = _error(p1, (xs[0][first], xs[1][first]), (ys[0][second], ys[1][second]))
        e2 = _error(p2, (xs[0][second], xs[1][second]), (ys[0][first], ys[1][first]))
        minors = (p1 - p2) + (e1 - e2)
        squares = minors * minors
        if single:
            for value in squares.tolist():  # one pair after the other (np.sum may reorder)
                total += value
        else:
            for term in squares:
                det += term
    return np.sqrt(np.float64(total)) if single else np.sqrt(det)


def tip_manipulability(J: np.ndarray) -> float:
    """The w of one (2, n) Jacobian [m²] (:func:`planar_manipulability`).

    Args:
        J: (2, n) the tip Jacobian J₁ [m/rad].
    """
    return float(planar_manipulability(J))


def tip_gram(J: np.ndarray, w: float) -> tuple[float, float, float, float] | None:
    """(a, b, c, w) of J₁J₁ᵀ = [[a, b], [b, c]] and w, or None where the gradient takes the SVD.

    For W = w(J₁⁺)ᵀ = adj(J₁J₁ᵀ)J₁/w of :func:`manipulability_weights`, which divides by w:
    used where w > 10⁻⁶ (a + c) (:data:`GRAM_THRESHOLD`, about σ₂/σ₁ > 10⁻⁶), where W
    carries relative errors of about ε σ₁/σ₂ like the SVD's. None (the SVD takes over) for
    n < 2 and below the threshold, with the exact singularity w = 0 among them. This switch
    is the gradient's only: w itself is :func:`planar_manipulability` everywhere.

    Args:
        J: (2, n) the tip Jacobian J₁ [m/rad].
        w: :func:`tip_manipulability` of J₁ [m²].

    Returns:
        (a, b, c, w) [m², m², m², m²], or None.
    """
    if J.shape[1] < 2:
        return None
    x, y = J[0], J[1]
    a, b, c = float(x @ x), float(x @ y), float(y @ y)
    if not w > GRAM_THRESHOLD * (a + c):
        return None
    return a, b, c, w


def manipulability_weights(
    J: np.ndarray,
    gram: tuple[float, float, float, float] | None,
    svd: tuple[np.ndarray, np.ndarray, np.ndarray] | None,
) -> np.ndarray | None:
    r"""W = Σ_i (Π_{l≠i} σ_l) u_i v_iᵀ, so that ∂w/∂q_k = Σ W ⊙ ∂J₁/∂q_k.

    .. math:: \frac{\partial w}{\partial q_k}
        = \sum_i \Big(\prod_{l \ne i} \sigma_l\Big)
          u_i^T \frac{\partial J_1}{\partial q_k} v_i

    Away from singularities W = σ₂u₁v₁ᵀ + σ₁u₂v₂ᵀ = w (J₁⁺)ᵀ = adj(J₁J₁ᵀ) J₁ / w, from the
    Gram matrix; otherwise from the SVD.

    Args:
        J: (2, n) the tip Jacobian J₁ [m/rad].
        gram: :func:`tip_gram` of J₁, or None.
        svd: (U, σ, Vᵀ) of J₁, needed when ``gram`` is None.

    Returns:
        (2, n) W [m], or None for n = 1 (w = 0 for every q).
    """
    if gram is not None:
        a, b, c, w = gram
        return np.array([[c, -b], [-b, a]]) @ J / w
    if svd is None:
        raise ValueError("the SVD of J₁ is needed where the Gram matrix is not used")
    U, sigma, Vt = svd
    if sigma.size < 2:
        return None
    others = sigma[::-1]  # Π_{l≠i} σ_l of two singular values: the other one
    return (U * others) @ Vt


def revolute_contraction(
    weights: np.ndarray, tip: np.ndarray, senses_origins: tuple[np.ndarray, np.ndarray]
) -> np.ndarray:
    r"""Σ_j W_j · ∂J_j/∂q_k of the tip for a chain of revolute joints only, in O(n).

    With a_j = s_j W_j and ∂J_j/∂q_k = −s_j s_k (p − o_{max(j,k)}) (see
    :func:`~toolkit.kinematics.planar_jacobians.point_jacobian_derivative`; every joint
    moves the tip):

    .. math:: -s_k \Big[\Big(\sum_{j \le k} a_j\Big)\cdot(p - o_k)
              + \sum_{j > k} a_j \cdot (p - o_j)\Big]

    Args:
        weights: (2, n) W of :func:`manipulability_weights`.
        tip: (2,) the tip p in plane coordinates [m].
        senses_origins: (s, o) of
            :func:`~toolkit.kinematics.planar_jacobians.joint_senses_origins`.

    Returns:
        (n,) ∂w/∂q [m²/rad].
    """
    senses, origins = senses_origins
    arms = tip - origins
    a = weights.T * senses[:, None]
    below = np.cumsum(a, axis=0)
    own = np.einsum("jk,jk->j", a, arms)
    above = np.cumsum(own[::-1])[::-1] - own
    return -senses * (np.einsum("jk,jk->j", below, arms) + above)
