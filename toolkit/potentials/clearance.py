r"""Clearance potential on the true signed distance of whole links (FIRAS-style).

.. math::
    P_c = \sum_{i,o:\ d_{io} < d_0} \tfrac12 \eta \Big(\frac1{d_{io}} - \frac1{d_0}\Big)^2,
    \qquad \frac{\partial P_c}{\partial q} = -\sum \eta \Big(\frac1{d} - \frac1{d_0}\Big)
    \frac{1}{d^2} \frac{\partial d}{\partial q}

d_io is coal's signed distance between link i's capsule and active obstacle o (the whole
link, not its midpoint) and ∂d/∂q comes from the witness point and normal (see
:mod:`toolkit.collision.scene`). The potential and its gradient vanish (with zero slope)
beyond the influence distance d₀ and grow without bound as d → 0; d ≤ 0 (touching or
overlapping) is outside the domain and is reported as a violation.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

import numpy as np

from toolkit import compiled
from toolkit.errors import InputError
from toolkit.potentials.base import Violation, as_floats, require_domain, require_gain

if TYPE_CHECKING:
    from toolkit.kinematics.configuration import Configuration


class ClearancePotential:
    """FIRAS barrier on the true link–obstacle distances, summed over the active pairs.

    Args:
        gain: η [J m²].
        influence: d₀, the distance beyond which an obstacle exerts nothing [m].
    """

    name = "clearance"
    variable: Literal["q", "qd"] = "q"

    def __init__(self, gain: float, influence: float = 0.15) -> None:
        distance = as_floats(influence, "the influence distance d0")
        if distance.shape != () or not (np.isfinite(distance) and distance > 0.0):
            raise InputError(f"the influence distance d0 must be positive [m], got {influence!r}")
        self.gain = require_gain(gain, "the clearance gain η")
        self.influence = float(influence)
        self._scene: object = None
        self._mask = np.zeros(0, dtype=bool)

    def _active(self, state: Configuration) -> np.ndarray:
        scene = state.scene
        if scene is None:
            raise InputError("the clearance potential needs a configuration with a collision scene")
        if self._scene is not scene:  # a scene's obstacles never change: one mask per scene
            self._mask = np.array([o.active for o in scene.obstacles], dtype=bool)
            self._scene = scene
        return self._mask

    def violations(self, state: Configuration) -> tuple[Violation, ...]:
        """Active pairs with d <= 0 (touching or overlapping)."""
        active = self._active(state)
        if compiled.kernels() is not None:
            near = state.near_distances(self.influence)
            if not ((near.distance <= 0.0) & active[None, :]).any():
                return ()
        distances = state.distances
        touching = (distances.distance <= 0.0) & active[None, :]
        if not touching.any():
            return ()
        return tuple(
            Violation(
                self.name,
                f"link '{distances.link_names[i]}' and obstacle '{distances.obstacle_names[k]}'",
                float(distances.distance[i, k]),
                0.0,
            )
            for i, k in zip(*np.nonzero(touching), strict=True)
        )

    def _near(self, state: Configuration) -> tuple[np.ndarray, np.ndarray]:
        """The distances d and ∂d/∂q of the active pairs with d < d₀, link-major.

        On the compiled path from :meth:`Configuration.near_distances` (witness points of
        the near pairs only), otherwise from every pair's :attr:`Configuration.distances`.
        """
        active = self._active(state)
        if compiled.kernels() is not None:
            near = state.near_distances(self.influence)
            keep = active[near.rows % active.size]
            return near.distance.reshape(-1)[near.rows[keep]], near.gradient[keep]
        distances = state.distances
        d = distances.distance[:, active]
        gradient = distances.gradient[:, active]
        near = d < self.influence
        return d[near], gradient[near]

    def value(self, state: Configuration) -> float:
        """P_c [J]."""
        require_domain(self, state)
        d, _ = self._near(state)
        return 0.5 * self.gain * float(np.sum((1.0 / d - 1.0 / self.influence) ** 2))

    def gradient(self, state: Configuration) -> np.ndarray:
        """∂P_c/∂q [J/rad]."""
        require_domain(self, state)
        d, dd_dq = self._near(state)
        weights = -self.gain * (1.0 / d - 1.0 / self.influence) / d**2
        return weights @ dd_dq if d.size else np.zeros(state.model.dof)
