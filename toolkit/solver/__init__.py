"""The strict multi-level task-priority solver and its pseudoinverses."""

from toolkit.solver.priority import PriorityLevel, PrioritySolution, PrioritySolver
from toolkit.solver.pseudoinverse import DampedPseudoInverse, Inversion, Inverter, PseudoInverse

__all__ = [
    "DampedPseudoInverse",
    "Inversion",
    "Inverter",
    "PriorityLevel",
    "PrioritySolution",
    "PrioritySolver",
    "PseudoInverse",
]
