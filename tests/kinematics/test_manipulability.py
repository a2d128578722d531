"""Yoshikawa's w of the planar tip Jacobian has one implementation, the same bits everywhere.

:func:`toolkit.kinematics.manipulability.planar_manipulability` is w for
:attr:`Configuration.manipulability`, the batch, the measures and the potential p = −w.
From the same Jacobian every entry point gives the same float (==); each agrees with w
computed in exact rational arithmetic to 4ε relative, from σ₂/σ₁ = 10⁻² down to 10⁻¹² and at
exact singularities. The Jacobians themselves differ by rounding (Pinocchio's frame
Jacobian, the batch's complex-number kinematics); their w then differ by at most what that
moves w, √2 σ₁ ‖ΔJ‖_F.
"""

from __future__ import annotations

from decimal import Decimal, localcontext
from fractions import Fraction

import numpy as np
import pytest

import toolkit
from tests.random_arms import random_planar_urdf
from toolkit import analysis
from toolkit.kinematics.manipulability import planar_manipulability, tip_manipulability
from toolkit.model import load
from toolkit.potentials import ManipulabilityPotential

EPS = float(np.finfo(float).eps)
#: w against exact arithmetic, relative (measured at most 1.5 ε on these cases).
ACCURACY = 4.0 * EPS
#: σ₂/σ₁ of the near-singular states.
RATIOS = (1e-2, 1e-4, 1e-6, 1e-8, 1e-10, 1e-12)


def _exact_w(J: np.ndarray) -> Decimal:
    """√Σ_{i<j}(x_i y_j − x_j y_i)² of the float entries of J, exactly, rounded to 40 digits."""
    x = [Fraction(float(value)) for value in J[0]]
    y = [Fraction(float(value)) for value in J[1]]
    det = sum(
        ((x[i] * y[j] - x[j] * y[i]) ** 2 for i in range(len(x)) for j in range(i + 1, len(x))),
        Fraction(0),
    )
    with localcontext() as context:
        context.prec = 40
        return (Decimal(det.numerator) / Decimal(det.denominator)).sqrt()


def _assert_accurate(w: float, J: np.ndarray) -> None:
    exact = _exact_w(J)
    if exact == 0:
        assert w == 0.0
    else:
        error = abs(Decimal(w) - exact) / exact
        assert error <= Decimal(ACCURACY), f"relative error {float(error):.3g} at J = {J.tolist()}"


def _ratio(J: np.ndarray) -> float:
    sigma = np.linalg.svd(J, compute_uv=False)
    return float(sigma[-1] / sigma[0])


def _singular_q(geometry: analysis.PlanarChainGeometry, rng: np.random.Generator) -> np.ndarray:
    """q of a revolute chain with every link on one line (some folded back): σ₂ = 0 exactly
    in exact arithmetic."""
    d = geometry.offsets[:, 0] + 1j * geometry.offsets[:, 1]
    flips = np.where(rng.random(d.size) < 0.3, np.pi, 0.0)
    theta = rng.uniform(-np.pi, np.pi) - np.angle(d) + flips
    steps = np.diff(np.concatenate([[0.0], theta]))
    return np.angle(np.exp(1j * steps)) * geometry.senses


def _near_singular(
    model: toolkit.PlanarModel,
    geometry: analysis.PlanarChainGeometry,
    rng: np.random.Generator,
    ratio: float,
) -> np.ndarray:
    """q with σ₂/σ₁ of J₁ within a factor 3 of ``ratio`` (σ₂ grows linearly off the line)."""
    base = _singular_q(geometry, rng)
    direction = rng.normal(size=base.size)
    step = ratio
    for _ in range(6):
        q = base + step * direction
        found = _ratio(toolkit.Configuration(model, q).tip_jacobian)
        if ratio / 3 < found < 3 * ratio:
            return q
        step *= ratio / found
    raise AssertionError(f"no state with σ₂/σ₁ near {ratio:g} (last {found:g})")


def _arms() -> list[tuple[str, toolkit.PlanarModel]]:
    arms = [(name, toolkit.load_preset(name)) for name in ("arm3", "arm7")]
    for seed in range(4):
        rng = np.random.default_rng(100 + seed)
        urdf = random_planar_urdf(rng, int(rng.integers(2, 10)), tilted=seed % 2 == 0)
        arms.append((f"random-{seed}", load(urdf)))
    return arms


ARMS = _arms()


def _states(model: toolkit.PlanarModel, seed: int) -> list[np.ndarray]:
    """Random states, the near-singular ones of RATIOS, and a singular one."""
    rng = np.random.default_rng(seed)
    geometry = analysis.PlanarChainGeometry.from_model(model)
    states = [model.random_configuration(rng) for _ in range(3)]
    states += [_near_singular(model, geometry, rng, ratio) for ratio in RATIOS]
    states.append(_singular_q(geometry, rng))
    states.append(np.zeros(model.dof))  # presets: stretched along e1, a zero row in J₁
    return states


def _all_paths_w(state: toolkit.Configuration) -> list[float]:
    """w of the tip position rows as every public entry point gives it at this state."""
    J = state.tip_jacobian
    return [
        state.manipulability,
        tip_manipulability(J),
        float(planar_manipulability(J[None])[0]),
        float(analysis.planar_singular_values(J[None])[0][0]),
        analysis.manipulability(state),
        analysis.manipulability(state, state.model.tip_link),
        analysis.manipulability(state, state.model.tip_frame_id),
        analysis.manipulability_measures(state).manipulability,
        -ManipulabilityPotential(1.0).value(state),
    ]


@pytest.mark.parametrize(("name", "model"), ARMS, ids=[name for name, _ in ARMS])
def test_every_entry_point_gives_the_same_bits_from_the_same_jacobian(
    name: str, model: toolkit.PlanarModel
) -> None:
    geometry = analysis.PlanarChainGeometry.from_model(model)
    for q in _states(model, seed=len(name)):
        state = toolkit.Configuration(model, q)
        batch = analysis.batch_kinematics(geometry, q)
        Jb = batch.jacobian[0]
        for path, values, J in (
            ("state", _all_paths_w(state), state.tip_jacobian),
            ("batch", [float(batch.manipulability[0]), tip_manipulability(Jb)], Jb),
        ):
            assert all(value == values[0] for value in values), (path, q.tolist(), values)
            _assert_accurate(values[0], J)
        # Between the two: the Jacobians differ by rounding, w by what that moves it.
        ws = state.manipulability
        sigma_1 = float(np.linalg.svd(state.tip_jacobian, compute_uv=False)[0])
        moved = float(np.linalg.norm(Jb - state.tip_jacobian))
        other = float(batch.manipulability[0])
        assert abs(other - ws) <= np.sqrt(2) * sigma_1 * moved + moved**2 + 8 * EPS * ws


def test_the_near_singular_states_span_the_ratios() -> None:
    """The states above reach every σ₂/σ₁ of RATIOS (the accuracy claim covers them)."""
    name, model = ARMS[-1]
    states = _states(model, seed=len(name))
    ratios = [_ratio(toolkit.Configuration(model, q).tip_jacobian) for q in states[3:-2]]
    for found, wanted in zip(ratios, RATIOS, strict=True):
        assert wanted / 3 < found < 3 * wanted


@pytest.mark.parametrize("ratio", [*RATIOS, 1e-14, 0.0])
def test_planar_manipulability_is_accurate_at_any_ratio(ratio: float) -> None:
    """Random rank-one-plus-σ₂ Jacobians against exact arithmetic: a few ε, not ε σ₁/σ₂."""
    rng = np.random.default_rng(int(-np.log10(ratio)) if ratio else 99)
    Js = []
    for _ in range(40):
        n = int(rng.integers(2, 12))
        U = np.linalg.qr(rng.normal(size=(2, 2)))[0]
        V = np.linalg.qr(rng.normal(size=(n, 2)))[0]
        sigma_1 = float(rng.uniform(0.1, 3.0))
        Js.append((U * [sigma_1, ratio * sigma_1]) @ V.T)
    for J in Js:
        _assert_accurate(tip_manipulability(J), J)
    # The batch form gives the same bits as one Jacobian at a time.
    same_n = np.array([J for J in Js if J.shape[1] == Js[0].shape[1]])
    batch = planar_manipulability(same_n)
    assert all(batch[k] == tip_manipulability(J) for k, J in enumerate(same_n))


def test_exactly_parallel_rows_and_short_chains_give_zero() -> None:
    x = np.random.default_rng(3).normal(size=7)
    for J in (np.array([x, 2.0 * x]), np.array([x, -0.5 * x]), np.zeros((2, 4))):
        assert tip_manipulability(J) == 0.0
    assert tip_manipulability(np.array([[0.3], [0.4]])) == 0.0  # n = 1: rank 1
    assert planar_manipulability(np.ones((5, 2, 1))).tolist() == [0.0] * 5
    stretched = analysis.PlanarChainGeometry.from_lengths([1.0, 0.5, 0.25])
    assert analysis.batch_kinematics(stretched, np.zeros(3)).manipulability[0] == 0.0


def test_the_gradient_switch_leaves_w_alone() -> None:
    """Below σ₂/σ₁ ≈ 10⁻⁶ ∂w/∂q comes from the SVD instead of the Gram matrix, while w is
    :func:`tip_manipulability` of J₁ on both sides of the switch."""
    model = toolkit.load_preset("arm3s")
    for fold, gram in ((1e-2, True), (1e-8, False)):
        state = toolkit.Configuration(model, np.array([0.4, np.pi - fold, 0.0]))
        assert (state._tip_gram is not None) is gram
        value = state.manipulability
        assert value == tip_manipulability(state.tip_jacobian)
        _assert_accurate(value, state.tip_jacobian)


@pytest.mark.parametrize("n", [2, 5, 8, 24])
def test_a_large_batch_gives_the_bits_of_one_jacobian_at_a_time(n: int) -> None:
    """Large batches of many columns take the pairs one row at a time: the same bits as one
    Jacobian at a time, near singularities too."""
    rng = np.random.default_rng(n)
    J = rng.normal(size=(200, 2, n))
    J[::2, 1] = 0.5 * J[::2, 0] + 1e-9 * rng.normal(size=(100, n))  # σ₂/σ₁ ~ 1e-9
    J[1::4, 1] = 2.0 * J[1::4, 0]  # exactly parallel rows
    batch = planar_manipulability(J)
    for k in range(J.shape[0]):
        assert batch[k] == tip_manipulability(J[k])
    for k in range(0, J.shape[0], 10):
        _assert_accurate(float(batch[k]), J[k])
    assert planar_manipulability(J.reshape(20, 10, 2, n)).reshape(-1).tolist() == batch.tolist()
