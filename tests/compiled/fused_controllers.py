"""Controllers the fused step's tests share."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pytest

from toolkit import compiled
from toolkit.bench.evaluation import INFLUENCE, TIME, reach
from toolkit.collision.scene import CollisionScene
from toolkit.errors import ToolkitError
from toolkit.model.planar_model import PlanarModel
from toolkit.potentials import ClearancePotential, JointLimitPotential
from toolkit.simulation.controller import TaskPriorityController
from toolkit.tasks import PotentialTask, TipPositionTask
from toolkit.trajectories.straight_line import straight_line


def clearance_controller(model: PlanarModel, scene: CollisionScene) -> TaskPriorityController:
    """The tip on the bench's line, then the clearance potential (d₀ = 0.2 R) and P_J."""
    R = reach(model)
    line = straight_line((0.45 * R, 0.2 * R), (0.3 * R, -0.3 * R), 1.0)
    potentials = [
        ClearancePotential(1e-3 * R**2, INFLUENCE * R),
        JointLimitPotential(np.full(model.dof, 2.9), 0.5),
    ]
    tasks = [TipPositionTask(line), PotentialTask(potentials)]
    return TaskPriorityController(model, tasks, "velocity", scene=scene)


#: The bound on |x_fused − x_reference|, relative to max(1, max |x_reference|).
TOLERANCE = 1e-10


def compare(controller: TaskPriorityController, t: object, q: object, qd: object) -> bool:
    """``evaluate`` against the Python path at one state; whether the fused step answered.

    Raises:
        AssertionError: Another shape, or a difference above :data:`TOLERANCE`.
    """
    x = controller.evaluate(t, q, qd)  # type: ignore[arg-type]
    taken = controller.last_solution is None
    with compiled.reference_path():
        reference = controller.evaluate(t, q, qd)  # type: ignore[arg-type]
        assert controller.last_solution is not None  # the reference path never fuses
    scale = max(1.0, float(np.abs(reference).max()))
    assert x.shape == reference.shape
    assert float(np.abs(x - reference).max()) <= TOLERANCE * scale
    return taken


def fused_commands(
    controller: TaskPriorityController,
    states: Sequence[tuple[np.ndarray, np.ndarray]],
    t: float = TIME,
) -> list[np.ndarray]:
    """The fused commands at the states, each answered by the fused step and equal to the reference."""
    assert controller.fused_reason == ""
    commands = []
    for q, qd in states:
        assert compare(controller, t, q, qd)  # the fused step answered
        commands.append(controller.evaluate(t, q, qd))
    return commands


def raises_alike(
    controller: TaskPriorityController, t: object, q: object, qd: object = None
) -> None:
    """``evaluate`` raises the error the Python path raises, with its message, at the state."""
    with compiled.reference_path(), pytest.raises(ToolkitError) as reference:
        controller.evaluate(t, q, qd)  # type: ignore[arg-type]
    with pytest.raises(type(reference.value)) as fused:
        controller.evaluate(t, q, qd)  # type: ignore[arg-type]
    assert str(fused.value) == str(reference.value)
