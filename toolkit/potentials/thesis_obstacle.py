r"""The thesis's obstacle potential P_o at the link midpoints, eqs. (5.12) and (5.15).

.. math::
    P_o = k_o \sum_{i} \sum_{o \in \text{active}} \big(C_o(p_i) - 1\big)^{-1}, \qquad
    C_o(p) = \Big(\frac{x - CG_x}{L/2}\Big)^8 + \Big(\frac{y - CG_y}{H/2}\Big)^8

p_i are the midpoints of the links. The thesis writes the sum to 2(n − 1), which matches
its Fig. 5.1 (two obstacles and the midpoints of links 2…n); we sum over **every link's
midpoint and every active obstacle** (n × O terms), so that no link is left unguarded; a
first link that never approaches an obstacle adds a negligible term.

Rotated rectangles use the rectangle's own axes; a circle of radius r uses the
superquadric with the same exponent, C_o = (|p − c| / r)⁸. C_o ≤ 1 means the midpoint is
inside the contour: there (C_o − 1)⁻¹ changes sign and would pull the link further in, so
the state is reported as a violation (:class:`~toolkit.potentials.base.PotentialDomainError`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Literal

import numpy as np

from toolkit.errors import InputError
from toolkit.obstacles.shapes import Circle, Obstacle, Rectangle
from toolkit.potentials.base import Violation, require_domain, require_gain

if TYPE_CHECKING:
    from toolkit.kinematics.configuration import Configuration

#: The superquadric exponent of eq. (5.15).
EXPONENT = 8


def contour(obstacle: Rectangle | Circle, point: np.ndarray) -> tuple[float, np.ndarray]:
    """C_o(p) of eq. (5.15) and its gradient ∂C_o/∂p [1/m] at a plane point."""
    if isinstance(obstacle, Rectangle):
        local = obstacle.rotation.T @ (point - obstacle.center)
        scaled = local / (0.5 * obstacle.size)
        value = float(np.sum(scaled**EXPONENT))
        local_gradient = EXPONENT * scaled ** (EXPONENT - 1) / (0.5 * obstacle.size)
        return value, obstacle.rotation @ local_gradient
    offset = point - obstacle.center
    rho2 = float(offset @ offset) / obstacle.radius**2
    half = EXPONENT // 2
    value = rho2**half
    gradient = EXPONENT * rho2 ** (half - 1) * offset / obstacle.radius**2
    return value, gradient


class ThesisObstaclePotential:
    """P_o of eq. (5.12) over the link midpoints and the active obstacles.

    Args:
        obstacles: All obstacles; only the ``active`` ones contribute.
        gain: k_o [J, in the thesis kg m²/min²].

    Raises:
        InputError: A polygon among the active obstacles (eq. 5.15 is for rectangles;
            circles use the same exponent), or a negative gain.
    """

    name = "thesis_obstacles"
    variable: Literal["q", "qd"] = "q"

    def __init__(self, obstacles: Sequence[Obstacle], gain: float) -> None:
        active = tuple(o for o in obstacles if o.active)
        for obstacle in active:
            if not isinstance(obstacle, (Rectangle, Circle)):
                raise InputError(
                    f"obstacle '{obstacle.name}': the thesis potential (5.15) is defined for "
                    "rectangles and circles; use the clearance potential for polygons"
                )
        self.obstacles: tuple[Rectangle | Circle, ...] = active  # type: ignore[assignment]
        self.gain = require_gain(gain, "k_o")

    def contours(self, state: Configuration) -> np.ndarray:
        """C_o(p_i) for every midpoint i and active obstacle o, (n, O)."""
        points = state.midpoint_positions
        return np.array([[contour(o, p)[0] for o in self.obstacles] for p in points]).reshape(
            len(points), len(self.obstacles)
        )

    def violations(self, state: Configuration) -> tuple[Violation, ...]:
        """Midpoints with C_o <= 1 (inside or on an obstacle's contour)."""
        values = self.contours(state)
        links = state.model.link_names
        return tuple(
            Violation(
                self.name, f"midpoint of '{links[i]}' in obstacle '{o.name}'", values[i, k], 1.0
            )
            for i in range(values.shape[0])
            for k, o in enumerate(self.obstacles)
            if values[i, k] <= 1.0
        )

    def value(self, state: Configuration) -> float:
        """P_o [J]."""
        require_domain(self, state)
        return self.gain * float(np.sum(1.0 / (self.contours(state) - 1.0)))

    def gradient(self, state: Configuration) -> np.ndarray:
        """∂P_o/∂θ = −k_o Σ (C_o − 1)⁻² ∇C_oᵀ J_{p_i} [J/rad]."""
        require_domain(self, state)
        gradient = np.zeros(state.model.dof)
        for i, frame in enumerate(state.model.midpoint_frame_ids):
            point = state.midpoint_positions[i]
            J = state.point_jacobian(frame)
            for obstacle in self.obstacles:
                value, grad_point = contour(obstacle, point)
                gradient -= self.gain / (value - 1.0) ** 2 * (grad_point @ J)
        return gradient
