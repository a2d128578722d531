r"""The closed loop every tracking task shares (eqs. 5.2–5.6 of the thesis).

A tracking task measures a task variable r(q) with Jacobian J and J̇q̇, and has a
desired r_d(t) with ṙ_d and r̈_d. With e = r_d − r (5.5):

- velocity level (closed-loop inverse kinematics): v = ṙ_d + K e;
- acceleration level, from ë + c₁ė + c₂e = 0 (5.4):

.. math:: J \ddot q = \ddot r_d - \dot J \dot q + c_1 \dot e + c_2 e = h

A subclass gives :meth:`TrackingTask.value`, :meth:`TrackingTask.jacobian`,
:meth:`TrackingTask.jdot_qdot` and :meth:`TrackingTask.desired`, and may override
:meth:`TrackingTask.difference` (an angle is compared on the circle) and
:meth:`TrackingTask.rate` (ṙ = q̇ when J = I). The loop itself is written once, here, for
the tip position, tip pose, point and joint reference tasks.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from toolkit import arrays
from toolkit.errors import InputError
from toolkit.watched import Watched

if TYPE_CHECKING:
    from toolkit.kinematics.configuration import Configuration


def _vector(values: np.ndarray, what: str) -> np.ndarray:
    """A task value r or r_d (:func:`toolkit.arrays.vector`)."""
    return arrays.vector(values, f"the task's {what} value", error=InputError)


class TrackingTask(Watched):
    """A task variable that follows a desired value (base of the tip, pose, point and joint tasks).

    Args:
        name: The task's name.
        gain: K of the velocity level [1/time unit].
        c1: c₁ of (5.4) [1/time unit].
        c2: c₂ of (5.4) [1/time unit²].

    The gains are watched (:mod:`toolkit.watched`): a cache of them is read again when one
    is set.
    """

    _watched = frozenset({"gain", "c1", "c2"})

    def __init__(self, name: str, gain: float, c1: float, c2: float) -> None:
        for key, value in (("gain", gain), ("c1", c1), ("c2", c2)):
            if not (np.isfinite(value) and value >= 0.0):
                raise InputError(f"task '{name}' {key} must be finite and >= 0, got {value!r}")
        self.name = name
        self.gain, self.c1, self.c2 = float(gain), float(c1), float(c2)

    def value(self, state: Configuration) -> np.ndarray:
        """r(q) of the task variable."""
        raise NotImplementedError

    def jacobian(self, state: Configuration) -> np.ndarray:
        """J = ∂r/∂q, (m, n)."""
        raise NotImplementedError

    def jdot_qdot(self, state: Configuration) -> np.ndarray:
        """J̇q̇ (m,): the task acceleration when q̈ = 0."""
        raise NotImplementedError

    def rate(self, state: Configuration) -> np.ndarray:
        """ṙ = J q̇ (m,) of the task variable (5.2)."""
        return self.jacobian(state) @ state.qd

    def desired(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """r_d, ṙ_d, r̈_d at time t."""
        raise NotImplementedError

    def difference(self, desired: np.ndarray, actual: np.ndarray) -> np.ndarray:
        """r_d − r (a subclass compares angles on the circle)."""
        return _vector(desired, "desired") - _vector(actual, "actual")

    def error(self, state: Configuration, t: float) -> np.ndarray:
        """E = r_d(t) − r(q) (5.5)."""
        return self.difference(self.desired(t)[0], self.value(state))

    def error_rate(self, state: Configuration, t: float) -> np.ndarray:
        """ė = ṙ_d − J q̇."""
        return self.desired(t)[1] - self.rate(state)

    def velocity_target(self, state: Configuration, t: float) -> np.ndarray:
        """ṙ_d + K e."""
        r_d, rd_d, _ = self.desired(t)
        return rd_d + self.gain * self.difference(r_d, self.value(state))

    def acceleration_target(self, state: Configuration, t: float) -> np.ndarray:
        """The right-hand side h = r̈_d − J̇q̇ + c₁ė + c₂e (5.6, with r̈_d)."""
        r_d, rd_d, rdd_d = self.desired(t)
        e = self.difference(r_d, self.value(state))
        e_rate = rd_d - self.rate(state)
        return rdd_d - self.jdot_qdot(state) + self.c1 * e_rate + self.c2 * e
