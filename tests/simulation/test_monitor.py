"""The step monitor: its compiled distances give the log of the scene's own queries.

On a scene without a broad-phase cutoff the monitor reads every pair's d by one compiled
call (:class:`toolkit.compiled.fused.FusedDistances`); a run's collision log and status are
then those of the scene's queries on the same states (the harness compares the numbers
state by state: ``tests/paths/test_reference.py``). Where the scene would find an answer
again in closed form (crossing links), refuse the state (a placement that is not finite) or
gets data of another model, the compiled call answers None and the scene's query runs.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pinocchio as pin
import pytest

from toolkit import compiled
from toolkit.bench.evaluation import arm_model, obstacles_for
from toolkit.collision.scene import CollisionScene
from toolkit.compiled.fused import FusedDistances
from toolkit.errors import ConfigurationError
from toolkit.kinematics.configuration import Configuration
from toolkit.scenarios import build, load_scenario
from toolkit.scenarios.build import RunSetup
from toolkit.simulation.fused_plan import distances_plan, fused_distances
from toolkit.simulation.monitor import CollisionLog

#: Thesis runs that end in a collision or pass close (fused controllers), an HQP run, and a
#: hyper-redundant world whose chain comes close to itself (its cutoff taken off).
RUNS = ("fig5_3", "fig5_5", "fig5_12", "hqp/fig5_12", "hyper/horn10_priority_vel")


def _built(name: str) -> RunSetup:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # check_step's stable-step warning
        built = build(load_scenario(name))
    if built.scene is not None and built.scene.cutoff is not None:
        built.scene.cutoff = None  # every pair exactly, so the compiled query covers it
    return built


def _same_log(mine: CollisionLog, theirs: CollisionLog) -> None:
    """Equal logs: the same links, obstacles and times, distances to 1e-12 m."""
    assert mine.minimum.keys() == theirs.minimum.keys()
    for name, value in mine.minimum.items():
        assert value == pytest.approx(theirs.minimum[name], rel=0.0, abs=1e-12)
    assert mine.first.keys() == theirs.first.keys()
    for name, (t, link, d) in mine.first.items():
        assert (t, link) == theirs.first[name][:2]
        assert d == pytest.approx(theirs.first[name][2], rel=0.0, abs=1e-12)
    assert mine.self_minimum == pytest.approx(theirs.self_minimum, rel=0.0, abs=1e-12)
    assert mine.self_closest == theirs.self_closest
    assert (mine.self_first is None) == (theirs.self_first is None)
    if mine.self_first is not None and theirs.self_first is not None:
        assert mine.self_first[:3] == theirs.self_first[:3]
        assert mine.self_first[3] == pytest.approx(theirs.self_first[3], rel=0.0, abs=1e-12)


def test_the_extension_is_built() -> None:
    assert compiled.fused.extension() is not None


@pytest.mark.parametrize("name", RUNS)
def test_a_run_logs_what_the_scenes_queries_log(name: str) -> None:
    runs = []
    for use_compiled in (True, False):
        built = _built(name)
        monitor = built.simulator.monitor
        if not use_compiled:
            monitor._compiled = lambda state: None  # type: ignore[method-assign]
        result = built.simulator.run(built.q0, built.qd0)
        runs.append((result, monitor))
    (mine, with_query), (theirs, without) = runs
    assert isinstance(with_query._query, FusedDistances)  # the compiled query ran
    assert not without._query_made
    assert (mine.status.code, mine.status.time) == (theirs.status.code, theirs.status.time)
    np.testing.assert_array_equal(mine.q, theirs.q)  # the monitor only reads
    _same_log(with_query.collisions, without.collisions)
    if name == "fig5_3":
        assert with_query.collisions.first  # a link overlaps an obstacle: logged alike
    if name.startswith("hyper/"):
        assert math.isfinite(with_query.collisions.self_minimum)


def test_the_reference_path_and_a_cutoff_keep_the_scenes_queries() -> None:
    built = _built("fig5_5")
    with compiled.reference_path():
        built.simulator.run(built.q0, built.qd0)
    assert not built.simulator.monitor._query_made  # never made
    again = _built("fig5_5")
    assert again.scene is not None
    again.scene.cutoff = 0.3
    assert distances_plan(again.scene) == (
        (),
        "the scene has a broad-phase cutoff (its skipped pairs get lower bounds)",
    )
    again.simulator.run(again.q0, again.qd0)
    assert not again.simulator.monitor._query_made


def _arm_scene() -> tuple[Configuration, CollisionScene, FusedDistances]:
    model = arm_model("arm7")
    scene = CollisionScene(model, obstacles_for(model))
    query = fused_distances(scene)
    assert query is not None and len(scene.self_pairs)
    return Configuration(model, np.zeros(model.dof), scene=scene), scene, query


def test_crossing_links_are_left_to_the_scenes_closed_form() -> None:
    state, scene, query = _arm_scene()
    rng = np.random.default_rng(11)
    crossed = answered = 0
    for _ in range(400):
        state.update(rng.uniform(-2.8, 2.8, state.model.dof))
        own = scene.self_signed_distances(state.data)
        found = query.signed(state.data)
        if found is None:
            assert own.min() < 0.0  # links that overlap: the closed form's answer
            crossed += 1
        else:
            np.testing.assert_allclose(found[1], own, rtol=1e-10, atol=1e-12)
            answered += 1
    assert crossed >= 20 and answered >= 100  # 140 and 260 with this seed


def test_a_state_that_is_not_finite_or_of_another_model_is_the_scenes_to_refuse() -> None:
    state, scene, query = _arm_scene()
    model = state.model.model
    data = model.createData()
    q = np.zeros(model.nq)
    q[2] = np.nan
    pin.forwardKinematics(model, data, q)
    assert query.signed(data) is None
    with pytest.raises(ConfigurationError):
        scene.signed_distances(data)
    other = arm_model("arm3").model.createData()
    assert query.signed(other) is None
    assert query.signed(object()) is None
