r"""The fused control step's boundary: the extension, its checks, and one call per evaluation.

The extension ``toolkit.compiled._fused_step`` (source ``fused_step.cpp`` and the headers of
``fused/``) computes a whole evaluation of the task-priority controller on Pinocchio's and
coal's own C++: the forward kinematics with q̇, the joint Jacobians and the frame placements
(on the controller state's own ``data``), the tip task's target (the CLIK law, or h₁ of 5.6
with J̇₁θ̇), a straight line's timing law (4.21–4.24), the potentials' gradients (5.13,
5.16, 5.12 with 5.15, the clearance barrier on coal's distances), the free acceleration by
ABA (5.9) and the two-level exact solve (4.17, 4.18, 5.10), with no Python between them.

:class:`FusedStep` is the one place the package calls it for a control step, and
:class:`FusedDistances` for the distances the simulation's monitor reads on every accepted
step (every link–obstacle and self pair's d, the values of
:meth:`~toolkit.collision.scene.CollisionScene.signed_distances` and
:meth:`~toolkit.collision.scene.CollisionScene.self_signed_distances`, by the same coal
calls). What a step is made of (the ``spec``) is read from a controller by
:mod:`toolkit.simulation.fused_plan`, which also says which controllers it covers and why
not the others (and reads a scene's pairs for the distances). A step never raises on numbers: where
the closed form is not the branch the Python path takes (a potential outside its domain, a
near-singular tip Jacobian, a damped inverse that damps, w ≈ 0, a coal answer the scene
would not accept, a non-finite number, an argument in another dtype or byte order), it
returns a status and :meth:`FusedStep.evaluate` returns None: the Python path then runs, as
the one general implementation and the reference the step is held to (1e-10,
``tests/compiled/test_fused.py``, ``tests/paths/test_reference.py``).

The extension is built by ``pip install`` (so by ``make setup``) against the pin wheel's
headers and libraries; one that is not built, was built from older source (another
:data:`ABI`) or against another Pinocchio than the one imported is not used: one
``RuntimeWarning`` per process, and the Python path runs.
"""

from __future__ import annotations

import importlib
import warnings
from collections.abc import Callable
from types import ModuleType
from typing import Protocol

import numpy as np
import numpy.typing as npt
import pinocchio as pin

#: The extension's import name.
MODULE = "toolkit.compiled._fused_step"
#: How to build the extension, for messages.
REBUILD = (
    "pip install -e . (make setup runs it) or python setup.py build_ext --inplace in a checkout, "
    "with a C++17 compiler and Python's headers; an installed sdist: pip install "
    "--force-reinstall"
)
#: The interface version the package is written for (``ABI`` of ``fused_step.cpp``).
ABI = 3
#: The timing laws of :mod:`toolkit.trajectories.timing`, by the step's codes.
LAWS = {"cubic": 0, "linear": 1, "trapezoidal": 2}
#: The potential kinds of ``fused/step.hpp`` (``Term::Kind``).
MANIPULABILITY, JOINT_LIMITS, THESIS, CLEARANCE = 0, 1, 2, 3
#: A sample (r_d, ṙ_d, r̈_d) of a path at time t, for a path the step does not sample itself.
Sampler = Callable[[float], tuple[np.ndarray, np.ndarray, np.ndarray]]

_module: ModuleType | None = None
_missing = False


class State(Protocol):
    """What the step needs of a state (a :class:`~toolkit.kinematics.Configuration`)."""

    @property
    def model(self) -> object:
        """The arm (a PlanarModel): the step reads its ``model`` (a pin.Model)."""

    @property
    def data(self) -> object:
        """The pin.Data the step writes the kinematics into."""

    def _adopt(self, q: np.ndarray, qd: np.ndarray) -> None:
        """Move to (q, q̇), whose kinematics the step has put into :attr:`data`."""


def extension() -> ModuleType | None:
    """The fused step's extension, or None (not built, or built from other source or Pinocchio).

    The first failure warns once per process (``RuntimeWarning``) and says how to build it.
    """
    global _module, _missing
    if _missing:
        return None
    if _module is not None:
        return _module
    module: ModuleType | None = None
    try:
        module = importlib.import_module(MODULE)
    except ImportError as error:
        problem: str | None = f"it is not built ({error})"
    else:
        problem = _out_of_date(module)
    if problem is not None or module is None:
        warnings.warn(
            f"the fused control step is not used: {problem}; the Python path runs instead "
            f"(build it: {REBUILD})",
            RuntimeWarning,
            stacklevel=2,
        )
        _missing = True
        return None
    _module = module
    return module


def _out_of_date(module: ModuleType) -> str | None:
    """Why an imported extension cannot be used, or None."""
    found = getattr(module, "ABI", None)
    if found != ABI:
        return f"it was built from older source (ABI {found}, expected {ABI})"
    built = getattr(module, "PINOCCHIO_VERSION", None)
    if built != pin.__version__:
        return (
            f"it was built against Pinocchio {built}, and Pinocchio {pin.__version__} is "
            "imported (their C++ types need not agree)"
        )
    return None


class FusedStep:
    """One controller's fused step: made from its constants, called once per evaluation.

    Args:
        module: The extension (:func:`extension`).
        state: The controller's state: the step reads its model and writes the kinematics of
            each evaluated (q, q̇) into its ``data``, by reference (both live as long as the
            step), and the state then adopts (q, q̇) (``Configuration._adopt``).
        spec: The constants (:func:`toolkit.simulation.fused_plan.plan`).
        sample: The path's sample for a path the step does not sample itself, else None.
    """

    def __init__(
        self,
        module: ModuleType,
        state: State,
        spec: tuple[object, ...],
        sample: Sampler | None,
    ) -> None:
        self._evaluate = module.evaluate
        self._sample = sample
        self._state = state
        self._model = state.model.model  # type: ignore[attr-defined]
        self._data = state.data
        self._step = module.make(self._model, self._data, spec)

    def evaluate(self, t: float, q: npt.ArrayLike, qd: npt.ArrayLike | None) -> np.ndarray | None:
        """θ̇ or θ̈ at (t, q, q̇), the state moved to (q, q̇); None where Python must run.

        A path that is not a straight line is sampled here, in Python; where that raises,
        the Python path runs (and raises what it raises, in its order).
        """
        desired = None
        if self._sample is not None:
            if not isinstance(t, float):
                return None
            try:
                r, rd, rdd = self._sample(t)
            except Exception:  # the Python path samples again and raises it,
                return None  # after its own checks of q and q̇ (in its order)
            desired = np.concatenate((r, rd, rdd))
        result = self._evaluate(self._step, t, q, qd, desired)
        if type(result) is int:
            return None
        x, q_copy, qd_copy = result
        self._state._adopt(q_copy, qd_copy)
        return x


class FusedDistances:
    """A scene's signed distances in one call: what the monitor reads on an accepted step.

    Every link–obstacle pair's d (active obstacles and passive ones, link-major) and every
    self pair's d (:attr:`~toolkit.collision.scene.CollisionScene.self_pairs`' order) [m]:
    the numbers of :meth:`~toolkit.collision.scene.CollisionScene.signed_distances` and
    :meth:`~toolkit.collision.scene.CollisionScene.self_signed_distances`, each pair by the
    same coal call on the same placements (``fused/distances.hpp``), for a scene without a
    broad-phase cutoff. Where the scene would find an answer again in closed form (two
    crossing links, a normal off the plane, an implausible answer) or refuse the state (a
    placement that is not finite), :meth:`signed` returns None and the scene's query runs.

    Args:
        module: The extension (:func:`extension`).
        model: The arm's pin.Model (read by reference: the caller keeps it alive).
        spec: The scene's pairs (:func:`toolkit.simulation.fused_plan.distances_plan`).
    """

    def __init__(self, module: ModuleType, model: object, spec: tuple[object, ...]) -> None:
        self._distances = module.distances
        self._query = module.make_distances(model, spec)

    def signed(self, data: object) -> tuple[np.ndarray, np.ndarray] | None:
        """(L · O obstacle pairs' d, P self pairs' d) [m] at the kinematics in ``data``.

        Args:
            data: The pin.Data of the arm's model after forward kinematics at the state.

        Returns:
            The two arrays, or None where the scene's own query must run.
        """
        result = self._distances(self._query, data)
        return None if type(result) is int else result
