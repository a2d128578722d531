"""The fused step with a scene that avoids self-contact equals the Python path (1e-10,
relative) at both levels: the clearance potential's link–link pairs, each acting below
d₀ᵢⱼ = min(d₀, s_ij) with ∂d/∂q = nᵀ(J_{p_j} − J_{p_i}), in the shipped hyper-redundant
worlds (whose broad-phase cutoff is 2 d₀) and on an arm of the benchmark; where two links
touch it falls back to the Python path, which raises what it raises."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from tests.compiled.fused_controllers import clearance_controller, fused_commands, raises_alike
from tests.random_arms import random_planar_urdf
from toolkit import compiled
from toolkit.bench.evaluation import TIME, arm_model, obstacles_for, reach
from toolkit.collision.scene import CollisionScene
from toolkit.errors import ToolkitError
from toolkit.kinematics.configuration import Configuration
from toolkit.model.loader import load
from toolkit.model.planar_model import PlanarModel
from toolkit.potentials import ClearancePotential
from toolkit.scenarios import build, load_scenario
from toolkit.scenarios.build import RunSetup
from toolkit.scenarios.registry import hyper_names
from toolkit.simulation.controller import TaskPriorityController

pytestmark = pytest.mark.skipif(
    compiled.fused.extension() is None, reason="the fused step's extension is not built"
)

#: The hyper-redundant worlds of n = 10 compared at states (each at both levels).
WORLDS = ("horn10", "pipe10", "corridor10")
LEVELS = ("vel", "acc")
#: The arm's clearance influence distance, a fraction of its reach.
INFLUENCE = 0.2


def _built(name: str) -> RunSetup:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # check_step's stable-step warning
        return build(load_scenario(name))


def _influence(controller: TaskPriorityController) -> float:
    potentials = controller.tasks[1].potentials  # type: ignore[attr-defined]
    return next(p.influence for p in potentials if isinstance(p, ClearancePotential))


def _self_margin(controller: TaskPriorityController, q: np.ndarray) -> float:
    """The largest 1 − d/d₀ᵢⱼ over the self pairs at q (> 0: a self pair acts)."""
    scene = controller.state.scene
    assert scene is not None
    state = Configuration(controller.model, q, scene=scene)
    d = scene.self_signed_distances(state.data)
    influence = np.minimum(_influence(controller), scene.self_rest_distances)
    return float(np.max(1.0 - d / influence))


def _self_states(
    controller: TaskPriorityController,
    q0: np.ndarray,
    qd0: np.ndarray,
    spread: float,
    count: int,
    seed: int,
) -> list[tuple[np.ndarray, np.ndarray]]:
    """States near q0 inside every domain where a self pair acts clearly (d < 0.97 d₀ᵢⱼ).

    (A chain bent a little keeps links i and i + 2 at their distance at rest, the link
    between them long: their pair then acts at round-off only; a fold brings them closer.)
    """
    n = q0.size
    rng = np.random.default_rng(seed)
    states: list[tuple[np.ndarray, np.ndarray]] = []
    for _ in range(200 * count):
        q = q0 + rng.normal(scale=spread, size=n)
        if _self_margin(controller, q) < 0.03:
            continue
        qd = qd0 + rng.normal(scale=0.1, size=n)
        try:
            with compiled.reference_path():
                controller.evaluate(TIME, q, qd)
        except ToolkitError:
            continue
        states.append((q, qd))
        if len(states) == count:
            return states
    raise AssertionError(f"no {count} states with a self pair acting for '{controller.model.name}'")


def _without_self_contact(built: RunSetup) -> TaskPriorityController:
    """The world's controller on a scene of the same obstacles and cutoff, self pairs off."""
    controller = built.controller
    scene = built.scene
    plain = CollisionScene(
        controller.model, scene.obstacles, cutoff=scene.cutoff, self_contact=False
    )
    return TaskPriorityController(
        controller.model, controller.tasks, controller.level, controller.solver, plain
    )


#: The hyper worlds with the priority solver of n ≤ 20, and one of n = 100 (each is fused).
FUSED_WORLDS = [
    name
    for name in hyper_names()
    if "_priority_" in name
    and (int("".join(filter(str.isdigit, name))) <= 20 or name == "hyper/horn100_priority_vel")
]


@pytest.mark.parametrize("name", FUSED_WORLDS)
def test_every_hyper_world_with_the_priority_solver_is_fused(name: str) -> None:
    built = _built(name)
    assert built.scene.self_contact and len(built.scene.self_pairs)
    assert built.scene.cutoff is not None
    assert built.scene.cutoff >= _influence(built.controller)
    assert built.controller.fused_reason == ""


@pytest.mark.parametrize("level", LEVELS)
@pytest.mark.parametrize("world", WORLDS)
def test_the_self_pairs_equal_the_reference(world: str, level: str) -> None:
    built = _built(f"hyper/{world}_priority_{level}")
    controller = built.controller
    states = _self_states(controller, built.q0, built.qd0, 0.5, 3, seed=len(world))
    commands = fused_commands(controller, states)
    # the self pairs are in the command: without them the fused step answers otherwise
    plain = _without_self_contact(built)
    assert plain.fused_reason == ""
    apart = [
        float(np.max(np.abs(plain.evaluate(TIME, q, qd) - x)))
        for (q, qd), x in zip(states, commands, strict=True)
    ]
    assert max(apart) > 1e-6


def _arm_controller(
    self_contact: bool, cutoff: float | None = None, model: PlanarModel | None = None
) -> TaskPriorityController:
    model = arm_model("arm7") if model is None else model
    scene = CollisionScene(model, obstacles_for(model), cutoff=cutoff, self_contact=self_contact)
    return clearance_controller(model, scene)


def test_an_arm_with_self_contact_equals_the_reference() -> None:
    controller = _arm_controller(self_contact=True)
    n = controller.model.dof
    fused_commands(controller, _self_states(controller, np.zeros(n), np.zeros(n), 1.2, 3, seed=7))


def test_links_at_different_heights_equal_the_reference() -> None:
    # a random arm on a tilted plane whose links lie at different heights along its normal:
    # no self pair is coplanar, and coal's normal may leave the plane
    urdf = random_planar_urdf(np.random.default_rng(14), 12, tilted=True, prismatic=False)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model = load(urdf)
    controller = _arm_controller(self_contact=True, model=model)
    scene = controller.state.scene
    assert scene is not None and len(scene.self_pairs)
    assert all(row[8] == 0 for row in scene.self_pair_bounds())
    n = model.dof
    fused_commands(controller, _self_states(controller, np.zeros(n), np.zeros(n), 1.0, 3, seed=14))


def test_a_cutoff_below_the_influence_distance_is_not_fused_with_self_contact() -> None:
    cutoff = 0.5 * INFLUENCE * reach(arm_model("arm7"))
    controller = _arm_controller(self_contact=True, cutoff=cutoff)
    assert "cutoff" in controller.fused_reason


def test_links_that_touch_fall_back_to_the_python_path() -> None:
    built = _built("hyper/horn10_priority_vel")
    controller = built.controller
    scene = built.scene
    rng = np.random.default_rng(3)
    for _ in range(2000):  # a fold of the chain that makes two links touch, no wall
        q = built.q0 + rng.normal(scale=0.8, size=built.q0.size)
        state = Configuration(controller.model, q, scene=scene)
        if (
            np.min(scene.self_signed_distances(state.data)) <= 0.0
            and np.min(scene.signed_distances(state.data)) > 0.0
        ):
            break
    else:
        raise AssertionError("no state with two links touching and no wall touched")
    assert controller.fused_reason == ""
    raises_alike(controller, TIME, q)
