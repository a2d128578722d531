"""Tasks of the priority stack (the tip trajectory, potentials) and inequality constraints."""

from toolkit.tasks.base import Constraint, Task
from toolkit.tasks.clearance_constraint import ClearanceConstraint
from toolkit.tasks.joint_bounds import JointBounds
from toolkit.tasks.manipulability_barrier import ManipulabilityBarrier
from toolkit.tasks.potential_task import PotentialTask
from toolkit.tasks.tip_position import TipPositionTask

__all__ = [
    "ClearanceConstraint",
    "Constraint",
    "JointBounds",
    "ManipulabilityBarrier",
    "PotentialTask",
    "Task",
    "TipPositionTask",
]
