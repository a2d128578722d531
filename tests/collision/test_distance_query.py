"""The scene's one distance query: every public query is a view of it, with its checks.

:meth:`CollisionScene._query` checks the inputs and the link placements once, runs the broad
phase, coal and the closed-form fall-backs; ``signed_distances``, ``near``, ``compute``,
``self_signed_distances`` and ``self_compute`` select from its answer. These tests hold
each view equal to the query on random arms (tilted planes, prismatic joints), random
obstacles, self pairs, deep overlaps and near-misses, with and without a broad phase; a bad
input is refused with one message through every view, before coal runs; the gradients the
views return match central differences; a closed form that is not finite names its pair.
"""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np
import pinocchio as pin
import pytest

import toolkit
import toolkit.collision.scene as scene_module
from tests.finite_differences import assert_jacobian
from tests.random_arms import random_planar_urdf
from toolkit.collision.scene import CollisionScene, DistanceError
from toolkit.errors import ConfigurationError, InputError
from toolkit.obstacles.shapes import Obstacle, circle, rectangle

#: Coal warm-starts GJK from the previous query: the same pair agrees to round-off [m].
ROUND_OFF = 1e-12


def _arm(seed: int) -> toolkit.PlanarModel:
    rng = np.random.default_rng(seed)
    urdf = random_planar_urdf(
        rng, int(rng.integers(3, 8)), tilted=seed % 2 == 0, prismatic=seed % 3 == 0
    )
    return toolkit.load(urdf)


def _obstacles(rng: np.random.Generator, reach: float, count: int) -> list[Obstacle]:
    shapes: list[Obstacle] = []
    for k in range(count):
        center = rng.uniform(-reach, reach, size=2)
        size = rng.uniform(0.05, 0.3) * reach
        if k % 2:
            shapes.append(circle(center, size, name=f"c{k}"))
        else:
            shapes.append(rectangle(center, (size, 0.5 * size), rng.uniform(-1, 1), name=f"r{k}"))
    return shapes


def _data(model: toolkit.PlanarModel, q: np.ndarray) -> pin.Data:
    data = model.model.createData()
    pin.forwardKinematics(model.model, data, q)
    pin.computeJointJacobians(model.model, data, q)
    return data


def _reach(model: toolkit.PlanarModel) -> float:
    ends = [frame[:3, 3] for frame in model.chain.joint_frames_at_zero()]
    return float(sum(np.linalg.norm(b - a) for a, b in itertools.pairwise(ends))) + 0.2


def _close(a: np.ndarray, b: np.ndarray) -> None:
    np.testing.assert_allclose(a, b, rtol=0.0, atol=ROUND_OFF)


def _assert_views_equal_the_query(
    scene: CollisionScene, data: pin.Data, q: np.ndarray, within: float
) -> None:
    n = scene.model.dof
    shape = (len(scene.capsules), len(scene.obstacles))
    every = scene._query(data, obstacles=True, self_pairs=True, read=True)
    full = scene.compute(data, q)
    # compute: every obstacle pair of the query, in [link, obstacle] order
    np.testing.assert_array_equal(every.obstacles.rows, np.arange(shape[0] * shape[1]))
    _close(full.distance.reshape(-1), every.obstacles.distance)
    _close(full.gradient.reshape(-1, n), every.obstacles.gradient)  # type: ignore[arg-type]
    basis = scene.model.plane.basis
    _close(full.normals.reshape(-1, 2), every.obstacles.normals @ basis)
    _close(full.link_points.reshape(-1, 2), every.obstacles.first @ basis)
    # signed_distances: the same d, nothing else
    _close(scene.signed_distances(data), full.distance)
    # the self pairs: self_compute and self_signed_distances
    mine = scene.self_compute(data)
    _close(mine.distance, every.self_pairs.distance)
    _close(mine.gradient, every.self_pairs.gradient)  # type: ignore[arg-type]
    _close(scene.self_signed_distances(data), mine.distance)
    # near: the rows of the query below ``within`` (the self pairs below their rest too)
    near = scene.near(data, within)
    rows = np.flatnonzero(full.distance.reshape(-1) < within)
    np.testing.assert_array_equal(near.rows, rows)
    _close(near.distance, full.distance)
    _close(near.row_distance, full.distance.reshape(-1)[rows])
    _close(near.gradient, full.gradient.reshape(-1, n)[rows])
    assert near.row_geometry is not None
    _close(near.row_geometry[0], full.normals.reshape(-1, 2)[rows])
    if scene.self_contact and len(scene.self_pairs):
        acting = np.flatnonzero(mine.distance < np.minimum(within, scene.self_rest_distances))
        np.testing.assert_array_equal(near.self_rows, acting)
        _close(near.self_gradient, mine.gradient[acting])
        _close(near.self_distance, mine.distance)
        assert full.self_contact is not None
        _close(full.self_contact.distance, mine.distance)


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("cutoff", [None, 0.15])
def test_every_view_equals_the_one_query_on_random_arms(seed: int, cutoff: float | None) -> None:
    model = _arm(seed)
    rng = np.random.default_rng(100 + seed)
    reach = _reach(model)
    scene = CollisionScene(
        model,
        _obstacles(rng, reach, 6),
        cutoff=None if cutoff is None else cutoff * reach,
        self_contact=True,
    )
    for _ in range(8):
        q = rng.uniform(-2.0, 2.0, model.dof)
        data = _data(model, q)
        for within in (0.05 * reach, 0.3 * reach):  # below and above the cutoff
            _assert_views_equal_the_query(scene, data, q, within)


def test_deep_overlaps_and_near_misses_are_views_of_the_query() -> None:
    """A disc centred on link one (coal's crossing capsules, found in closed form), a folded
    chain (crossing links), and a disc just beyond ``within`` (a near-miss: no row)."""
    arm4 = toolkit.load_preset("arm4")
    q = np.radians([0.0, 0.0, 0.0, 1.0])
    data = _data(arm4, q)
    deep = CollisionScene(arm4, [circle((0.25, 0.0), 0.1, name="C")], self_contact=True)
    _assert_views_equal_the_query(deep, data, q, 0.2)
    assert deep.compute(data, q).distance[0, 0] == pytest.approx(-0.12, abs=1e-12)
    d = float(deep.signed_distances(data)[0, 0])
    near = deep.near(data, 0.2)
    assert 0 in near.rows and near.row_distance[0] == d
    miss = CollisionScene(arm4, [circle((0.25, 0.5), 0.1, name="M")])
    gap = float(miss.signed_distances(data).min())
    assert gap > 0.0
    for within, rows in ((gap, 0), (np.nextafter(gap, np.inf), 1)):
        assert miss.near(data, within).rows.size == rows  # d < within, strictly
    folded = np.array([0.0, 2.9, 2.9, 0.0])
    crossing = _data(arm4, folded)
    _assert_views_equal_the_query(deep, crossing, folded, 0.2)
    assert deep.self_compute(crossing).collides


def _refusals(scene: CollisionScene, data: object) -> set[tuple[type, str]]:
    """(error type, message) of every view given ``data``; coal never runs."""
    before = scene.last_pairs
    scene.last_pairs = (-1, -1)
    caught = set()
    calls = (
        lambda: scene.signed_distances(data),
        lambda: scene.near(data, 0.1),
        lambda: scene.compute(data, np.zeros(scene.model.dof)),
        lambda: scene.self_signed_distances(data),
        lambda: scene.self_compute(data),
    )
    for call in calls:
        with pytest.raises(InputError) as error:
            call()
        caught.add((type(error.value), str(error.value)))
    assert scene.last_pairs == (-1, -1)  # refused before the sweep
    scene.last_pairs = before
    return caught


def test_a_bad_input_is_refused_with_one_message_through_every_view() -> None:
    arm4 = toolkit.load_preset("arm4")
    scene = CollisionScene(arm4, [circle((0.5, 0.5), 0.1, name="a")], self_contact=True)
    other = toolkit.load_preset("arm3").model.createData()
    (refusal,) = _refusals(scene, other)
    assert refusal[0] is InputError
    assert "scene's model (5 joints" in refusal[1] and "data of 4 joints" in refusal[1]
    ((kind, message),) = _refusals(scene, "data")
    assert kind is InputError and message.endswith("got str")
    ((kind, message),) = _refusals(scene, _data(arm4, np.array([0.0, np.nan, 0.0, 0.0])))
    assert kind is ConfigurationError
    assert message.startswith("the placement of the links [m] has non-finite entries")
    good = _data(arm4, np.zeros(4))
    for within in (0.0, -1.0, np.nan):
        with pytest.raises(InputError, match=r"within must be a positive distance \[m\]"):
            scene.near(good, within)
    with pytest.raises(InputError, match=r"within must be a distance \[m\], got booleans"):
        scene.near(good, True)
    with pytest.raises(ConfigurationError, match="q has 3 entries, expected 4"):
        scene.compute(good, np.zeros(3))
    with pytest.raises(InputError, match="every must be True or False, got 'yes'"):
        scene.self_signed_distances(good, every="yes")  # type: ignore[arg-type]


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_the_gradients_of_every_view_match_finite_differences(seed: int) -> None:
    model = _arm(seed)
    rng = np.random.default_rng(200 + seed)
    reach = _reach(model)
    scene = CollisionScene(model, _obstacles(rng, reach, 4), self_contact=True)
    q = rng.uniform(-1.5, 1.5, model.dof)
    data = _data(model, q)
    full = scene.compute(data, q)
    flat = full.distance.reshape(-1)
    # away from the kinks (a capsule's end meeting a face): pairs whose d is smooth near q
    assert_jacobian(
        lambda x: scene.compute(_data(model, x), x).distance.reshape(-1),
        full.gradient.reshape(flat.size, -1),
        q,
        1e-5,
    )
    within = float(np.sort(flat)[min(2, flat.size - 1)]) + 1e-3
    near = scene.near(data, within)
    assert near.rows.size
    assert_jacobian(
        lambda x: scene.signed_distances(_data(model, x)).reshape(-1)[near.rows],
        near.gradient,
        q,
        1e-5,
    )
    mine = scene.self_compute(data)
    if mine.distance.size:
        assert_jacobian(
            lambda x: scene.self_signed_distances(_data(model, x), every=True),
            mine.gradient,
            q,
            1e-5,
        )


def test_a_closed_form_that_is_not_finite_names_the_pair(monkeypatch: pytest.MonkeyPatch) -> None:
    """Where coal fails (a disc centred on link one, two crossing links) and even the closed
    form is not finite, the error names the obstacle pair or the self pair."""
    for name in ("capsule_distance", "capsule_pair_distance"):
        closed_form = getattr(scene_module, name)

        def not_finite(*args: object, closed_form=closed_form) -> object:
            return dataclasses.replace(closed_form(*args), distance=float("nan"))

        monkeypatch.setattr(scene_module, name, not_finite)
    arm4 = toolkit.load_preset("arm4")
    scene = CollisionScene(arm4, [circle((0.25, 0.0), 0.1, name="C")], self_contact=True)
    straight, folded = np.radians([0.0, 0.0, 0.0, 1.0]), np.array([0.0, 2.9, 2.9, 0.0])
    obstacle = r"^link 'link1' and obstacle 'C': the distance is not finite \(d = nan m\)$"
    own = r"^links 'link1' and 'link3': the distance is not finite \(d = nan m\)$"
    with pytest.raises(DistanceError, match=obstacle):
        scene.compute(_data(arm4, straight), straight)
    with pytest.raises(DistanceError, match=own):
        scene.self_compute(_data(arm4, folded))
