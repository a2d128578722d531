"""The one helper that checks every analytic derivative against central differences."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

#: Central-difference step [units of x].
STEP = 1e-6


def numerical_jacobian(
    function: Callable[[np.ndarray], np.ndarray], x: np.ndarray, step: float = STEP
) -> np.ndarray:
    """Central-difference Jacobian of ``function`` at ``x``: (len(f(x)), len(x))."""
    x = np.asarray(x, dtype=float)
    columns = []
    for i in range(x.size):
        dx = np.zeros_like(x)
        dx[i] = step
        columns.append(
            (np.atleast_1d(function(x + dx)) - np.atleast_1d(function(x - dx))) / (2.0 * step)
        )
    return np.column_stack(columns)


def assert_jacobian(
    function: Callable[[np.ndarray], np.ndarray],
    analytic: np.ndarray,
    x: np.ndarray,
    tolerance: float = 1e-6,
    step: float = STEP,
) -> None:
    """Fail unless ``analytic`` equals the central-difference Jacobian (inf-norm, relative)."""
    numeric = numerical_jacobian(function, x, step)
    analytic = np.atleast_2d(analytic)
    assert analytic.shape == numeric.shape, (analytic.shape, numeric.shape)
    scale = max(1.0, float(np.max(np.abs(numeric))))
    error = float(np.max(np.abs(analytic - numeric))) / scale
    assert error < tolerance, (
        f"analytic vs finite differences: error {error:.3e}\n{analytic}\n{numeric}"
    )
