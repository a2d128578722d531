r"""Second priority from potentials: r₂ = θ, J₂ = I.

Velocity level, gradient projection (4.18): ṙ₂ = −k ∂P/∂θ, so
θ̇ = J₁⁺ṙ₁ + (I − J₁⁺J₁)(−k ∂P/∂θ).

Acceleration level, the dynamic potential method (5.8)–(5.10): the torque
τ = −(∂P/∂θ + ∂D/∂θ̇)ᵀ applied to the free arm (5.1 b) gives

.. math:: \ddot r_2 = -M^{-1}(\theta)\Big\{\Big(\frac{\partial P}{\partial\theta}
          + \frac{\partial D}{\partial\dot\theta}\Big)^T + c(\theta, \dot\theta)\Big\}

which the solver projects into the null space of the tip task (5.10).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from toolkit.errors import InputError
from toolkit.linalg import identity
from toolkit.potentials.base import Potential
from toolkit.watched import Watched

if TYPE_CHECKING:
    from toolkit.kinematics.configuration import Configuration


class PotentialTask(Watched):
    """θ follows the descent of Σ P (and, at acceleration level, the damping of D).

    Args:
        potentials: Potentials with ``variable == "q"`` (summed).
        dissipation: Potentials with ``variable == "qd"`` (summed), acceleration level.
        gain: k of the velocity level [1/time unit per unit of ∂P/∂θ].
        name: Task name.
    """

    _watched = frozenset({"potentials", "dissipation", "gain"})

    def __init__(
        self,
        potentials: Sequence[Potential],
        dissipation: Sequence[Potential] = (),
        gain: float = 1.0,
        name: str = "potentials",
    ) -> None:
        if any(p.variable != "q" for p in potentials):
            raise InputError("potentials must be functions of q; pass dissipations separately")
        if any(d.variable != "qd" for d in dissipation):
            raise InputError("dissipations must be functions of q̇")
        if not (np.isfinite(gain) and gain >= 0.0):
            raise InputError(f"the potential task gain must be finite and >= 0, got {gain!r}")
        self.potentials = tuple(potentials)
        self.dissipation = tuple(dissipation)
        self.gain = float(gain)
        self.name = name

    def potential_gradient(self, state: Configuration) -> np.ndarray:
        """Σ ∂P/∂θ."""
        total = np.zeros(state.q.size)
        for potential in self.potentials:
            total += potential.gradient(state)
        return total

    def error(self, state: Configuration, t: float) -> np.ndarray:
        """−Σ ∂P/∂θ: the descent direction (zero at a minimum of P)."""
        return -self.potential_gradient(state)

    def jacobian(self, state: Configuration) -> np.ndarray:
        """J₂ = I (the solver's read-only identity, which it recognises without a look)."""
        return identity(state.q.size)

    def velocity_target(self, state: Configuration, t: float) -> np.ndarray:
        """ṙ₂ = −k ∂P/∂θ (4.18)."""
        return -self.gain * self.potential_gradient(state)

    def acceleration_target(self, state: Configuration, t: float) -> np.ndarray:
        """r̈₂ of (5.9): −M⁻¹(∂P/∂θ + ∂D/∂θ̇ + c), by ABA with τ = −(∂P/∂θ + ∂D/∂θ̇)."""
        force = self.potential_gradient(state)
        for dissipation in self.dissipation:
            force = force + dissipation.gradient(state)
        return state.free_acceleration(-force)
