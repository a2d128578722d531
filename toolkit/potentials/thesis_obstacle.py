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
import numpy.typing as npt

from toolkit import arrays
from toolkit.errors import InputError
from toolkit.obstacles.shapes import Circle, Obstacle, Rectangle
from toolkit.potentials.base import Violation, require_domain, require_gain
from toolkit.watched import Watched

if TYPE_CHECKING:
    from toolkit.kinematics.configuration import Configuration

#: The superquadric exponent of eq. (5.15).
EXPONENT = 8


def contour(obstacle: Rectangle | Circle, point: np.ndarray) -> tuple[float, np.ndarray]:
    """C_o(p) of eq. (5.15) and its gradient ∂C_o/∂p [1/m] at a plane point.

    Raises:
        InputError: A point that is not 2 real numbers.
    """
    point = arrays.vector(point, "point", 2, error=InputError)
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


def _rows(values: list[npt.ArrayLike], width: int, what: str) -> np.ndarray:
    """(k, ``width``) float64 rows of the obstacles' numbers.

    Raises:
        InputError: Entries that are not real numbers.
    """
    if not values:
        return np.zeros((0, width))
    rows = [arrays.vector(value, f"obstacle {what}", error=InputError) for value in values]
    return arrays.floats(
        np.vstack(rows), f"obstacle {what}", shape=(len(rows), width), error=InputError
    )


class ThesisObstaclePotential(Watched):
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

    _watched = frozenset({"gain"})  # the obstacles are fixed when it is made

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
        circles = np.array([isinstance(o, Circle) for o in active], dtype=bool)
        self._rectangles = np.flatnonzero(~circles)
        self._circles = np.flatnonzero(circles)
        rectangles = [o for o in active if isinstance(o, Rectangle)]
        discs = [o for o in active if isinstance(o, Circle)]
        # Rectangles: centre c, rotation R (plane ← rectangle), 1 / half-sizes.
        self._rectangle_centers = _rows([o.center for o in rectangles], 2, "rectangle centres")
        rotations = _rows([o.rotation for o in rectangles], 4, "rotations").reshape(-1, 2, 2)
        self._r00, self._r01 = rotations[:, 0, 0], rotations[:, 0, 1]
        self._r10, self._r11 = rotations[:, 1, 0], rotations[:, 1, 1]
        self._inverse_half = _rows([2.0 / o.size for o in rectangles], 2, "rectangle sizes")
        # Circles: centre c and 1 / r².
        self._circle_centers = _rows([o.center for o in discs], 2, "circle centres")
        self._inverse_r2 = _rows([1.0 / o.radius**2 for o in discs], 1, "radii").reshape(-1)

    def contour_constants(self) -> tuple[tuple[float, ...], ...]:
        """The constants of each C_o (5.15), one row per active obstacle in order.

        (0, c₁, c₂, R₀₀, R₀₁, R₁₀, R₁₁, 2/L, 2/H) for a rectangle (centre [m], rotation
        plane ← rectangle, inverse half sizes [1/m]) and (1, c₁, c₂, 1/r², 0, 0, 0, 0, 0) for
        a circle: the numbers this potential evaluates (the fused step reads them).
        """
        rows: list[tuple[float, ...]] = [()] * len(self.obstacles)
        for r, column in enumerate(self._rectangles.tolist()):
            rows[column] = (
                0.0,
                *self._rectangle_centers[r].tolist(),
                float(self._r00[r]),
                float(self._r01[r]),
                float(self._r10[r]),
                float(self._r11[r]),
                *self._inverse_half[r].tolist(),
            )
        for c, column in enumerate(self._circles.tolist()):
            inverse = float(self._inverse_r2[c])
            rows[column] = (
                1.0,
                *self._circle_centers[c].tolist(),
                inverse,
                0.0,
                0.0,
                0.0,
                0.0,
                0.0,
            )
        return tuple(rows)

    def _evaluate(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """C_o and ∂C_o/∂p at every point and obstacle: (P, O) and (P, O, 2) [1/m].

        The same numbers as :func:`contour`, for all pairs at once: for a rectangle
        s = Rᵀ(p − c)/(L/2, H/2), C = Σ s⁸ and ∇C = R (8 s⁷/(L/2, H/2)); for a circle
        ρ² = |p − c|²/r², C = ρ⁸ and ∇C = 8 ρ⁶ (p − c)/r².
        """
        P = points.shape[0]
        value = np.empty((P, len(self.obstacles)))
        gradient = np.empty((P, len(self.obstacles), 2))
        if self._rectangles.size:
            # Elementwise 2×2 products (a stacked matmul would call BLAS once per pair).
            R = self._rectangles.size
            x = points[:, None, 0] - self._rectangle_centers[:, 0]
            y = points[:, None, 1] - self._rectangle_centers[:, 1]
            scaled = np.empty((P, R, 2))
            scaled[..., 0] = (x * self._r00 + y * self._r10) * self._inverse_half[:, 0]
            scaled[..., 1] = (x * self._r01 + y * self._r11) * self._inverse_half[:, 1]
            s2 = scaled * scaled
            s4 = s2 * s2
            local = (EXPONENT * s4 * s2 * scaled) * self._inverse_half
            local_x, local_y = local[..., 0], local[..., 1]
            if self._circles.size:  # rectangles and circles: fill the rectangles' columns
                value[:, self._rectangles] = (s4 * s4).sum(axis=-1)
                rotated = np.empty((P, R, 2))
            else:
                value = (s4 * s4).sum(axis=-1)
                rotated = gradient
            rotated[..., 0] = self._r00 * local_x + self._r01 * local_y
            rotated[..., 1] = self._r10 * local_x + self._r11 * local_y
            if self._circles.size:
                gradient[:, self._rectangles] = rotated
        if self._circles.size:
            offset = points[:, None, :] - self._circle_centers
            rho2 = (offset * offset).sum(axis=-1) * self._inverse_r2
            rho4 = rho2 * rho2
            value[:, self._circles] = rho4 * rho4
            gradient[:, self._circles] = (EXPONENT * rho4 * rho2 * self._inverse_r2)[
                ..., None
            ] * offset
        return value, gradient

    def _contours(self, state: Configuration) -> tuple[np.ndarray, np.ndarray]:
        """C_o(p_i) (n, O) and ∂C_o/∂p (n, O, 2), once per state."""
        return state.cached(
            (id(self), "contours"), lambda: self._evaluate(state.midpoint_positions)
        )

    def contours(self, state: Configuration) -> np.ndarray:
        """C_o(p_i) for every midpoint i and active obstacle o, (n, O)."""
        return self._contours(state)[0]

    def violations(self, state: Configuration) -> tuple[Violation, ...]:
        """Midpoints with C_o <= 1 (inside or on an obstacle's contour)."""
        values = self.contours(state)
        inside = values <= 1.0
        if not inside.any():
            return ()
        links = state.model.link_names
        return tuple(
            Violation(
                self.name,
                f"midpoint of '{links[i]}' in obstacle '{self.obstacles[k].name}'",
                values[i, k],
                1.0,
            )
            for i, k in zip(*np.nonzero(inside), strict=True)
        )

    def value(self, state: Configuration) -> float:
        """P_o [J]."""
        require_domain(self, state)
        return self.gain * float(np.sum(1.0 / (self.contours(state) - 1.0)))

    def gradient(self, state: Configuration) -> np.ndarray:
        """∂P_o/∂θ = −k_o Σ (C_o − 1)⁻² ∇C_oᵀ J_{p_i} [J/rad], eq. (5.12)."""
        require_domain(self, state)
        values, gradients = self._contours(state)
        if values.size == 0:
            return np.zeros(state.model.dof)
        forces = np.einsum("po,pok->pk", self.gain / (values - 1.0) ** 2, gradients)
        return -np.einsum("pk,pkn->n", forces, state.midpoint_jacobians)
