r"""Joint position, velocity and torque limits as inequality rows (bounds on q̇ or q̈).

Velocity level, with step h = ``dt``: the joint speed limit |q̇| ≤ q̇_max, and the position
limits as a first-order barrier that one explicit step of h can never cross,

.. math:: -\gamma_q (q - q_{\min}) \le \dot q \le \gamma_q (q_{\max} - q),
          \qquad \gamma_q h \le 1

(q + h q̇ ≤ q_max whenever q̇ ≤ (q_max − q)/h; γ_q = 1/h is the least conservative).

Acceleration level: the position limits as the second-order barrier d̈ + k₁ḋ + k₂d ≥ 0 on
d = q_max − q and d = q − q_min, the speed limit as q̇ + q̈/γ_v within ±q̇_max (γ_v h ≤ 1:
one step of h never exceeds it), and optionally the torque τ = M q̈ + c + g within ±τ_max
(eq. 5.1 b).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from toolkit import arrays
from toolkit.errors import InputError
from toolkit.watched import Watched

if TYPE_CHECKING:
    from toolkit.kinematics.configuration import Configuration


def _limits(values: npt.ArrayLike | None, n: int, what: str) -> np.ndarray | None:
    """``values`` as n positive limits (one value for every joint, too), read-only; or None."""
    if values is None:
        return None
    array = arrays.vector(
        values, f"joint bounds {what}", copy=True, error=InputError, expected=f"{n} positive values"
    )
    if array.size == 1:
        array = np.full(n, float(array[0]))
    if array.shape != (n,) or np.any(np.isnan(array)) or np.any(array <= 0.0):
        raise InputError(f"joint bounds {what} must be {n} positive values, got {values!r}")
    return _frozen(array)


def _frozen(array: np.ndarray) -> np.ndarray:
    """``array`` made read-only."""
    array.setflags(write=False)
    return array


def _ordered(lower: np.ndarray, upper: np.ndarray) -> None:
    """Raise unless lower < upper entry by entry, one value per joint."""
    if upper.shape != lower.shape or np.any(~(lower < upper)):
        raise InputError(
            f"joint bounds: lower {lower.tolist()} must be below upper "
            f"{upper.tolist()}, one value per joint"
        )


class JointBounds(Watched):
    """Position limits, and optionally speed and torque limits, of every joint.

    Args:
        lower: q_min per joint [rad or m].
        upper: q_max per joint [rad or m].
        dt: The integration step h [time unit]; the gains below must satisfy γ h ≤ 1.
        velocity_limit: q̇_max per joint (or one for all) [rad per time unit], or None.
        torque_limit: τ_max per joint (or one for all) [N m], or None (acceleration level).
        gamma: γ_q of the velocity-level position barrier [1/time unit] (default 1/h).
        velocity_gamma: γ_v of the acceleration-level speed limit [1/time unit] (default 1/h).
        k1: k₁ of the acceleration-level position barrier [1/time unit].
        k2: k₂ of the acceleration-level position barrier [1/time unit²].
        name: Constraint name.
    """

    #: What the fused step reads (:mod:`toolkit.simulation.fused_plan`); the limits are
    #: read-only arrays, checked and copied again when set.
    _watched = frozenset({"lower", "upper", "velocity_limit", "torque_limit", "gamma", "dt"})

    def __init__(
        self,
        lower: npt.ArrayLike,
        upper: npt.ArrayLike,
        dt: float,
        velocity_limit: npt.ArrayLike | None = None,
        torque_limit: npt.ArrayLike | None = None,
        gamma: float | None = None,
        velocity_gamma: float | None = None,
        k1: float = 200.0,
        k2: float = 10000.0,
        name: str = "joint_bounds",
    ) -> None:
        self._lower = _frozen(
            arrays.vector(lower, "joint bounds lower", copy=True, error=InputError)
        )
        self.upper = upper
        n = self.lower.size
        if not (np.isfinite(dt) and dt > 0.0):
            raise InputError(f"joint bounds dt must be positive [time unit], got {dt!r}")
        self.dt = float(dt)
        self.velocity_limit = _limits(velocity_limit, n, "velocity_limit")
        self.torque_limit = _limits(torque_limit, n, "torque_limit")
        self.gamma = self._gain(1.0 / dt if gamma is None else gamma, "gamma")
        self.velocity_gamma = self._gain(
            1.0 / dt if velocity_gamma is None else velocity_gamma, "velocity_gamma"
        )
        for what, value in (("k1", k1), ("k2", k2)):
            if not (np.isfinite(value) and value >= 0.0):
                raise InputError(f"joint bounds {what} must be finite and >= 0, got {value!r}")
        self.k1, self.k2 = float(k1), float(k2)
        self.name = name
        self._boxes: dict[int, np.ndarray] = {}

    @property
    def lower(self) -> np.ndarray:
        """q_min per joint [rad or m] (read-only; set a new one to change it)."""
        return self._lower

    @lower.setter
    def lower(self, values: npt.ArrayLike) -> None:
        lower = arrays.vector(values, "joint bounds lower", copy=True, error=InputError)
        _ordered(lower, self._upper)
        self._lower = _frozen(lower)

    @property
    def upper(self) -> np.ndarray:
        """q_max per joint [rad or m] (read-only; set a new one to change it)."""
        return self._upper

    @upper.setter
    def upper(self, values: npt.ArrayLike) -> None:
        upper = arrays.vector(values, "joint bounds upper", copy=True, error=InputError)
        _ordered(self._lower, upper)
        self._upper = _frozen(upper)

    @property
    def velocity_limit(self) -> np.ndarray | None:
        """q̇_max per joint [rad per time unit], or None (read-only)."""
        return self._velocity_limit

    @velocity_limit.setter
    def velocity_limit(self, values: npt.ArrayLike | None) -> None:
        self._velocity_limit = _limits(values, self._lower.size, "velocity_limit")

    @property
    def torque_limit(self) -> np.ndarray | None:
        """τ_max per joint [N m], or None (read-only)."""
        return self._torque_limit

    @torque_limit.setter
    def torque_limit(self, values: npt.ArrayLike | None) -> None:
        self._torque_limit = _limits(values, self._lower.size, "torque_limit")

    def _gain(self, value: float, what: str) -> float:
        value = float(value)
        if not (np.isfinite(value) and value > 0.0):
            raise InputError(f"joint bounds {what} must be positive, got {value!r}")
        if value * self.dt > 1.0 + 1e-12:
            raise InputError(
                f"joint bounds {what} = {value!r} [1/time unit] with step dt = {self.dt!r}: "
                f"{what}·dt = {value * self.dt:.3g} > 1 lets one step cross the limit; "
                f"use {what} <= {1.0 / self.dt:.6g}"
            )
        return value

    def _box(self, n: int) -> np.ndarray:
        """[I; −I], (2n, n), made once per n and read-only."""
        box = self._boxes.get(n)
        if box is None:
            box = self._boxes[n] = np.vstack([np.eye(n), -np.eye(n)])
            box.setflags(write=False)
        return box

    def velocity_bounds(self, state: Configuration) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) bounds on q̇."""
        q = state.q
        low = -self.gamma * (q - self.lower)
        high = self.gamma * (self.upper - q)
        if self.velocity_limit is not None:
            low = np.maximum(low, -self.velocity_limit)
            high = np.minimum(high, self.velocity_limit)
        return low, high

    def acceleration_bounds(self, state: Configuration) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) bounds on q̈ (position barrier and speed limit)."""
        q, qd = state.q, state.qd
        low = -self.k1 * qd - self.k2 * (q - self.lower)
        high = -self.k1 * qd + self.k2 * (self.upper - q)
        if self.velocity_limit is not None:
            low = np.maximum(low, -self.velocity_gamma * (self.velocity_limit + qd))
            high = np.minimum(high, self.velocity_gamma * (self.velocity_limit - qd))
        return low, high

    def velocity_rows(self, state: Configuration, t: float) -> tuple[np.ndarray, np.ndarray]:
        """[I; −I] q̇ ≤ [upper; −lower]."""
        low, high = self.velocity_bounds(state)
        return self._box(low.size), np.concatenate([high, -low])

    def acceleration_rows(self, state: Configuration, t: float) -> tuple[np.ndarray, np.ndarray]:
        """[I; −I] q̈ ≤ [upper; −lower], and ±(M q̈ + c + g) ≤ τ_max with torque limits."""
        low, high = self.acceleration_bounds(state)
        if self.torque_limit is None:
            return self._box(low.size), np.concatenate([high, -low])
        eye = np.eye(low.size)
        G, h = [eye, -eye], [high, -low]
        if self.torque_limit is not None:
            M = state.mass_matrix
            bias = state.nonlinear_effects + state.gravity_torques
            G += [M, -M]
            h += [self.torque_limit - bias, self.torque_limit + bias]
        return np.vstack(G), np.concatenate(h)
