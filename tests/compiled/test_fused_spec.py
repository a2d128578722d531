"""The extension refuses a malformed spec with one Python error, naming what is wrong.

``fused_plan.py`` makes every spec the package passes; these tests pass specs it would never
make (rows of the wrong width, indices outside the models, a self pair that is not its
collision pair) to ``make`` and ``make_distances`` directly, and check that each is refused
as a ``ValueError`` or ``TypeError`` with its message, and that the valid spec still makes.
"""

from __future__ import annotations

import re

import pytest

from toolkit.bench.evaluation import arm_model, build_controller
from toolkit.compiled import fused
from toolkit.simulation.controller import TaskPriorityController
from toolkit.simulation.fused_plan import distances_plan, plan


def _module():  # type: ignore[no-untyped-def]
    module = fused.extension()
    assert module is not None  # built and up to date
    return module


def _controller(potential: str, self_contact: bool = False) -> TaskPriorityController:
    controller = build_controller(arm_model("arm4"), "velocity", potential)
    scene = controller.state.scene
    assert scene is not None
    scene.self_contact = self_contact
    return controller


def _with_payload(spec: tuple[object, ...], kind: int, payload: object) -> tuple[object, ...]:
    """``spec`` with the payload of its term of ``kind`` replaced."""
    terms = tuple(
        (k, gain, payload if k == kind else old)
        for k, gain, old in spec[7]  # type: ignore[attr-defined]
    )
    assert any(k == kind for k, _, _ in terms)
    return (*spec[:7], terms, *spec[8:])


def _make(controller: TaskPriorityController, spec: tuple[object, ...]) -> object:
    state = controller.state
    return _module().make(state.model.model, state.data, spec)


def test_the_valid_specs_make_a_step_and_a_query() -> None:
    for potential, self_contact in (("clearance", True), ("clearance", False), ("thesis", False)):
        controller = _controller(potential, self_contact)
        spec, why = plan(controller)
        assert why == "" and _make(controller, spec) is not None
    scene = _controller("clearance", True).state.scene
    assert scene is not None
    query, _ = distances_plan(scene)
    assert _module().make_distances(scene.model.model, query) is not None


def test_malformed_clearance_and_self_pairs_are_refused() -> None:
    controller = _controller("clearance", True)
    spec, _ = plan(controller)
    payload = next(p for k, _, p in spec[7] if k == fused.CLEARANCE)  # type: ignore[attr-defined]
    geometry, data, influence, pairs, own, own_data, rows = payload
    first, first_row = pairs[0], rows[0]
    cases = {
        "a clearance pair must have 6 numbers": (pairs[:-1] + (first[:5],), rows),
        "a clearance pair outside the models": (((1e6, *first[1:]),) + pairs[1:], rows),
        "a self pair must have 10 numbers": (pairs, (first_row[:9],) + rows[1:]),
        "a self pair outside the models": (pairs, ((-1.0, *first_row[1:]),) + rows[1:]),
        "a self pair is not its collision pair": (
            pairs,
            ((first_row[0], first_row[2], first_row[1], *first_row[3:]),) + rows[1:],
        ),
    }
    for message, (new_pairs, new_rows) in cases.items():
        broken = (geometry, data, influence, new_pairs, own, own_data, new_rows)
        with pytest.raises(ValueError, match=re.escape(message)):
            _make(controller, _with_payload(spec, fused.CLEARANCE, broken))
    with pytest.raises(TypeError, match="pairs"):
        _make(controller, _with_payload(spec, fused.CLEARANCE, (geometry, data, influence, 3)))


def test_a_malformed_thesis_obstacle_is_refused() -> None:
    controller = _controller("thesis")
    spec, _ = plan(controller)
    frames, joints, obstacles = next(
        p
        for k, _, p in spec[7]  # type: ignore[attr-defined]
        if k == fused.THESIS
    )
    broken = (frames, joints, (obstacles[0][:8],) + tuple(obstacles[1:]))
    with pytest.raises(ValueError, match="a thesis obstacle must have 9 numbers"):
        _make(controller, _with_payload(spec, fused.THESIS, broken))


def test_a_malformed_distance_query_is_refused() -> None:
    scene = _controller("clearance", True).state.scene
    assert scene is not None
    query, _ = distances_plan(scene)
    normal, geometry, data, count, own, own_data, rows = query
    model = scene.model.model
    make = _module().make_distances
    with pytest.raises(ValueError, match="a self pair must have 3 numbers"):
        make(model, (normal, geometry, data, count, own, own_data, ((0.0, 1.0),)))
    with pytest.raises(ValueError, match="a self pair outside the self geometry model"):
        make(model, (normal, geometry, data, count, own, own_data, ((1e6, 1.0, 0.0),)))
    with pytest.raises(ValueError, match="more obstacle pairs than collision pairs"):
        make(model, (normal, geometry, data, 10**6, own, own_data, rows))
    with pytest.raises(TypeError, match="self pairs"):
        make(model, (normal, geometry, data, count, own, own_data, 3))
    with pytest.raises(TypeError, match="distances\\(query, data\\)"):
        _module().distances(make(model, query))
