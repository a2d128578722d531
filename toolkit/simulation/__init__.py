"""The controller, the simulator that never fails silently, and its record."""

from toolkit.simulation.controller import TaskPriorityController
from toolkit.simulation.monitor import CollisionLog, StepMonitor
from toolkit.simulation.result import (
    STATUS_CODES,
    ResultFileError,
    SimulationResult,
    SimulationStatus,
)
from toolkit.simulation.simulator import SimulationSettings, Simulator

__all__ = [
    "STATUS_CODES",
    "CollisionLog",
    "ResultFileError",
    "SimulationResult",
    "SimulationSettings",
    "SimulationStatus",
    "Simulator",
    "StepMonitor",
    "TaskPriorityController",
]
