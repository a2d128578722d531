"""The fused step with the thesis obstacle potential (5.12, 5.15) and the clearance potential
equals the Python path (1e-10, relative) at both levels, states near the obstacles; outside a
domain it falls back to the Python path, which raises what it raises."""

from __future__ import annotations

import numpy as np
import pytest

from tests.compiled.fused_controllers import clearance_controller, fused_commands, raises_alike
from toolkit import compiled
from toolkit.bench.evaluation import TIME, arm_model, build_controller, obstacles_for, reach
from toolkit.collision.scene import CollisionScene
from toolkit.errors import ToolkitError
from toolkit.kinematics.configuration import Configuration
from toolkit.model.planar_model import PlanarModel
from toolkit.obstacles import circle
from toolkit.obstacles.shapes import Obstacle
from toolkit.simulation.controller import TaskPriorityController

pytestmark = pytest.mark.skipif(
    compiled.fused.extension() is None, reason="the fused step's extension is not built"
)

ARMS = ("arm3", "arm4", "arm7", "planar15")
LEVELS = ("velocity", "acceleration")
POTENTIALS = ("thesis", "clearance")
#: The clearance potential's influence distance, a fraction of the reach (the bench's).
INFLUENCE = 0.2


def _near_states(
    controller: TaskPriorityController, count: int, seed: int
) -> list[tuple[np.ndarray, np.ndarray]]:
    """States inside every domain with some link–obstacle pair closer than d₀."""
    model = controller.model
    n = model.dof
    rng = np.random.default_rng(seed)
    span = np.full(n, 2.5) if n < 10 else np.r_[np.pi, np.full(n - 1, 8.0 / n)]
    influence = INFLUENCE * reach(model)
    probe = Configuration(model, np.zeros(n), scene=controller.scene)
    states: list[tuple[np.ndarray, np.ndarray]] = []
    for _ in range(400 * count):
        q = np.clip(rng.uniform(-span, span), 0.95 * model.lower, 0.95 * model.upper)
        probe.update(q)
        if not np.any(probe.signed_distances < influence):
            continue
        try:
            with compiled.reference_path():
                controller.evaluate(TIME, q)
        except ToolkitError:
            continue
        states.append((q, rng.normal(size=n)))
        if len(states) == count:
            return states
    raise AssertionError(f"no {count} states near the obstacles for '{model.name}'")


_MODELS: dict[str, PlanarModel] = {}


def _model(arm: str) -> PlanarModel:
    if arm not in _MODELS:
        _MODELS[arm] = arm_model(arm)
    return _MODELS[arm]


@pytest.mark.parametrize("potential", POTENTIALS)
@pytest.mark.parametrize("level", LEVELS)
@pytest.mark.parametrize("arm", ARMS)
def test_fused_obstacle_potentials_equal_the_reference(
    arm: str, level: str, potential: str
) -> None:
    controller = build_controller(_model(arm), level, potential)  # type: ignore[arg-type]
    fused_commands(controller, _near_states(controller, 3, seed=len(arm)))


def _midpoint_circle(model: PlanarModel, q: np.ndarray, link: int, active: bool) -> Obstacle:
    """A small circle around link ``link``'s midpoint at ``q`` (inside both domains' limits)."""
    state = Configuration(model, q)
    center = state.midpoint_positions[link]
    return circle(center, 0.02 * reach(model), name="inside", active=active)


@pytest.mark.parametrize("potential", POTENTIALS)
@pytest.mark.parametrize("level", LEVELS)
def test_inactive_obstacles_contribute_nothing(level: str, potential: str) -> None:
    model = _model("arm4")
    plain = build_controller(model, level, potential)  # type: ignore[arg-type]
    states = _near_states(plain, 2, seed=5)
    q = states[0][0]
    obstacles = (*obstacles_for(model), _midpoint_circle(model, q, 2, active=False))
    controller = build_controller(model, level, potential, obstacles)  # type: ignore[arg-type]
    fused_commands(controller, states)


@pytest.mark.parametrize("potential", POTENTIALS)
@pytest.mark.parametrize("level", LEVELS)
def test_outside_the_domain_the_python_path_raises(level: str, potential: str) -> None:
    model = _model("arm4")
    q = np.full(model.dof, 0.3)
    obstacles = (*obstacles_for(model), _midpoint_circle(model, q, 2, active=True))
    controller = build_controller(model, level, potential, obstacles)  # type: ignore[arg-type]
    assert controller.fused_reason == ""
    raises_alike(controller, TIME, q)


def test_a_cutoff_below_the_influence_distance_is_not_fused() -> None:
    model = _model("arm7")
    cutoff = 0.5 * INFLUENCE * reach(model)
    controller = clearance_controller(
        model, CollisionScene(model, obstacles_for(model), cutoff=cutoff)
    )
    assert "cutoff" in controller.fused_reason


def test_a_cutoff_at_the_influence_distance_is_fused() -> None:
    model = _model("arm7")
    cutoff = INFLUENCE * reach(model)
    controller = clearance_controller(
        model, CollisionScene(model, obstacles_for(model), cutoff=cutoff)
    )
    fused_commands(controller, _near_states(controller, 3, seed=3))
