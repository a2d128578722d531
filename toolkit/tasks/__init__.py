"""Tasks of the priority stack: the tip trajectory, potentials in the null space."""

from toolkit.tasks.base import Task
from toolkit.tasks.potential_task import PotentialTask
from toolkit.tasks.tip_position import TipPositionTask

__all__ = ["PotentialTask", "Task", "TipPositionTask"]
