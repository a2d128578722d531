"""The strict multi-level task-priority solvers: null-space projection and hierarchical QP."""

from toolkit.solver.hqp import HierarchicalQP, HQPLevel, HQPSolution, LevelSlack
from toolkit.solver.priority import PriorityLevel, PrioritySolution, PrioritySolver
from toolkit.solver.pseudoinverse import DampedPseudoInverse, Inversion, Inverter, PseudoInverse
from toolkit.solver.qp_backends import QPBackend, QPBackendError, QPError, QuadraticProgram

__all__ = [
    "DampedPseudoInverse",
    "HQPLevel",
    "HQPSolution",
    "HierarchicalQP",
    "Inversion",
    "Inverter",
    "LevelSlack",
    "PriorityLevel",
    "PrioritySolution",
    "PrioritySolver",
    "PseudoInverse",
    "QPBackend",
    "QPBackendError",
    "QPError",
    "QuadraticProgram",
]
