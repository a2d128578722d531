r"""Joint-limit potential P_J, eq. (5.13) of the thesis.

.. math:: P_J = k_J \sum_{i=1}^{n} \left(\theta_{i,\max}^2 - \theta_i^2\right)^{-1}
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

import numpy as np
import numpy.typing as npt

from toolkit.errors import InputError
from toolkit.potentials.base import Violation, as_floats, require_domain, require_gain
from toolkit.watched import Watched

if TYPE_CHECKING:
    from toolkit.kinematics.configuration import Configuration
    from toolkit.model.planar_model import PlanarModel


def symmetric_limits(model: PlanarModel) -> np.ndarray:
    """θ_max per joint: the model's limits made symmetric (the tighter side) [rad].

    Unbounded joints get +inf (no term in P_J).
    """
    return np.minimum(np.abs(model.lower), np.abs(model.upper))


class JointLimitPotential(Watched):
    """P_J of eq. (5.13): a barrier that grows without bound as |θ_i| → θ_i,max.

    Args:
        q_max: θ_max per joint [rad], positive; +inf for no limit.
        gain: k_J [J rad², in the thesis kg m²/min²].
    """

    name = "joint_limits"
    variable: Literal["q", "qd"] = "q"

    _watched = frozenset({"gain", "q_max"})

    def __init__(self, q_max: npt.ArrayLike, gain: float) -> None:
        self.q_max = q_max
        self.gain = require_gain(gain, "k_J")

    @property
    def q_max(self) -> np.ndarray:
        """θ_max per joint [rad], read-only; set it to change the limits (checked again)."""
        return self._q_max

    @q_max.setter
    def q_max(self, values: npt.ArrayLike) -> None:
        limits = as_floats(values, "joint limits θ_max").reshape(-1).copy()
        if np.any(~(limits > 0.0)):
            raise InputError(f"joint limits θ_max must be positive [rad], got {limits.tolist()}")
        limits.setflags(write=False)  # a constant: an in-place change would not be seen
        self._q_max = limits
        self._finite = np.isfinite(limits)
        self._q_max_squared = limits[self._finite] ** 2

    def violations(self, state: Configuration) -> tuple[Violation, ...]:
        """Joints with |θ_i| >= θ_i,max."""
        q = state.q
        outside = np.abs(q) >= self.q_max
        if not outside.any():
            return ()
        return tuple(
            Violation(self.name, f"joint '{state.model.joint_names[i]}'", abs(q[i]), self.q_max[i])
            for i in np.flatnonzero(outside)
        )

    def value(self, state: Configuration) -> float:
        """P_J [J]."""
        require_domain(self, state)
        q = state.q[self._finite]
        gap = self._q_max_squared - q * q
        return self.gain * float(np.sum(1.0 / gap))

    def gradient(self, state: Configuration) -> np.ndarray:
        """∂P_J/∂θ_i = 2 k_J θ_i (θ_max² − θ_i²)⁻² [J/rad]."""
        require_domain(self, state)
        q = state.q
        finite = self._finite
        if finite.all():
            gap = self._q_max_squared - q * q
            return 2.0 * self.gain * q / (gap * gap)
        gradient = np.zeros(q.size)
        bounded = q[finite]
        gap = self._q_max_squared - bounded * bounded
        gradient[finite] = 2.0 * self.gain * bounded / (gap * gap)
        return gradient
