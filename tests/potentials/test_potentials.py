"""Every potential's gradient against finite differences, and its behaviour at its domain's edge."""

from __future__ import annotations

import numpy as np
import pytest

import toolkit
from tests.collision.test_scene import TABLE_5_2
from tests.finite_differences import assert_jacobian
from toolkit.bench.evaluation import arm_model, obstacles_for
from toolkit.collision import CollisionScene
from toolkit.errors import InputError
from toolkit.kinematics.configuration import Configuration
from toolkit.obstacles import circle, polygon, rectangle
from toolkit.potentials import (
    ClearancePotential,
    Dissipation,
    JointLimitPotential,
    ManipulabilityPotential,
    PotentialDomainError,
    ThesisObstaclePotential,
    WeightedSum,
    contour,
    symmetric_limits,
)
from toolkit.potentials.clearance import SelfPairDistances, keep_self_distances
from toolkit.simulation.fused_plan import fused_distances

ARM3 = toolkit.load_preset("arm3")
ARM4 = toolkit.load_preset("arm4")
Q0_ARM3 = toolkit.preset("arm3").q0_array


def _state(model, q, qd=None, scene=None):
    return toolkit.Configuration(model, q, qd, scene=scene)


def test_contour_is_eq_5_15() -> None:
    r = rectangle((0.6, -0.15), (0.4, 0.3))
    value, gradient = contour(r, np.array([0.9, 0.0]))
    assert value == pytest.approx(((0.9 - 0.6) / 0.2) ** 8 + ((0.0 + 0.15) / 0.15) ** 8)
    assert_jacobian(lambda p: contour(r, p)[0], gradient[None, :], np.array([0.9, 0.0]))
    tilted = rectangle((0.0, 0.0), (0.4, 0.2), angle=0.7)
    p = np.array([0.25, 0.3])
    assert_jacobian(lambda x: contour(tilted, x)[0], contour(tilted, p)[1][None, :], p)
    disc = circle((1.0, 1.0), 0.5)
    assert contour(disc, np.array([1.5, 1.0]))[0] == pytest.approx(1.0)
    assert_jacobian(lambda x: contour(disc, x)[0], contour(disc, p)[1][None, :], p)


@pytest.mark.parametrize("seed", range(4))
def test_thesis_obstacle_gradient(seed: int) -> None:
    obstacles = [
        *TABLE_5_2,
        rectangle((-0.5, 0.5), (0.3, 0.2), angle=0.4, name="t"),
        circle((0.0, -1.0), 0.3, name="c"),
    ]
    potential = ThesisObstaclePotential(obstacles, gain=50.0)
    rng = np.random.default_rng(seed)
    while True:
        q = ARM3.random_configuration(rng)
        if not potential.violations(_state(ARM3, q)):
            break
    state = _state(ARM3, q)
    assert_jacobian(
        lambda x: potential.value(_state(ARM3, x)), potential.gradient(state)[None, :], q
    )


def test_thesis_potential_counts_active_obstacles_only() -> None:
    inactive = [rectangle((0.3, 0.7), (0.2, 0.2), name="O1", active=False)]
    assert ThesisObstaclePotential(inactive, 50.0).value(_state(ARM3, Q0_ARM3)) == 0.0
    with pytest.raises(InputError, match="rectangles and circles"):
        ThesisObstaclePotential([polygon([(0, 0), (1, 0), (0, 1)])], 1.0)


def test_midpoint_inside_a_contour_is_a_violation_not_a_force() -> None:
    potential = ThesisObstaclePotential([rectangle((0.65, 0.0), (0.3, 0.3), name="box")], 1.0)
    state = _state(ARM3, np.zeros(3))  # link 1's midpoint (0.65, 0) is the box centre
    found = potential.violations(state)
    assert len(found) == 1 and "link1" in found[0].where and found[0].value < 1.0
    with pytest.raises(PotentialDomainError, match="link1"):
        potential.value(state)
    with pytest.raises(PotentialDomainError) as error:
        potential.gradient(state)
    assert error.value.violations == found


def test_thesis_method_misses_a_link_through_an_obstacle() -> None:
    """The gap of the midpoint method: every midpoint outside every obstacle of Table 5.2
    (C_o > 1), yet link 1 runs through O2 by the true geometry."""
    q = np.radians([13.7, 2.1, -108.8])
    scene = CollisionScene(ARM3, TABLE_5_2)
    state = _state(ARM3, q, scene=scene)
    potential = ThesisObstaclePotential(TABLE_5_2, gain=1.0)
    assert potential.contours(state).min() > 1.0
    assert potential.violations(state) == ()
    assert np.isfinite(potential.value(state))
    d = state.distances
    assert d.collides
    assert d.distance[0, 1] < -0.25  # link 1 is 0.3 m deep inside O2
    assert TABLE_5_2[1].contains(state.point_position(ARM3.link_frame_ids[0], (1.0, 0.0, 0.0)))
    assert not TABLE_5_2[1].contains(state.midpoint_positions[0])


def test_joint_limit_potential() -> None:
    limits = symmetric_limits(ARM4)
    assert np.allclose(np.degrees(limits), [180, 120, 120, 150])
    potential = JointLimitPotential(limits, gain=6.0)
    q = np.radians([10.0, 25.0, 50.0, -55.0])
    expected = 6.0 * np.sum(1.0 / (limits**2 - q**2))
    assert potential.value(_state(ARM4, q)) == pytest.approx(expected)
    assert_jacobian(
        lambda x: potential.value(_state(ARM4, x)), potential.gradient(_state(ARM4, q))[None, :], q
    )
    at_limit = q.copy()
    at_limit[1] = np.radians(-120.0)
    found = potential.violations(_state(ARM4, at_limit))
    assert [v.where for v in found] == ["joint 'joint2'"]
    with pytest.raises(PotentialDomainError, match="joint2"):
        potential.gradient(_state(ARM4, at_limit))
    with pytest.raises(InputError):
        JointLimitPotential([1.0, 0.0, 1.0, 1.0], 1.0)


def test_joint_limit_potential_ignores_unbounded_joints() -> None:
    potential = JointLimitPotential([np.inf, 1.0, 1.0, 1.0], gain=1.0)
    state = _state(ARM4, [100.0, 0.5, 0.0, 0.0])
    assert potential.violations(state) == ()
    assert potential.gradient(state)[0] == 0.0


def test_dissipation_gradient_is_with_respect_to_qd() -> None:
    potential = Dissipation(gain=1.5)
    q, qd = np.zeros(4), np.array([0.3, -1.0, 2.0, 0.1])
    assert potential.variable == "qd"
    assert potential.value(_state(ARM4, q, qd)) == pytest.approx(0.75 * qd @ qd)
    assert_jacobian(
        lambda v: potential.value(_state(ARM4, q, v)),
        potential.gradient(_state(ARM4, q, qd))[None, :],
        qd,
    )


@pytest.mark.parametrize("name", ["arm3", "arm3s", "arm7"])
def test_manipulability_potential_gradient(name: str) -> None:
    model = toolkit.load_preset(name)
    potential = ManipulabilityPotential(gain=2.0)
    rng = np.random.default_rng(9)
    for _ in range(3):
        q = model.random_configuration(rng)
        state = _state(model, q)
        assert potential.value(state) == pytest.approx(-2.0 * state.manipulability)
        assert_jacobian(
            lambda x: potential.value(_state(model, x)), potential.gradient(state)[None, :], q
        )


def test_manipulability_gradient_stays_bounded_at_the_singularity() -> None:
    model = toolkit.load_preset("arm3s")
    q = np.radians([180.0, -180.0, 0.0])  # links 1 and 2 folded back: singular
    state = _state(model, q)
    assert state.manipulability < 1e-12
    gradient = ManipulabilityPotential().gradient(state)
    assert np.all(np.isfinite(gradient)) and np.linalg.norm(gradient) > 1e-3
    # w is not differentiable here; moving along −∂p/∂q = ∂w/∂q raises w at least at the
    # rate |∂w/∂q| (the singular vector numpy picks in J's 2-D null space is one ascent
    # direction, not necessarily the steepest).
    step = 1e-6 * -gradient / np.linalg.norm(gradient)
    rate = (_state(model, q + step).manipulability - state.manipulability) / 1e-6
    assert rate >= np.linalg.norm(gradient) * (1.0 - 1e-4)


def test_clearance_potential_gradient_and_range() -> None:
    scene = CollisionScene(ARM3, TABLE_5_2)
    potential = ClearancePotential(gain=0.01, influence=0.2)
    q = Q0_ARM3  # link 1 is 0.06 m from O1 and 0.08 m from O2
    state = _state(ARM3, q, scene=scene)
    assert 0.0 < state.distances.distance.min() < 0.2
    assert potential.value(state) > 0.0
    assert_jacobian(
        lambda x: potential.value(_state(ARM3, x, scene=scene)),
        potential.gradient(state)[None, :],
        q,
    )
    far = ClearancePotential(gain=0.01, influence=0.01)
    assert far.value(state) == 0.0 and not np.any(far.gradient(state))


def test_clearance_grows_without_bound_and_stops_at_contact() -> None:
    model = ARM3
    values = []
    for gap in (0.1, 0.01, 0.001):
        scene = CollisionScene(model, [rectangle((0.65, 0.02 + gap + 0.1), (0.4, 0.2), name="lid")])
        values.append(
            ClearancePotential(1.0, influence=0.5).value(_state(model, np.zeros(3), scene=scene))
        )
    assert values[0] < values[1] < values[2] and values[2] > 1e5
    scene = CollisionScene(model, [rectangle((0.65, 0.0), (0.4, 0.2), name="lid")])
    state = _state(model, np.zeros(3), scene=scene)
    potential = ClearancePotential(1.0)
    found = potential.violations(state)
    assert found and found[0].value < 0.0
    with pytest.raises(PotentialDomainError, match="lid"):
        potential.value(state)
    inactive = CollisionScene(model, [rectangle((0.65, 0.0), (0.4, 0.2), name="lid", active=False)])
    assert potential.value(_state(model, np.zeros(3), scene=inactive)) == 0.0


def test_weighted_sum() -> None:
    joint = JointLimitPotential(symmetric_limits(ARM4), 6.0)
    manipulability = ManipulabilityPotential(1.0)
    total = WeightedSum([(1.0, joint), (3.0, manipulability)])
    q = np.radians([10.0, 25.0, 50.0, -55.0])
    state = _state(ARM4, q)
    assert total.value(state) == pytest.approx(
        joint.value(state) + 3.0 * manipulability.value(state)
    )
    assert_jacobian(lambda x: total.value(_state(ARM4, x)), total.gradient(state)[None, :], q)
    with pytest.raises(InputError, match="mixes"):
        WeightedSum([(1.0, joint), (1.0, Dissipation(1.0))])


def test_clearance_violations_are_the_same_from_kept_or_computed_distances(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """The clearance potential's domain check reads the d kept at a state (the monitor's
    compiled query) as it reads the pairs it computes: the same violations either way, and
    no query of its own when kept."""
    model = arm_model("arm7")
    scene = CollisionScene(model, obstacles_for(model), self_contact=True)
    potential = ClearancePotential(1e-3, 0.15)
    rng = np.random.default_rng(5)
    query = fused_distances(scene)
    assert query is not None
    asked: list[float] = []
    near = scene.near
    monkeypatch.setattr(
        scene, "near", lambda data, within: asked.append(within) or near(data, within)
    )
    seen = 0
    for _ in range(60):
        q = rng.uniform(-2.5, 2.5, model.dof)
        computed = Configuration(model, q, scene=scene)
        assert not computed.knows_signed_distances()
        expected = potential.violations(computed)
        assert asked == [0.15]  # the pairs within d0, which the gradient reads too
        asked.clear()
        kept = Configuration(model, q, scene=scene)
        found = query.signed(kept.data)
        if found is None:  # crossing links: the scene's closed form, not kept
            continue
        kept.keep_signed_distances(found[0].reshape(len(scene.link_names), -1))
        keep_self_distances(kept, SelfPairDistances(found[1]))
        assert kept.knows_signed_distances()
        assert potential.violations(kept) == expected
        assert asked == []  # no query of its own
        asked.clear()
        seen += bool(expected)
    assert seen >= 5  # states that touch, as well as states that do not
