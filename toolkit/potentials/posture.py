r"""Posture potential: a quadratic pull towards a reference configuration.

.. math:: P_q = \tfrac12 k \lVert q - q_{\mathrm{ref}} \rVert^2, \qquad
          \frac{\partial P_q}{\partial q} = k (q - q_{\mathrm{ref}})

With the potential task's J₂ = I this is the posture task of differential-IK libraries
(pink's ``PostureTask``), projected into the tip task's null space.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

import numpy as np
import numpy.typing as npt

from toolkit.errors import InputError
from toolkit.potentials.base import Violation, as_floats, require_gain

if TYPE_CHECKING:
    from toolkit.kinematics.configuration import Configuration


class PosturePotential:
    """½ k ‖q − q_ref‖²: defined everywhere, minimal at the reference.

    Args:
        reference: q_ref, one entry per joint [rad].
        gain: k [J/rad²].
    """

    name = "posture"
    variable: Literal["q", "qd"] = "q"

    def __init__(self, reference: npt.ArrayLike, gain: float = 1.0) -> None:
        values = as_floats(reference, "the posture reference").reshape(-1)
        if not np.all(np.isfinite(values)):
            raise InputError(f"the posture reference must be finite [rad], got {values.tolist()}")
        values.setflags(write=False)
        self.reference = values
        self.gain = require_gain(gain, "the posture gain")

    def _offset(self, state: Configuration) -> np.ndarray:
        if state.q.size != self.reference.size:
            raise InputError(
                f"the posture reference has {self.reference.size} entries; the arm has "
                f"{state.q.size} joints"
            )
        return state.q - self.reference

    def violations(self, state: Configuration) -> tuple[Violation, ...]:
        """None: the potential is defined everywhere."""
        return ()

    def value(self, state: Configuration) -> float:
        """P_q [J]."""
        offset = self._offset(state)
        return 0.5 * self.gain * float(offset @ offset)

    def gradient(self, state: Configuration) -> np.ndarray:
        """∂P_q/∂q = k (q − q_ref) [J/rad]."""
        return self.gain * self._offset(state)
