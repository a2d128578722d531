"""A weighted sum of potentials of the same variable: P = Σ w_k P_k."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Literal

import numpy as np

from toolkit.errors import InputError
from toolkit.potentials.base import Potential, Violation, as_floats

if TYPE_CHECKING:
    from toolkit.kinematics.configuration import Configuration


class WeightedSum:
    """Σ w_k P_k of potentials that all take their gradient with respect to one variable.

    Args:
        terms: ``(weight, potential)`` pairs; weights finite and >= 0.
    """

    name = "weighted_sum"

    def __init__(self, terms: Sequence[tuple[float, Potential]]) -> None:
        if not terms:
            raise InputError("a weighted sum needs at least one potential")
        variables = {potential.variable for _, potential in terms}
        if len(variables) != 1:
            raise InputError("a weighted sum mixes ∂/∂q and ∂/∂q̇ potentials; keep them apart")
        for weight, potential in terms:
            value = as_floats(weight, f"weight of '{potential.name}'")
            if value.shape != () or not (np.isfinite(value) and value >= 0.0):
                raise InputError(f"weight of '{potential.name}' must be finite and >= 0")
        self.terms = tuple((float(w), p) for w, p in terms)
        self.variable: Literal["q", "qd"] = next(iter(variables))

    def violations(self, state: Configuration) -> tuple[Violation, ...]:
        """Every term's violations."""
        return tuple(v for _, p in self.terms for v in p.violations(state))

    def value(self, state: Configuration) -> float:
        """Σ w_k P_k."""
        return sum(w * p.value(state) for w, p in self.terms)

    def gradient(self, state: Configuration) -> np.ndarray:
        """Σ w_k ∇P_k."""
        return np.sum([w * p.gradient(state) for w, p in self.terms], axis=0)
