"""The fused control step equals the Python reference to 1e-10 on every case of the harness.

``tests/paths/harness.py`` holds the cases (presets, the regression's solvers, the
hierarchical QP, random planar URDFs, third-party files, the hyper-redundant worlds with
self-contact) and the comparison of ``controller.evaluate`` (the fused step where it
applies) with ``controller.solve(t, q, q̇).x`` inside :func:`toolkit.compiled.reference_path`.
"""

from __future__ import annotations

import numpy as np
import pytest

from tests.paths.harness import CASES, Case, compare, setup
from toolkit.compiled import fused
from toolkit.kinematics.configuration import Configuration
from toolkit.simulation.fused_plan import distances_plan, fused_distances


@pytest.mark.parametrize("case", CASES, ids=[case.id for case in CASES])
def test_the_fused_step_equals_the_reference(case: Case) -> None:
    assert fused.extension() is not None  # the extension is built and up to date
    built = setup(case)
    assert len(built.states) == case.states
    comparison = compare(built.controller, built.states, case.id)
    # evaluate took the fused step where it covers the controller (not at a near-singular
    # state, nor where a damped first level damps); a controller it does not cover says why
    reason = getattr(built.controller, "fused_reason", "not the task-priority controller")
    if reason == "":
        # (an arm whose tip Jacobian has rank 1 at every state, w = 0, takes the SVD always)
        model = built.controller.model
        singular = all(Configuration(model, q).manipulability == 0.0 for q, _ in built.states)
        assert comparison.fused >= 1 or singular
    else:
        assert comparison.fused == 0


@pytest.mark.parametrize("case", CASES, ids=[case.id for case in CASES])
def test_the_monitors_distances_equal_the_scenes(case: Case) -> None:
    built = setup(case)
    state = built.controller.state
    scene = state.scene
    assert scene is not None  # every case has obstacles (and most have self pairs)
    if scene.cutoff is not None:  # the hyper worlds: their broad phase gives lower bounds
        assert distances_plan(scene)[1].startswith("the scene has a broad-phase cutoff")
        scene.cutoff = None  # every pair exactly: what the compiled query computes
    query = fused_distances(scene)
    assert query is not None
    shape = (len(scene.link_names), len(scene.obstacle_names))
    answered = 0
    for q, qd in built.states:
        here = Configuration(state.model, q, qd, scene)
        obstacle = scene.signed_distances(here.data)
        own = scene.self_signed_distances(here.data)
        found = query.signed(here.data)
        if found is None:  # an answer the scene finds again in closed form: links overlap
            assert min(obstacle.min(initial=np.inf), own.min(initial=np.inf)) < 0.0
            continue
        answered += 1
        np.testing.assert_allclose(found[0].reshape(shape), obstacle, rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(found[1], own, rtol=1e-10, atol=1e-12)
    assert answered >= 1
