r"""First priority: the tip follows a trajectory, eqs. (5.2)–(5.6) of the thesis.

The task variable is r₁ = (x_tip, y_tip) with J₁ and J̇₁θ̇ of the tip; the closed loop is
the one of every tracking task (:mod:`toolkit.tasks.tracking`):

Velocity level (closed-loop inverse kinematics): v = ṙ_d + K e.

Acceleration level: the closed loop ë + c₁ė + c₂e = 0 (5.4) with e = r_d − r (5.5) needs

.. math:: J_1 \ddot\theta = \ddot r_d - \dot J_1 \dot\theta + c_1 \dot e + c_2 e = h_1

The thesis prints ṙ_d in (5.6) where r̈_d belongs (substitute ë = r̈_d − J̇θ̇ − Jθ̈ into
(5.4)); we implement the correct form.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from toolkit.errors import InputError
from toolkit.tasks.tracking import TrackingTask
from toolkit.trajectories.base import Path, sample

if TYPE_CHECKING:
    from toolkit.kinematics.configuration import Configuration


class TipPositionTask(TrackingTask):
    """r₁ = (x_tip, y_tip) tracks ``trajectory``.

    Args:
        trajectory: r_d(t) in plane coordinates [m]: any path (line, arc, polyline, spline).
        gain: K of the velocity level [1/time unit].
        c1: c₁ of (5.4) [1/time unit].
        c2: c₂ of (5.4) [1/time unit²].

    Raises:
        InputError: A gain that is negative or not finite, or a path not in (x, y).
    """

    _watched = TrackingTask._watched | {"trajectory"}

    def __init__(
        self, trajectory: Path, gain: float = 10.0, c1: float = 50.0, c2: float = 100.0
    ) -> None:
        super().__init__("tip_position", gain, c1, c2)
        if trajectory.start.shape != (2,):
            raise InputError("the tip trajectory must be in plane coordinates (x, y)")
        self.trajectory = trajectory

    def value(self, state: Configuration) -> np.ndarray:
        """r₁ = (x_tip, y_tip) [m]."""
        return state.tip_position

    def jacobian(self, state: Configuration) -> np.ndarray:
        """J₁, (2, n) [m/rad]."""
        return state.tip_jacobian

    def jdot_qdot(self, state: Configuration) -> np.ndarray:
        """J̇₁θ̇ (2,) [m per time unit²]."""
        return state.tip_jdot_qdot

    def desired(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """r_d, ṙ_d, r̈_d at time t, from one sample of the path.

        Units: [m], [m per time unit], [m per time unit²].
        """
        return sample(self.trajectory, t)
