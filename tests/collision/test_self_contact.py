"""Self-contact: distances between links that are not adjacent, reported and avoided.

The curled 8-link loop whose tip is drawn out through it crossed itself unreported before;
here the monitor, the metrics and the verdict see it, and the clearance potential and the
HQP's clearance rows keep the same chain apart. Distances against an independent
segment–segment form, gradients and curvatures against finite differences.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import toolkit
from tests.finite_differences import assert_jacobian
from tests.random_arms import random_planar_urdf
from toolkit.collision import CollisionScene
from toolkit.collision.planar_distance import capsule_pair_distance
from toolkit.description.arm_spec import planar_arm
from toolkit.description.urdf_writer import arm_urdf_string
from toolkit.errors import InputError
from toolkit.kinematics.configuration import Configuration
from toolkit.model.loader import load
from toolkit.potentials import ClearancePotential
from toolkit.scenarios.build import avoids_self_contact, build
from toolkit.scenarios.metrics import compute_metrics, judge
from toolkit.scenarios.schema import ScenarioError, parse_mapping
from toolkit.tasks import ClearanceConstraint

#: The loop: 8 links of 0.25 m, every joint but the first at 40° (the tip near link 1).
LOOP_Q0 = [0.0] + [40.0] * 7


# --- an independent segment–segment form ------------------------------------------------


def _point_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    axis = b - a
    t = float(np.clip((p - a) @ axis / (axis @ axis), 0.0, 1.0)) if axis @ axis > 0 else 0.0
    return float(np.linalg.norm(p - a - t * axis))


def _cross(u: np.ndarray, v: np.ndarray) -> float:
    return float(u[0] * v[1] - u[1] * v[0])


def _segments_cross(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray) -> bool:
    """Proper crossing of [a, b] and [c, d] (the endpoints strictly on either side)."""
    return (_cross(b - a, c - a) * _cross(b - a, d - a) < 0.0) and (
        _cross(d - c, a - c) * _cross(d - c, b - c) < 0.0
    )


def reference_distance(
    a: np.ndarray, b: np.ndarray, r1: float, c: np.ndarray, d: np.ndarray, r2: float
) -> float:
    """Signed distance of two coplanar capsules, computed another way.

    Apart: the smallest of the four endpoint-to-segment distances, less both radii. Crossing:
    minus the smallest translation that uncrosses the segments, found by scanning the
    direction of translation (the support function of the Minkowski difference, 20 000
    directions, refined twice around the best one), less both radii.
    """
    if not _segments_cross(a, b, c, d):
        gap = min(
            _point_segment(a, c, d),
            _point_segment(b, c, d),
            _point_segment(c, a, b),
            _point_segment(d, a, b),
        )
        return gap - r1 - r2

    def push(angle: np.ndarray) -> np.ndarray:
        u = np.stack([np.cos(angle), np.sin(angle)], axis=-1)
        first = np.stack([a @ u.T, b @ u.T])
        second = np.stack([c @ u.T, d @ u.T])
        return second.max(axis=0) - first.min(axis=0)  # move [a, b] along u past [c, d]

    angles = np.linspace(0.0, 2.0 * np.pi, 20_000, endpoint=False)
    best = angles[int(np.argmin(push(angles)))]
    for width in (1e-3, 1e-6):
        fine = np.linspace(best - width, best + width, 20_001)
        best = fine[int(np.argmin(push(fine)))]
    return -float(np.min(push(fine))) - r1 - r2


# --- the loop scenario -------------------------------------------------------------------


@pytest.fixture(scope="module")
def loop_urdf(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("loop")
    spec = planar_arm("loop8", [0.25] * 8, [1.0] * 8, math.radians(170.0))
    path = folder / "loop8.urdf"
    path.write_text(arm_urdf_string(spec), encoding="utf-8")
    return path


def _loop(urdf: Path, avoid: bool, solver: str = "exact") -> dict[str, object]:
    """The loop's scenario: the tip from its start through link 1 to (0.6, −0.3)."""
    model = load(urdf)
    tip = Configuration(model, np.radians(LOOP_Q0)).tip_position
    control: dict[str, object] = {
        "level": "velocity",
        "secondary": ["obstacles", "joint_limits"] if avoid else ["joint_limits"],
        "potential": "clearance",
        "solver": solver,
        "self_contact": avoid,
    }
    if solver == "hqp":
        control |= {"d_s": 0.01, "d_watch": 0.1}
        del control["potential"]
    else:
        control |= {"eta": 1e-4, "d0": 0.1}
    return {
        "name": "loop8",
        "claim": "the tip follows the line",
        "arm": {"urdf": str(urdf), "q0_deg": LOOP_Q0, "link_radius": 0.02},
        "trajectory": {
            "kind": "line",
            "start": [float(tip[0]), float(tip[1])],
            "end": [0.6, -0.3],
            "duration": 2.0,
            "time_unit": "s",
        },
        "control": control,
        "sim": {"dt": 0.01, "samples": 50},
    }


def _run(data: dict[str, object]) -> dict[str, object]:
    setup = build(parse_mapping(data, "loop8.toml"))
    result = setup.simulator.run(setup.q0, setup.qd0)
    metrics = compute_metrics(setup, result)
    return metrics | judge(setup, metrics)


def test_a_loop_drawn_through_itself_is_reported_and_never_as_claimed(loop_urdf: Path) -> None:
    """No avoidance: links 1 and 8 cross; the monitor, the metrics and the verdict say so."""
    metrics = _run(_loop(loop_urdf, avoid=False))
    assert metrics["status"] == "completed"
    assert metrics["self_collided"] is True
    assert metrics["collided"] is True  # never "collided False" while two links cross
    assert metrics["min_self_clearance"] < -0.05
    first = metrics["self_contact"]["first_contact"]
    assert first["links"] == ["link1", "link8"] and first["distance"] < 0.0
    assert not metrics["reproduced"] and "links cross" in metrics["verdict"]
    assert "as claimed" not in metrics["verdict_1mm"]


@pytest.mark.parametrize("solver", ["exact", "hqp"])
def test_the_potential_and_the_constraint_keep_the_loop_apart(loop_urdf: Path, solver: str) -> None:
    """Self-contact on: the clearance potential (priority solver) and the HQP's clearance
    rows keep every pair of links apart along the same path."""
    metrics = _run(_loop(loop_urdf, avoid=True, solver=solver))
    assert metrics["status"] == "completed"
    assert metrics["self_collided"] is False and metrics["collided"] is False
    assert metrics["min_self_clearance"] > 0.0
    if solver == "hqp":  # d ≥ d_s held above the tip task
        assert metrics["min_self_clearance"] > 0.01 - 1e-4
    else:
        assert metrics["max_tracking_error"] < 2e-3


def test_the_monitor_stops_on_self_contact_when_asked(loop_urdf: Path) -> None:
    data = _loop(loop_urdf, avoid=False)
    data["sim"] = {"dt": 0.01, "samples": 50, "stop_on_collision": True}
    metrics = _run(data)
    assert metrics["status"] == "collision"
    assert "link 'link1' overlaps link 'link8'" in metrics["reason"]


# --- which pairs -------------------------------------------------------------------------


def test_self_pairs_skip_adjacent_links_and_links_that_never_meet() -> None:
    model = toolkit.load_preset("arm7")
    scene = CollisionScene(model, [])
    pairs = scene.self_pairs
    assert np.all(pairs[:, 1] - pairs[:, 0] >= 2)
    assert len(pairs) == 15  # every pair of 7 links two or more apart
    assert np.all(scene.self_rest_distances > 0.0)
    # Links two apart on the straight chain: the middle link's length less both radii.
    lengths = np.array(model.link_lengths)
    first = [k for k, (i, j) in enumerate(pairs) if j == i + 2]
    expected = lengths[pairs[first, 0] + 1] - 0.04
    np.testing.assert_allclose(scene.self_rest_distances[first], expected, atol=1e-12)


def test_links_stacked_along_the_normal_are_not_self_pairs() -> None:
    rng = np.random.default_rng(11)
    for _ in range(20):
        model = load(random_planar_urdf(rng, 6))
        scene = CollisionScene(model, [])
        heights = []
        frames = model.chain.joint_frames_at_zero()
        for capsule in scene.capsules:
            frame = frames[capsule.joint_id - 1]
            ends = np.array([capsule.start, capsule.end]) @ frame[:3, :3].T + frame[:3, 3]
            heights.append(ends @ model.plane.normal)
        listed = {tuple(p) for p in scene.self_pairs.tolist()}
        for i in range(len(heights)):
            for j in range(i + 2, len(heights)):
                gap = max(heights[j].min() - heights[i].max(), heights[i].min() - heights[j].max())
                if gap >= 0.04:
                    assert (i, j) not in listed


def test_the_scenario_key_switches_self_contact() -> None:
    control = {"level": "velocity"}
    world = {
        "name": "w",
        "world": {"kind": "horn", "n": 10},
        "trajectory": {"duration": 1.0},
        "control": control,
    }
    plain = {
        "name": "p",
        "arm": {"preset": "arm3", "q0_deg": [10.0, 20.0, 30.0]},
        "trajectory": {"start": [1.5, 1.0], "end": [1.2, 1.0], "duration": 1.0},
        "control": control,
    }
    assert avoids_self_contact(parse_mapping(world, "w.toml"))
    assert not avoids_self_contact(parse_mapping(plain, "p.toml"))
    off = world | {"control": control | {"self_contact": False}}
    assert not avoids_self_contact(parse_mapping(off, "w.toml"))
    assert build(parse_mapping(world, "w.toml")).scene.self_contact
    with pytest.raises(ScenarioError, match="self_contact must be true or false"):
        parse_mapping(plain | {"control": control | {"self_contact": "yes"}}, "p.toml")
    with pytest.raises(InputError, match="self_contact must be True or False"):
        CollisionScene(toolkit.load_preset("arm3"), [], self_contact=1)  # type: ignore[arg-type]


# --- distances ---------------------------------------------------------------------------


def test_capsule_pairs_in_closed_form_match_an_independent_form() -> None:
    """Random coplanar segment pairs, apart and crossing: d and the witness points."""
    rng = np.random.default_rng(5)
    crossing = 0
    for _ in range(300):
        a, b, c, d = rng.uniform(-1.0, 1.0, (4, 2))
        r1, r2 = rng.uniform(0.0, 0.1, 2)
        answer = capsule_pair_distance(a, b, r1, c, d, r2)
        expected = reference_distance(a, b, r1, c, d, r2)
        assert answer.distance == pytest.approx(expected, abs=1e-9)
        np.testing.assert_allclose(
            answer.obstacle_point - answer.link_point, answer.distance * answer.normal, atol=1e-12
        )
        assert np.linalg.norm(answer.normal) == pytest.approx(1.0)
        # p₁ on the first capsule's surface; apart, p₂ on the second's.
        assert _point_segment(answer.link_point, a, b) == pytest.approx(r1, abs=1e-9)
        if answer.distance > 0.0:
            assert _point_segment(answer.obstacle_point, c, d) == pytest.approx(r2, abs=1e-9)
        crossing += _segments_cross(a, b, c, d)
    assert crossing >= 30


def test_scene_self_distances_match_the_independent_form() -> None:
    """coal's answers (or the closed form where coal fails) on random states of arm7 and
    of a 12-link chain, crossing links included."""
    rng = np.random.default_rng(7)
    chain = load(arm_urdf_string(planar_arm("c12", [0.2] * 12, [1.0] * 12, 3.0)))
    checked = overlapping = 0
    for model in (toolkit.load_preset("arm7"), chain):
        scene = CollisionScene(model, [], self_contact=True)
        for _ in range(25):
            q = model.random_configuration(rng, span=np.pi)
            state = Configuration(model, q, scene=scene)
            record = scene.self_compute(state.data)
            points = state.joint_positions
            for k, (i, j) in enumerate(record.pairs):
                expected = reference_distance(
                    points[i], points[i + 1], 0.02, points[j], points[j + 1], 0.02
                )
                assert record.distance[k] == pytest.approx(expected, abs=1e-7), (i, j)
                checked += 1
                overlapping += record.distance[k] < 0.0
            gap = record.second_points - record.first_points
            np.testing.assert_allclose(gap, record.distance[:, None] * record.normals, atol=1e-9)
    assert checked >= 1000 and overlapping >= 20


def test_near_and_compute_agree_on_self_pairs_with_a_broad_phase() -> None:
    chain = load(arm_urdf_string(planar_arm("c20", [0.1] * 20, [1.0] * 20, 3.0)))
    exact = CollisionScene(chain, [], self_contact=True)
    broad = CollisionScene(chain, [], self_contact=True, cutoff=0.15)
    rng = np.random.default_rng(2)
    compared = 0
    for _ in range(10):
        q = chain.random_configuration(rng, span=2.0)
        a = Configuration(chain, q, scene=exact)
        b = Configuration(chain, q, scene=broad)
        full = exact.self_compute(a.data)
        near = broad.near(b.data, 0.1)
        acting = np.flatnonzero(full.distance < np.minimum(0.1, exact.self_rest_distances))
        np.testing.assert_array_equal(near.self_rows, acting)
        np.testing.assert_allclose(near.self_row_distance, full.distance[acting], atol=1e-12)
        np.testing.assert_allclose(near.self_gradient, full.gradient[acting], atol=1e-12)
        below = full.distance <= 0.15
        np.testing.assert_allclose(near.self_distance[below], full.distance[below], atol=1e-12)
        assert np.all(near.self_distance[~below] > 0.15)
        assert np.all(near.self_distance <= full.distance + 1e-12)  # a lower bound above
        compared += acting.size
    assert compared >= 20


# --- derivatives -------------------------------------------------------------------------


def _arms() -> list[toolkit.PlanarModel]:
    rng = np.random.default_rng(21)
    return [
        toolkit.load_preset("arm7"),
        load(arm_urdf_string(planar_arm("c10", [0.2] * 10, [1.0] * 10, 3.0))),
        load(random_planar_urdf(rng, 6)),
        load(random_planar_urdf(rng, 6, tilted=True)),
        load(random_planar_urdf(rng, 6, prismatic=True)),
    ]


def test_self_gradients_match_finite_differences() -> None:
    """∂d/∂q = nᵀ(J_{p_j} − J_{p_i}) on random states of the thesis's 7-link arm, a chain
    and third-party-like arms (tilted planes, a prismatic joint, fixed links, offsets)."""
    rng = np.random.default_rng(3)
    checked = 0
    for model in _arms():
        scene = CollisionScene(model, [], self_contact=True)
        for _ in range(4):
            q = model.random_configuration(rng, span=2.5)
            state = Configuration(model, q, scene=scene)

            def distances(x: np.ndarray, scene: CollisionScene = scene) -> np.ndarray:
                moved = Configuration(scene.model, x, scene=scene)
                return scene.self_signed_distances(moved.data, every=True)

            record = scene.self_compute(state.data)
            assert_jacobian(distances, record.gradient, q, tolerance=1e-5)
            checked += len(record.pairs)
    assert checked >= 100


def test_the_clearance_potential_over_self_pairs_matches_finite_differences() -> None:
    """P_c with the self pairs (influence min(d₀, s_ij)): ∂P_c/∂q against central differences."""
    model = load(arm_urdf_string(planar_arm("c10", [0.2] * 10, [1.0] * 10, 3.0)))
    scene = CollisionScene(model, [], self_contact=True)
    potential = ClearancePotential(1e-4, 0.3)
    rng = np.random.default_rng(8)
    acting = 0
    while acting < 8:
        q = model.random_configuration(rng, span=2.0)
        state = Configuration(model, q, scene=scene)
        if potential.violations(state):
            continue
        d = scene.self_signed_distances(state.data, every=True)
        if not np.any(d < np.minimum(0.3, scene.self_rest_distances)):
            continue
        acting += 1

        def value(x: np.ndarray) -> float:
            return potential.value(Configuration(model, x, scene=scene))

        gradient = potential.gradient(state)
        assert_jacobian(value, gradient, q, tolerance=1e-5)
        assert np.any(gradient != 0.0)


def test_the_potential_ignores_links_at_their_distance_on_the_straight_chain() -> None:
    """d₀ longer than a link: links two apart on the straight chain are at their distance
    with every joint at zero, and exert nothing."""
    model = load(arm_urdf_string(planar_arm("c10", [0.05] * 10, [1.0] * 10, 3.0)))
    scene = CollisionScene(model, [], link_radius=0.005, self_contact=True)
    potential = ClearancePotential(1e-4, 0.2)
    state = Configuration(model, np.zeros(10), scene=scene)
    assert np.min(scene.self_signed_distances(state.data)) < 0.2
    assert potential.value(state) == 0.0
    np.testing.assert_array_equal(potential.gradient(state), np.zeros(10))


def test_self_curvatures_match_the_second_derivative() -> None:
    """d̈ = (∂d/∂q) q̈ + κ against central differences of d along q + t q̇ + ½ t² q̈."""
    model = load(arm_urdf_string(planar_arm("c8", [0.25] * 8, [1.0] * 8, 3.0)))
    scene = CollisionScene(model, [], self_contact=True)
    constraint = ClearanceConstraint(watch=10.0)
    rng = np.random.default_rng(4)
    step = 1e-4
    checked = 0
    for _ in range(25):
        q, qd, qdd = (
            model.random_configuration(rng, span=2.5),
            rng.normal(size=8),
            rng.normal(size=8),
        )
        state = Configuration(model, q, qd, scene=scene)

        def distance(t: float, q: np.ndarray = q, qd: np.ndarray = qd, qdd: np.ndarray = qdd):
            moved = Configuration(model, q + t * qd + 0.5 * t * t * qdd, scene=scene)
            return scene.self_signed_distances(moved.data, every=True)

        numeric = (distance(step) - 2.0 * distance(0.0) + distance(-step)) / step**2
        record = state.distances.self_contact
        assert record is not None
        rows = np.flatnonzero(record.distance > 0.0)
        kappa = constraint.self_curvatures(state, rows)
        analytic = record.gradient[rows] @ qdd + kappa
        scale = np.maximum(1.0, np.abs(numeric[rows]))
        assert np.all(np.abs(analytic - numeric[rows]) / scale < 1e-4)
        checked += rows.size
    assert checked >= 300


def test_the_constraint_has_a_row_per_watched_self_pair() -> None:
    model = load(arm_urdf_string(planar_arm("c8", [0.25] * 8, [1.0] * 8, 3.0)))
    scene = CollisionScene(model, [], self_contact=True)
    state = Configuration(model, np.radians(LOOP_Q0), np.full(8, 0.1), scene=scene)
    constraint = ClearanceConstraint(d_safe=0.01, watch=0.5)
    rows = constraint.self_rows(state)
    record = state.distances.self_contact
    assert record is not None
    watched = record.distance < np.minimum(0.5, scene.self_rest_distances)
    np.testing.assert_array_equal(rows, np.flatnonzero(watched))
    assert rows.size >= 3
    G, h = constraint.velocity_rows(state, 0.0)
    np.testing.assert_allclose(G, -record.gradient[rows])
    np.testing.assert_allclose(h, constraint.gamma * (record.distance[rows] - 0.01))
    G2, _ = constraint.acceleration_rows(state, 0.0)
    assert G2.shape == G.shape
    with pytest.raises(InputError, match="does not avoid self-contact"):
        off = CollisionScene(model, [])
        constraint.self_curvatures(Configuration(model, np.zeros(8), scene=off), [0])
