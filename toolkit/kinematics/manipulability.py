r"""Yoshikawa's manipulability w = sqrt(det(J₁J₁ᵀ)) of a 2×n tip Jacobian and its gradient.

Eq. (5.16) of the thesis. The pieces :class:`~toolkit.kinematics.Configuration` caches
per state: the Gram matrix of J₁ in a form without cancellation (:func:`tip_gram`), the
weights W with ∂w/∂q_k = Σ W ⊙ ∂J₁/∂q_k (:func:`manipulability_weights`), and that
contraction in O(n) for a chain of revolute joints (:func:`revolute_contraction`).
"""

from __future__ import annotations

import math

import numpy as np


def tip_gram(J: np.ndarray) -> tuple[float, float, float, float] | None:
    """(a, b, c, w) of J₁J₁ᵀ = [[a, b], [b, c]] and w = √(ac − b²), or None.

    ac − b² is summed as Lagrange's identity Σ_{i<j} (x_i y_j − x_j y_i)² of the rows x, y
    of J₁ (no cancellation), so w and W = w(J₁⁺)ᵀ = adj(J₁J₁ᵀ)J₁/w of
    :func:`manipulability_weights` carry relative errors of about ε σ₁/σ₂, as the SVD
    does. None (the SVD takes over) for n < 2 and for σ₂/σ₁ < 10⁻⁶, i.e.
    ac − b² < 10⁻¹² (a + c)², with the exact singularity ac − b² = 0 among them.

    Args:
        J: (2, n) the tip Jacobian J₁ [m/rad].

    Returns:
        (a, b, c, w) [m², m², m², m²], or None.
    """
    if J.shape[1] < 2:
        return None
    x, y = J[0], J[1]
    a, b, c = float(x @ x), float(x @ y), float(y @ y)
    minors = np.outer(x, y)
    minors -= minors.T
    det = 0.5 * float(np.einsum("ij,ij->", minors, minors))
    if not det > 1e-12 * (a + c) ** 2:
        return None
    return a, b, c, math.sqrt(det)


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
