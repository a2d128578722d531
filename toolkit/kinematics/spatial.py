"""Small 3-D helpers used on hot paths (numpy's ``cross`` costs tens of µs per call)."""

from __future__ import annotations

import numpy as np


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The cross product a × b of 3-vectors (or of stacks of them along the last axis)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def point_jacobian_from_frame(J6: np.ndarray, offset: np.ndarray) -> np.ndarray:
    r"""Linear Jacobian (3, n) of a point at ``offset`` from a frame with Jacobian ``J6``.

    ``J6`` is a 6×n LOCAL_WORLD_ALIGNED Jacobian (linear rows first) of the frame's origin;
    the point's velocity is v + ω × r, so its Jacobian is

    .. math:: J_p = J_v + J_\omega \times r \quad\text{(column by column)}
    """
    Jw = J6[3:]
    r = offset
    return J6[:3] + np.array(
        [Jw[1] * r[2] - Jw[2] * r[1], Jw[2] * r[0] - Jw[0] * r[2], Jw[0] * r[1] - Jw[1] * r[0]]
    )
