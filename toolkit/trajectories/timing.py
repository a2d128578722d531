r"""Timing laws: how far along a path, s ∈ [0, 1], the tip is at time t.

``"cubic"``: rest to rest, s = 3τ² − 2τ³ with τ = t/T (eq. 4.24 of the thesis).
``"linear"``: constant speed, s = τ (section 5.3.1).
``"trapezoidal"``: rest to rest with a trapezoidal speed: constant acceleration for the
first fraction α of T, constant speed v = 1/((1 − α)T), constant deceleration for the
last α T (α = :data:`TRAPEZOID_RAMP`):

.. math::

    s(t) = \begin{cases}
        \tfrac12 a t^2 & 0 \le t < \alpha T \\
        v (t - \tfrac12 \alpha T) & \alpha T \le t \le (1 - \alpha) T \\
        1 - \tfrac12 a (T - t)^2 & (1 - \alpha) T < t \le T
    \end{cases}, \qquad a = \frac{v}{\alpha T}

Before t = 0 the law rests at s = 0 and after T at s = 1; on [0, T] its own formulas hold.
Times are in the scenario's time unit. A time that is not a Python or numpy float (an
integer, a float32, a 0-d array in the other byte order) is read by
:mod:`toolkit.arrays` first, so that the law is always evaluated in float64; a boolean,
complex number or string is an :class:`~toolkit.errors.InputError` naming it.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
import numpy.typing as npt

from toolkit import arrays
from toolkit.errors import InputError
from toolkit.trajectories.bounds import check_duration

#: The timing laws a path may use.
TIMING_LAWS = ("cubic", "linear", "trapezoidal")
#: Fraction α of the duration spent accelerating (and decelerating) by ``"trapezoidal"``.
TRAPEZOID_RAMP = 0.25

Law = Literal["cubic", "linear", "trapezoidal"]


def check_timing(duration: float, law: str) -> float:
    """Refuse a duration out of range or an unknown law.

    The duration must lie in :data:`~toolkit.trajectories.bounds.DURATION_RANGE`.

    Returns:
        The duration as a float [time unit].

    Raises:
        InputError: Naming the bad value.
    """
    T = check_duration(duration)
    _check_law(law)
    return T


def _check_law(law: object) -> None:
    """Refuse anything but the name of a law in :data:`TIMING_LAWS`.

    Raises:
        InputError: Naming the value and the laws.
    """
    if not (isinstance(law, str) and law in TIMING_LAWS):
        raise InputError(f"profile must be one of {', '.join(TIMING_LAWS)}, got {law!r}")


def _time(value: npt.ArrayLike, what: str) -> float:
    """A time [time unit] as a float, by :func:`toolkit.arrays.floats` (one real number).

    Raises:
        InputError: Not one real number, naming ``what``.
    """
    array = arrays.floats(value, what, error=InputError, expected="one real number (a time)")
    if array.ndim:
        raise InputError(f"{what} must be one real number (a time), got {value!r}")
    return float(array)


def timing(t: float, duration: float, law: str) -> tuple[float, float, float]:
    """s, ds/dt [1/time unit], d²s/dt² [1/time unit²] at time t of a law over ``duration``.

    Args:
        t: The time [time unit].
        duration: T [time unit] (checked by the paths that call it: :func:`check_timing`).
        law: One of :data:`TIMING_LAWS`.

    Raises:
        InputError: A time or duration that is not one real number, or an unknown law.
    """
    if not (isinstance(t, float) and isinstance(duration, float)):  # a float64 passes
        t, duration = _time(t, "the time t"), _time(duration, "the duration")
    T = duration
    if t < 0.0 or t > T:
        return (0.0 if t < 0.0 else 1.0), 0.0, 0.0
    tau = t / T
    if law == "linear":
        return tau, 1.0 / T, 0.0
    if law == "cubic":
        return 3 * tau**2 - 2 * tau**3, (6 * tau - 6 * tau**2) / T, (6 - 12 * tau) / T**2
    if law != "trapezoidal":
        _check_law(law)
    alpha = TRAPEZOID_RAMP
    v = 1.0 / ((1.0 - alpha) * T)
    a = v / (alpha * T)
    ramp = alpha * T
    if t < ramp:
        return 0.5 * a * t * t, a * t, a
    if t <= T - ramp:
        return v * (t - 0.5 * ramp), v, 0.0
    rest = T - t
    return 1.0 - 0.5 * a * rest * rest, a * rest, -a


def positions(times: np.ndarray, duration: float, law: str) -> np.ndarray:
    """s(t) at every time of an array: :func:`timing`'s first value, computed on the array.

    The same formulas as :func:`timing`, term for term, so each value is :func:`timing`'s to
    the rounding of numpy's powers (a few units in the last place).

    Args:
        times: The times [time unit], a float64 array of any shape.
        duration: T [time unit] (checked by the caller: :func:`check_timing`).
        law: One of :data:`TIMING_LAWS`.

    Raises:
        InputError: An unknown law.
    """
    _check_law(law)
    T = float(duration)
    t = np.clip(np.asarray(times, dtype=float), 0.0, T)
    tau = t / T
    if law == "linear":
        return tau
    if law == "cubic":
        return 3 * tau**2 - 2 * tau**3
    alpha = TRAPEZOID_RAMP
    v = 1.0 / ((1.0 - alpha) * T)
    a = v / (alpha * T)
    ramp = alpha * T
    rest = T - t
    return np.where(
        t < ramp,
        0.5 * a * t * t,
        np.where(t <= T - ramp, v * (t - 0.5 * ramp), 1.0 - 0.5 * a * rest * rest),
    )
