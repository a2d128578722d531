"""The evaluation path gives the recorded outputs to 1e-10 (tests/data/regression/).

The fixtures hold, for every preset, random states in every potential's domain (half of
them with a link inside the clearance potential's d₀) and one nearly stretched state: the
Configuration's kinematics, dynamics and distances, each potential's value and gradient,
and the controller's output for every potential, level and solver. They were recorded from
the evaluation path before it was optimised (``tests/make_regression_fixtures.py``).
Tolerance: 1e-10 relative to the largest entry of the quantity at that state (or absolute
below 1).
"""

from __future__ import annotations

import numpy as np
import pytest

from tests.regression_cases import FIXTURES, PRESETS, arm_case, outputs

TOLERANCE = 1e-10


@pytest.mark.parametrize("name", PRESETS)
def test_outputs_match_the_recorded_ones(name: str) -> None:
    recorded = np.load(FIXTURES / f"{name}.npz")
    case = arm_case(name)
    q, qd = recorded["q"], recorded["qd"]
    produced = dict(outputs(case, q, qd))
    assert set(produced) | {"q", "qd"} == set(recorded.files)
    for key, value in produced.items():
        expected = recorded[key]
        assert value.shape == expected.shape, key
        axes = tuple(range(1, expected.ndim))
        scale = np.maximum(1.0, np.abs(expected).max(axis=axes, initial=0.0))
        error = np.abs(value - expected).max(axis=axes, initial=0.0)
        worst = int(np.argmax(error / scale))
        assert np.all(error <= TOLERANCE * scale), (
            f"{name} {key}: state {worst} differs by {error[worst]:.3g} (scale {scale[worst]:.3g})"
        )


def test_fixtures_exercise_the_clearance_gradient() -> None:
    for name in PRESETS:
        recorded = np.load(FIXTURES / f"{name}.npz")
        gradients = recorded["potential/clearance/gradient"]
        moving = np.abs(gradients).max(axis=1) > 0.0
        assert moving.sum() >= 4, name
