r"""Dissipation function D, eq. (5.14) of the thesis.

.. math:: D = \tfrac12 k_D \sum_{i=1}^{n} \dot\theta_i^2
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

import numpy as np

from toolkit.potentials.base import Violation, require_gain
from toolkit.watched import Watched

if TYPE_CHECKING:
    from toolkit.kinematics.configuration import Configuration


class Dissipation(Watched):
    """D of eq. (5.14); its gradient is taken with respect to q̇ (``variable = "qd"``).

    Args:
        gain: k_D [J s/rad², in the thesis kg m²/min].
    """

    name = "dissipation"
    variable: Literal["q", "qd"] = "qd"

    _watched = frozenset({"gain"})

    def __init__(self, gain: float) -> None:
        self.gain = require_gain(gain, "k_D")

    def violations(self, state: Configuration) -> tuple[Violation, ...]:
        """None: D is defined everywhere."""
        return ()

    def value(self, state: Configuration) -> float:
        """D [W]."""
        return 0.5 * self.gain * float(state.qd @ state.qd)

    def gradient(self, state: Configuration) -> np.ndarray:
        """∂D/∂q̇ = k_D q̇ [N m]."""
        return self.gain * np.array(state.qd)
