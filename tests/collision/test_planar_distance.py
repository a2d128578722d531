"""A deep overlap is a negative distance, never a refusal.

A circle centred on a link (its centre exactly on the link's axis) makes coal's two
capsules cross: coal returns the right depth with the normal along the plane normal, and its
EPA gives up on some deep penetrations. The scene then finds the pair in closed form in the
plane (:mod:`toolkit.collision.planar_distance`). Here: the signed distance at many depths,
on the axis and off it, against an independent planar computation; witness points and
normal consistent (p₂ − p₁ = d n, p₁ on the capsule, p₂ on the obstacle); ∂d/∂q against
finite differences (one-sided ones at the kink on the axis); ``inspect`` and ``run``
complete with a negative distance.
"""

from __future__ import annotations

import json
import math
import subprocess
from pathlib import Path

import numpy as np
import pytest

import toolkit
from tests.finite_differences import assert_jacobian, numerical_jacobian
from toolkit.cli.main import main
from toolkit.collision import CollisionScene
from toolkit.collision.planar_distance import capsule_distance
from toolkit.obstacles import circle, polygon, rectangle

#: arm4's link lengths [m] and its capsules' radius [m] (checked below).
LENGTHS = (0.5, 0.45, 0.35, 0.25)
RADIUS = 0.02
#: q₀ of the report: link 1 along e₁, the last joint turned by 1° [rad].
Q0 = np.radians([0.0, 0.0, 0.0, 1.0])


@pytest.fixture(scope="module")
def arm4() -> toolkit.PlanarModel:
    return toolkit.load_preset("arm4")


def _joints(q: np.ndarray) -> np.ndarray:
    """(n + 1, 2) the joints and the tip of arm4 at q, by hand [m]."""
    headings = np.cumsum(q)
    steps = np.column_stack([np.cos(headings), np.sin(headings)]) * np.array(LENGTHS)[:, None]
    return np.vstack([[0.0, 0.0], np.cumsum(steps, axis=0)])


def _segment_gap(a: np.ndarray, b: np.ndarray, point: np.ndarray) -> float:
    """Distance from ``point`` to the segment [a, b] [m]."""
    axis = b - a
    t = float(np.clip((point - a) @ axis / (axis @ axis), 0.0, 1.0))
    return float(np.hypot(*(point - (a + t * axis))))


def _disc_distance(a: np.ndarray, b: np.ndarray, center: np.ndarray, radius: float) -> float:
    """Signed distance of the capsule [a, b] of radius RADIUS to a disc, in closed form."""
    return _segment_gap(a, b, center) - radius - RADIUS


def _polygon_distance(a: np.ndarray, b: np.ndarray, vertices: np.ndarray) -> float:
    """Signed distance of the capsule to a convex polygon P, through the Minkowski difference.

    M = P ⊕ (−S) is the convex hull of the points v − a and v − b (scipy's hull): the
    segment S overlaps P when the origin lies in M, by its distance to M's boundary (the
    least translation that clears S); apart, the origin's distance to M is that of S to P.
    The capsule's radius comes off both.
    """
    from scipy.spatial import ConvexHull

    points = np.vstack([vertices - a, vertices - b])
    hull = ConvexHull(points)
    offsets = hull.equations[:, 2]  # n·x + offset <= 0 inside, |n| = 1
    if np.all(offsets <= 0.0):
        return float(offsets.max()) - RADIUS  # minus the depth: the nearest face
    corners = points[hull.vertices]
    origin = np.zeros(2)
    gap = min(
        _segment_gap(corners[k], corners[(k + 1) % len(corners)], origin)
        for k in range(len(corners))
    )
    return gap - RADIUS


def _state(model: toolkit.PlanarModel, scene: CollisionScene, q: np.ndarray):  # type: ignore[no-untyped-def]
    return toolkit.Configuration(model, q, scene=scene)


def _check_witnesses(record, center: np.ndarray | None, radius: float | None) -> None:  # type: ignore[no-untyped-def]
    """p₂ − p₁ = d n, |n| = 1, p₁ on its capsule, p₂ on the disc (when one is given)."""
    for i in range(record.distance.shape[0]):
        d, n = record.distance[i, 0], record.normals[i, 0]
        p1, p2 = record.link_points[i, 0], record.obstacle_points[i, 0]
        assert np.linalg.norm(n) == pytest.approx(1.0, abs=1e-9)
        np.testing.assert_allclose(p2 - p1, d * n, atol=1e-9)
        if center is not None and radius is not None:
            assert np.hypot(*(p2 - center)) == pytest.approx(radius, abs=1e-7)


def test_the_arm_is_the_one_the_closed_forms_assume(arm4: toolkit.PlanarModel) -> None:
    scene = CollisionScene(arm4, [circle((5.0, 5.0), 0.1, name="far")])
    assert [c.radius for c in scene.capsules] == [RADIUS] * 4
    assert np.allclose([c.length for c in scene.capsules], LENGTHS)
    state = _state(arm4, scene, Q0)
    np.testing.assert_allclose(state.tip_position, _joints(Q0)[-1], atol=1e-12)


@pytest.mark.parametrize("along", [0.0, 0.1, 0.25, 0.4, 0.5])
@pytest.mark.parametrize("offset", [0.0, 1e-9, 1e-4, 0.03, -0.07])
def test_a_circle_centred_on_link_one_at_many_depths(
    arm4: toolkit.PlanarModel, along: float, offset: float
) -> None:
    """Every pair equals the planar closed form, on the axis (offset 0) and beside it."""
    joints = _joints(Q0)
    center = np.array([along, offset])
    for radius in (1e-3, 0.05, 0.1, 0.3, 1.0, 2.0):
        scene = CollisionScene(arm4, [circle(center, radius, name="C", active=False)])
        record = _state(arm4, scene, Q0).distances
        expected = [_disc_distance(joints[i], joints[i + 1], center, radius) for i in range(4)]
        np.testing.assert_allclose(record.distance[:, 0], expected, atol=1e-9)
        if radius + RADIUS > abs(offset):
            assert record.distance[0, 0] < 0.0  # link 1 overlaps the disc
        _check_witnesses(record, center, radius)


def test_on_the_axis_the_normal_is_in_the_plane_and_across_the_link(
    arm4: toolkit.PlanarModel,
) -> None:
    scene = CollisionScene(arm4, [circle((0.25, 0.0), 0.1, name="C", active=False)])
    record = _state(arm4, scene, Q0).distances
    assert record.distance[0, 0] == pytest.approx(-0.12, abs=1e-12)
    # link 1 lies along e1: the normal is ±e2, the link point on the capsule's side
    assert abs(record.normals[0, 0] @ np.array([1.0, 0.0])) < 1e-12
    assert np.hypot(*(record.link_points[0, 0] - (0.25, 0.0))) == pytest.approx(RADIUS)


@pytest.mark.parametrize("offset", [1e-3, 0.02, -0.05])
@pytest.mark.parametrize("radius", [0.05, 0.3, 1.0])
def test_the_gradient_of_a_deep_pair_matches_finite_differences(
    arm4: toolkit.PlanarModel, offset: float, radius: float
) -> None:
    q = Q0 + np.array([0.0, 0.3, -0.4, 0.2])
    scene = CollisionScene(arm4, [circle((0.25, offset), radius, name="C", active=False)])
    record = _state(arm4, scene, q).distances
    assert record.distance[0, 0] < 0.0
    assert_jacobian(
        lambda x: _state(arm4, scene, x).distances.distance[:, 0],
        record.gradient[:, 0, :],
        q,
        tolerance=1e-6,
    )


@pytest.mark.parametrize("along", [0.1, 0.25, 0.4])
def test_on_the_axis_the_gradient_is_a_one_sided_derivative_of_the_kink(
    arm4: toolkit.PlanarModel, along: float
) -> None:
    """d = |offset| − R − r has a kink where the centre crosses the axis: the gradient is
    one of its one-sided derivatives, so it lies between them (a subgradient)."""
    scene = CollisionScene(arm4, [circle((along, 0.0), 0.1, name="C", active=False)])
    record = _state(arm4, scene, Q0).distances
    gradient = record.gradient[0, 0]
    step = 1e-7

    def d(x: np.ndarray) -> float:
        return float(_state(arm4, scene, x).distances.distance[0, 0])

    for j in range(4):
        e = np.zeros(4)
        e[j] = step
        forward = (d(Q0 + e) - d(Q0)) / step
        backward = (d(Q0) - d(Q0 - e)) / step
        low, high = min(forward, backward), max(forward, backward)
        assert low - 1e-6 <= gradient[j] <= high + 1e-6
        assert min(abs(gradient[j] - forward), abs(gradient[j] - backward)) < 1e-6
    # joint 1 turns link 1 across the centre: the one-sided derivatives are ∓along
    assert abs(gradient[0]) == pytest.approx(along, abs=1e-9)
    np.testing.assert_allclose(gradient[1:], 0.0, atol=1e-12)


@pytest.mark.parametrize(
    "obstacle",
    [
        rectangle((0.25, 0.0), (0.3, 0.3), name="R"),
        rectangle((0.25, 0.01), (1.2, 0.5), angle=0.4, name="R"),
        rectangle((0.5, 0.0), (2.5, 2.0), name="R"),
        polygon([(0.0, -1.0), (1.0, -1.0), (0.5, 1.0)], name="P"),
        polygon([(0.1, -0.05), (0.4, -0.05), (0.4, 0.05), (0.1, 0.05)], name="P"),
    ],
)
def test_deep_rectangles_and_polygons_equal_the_planar_answer(
    arm4: toolkit.PlanarModel, obstacle
) -> None:  # type: ignore[no-untyped-def]
    joints = _joints(Q0)
    scene = CollisionScene(arm4, [obstacle])
    record = _state(arm4, scene, Q0).distances
    vertices = obstacle.vertices()
    expected = [_polygon_distance(joints[i], joints[i + 1], vertices) for i in range(4)]
    np.testing.assert_allclose(record.distance[:, 0], expected, atol=1e-6)
    assert record.distance[0, 0] < 0.0
    _check_witnesses(record, None, None)


def test_the_closed_form_equals_coal_where_coal_answers(arm4: toolkit.PlanarModel) -> None:
    """On random states and obstacles (most overlapping), the planar closed form gives coal's
    distance, normal and link point: a pair found either way is consistent with the rest."""
    rng = np.random.default_rng(14)
    overlapping = 0
    for trial in range(90):
        c = rng.uniform(-1.2, 1.2, 2)
        if trial % 3 == 0:
            obstacle = circle(c, rng.uniform(0.02, 1.2), name="o")
        elif trial % 3 == 1:
            obstacle = rectangle(c, rng.uniform(0.02, 1.5, 2), rng.uniform(-3, 3), name="o")
        else:
            t = np.sort(rng.uniform(0.0, 2.0 * math.pi, 5))
            obstacle = polygon(c + rng.uniform(0.1, 1.2) * np.column_stack([np.cos(t), np.sin(t)]))
        q = rng.uniform(-2.0, 2.0, 4)
        scene = CollisionScene(arm4, [obstacle])
        record = _state(arm4, scene, q).distances
        joints = _joints(q)
        for i in range(4):
            answer = capsule_distance(joints[i], joints[i + 1], RADIUS, obstacle)
            assert answer.distance == pytest.approx(record.distance[i, 0], abs=1e-9)
            if trial % 3:  # and the Minkowski difference's answer
                independent = _polygon_distance(joints[i], joints[i + 1], obstacle.vertices())
                assert answer.distance == pytest.approx(independent, abs=1e-9)
            np.testing.assert_allclose(answer.normal, record.normals[i, 0], atol=1e-6)
            np.testing.assert_allclose(answer.link_point, record.link_points[i, 0], atol=1e-6)
            np.testing.assert_allclose(
                answer.obstacle_point - answer.link_point, answer.distance * answer.normal
            )
            overlapping += answer.distance < 0.0
    assert overlapping >= 60


def test_an_out_of_plane_answer_from_coal_is_replaced_by_the_planar_one(
    arm4: toolkit.PlanarModel,
) -> None:
    """coal's EPA on a cylinder at a tight tolerance gives up along the prism's height; the
    pair is found in closed form instead of being passed on (or refused)."""
    import coal
    import pinocchio as pin

    model = toolkit.load_preset("arm3")
    obstacle = circle((1.0, 2.0), 3.0, name="big")
    scene = CollisionScene(model, [obstacle])
    honest = _state(model, scene, np.zeros(3)).distances
    scene.geometry_model.geometryObjects[3].geometry = coal.Cylinder(3.0, 50.0)
    scene.geometry_data = pin.GeometryData(scene.geometry_model)
    for request in scene.geometry_data.distanceRequests:
        request.enable_signed_distance = True
        request.epa_tolerance = 1e-12
    record = _state(model, scene, np.zeros(3)).distances
    np.testing.assert_allclose(record.distance, honest.distance, atol=1e-9)
    # (coal's EPA on the cylinder answers the other pairs in the plane, to its tolerance)
    np.testing.assert_allclose(record.normals, honest.normals, atol=1e-4)
    assert np.all(np.isfinite(record.gradient))
    assert np.all(record.distance < 0.0)


def test_near_and_signed_distances_hand_over_as_compute_does(arm4: toolkit.PlanarModel) -> None:
    """The pair checks flag the crossing capsules; near() and signed_distances() then read
    every pair as compute() does."""
    scene = CollisionScene(arm4, [circle((0.25, 0.0), 0.1, name="C")])
    q = Q0
    state = _state(arm4, scene, q)
    full = scene.compute(state.data, q)
    near = scene.near(state.data, 0.2)
    only = scene.signed_distances(state.data)
    flat = full.distance.reshape(-1)
    assert full.distance[0, 0] == pytest.approx(-0.12, abs=1e-12)
    np.testing.assert_allclose(near.distance, full.distance, atol=1e-12)
    np.testing.assert_allclose(only, full.distance, atol=1e-12)
    np.testing.assert_array_equal(near.rows, np.flatnonzero(flat < 0.2))
    np.testing.assert_allclose(
        near.gradient, full.gradient.reshape(flat.size, -1)[near.rows], atol=1e-12
    )


def test_a_far_obstacle_is_a_distance_not_a_failure(arm4: toolkit.PlanarModel) -> None:
    """Thousands of metres away (beyond coal's old failure threshold of 1e3 m) is a distance;
    with a broad phase, the gap of the bounding circles (here, on one line, the same)."""
    joints = _joints(Q0)
    for cutoff in (None, 1.0):
        scene = CollisionScene(arm4, [circle((5000.0, 0.0), 1.0, name="far")], cutoff=cutoff)
        record = _state(arm4, scene, Q0).distances
        expected = _disc_distance(joints[0], joints[1], np.array([5000.0, 0.0]), 1.0)
        assert record.distance[0, 0] == pytest.approx(expected, rel=1e-9)


def _main(capsys: pytest.CaptureFixture[str], *args: str) -> subprocess.CompletedProcess[str]:
    code = main(list(args))
    out, err = capsys.readouterr()
    return subprocess.CompletedProcess(args, code, out, err)


@pytest.mark.parametrize(
    ("options", "expected"),
    [
        (("--obstacle", "circle:0,0,1"), -1.02),
        (("--obstacle", "circle:0.25,0,0.1", "--q", "0,0,0,1", "--deg"), -0.12),
    ],
)
def test_inspect_prints_a_negative_distance(
    capsys: pytest.CaptureFixture[str], options: tuple[str, ...], expected: float
) -> None:
    result = _main(capsys, "inspect", "arm4", *options, "--json")
    assert result.returncode == 0, result.stderr
    record = json.loads(result.stdout)
    text = json.dumps(record)
    assert "coal could not resolve" not in text + result.stderr
    distances = record["distances"]
    first = next(entry for entry in distances if entry["link"] == "link1")
    assert first["distance"] == pytest.approx(expected, abs=1e-9)
    assert first["collides"] is True


SCENARIO = """
name = "deep_overlap"
description = "an inactive circle centred on link 1"

[arm]
preset = "arm4"
q0_deg = [0, 0, 0, 1]

[trajectory]
start = [{x:.9f}, {y:.9f}]
end = [1.45, 0.2]
duration = 1.0

[[obstacles]]
shape = "circle"
name = "C"
center = [0.25, 0.0]
radius = 0.1
active = false

[control]
secondary = []

[sim]
dt = 0.01
samples = 10
"""


def test_run_of_a_circle_centred_on_link_one_completes(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    tip = _joints(Q0)[-1]
    path = tmp_path / "deep.toml"
    path.write_text(SCENARIO.format(x=tip[0], y=tip[1]), encoding="utf-8")
    out = tmp_path / "out"
    result = _main(capsys, "run", str(path), "--quiet", "--out", str(out))
    assert result.returncode == 0, result.stderr
    assert "completed" in result.stdout
    metrics = json.loads((out / "metrics.json").read_text(encoding="utf-8"))
    assert metrics["status"] == "completed" and metrics["steps"] == 100
    # the passive disc is crossed from the start: link 1 is 0.1 + 0.02 m deep in it
    assert metrics["collided_inactive"] == ["C"]
    assert metrics["collisions"]["C"]["link"] == "link1"
    assert metrics["collisions"]["C"]["distance"] == pytest.approx(-0.12, abs=1e-9)
    assert (out / "result.npz").is_file()


def test_the_closed_form_gradient_of_a_sphere_and_a_point_segment() -> None:
    """A capsule of no length (coal's sphere) inside a disc and a polygon: the distance and
    its derivative in the capsule's position, against finite differences."""
    disc = circle((0.0, 0.0), 1.0)
    square = rectangle((0.0, 0.0), (2.0, 2.0))
    for obstacle in (disc, square):
        for where in ([0.3, 0.2], [0.0, 0.0], [2.0, 0.5]):
            point = np.array(where)
            answer = capsule_distance(point, point, RADIUS, obstacle)

            def d(x: np.ndarray, o=obstacle) -> float:  # type: ignore[no-untyped-def]
                return capsule_distance(x, x, RADIUS, o).distance

            numeric = numerical_jacobian(d, point)[0]
            if np.any(point != 0.0):  # the centre of a disc is the kink
                np.testing.assert_allclose(-answer.normal, numeric, atol=1e-6)
            assert np.linalg.norm(answer.normal) == pytest.approx(1.0)


@pytest.mark.parametrize("seed", range(4))
def test_tilted_and_lifted_arms_through_a_disc_centre(seed: int) -> None:
    """Random planar arms in any plane (links offset along its normal too): a disc centred
    on a link's axis gives d = −R − r for that link, and a finite gradient."""
    from tests.random_arms import random_planar_urdf

    rng = np.random.default_rng(900 + seed)
    model = toolkit.load(random_planar_urdf(rng, 3, tilted=True))
    q = rng.uniform(-1.0, 1.0, model.dof)
    state = toolkit.Configuration(model, q)
    probe = CollisionScene(model, [])
    for link, capsule in enumerate(probe.capsules):
        placement = state.data.oMi[capsule.joint_id]
        ends = [
            model.plane.to_plane(placement.act(np.asarray(p, dtype=float)))
            for p in (capsule.start, capsule.end)
        ]
        center = 0.5 * (ends[0] + ends[1])  # exactly on the axis
        radius = 0.05
        scene = CollisionScene(model, [circle(center, radius, name="C")])
        record = toolkit.Configuration(model, q, scene=scene).distances
        assert record.distance[link, 0] == pytest.approx(-radius - capsule.radius, abs=1e-9)
        assert np.all(np.isfinite(record.gradient))
        _check_witnesses(record, center, radius)
