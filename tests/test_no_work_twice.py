"""One controller evaluation calls each Pinocchio and coal kernel once (no work done twice)."""

from __future__ import annotations

from collections import Counter

import numpy as np
import pinocchio as pin
import pytest

from toolkit.benchmark import _controller

KERNELS = (
    "forwardKinematics",
    "computeJointJacobians",
    "updateFramePlacements",
    "crba",
    "rnea",
    "updateGeometryPlacements",
    "computeDistances",
    "getFrameClassicalAcceleration",
)


def test_each_kernel_runs_once_per_evaluation(monkeypatch: pytest.MonkeyPatch) -> None:
    controller = _controller("arm4", 3)
    q, qd = np.array([-1.2, 0.5, -0.4, 0.8]), np.full(4, 0.1)  # clear of every obstacle
    controller.evaluate(0.3, q, qd)  # warm up
    calls: Counter[str] = Counter()
    for name in KERNELS:
        original = getattr(pin, name)

        def counting(*args, _name=name, _original=original, **kwargs):
            calls[_name] += 1
            return _original(*args, **kwargs)

        monkeypatch.setattr(pin, name, counting)
    controller.evaluate(0.3, q, qd)
    assert dict(calls) == dict.fromkeys(KERNELS, 1)
