"""Linear-algebra helpers shared by the tasks and the solvers (below both).

The shared read-only identity: a task whose Jacobian is the identity
(:class:`~toolkit.tasks.PotentialTask`, J₂ = I of eq. (4.18) of the thesis) returns
:func:`identity`, and a solver recognises it by object identity
(:func:`is_shared_identity`) without reading its n² entries.
"""

from __future__ import annotations

import numpy as np

#: Read-only identities by size, made once per size.
_IDENTITIES: dict[int, np.ndarray] = {}


def identity(n: int) -> np.ndarray:
    """The read-only n×n identity, made once per n.

    Args:
        n: Size (number of joints).

    Returns:
        The same read-only ``(n, n)`` array on every call with this n.
    """
    eye = _IDENTITIES.get(n)
    if eye is None:
        eye = _IDENTITIES[n] = np.eye(n)
        eye.setflags(write=False)
    return eye


def is_shared_identity(matrix: np.ndarray) -> bool:
    """Whether ``matrix`` is the very array :func:`identity` returns for its size.

    A test of object identity, O(1): an equal copy is not the shared identity.

    Args:
        matrix: A 2-D array.

    Returns:
        True when ``matrix`` is ``identity(n)`` for its row count n.
    """
    return matrix is _IDENTITIES.get(matrix.shape[0])
