"""Artificial potentials for the null-space (second-priority) term, eqs. (5.11)–(5.16)."""

from toolkit.potentials.base import Potential, PotentialDomainError, Violation, require_domain
from toolkit.potentials.clearance import ClearancePotential
from toolkit.potentials.dissipation import Dissipation
from toolkit.potentials.joint_limits import JointLimitPotential, symmetric_limits
from toolkit.potentials.manipulability import ManipulabilityPotential
from toolkit.potentials.posture import PosturePotential
from toolkit.potentials.thesis_obstacle import ThesisObstaclePotential, contour
from toolkit.potentials.weighted_sum import WeightedSum

__all__ = [
    "ClearancePotential",
    "Dissipation",
    "JointLimitPotential",
    "ManipulabilityPotential",
    "PosturePotential",
    "Potential",
    "PotentialDomainError",
    "ThesisObstaclePotential",
    "Violation",
    "WeightedSum",
    "contour",
    "require_domain",
    "symmetric_limits",
]
