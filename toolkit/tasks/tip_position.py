r"""First priority: the tip follows a trajectory, eqs. (5.2)–(5.6) of the thesis.

Velocity level (closed-loop inverse kinematics): v = ṙ_d + K e.

Acceleration level: the closed loop ë + c₁ė + c₂e = 0 (5.4) with e = r_d − r (5.5) needs

.. math:: J_1 \ddot\theta = \ddot r_d - \dot J_1 \dot\theta + c_1 \dot e + c_2 e = h_1

The thesis prints ṙ_d in (5.6) where r̈_d belongs (substitute ë = r̈_d − J̇θ̇ − Jθ̈ into
(5.4)); we implement the correct form.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from toolkit import compiled
from toolkit.errors import InputError
from toolkit.trajectories.base import Path, sample

if TYPE_CHECKING:
    from toolkit.kinematics.configuration import Configuration


class TipPositionTask:
    """r₁ = (x_tip, y_tip) tracks ``trajectory``.

    Args:
        trajectory: r_d(t) in plane coordinates [m]: any path (line, arc, polyline, spline).
        gain: K of the velocity level [1/time unit].
        c1: c₁ of (5.4) [1/time unit].
        c2: c₂ of (5.4) [1/time unit²].
    """

    name = "tip_position"

    def __init__(
        self, trajectory: Path, gain: float = 10.0, c1: float = 50.0, c2: float = 100.0
    ) -> None:
        for key, value in (("gain", gain), ("c1", c1), ("c2", c2)):
            if not (np.isfinite(value) and value >= 0.0):
                raise InputError(f"tip task {key} must be finite and >= 0, got {value!r}")
        if trajectory.start.shape != (2,):
            raise InputError("the tip trajectory must be in plane coordinates (x, y)")
        self.trajectory = trajectory
        self.gain, self.c1, self.c2 = float(gain), float(c1), float(c2)

    def error(self, state: Configuration, t: float) -> np.ndarray:
        """E = r_d(t) − r (5.5) [m]."""
        return self.trajectory.position(t) - state.tip_position

    def error_rate(self, state: Configuration, t: float) -> np.ndarray:
        """ė = ṙ_d − J₁θ̇ [m per time unit]."""
        return self.trajectory.velocity(t) - state.tip_jacobian @ state.qd

    def jacobian(self, state: Configuration) -> np.ndarray:
        """J₁, (2, n)."""
        return state.tip_jacobian

    def velocity_target(self, state: Configuration, t: float) -> np.ndarray:
        """ṙ_d + K e."""
        if compiled.kernels() is not None:
            r, rd, _ = sample(self.trajectory, t)
            return rd + self.gain * (r - state.tip_position)
        return self.trajectory.velocity(t) + self.gain * self.error(state, t)

    def acceleration_target(self, state: Configuration, t: float) -> np.ndarray:
        """h₁ = r̈_d − J̇₁θ̇ + c₁ė + c₂e (5.6, with r̈_d).

        On the compiled path from one sample of the path and
        ``_step_kernels.tracking_acceleration``.
        """
        kernels = compiled.kernels()
        if kernels is not None:
            r, rd, rdd = sample(self.trajectory, t)
            return kernels.tracking_acceleration(
                r,
                rd,
                rdd,
                state.tip_position,
                state.tip_jacobian,
                state.qd,
                state.tip_jdot_qdot,
                self.c1,
                self.c2,
            )
        return (
            self.trajectory.acceleration(t)
            - state.tip_jdot_qdot
            + self.c1 * self.error_rate(state, t)
            + self.c2 * self.error(state, t)
        )
