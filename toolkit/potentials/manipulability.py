r"""Manipulability potential p = −w, eq. (5.16) of the thesis.

.. math:: p(\theta) = -k\,\sqrt{\det J_1 J_1^T}
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

import numpy as np

from toolkit.potentials.base import Violation, require_gain
from toolkit.watched import Watched

if TYPE_CHECKING:
    from toolkit.kinematics.configuration import Configuration


class ManipulabilityPotential(Watched):
    """p = −k w (eq. 5.16): minimising it drives the arm away from singular postures.

    Args:
        gain: k [dimensionless scale; 1 is the thesis's p].
    """

    name = "manipulability"
    variable: Literal["q", "qd"] = "q"

    _watched = frozenset({"gain"})

    def __init__(self, gain: float = 1.0) -> None:
        self.gain = require_gain(gain, "the manipulability gain")

    def violations(self, state: Configuration) -> tuple[Violation, ...]:
        """None: w is defined everywhere (it is 0 at singular postures)."""
        return ()

    def value(self, state: Configuration) -> float:
        """P = −k w [m²].

        w is :attr:`~toolkit.kinematics.configuration.Configuration.manipulability`,
        :func:`~toolkit.kinematics.manipulability.planar_manipulability` of J₁, the
        one implementation of w (eq. 5.16; a relative error of a few ε at any σ₂/σ₁).
        """
        return -self.gain * state.manipulability

    def gradient(self, state: Configuration) -> np.ndarray:
        """∂p/∂θ = −k ∂w/∂θ [m²/rad], analytic (see ``Configuration.manipulability_gradient``)."""
        return -self.gain * state.manipulability_gradient
