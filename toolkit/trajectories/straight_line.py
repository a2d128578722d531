r"""Straight-line tip trajectories, eqs. (4.21)–(4.24) of the thesis.

``"cubic"``: rest to rest, r(t) = r₀ + (r_f − r₀) s(τ) with τ = t/T and
s = 3τ² − 2τ³ (4.24): zero velocity at both ends.
``"linear"``: constant velocity (r_f − r₀)/T (section 5.3.1).

Before t = 0 the trajectory rests at its start and after t = T at its end; on the closed
interval [0, T] the profile's own formulas hold (so an integrator stage at t = 0 or t = T
sees the moving profile, not the rest on either side). Times are in the scenario's time
unit (the thesis uses minutes), positions in metres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
import numpy.typing as npt

from toolkit.errors import InputError


@dataclass(frozen=True)
class StraightLine:
    """A straight line from ``start`` to ``end`` in ``duration``.

    Attributes:
        start: r(0) [m].
        end: r(T) [m].
        duration: T [time unit], positive.
        profile: ``"cubic"`` (4.24) or ``"linear"``.
    """

    start: np.ndarray
    end: np.ndarray
    duration: float
    profile: Literal["cubic", "linear"] = "cubic"

    def __post_init__(self) -> None:
        for key in ("start", "end"):
            value = np.array(getattr(self, key), dtype=float).reshape(-1)
            if value.size < 1 or not np.all(np.isfinite(value)):
                raise InputError(f"trajectory {key} must be finite coordinates [m], got {value!r}")
            value.setflags(write=False)
            object.__setattr__(self, key, value)
        if self.start.shape != self.end.shape:
            raise InputError("trajectory start and end must have the same length")
        if not (math.isfinite(self.duration) and self.duration > 0.0):
            raise InputError(f"trajectory duration must be positive, got {self.duration!r}")
        if self.profile not in ("cubic", "linear"):
            raise InputError(f"profile must be 'cubic' or 'linear', got {self.profile!r}")

    def _shape(self, t: float) -> tuple[float, float, float]:
        """s, ds/dt, d²s/dt² at time t."""
        T = self.duration
        if t < 0.0 or t > T:
            return (0.0 if t < 0.0 else 1.0), 0.0, 0.0
        tau = t / T
        if self.profile == "linear":
            return tau, 1.0 / T, 0.0
        return 3 * tau**2 - 2 * tau**3, (6 * tau - 6 * tau**2) / T, (6 - 12 * tau) / T**2

    def position(self, t: float) -> np.ndarray:
        """r_d(t) [m]."""
        s, _, _ = self._shape(t)
        return self.start + (self.end - self.start) * s

    def velocity(self, t: float) -> np.ndarray:
        """ṙ_d(t) [m per time unit]."""
        _, ds, _ = self._shape(t)
        return (self.end - self.start) * ds

    def acceleration(self, t: float) -> np.ndarray:
        """r̈_d(t) [m per time unit²]."""
        _, _, dds = self._shape(t)
        return (self.end - self.start) * dds


def straight_line(
    start: npt.ArrayLike,
    end: npt.ArrayLike,
    duration: float,
    profile: Literal["cubic", "linear"] = "cubic",
) -> StraightLine:
    """A :class:`StraightLine` from array-likes."""
    return StraightLine(np.asarray(start, float), np.asarray(end, float), float(duration), profile)
