"""Kinematics of a state: every Jacobian against central finite differences."""

from __future__ import annotations

import numpy as np
import pytest

import toolkit
from tests.finite_differences import assert_jacobian, numerical_jacobian
from tests.random_arms import random_planar_urdf
from toolkit.bench.evaluation import arm_model, obstacles_for
from toolkit.collision import CollisionScene
from toolkit.errors import ConfigurationError, InputError
from toolkit.model import load

MODELS = {
    "arm3": lambda: toolkit.load_preset("arm3"),
    "arm7": lambda: toolkit.load_preset("arm7"),
    "tilted": lambda: load(
        random_planar_urdf(np.random.default_rng(11), 5, tilted=True, prismatic=True)
    ),
}


@pytest.fixture(params=sorted(MODELS))
def model(request: pytest.FixtureRequest) -> toolkit.PlanarModel:
    return MODELS[request.param]()


def test_tip_jacobian(model: toolkit.PlanarModel) -> None:
    rng = np.random.default_rng(0)
    for _ in range(3):
        q = model.random_configuration(rng)
        state = toolkit.Configuration(model, q)
        assert_jacobian(
            lambda x: toolkit.Configuration(model, x).tip_position, state.tip_jacobian, q
        )


def test_tip_jacobian_with_orientation(model: toolkit.PlanarModel) -> None:
    rng = np.random.default_rng(1)
    q = model.random_configuration(rng)
    state = toolkit.Configuration(model, q)

    def pose(x: np.ndarray) -> np.ndarray:
        s = toolkit.Configuration(model, x)
        # unwrap the angle around its value at q so the difference does not jump by 2π
        angle = np.angle(np.exp(1j * (s.tip_angle - state.tip_angle))) + state.tip_angle
        return np.append(s.tip_position, angle)

    assert_jacobian(pose, state.tip_jacobian_with_orientation, q)


def test_point_jacobian_on_every_link(model: toolkit.PlanarModel) -> None:
    rng = np.random.default_rng(2)
    q = model.random_configuration(rng)
    state = toolkit.Configuration(model, q)
    for frame in model.link_frame_ids:
        point = rng.normal(scale=0.3, size=3)
        assert_jacobian(
            lambda x, f=frame, p=point: toolkit.Configuration(model, x).point_position(f, p),
            state.point_jacobian(frame, point),
            q,
        )


def test_jdot_qdot_is_the_time_derivative_of_the_jacobian(model: toolkit.PlanarModel) -> None:
    rng = np.random.default_rng(3)
    q, qd = model.random_configuration(rng), rng.normal(size=model.dof)
    state = toolkit.Configuration(model, q, qd)
    h = 1e-6
    forward = toolkit.Configuration(model, q + h * qd).tip_jacobian
    backward = toolkit.Configuration(model, q - h * qd).tip_jacobian
    expected = (forward - backward) / (2 * h) @ qd
    assert np.allclose(state.tip_jdot_qdot, expected, atol=1e-6)
    frame, point = model.link_frame_ids[-1], np.array([0.1, 0.05, 0.0])
    forward = toolkit.Configuration(model, q + h * qd).point_jacobian(frame, point, True)
    backward = toolkit.Configuration(model, q - h * qd).point_jacobian(frame, point, True)
    expected = (forward - backward) / (2 * h) @ qd
    assert np.allclose(state.point_jdot_qdot(frame, point, True), expected, atol=1e-6)


def test_mass_matrix_is_symmetric_positive_definite(model: toolkit.PlanarModel) -> None:
    rng = np.random.default_rng(4)
    M = toolkit.Configuration(model, model.random_configuration(rng)).mass_matrix
    assert np.array_equal(M, M.T)
    assert np.linalg.eigvalsh(M).min() > 0.0


def test_coriolis_is_quadratic_and_matches_the_mass_matrix_derivative() -> None:
    """c = Ṁq̇ − ½ ∂(q̇ᵀMq̇)/∂q: checked with finite differences of M."""
    model = toolkit.load_preset("arm4")
    rng = np.random.default_rng(5)
    q, qd = model.random_configuration(rng), rng.normal(size=4)
    c = toolkit.Configuration(model, q, qd).nonlinear_effects
    assert np.allclose(toolkit.Configuration(model, q, 2 * qd).nonlinear_effects, 4 * c)

    def mass(x: np.ndarray) -> np.ndarray:
        return toolkit.Configuration(model, x).mass_matrix.reshape(-1)

    dM = numerical_jacobian(mass, q).reshape(4, 4, 4)  # dM[i, j, k] = ∂M_ij/∂q_k
    expected = np.einsum("ijk,k,j->i", dM, qd, qd) - 0.5 * np.einsum("jki,j,k->i", dM, qd, qd)
    assert np.allclose(c, expected, atol=1e-6)


def test_manipulability_is_the_product_of_singular_values(model: toolkit.PlanarModel) -> None:
    state = toolkit.Configuration(model, model.random_configuration(np.random.default_rng(6)))
    singular_values = np.linalg.svd(state.tip_jacobian, compute_uv=False)
    assert np.isclose(state.manipulability, np.prod(singular_values))


def test_stretched_arm_is_singular() -> None:
    model = toolkit.load_preset("arm3")
    assert toolkit.Configuration(model, np.zeros(3)).manipulability < 1e-12


def test_update_clears_the_cache() -> None:
    model = toolkit.load_preset("arm3")
    state = toolkit.Configuration(model, np.zeros(3))
    before = state.tip_position.copy()
    state.update([0.5, 0.1, -0.2])
    assert not np.allclose(state.tip_position, before)
    fresh = toolkit.Configuration(model, [0.5, 0.1, -0.2])
    assert np.allclose(state.tip_position, fresh.tip_position)
    assert np.allclose(state.mass_matrix, fresh.mass_matrix)


def test_state_is_read_only_and_checked() -> None:
    model = toolkit.load_preset("arm3")
    state = toolkit.Configuration(model, np.zeros(3))
    with pytest.raises(ValueError):
        state.q[0] = 1.0
    with pytest.raises(ConfigurationError, match="expected 3"):
        state.update(np.zeros(4))
    with pytest.raises(ConfigurationError, match="non-finite"):
        state.update([0.0, np.nan, 0.0])


def test_jacobian_derivative_and_manipulability_gradient(model: toolkit.PlanarModel) -> None:
    """Planar ∂J/∂q and ∂w/∂q, on revolute arms and a tilted arm with a prismatic joint."""
    rng = np.random.default_rng(8)
    q = model.random_configuration(rng)
    state = toolkit.Configuration(model, q)
    frame, point = model.link_frame_ids[-1], np.array([0.12, -0.03, 0.0])
    dJ = state.point_jacobian_derivative(frame, point)
    for k in range(model.dof):
        assert_jacobian(
            lambda x, k=k: toolkit.Configuration(model, x).point_jacobian(frame, point)[:, k],
            dJ[:, k, :],
            q,
        )
    assert_jacobian(
        lambda x: toolkit.Configuration(model, x).manipulability,
        state.manipulability_gradient[None, :],
        q,
    )


def test_kept_signed_distances_are_checked_copied_and_forgotten_on_update() -> None:
    model = arm_model("arm4")
    scene = CollisionScene(model, obstacles_for(model))
    state = toolkit.Configuration(model, np.zeros(model.dof), scene=scene)
    shape = (len(scene.link_names), len(scene.obstacle_names))
    with pytest.raises(InputError, match="signed distances"):
        state.keep_signed_distances(np.zeros((shape[0] + 1, shape[1])))
    with pytest.raises(InputError, match="no collision scene"):
        toolkit.Configuration(model, np.zeros(model.dof)).keep_signed_distances(np.zeros(shape))
    mine = np.full(shape, 0.25)
    state.keep_signed_distances(mine)
    mine[0, 0] = -1.0  # the caller's array is not the state's
    assert state.knows_signed_distances()
    np.testing.assert_array_equal(state.signed_distances, np.full(shape, 0.25))
    assert not state.signed_distances.flags.writeable
    state.update(np.full(model.dof, 0.1))
    assert not state.knows_signed_distances()
    # computed at the new state (coal's answers to a few units of the last place)
    np.testing.assert_allclose(
        state.signed_distances, scene.signed_distances(state.data), rtol=0, atol=1e-12
    )
    assert not np.allclose(state.signed_distances, 0.25)
