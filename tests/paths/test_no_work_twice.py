"""One controller evaluation calls each Pinocchio and coal kernel at most once (no work done
twice), and none that it does not need.

``solve`` (the Python implementation) is counted through Pinocchio's Python functions;
``evaluate`` by the fused step calls none of them (its Pinocchio and coal calls are C++ calls
inside the one compiled call).
"""

from __future__ import annotations

from collections import Counter

import numpy as np
import pinocchio as pin
import pytest

from toolkit.bench.evaluation import _controller, arm_model, build_controller
from toolkit.potentials import ThesisObstaclePotential

KERNELS = (
    "forwardKinematics",
    "computeJointJacobians",
    "updateFramePlacements",
    "getFrameJacobian",
    "getJointJacobian",
    "getFrameClassicalAcceleration",
    "crba",
    "rnea",
    "aba",
    "computeGeneralizedGravity",
    "updateGeometryPlacements",
    "computeDistances",
)


def _count(monkeypatch: pytest.MonkeyPatch, evaluate) -> Counter[str]:
    calls: Counter[str] = Counter()
    for name in KERNELS:
        original = getattr(pin, name)

        def counting(*args, _name=name, _original=original, **kwargs):
            calls[_name] += 1
            return _original(*args, **kwargs)

        monkeypatch.setattr(pin, name, counting)
    evaluate()
    return calls


def test_each_kernel_runs_once_per_evaluation(monkeypatch: pytest.MonkeyPatch) -> None:
    controller = _controller("arm4", 3)
    q, qd = np.array([-1.2, 0.5, -0.4, 0.8]), np.full(4, 0.1)  # clear of every obstacle
    controller.solve(0.3, q, qd)  # warm up
    calls = _count(monkeypatch, lambda: controller.solve(0.3, q, qd))
    once = {
        "forwardKinematics",
        "computeJointJacobians",
        "updateFramePlacements",
        "getFrameClassicalAcceleration",
        "aba",
        "updateGeometryPlacements",
        "computeDistances",
        "getFrameJacobian",
    }
    assert dict(calls) == dict.fromkeys(once, 1)


def test_velocity_level_thesis_potential_needs_kinematics_only(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    model = arm_model("arm7")
    controller = build_controller(model, "velocity", "thesis")
    potential = next(
        p for p in controller.tasks[1].potentials if isinstance(p, ThesisObstaclePotential)
    )  # type: ignore[attr-defined]
    q = np.radians([170.0, 0.0, -160.0, -10.0, 0.0, -20.0, 30.0])
    contours = Counter[str]()
    original = potential._evaluate

    def counting(points):
        contours["evaluate"] += 1
        return original(points)

    controller.solve(0.3, q)
    monkeypatch.setattr(potential, "_evaluate", counting)
    calls = _count(monkeypatch, lambda: controller.solve(0.3, q))
    once = {
        "forwardKinematics",
        "computeJointJacobians",
        "updateFramePlacements",
        "getFrameJacobian",
    }
    assert dict(calls) == dict.fromkeys(once, 1)
    assert contours["evaluate"] == 1  # the domain check and the gradient share the contours


@pytest.mark.parametrize("potential", ["clearance", "thesis", "manipulability"])
@pytest.mark.parametrize("level", ["velocity", "acceleration"])
def test_the_fused_evaluation_calls_no_python_kernel(
    monkeypatch: pytest.MonkeyPatch, level: str, potential: str
) -> None:
    controller = build_controller(arm_model("arm4"), level, potential)  # type: ignore[arg-type]
    q, qd = np.array([-1.2, 0.5, -0.4, 0.8]), np.full(4, 0.1)
    expected = controller.solve(0.3, q, qd).x
    results = []
    calls = _count(monkeypatch, lambda: results.append(controller.evaluate(0.3, q, qd)))
    assert controller.fused_reason == "" and controller.last_solution is None  # fused
    assert dict(calls) == {}
    np.testing.assert_allclose(
        results[0], expected, rtol=0, atol=1e-10 * max(1, abs(expected).max())
    )
