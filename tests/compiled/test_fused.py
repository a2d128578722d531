"""The fused control step (toolkit.compiled.fused): what it covers, equal to the Python path.

Each comparison evaluates a controller with ``evaluate`` (the fused step where it applies)
and again inside :func:`toolkit.compiled.reference_path` (the Python path, the reference),
and holds the commands to 1e-10 relative to max(1, max |x_ref|). The harness of
``tests/paths`` compares ``evaluate`` on every case besides; here are the step's own
branches: its coverage, its fallbacks, its inputs, the state it leaves and its build.
"""

from __future__ import annotations

import math
import types
import warnings

import numpy as np
import pytest

from tests.compiled.fused_controllers import TOLERANCE, compare, raises_alike
from tests.random_arms import random_planar_urdf
from toolkit import compiled
from toolkit.bench.evaluation import arm_model, build_controller
from toolkit.compiled import fused
from toolkit.description.arm_spec import planar_arm
from toolkit.description.urdf_writer import arm_urdf_string
from toolkit.errors import ToolkitError
from toolkit.kinematics.configuration import Configuration
from toolkit.model.loader import load
from toolkit.model.planar_model import PlanarModel
from toolkit.potentials import (
    Dissipation,
    JointLimitPotential,
    ManipulabilityPotential,
    PosturePotential,
    symmetric_limits,
)
from toolkit.simulation.controller import Level, TaskPriorityController
from toolkit.solver.priority import PrioritySolver
from toolkit.solver.pseudoinverse import DampedPseudoInverse
from toolkit.tasks import PotentialTask, TipPositionTask
from toolkit.trajectories.curves import CircularArc
from toolkit.trajectories.straight_line import straight_line

LEVELS: tuple[Level, ...] = ("velocity", "acceleration")


def _controller(
    model: PlanarModel,
    level: Level,
    *,
    path: object = None,
    solver: PrioritySolver | None = None,
    manipulability: float = 1.0,
) -> TaskPriorityController:
    """The tip on a line (or ``path``), then p = −k w and P_J (and D at acceleration level)."""
    R = float(np.sum(model.link_lengths))
    line = path or straight_line((0.45 * R, 0.2 * R), (0.3 * R, -0.3 * R), 1.0)
    potentials = [
        ManipulabilityPotential(manipulability),
        JointLimitPotential(symmetric_limits(model), 0.5),
    ]
    dissipation = [Dissipation(0.5), Dissipation(0.25)] if level == "acceleration" else []
    tasks = [TipPositionTask(line), PotentialTask(potentials, dissipation, gain=0.7)]  # type: ignore[arg-type]
    return TaskPriorityController(model, tasks, level, solver=solver)


def _states(model: PlanarModel, count: int, seed: int) -> list[tuple[np.ndarray, np.ndarray]]:
    rng = np.random.default_rng(seed)
    limits = np.minimum(symmetric_limits(model), 2.5)
    return [
        (rng.uniform(-0.9, 0.9, model.dof) * limits, rng.normal(size=model.dof))
        for _ in range(count)
    ]


def _fused_arm4(level: Level, seed: int) -> tuple[TaskPriorityController, np.ndarray, np.ndarray]:
    """arm4's controller at ``level`` and a seeded state, the fused step checked at it."""
    model = arm_model("arm4")
    controller = _controller(model, level)
    q, qd = _states(model, 1, seed)[0]
    assert compare(controller, 0.3, q, qd)
    return controller, q, qd


def _gravity_arm() -> PlanarModel:
    spec = planar_arm("vertical", [0.5, 0.4, 0.3, 0.2], [2.0, 1.5, 1.0, 0.5], math.radians(160))
    return load(arm_urdf_string(spec), gravity=(0.0, -9.81))


MODELS = {
    "arm3": lambda: arm_model("arm3"),
    "arm4": lambda: arm_model("arm4"),
    "arm7": lambda: arm_model("arm7"),
    "planar15": lambda: arm_model("planar15"),
    "random-tilted": lambda: load(random_planar_urdf(np.random.default_rng(5), 6, tilted=True)),
    "random-fixed": lambda: load(random_planar_urdf(np.random.default_rng(9), 5)),
    "gravity": _gravity_arm,
}


@pytest.mark.parametrize("level", LEVELS)
@pytest.mark.parametrize("name", sorted(MODELS))
def test_the_fused_step_equals_the_python_path(name: str, level: Level) -> None:
    model = MODELS[name]()
    controller = _controller(model, level)
    assert controller.fused_reason == ""
    taken = [compare(controller, 0.3, q, qd) for q, qd in _states(model, 12, 1)]
    assert sum(taken) >= 10  # the closed form is the branch almost everywhere


@pytest.mark.parametrize("profile", ["cubic", "linear", "trapezoidal"])
@pytest.mark.parametrize("t", [-0.5, 0.0, 0.1, 0.2, 0.5, 0.8, 0.9, 1.0, 1.7])
def test_the_line_is_sampled_by_its_timing_law_in_the_step(profile: str, t: float) -> None:
    model = arm_model("arm4")
    path = straight_line((0.6, 0.9), (1.1, -0.4), 1.0, profile)  # type: ignore[arg-type]
    controller = _controller(model, "acceleration", path=path)
    q, qd = _states(model, 1, 2)[0]
    assert compare(controller, t, q, qd)


def test_another_path_is_sampled_in_python_and_the_step_fused() -> None:
    model = arm_model("arm4")
    arc = CircularArc(np.array([0.2, 0.3]), 0.4, 0.0, 2.0, 1.5)
    controller = _controller(model, "acceleration", path=arc)
    assert controller.fused_reason == ""
    for q, qd in _states(model, 4, 3):
        assert compare(controller, 0.6, q, qd)


def test_a_damped_first_level_is_fused_where_it_does_not_damp() -> None:
    model = arm_model("arm4")
    # σ₂ above ε nearly everywhere: the exact inverse, fused; at q = 0 (stretched) it damps
    solver = PrioritySolver(first_inverse=DampedPseudoInverse(epsilon=1e-3, max_damping=0.1))
    controller = _controller(model, "velocity", solver=solver)
    assert controller.fused_reason == ""
    assert all(compare(controller, 0.3, q, qd) for q, qd in _states(model, 6, 4))
    stretched = np.zeros(model.dof)
    assert not compare(controller, 0.3, stretched, stretched)  # the Python path damps it


def test_a_singular_arm_falls_back_to_the_svd_of_the_python_path() -> None:
    model = arm_model("arm7")
    for level in LEVELS:
        controller = _controller(model, level)
        zeros = np.zeros(model.dof)
        assert not compare(controller, 0.3, zeros, zeros)  # w = 0: the SVD branch
        assert controller.fused_reason == ""


def test_a_state_outside_a_domain_raises_as_the_python_path_does() -> None:
    model = arm_model("arm4")
    controller = _controller(model, "acceleration")
    q = symmetric_limits(model) * 1.01
    with pytest.raises(ToolkitError) as fused_error:
        controller.evaluate(0.3, q, np.zeros(model.dof))
    with compiled.reference_path(), pytest.raises(ToolkitError) as reference_error:
        controller.evaluate(0.3, q, np.zeros(model.dof))
    assert type(fused_error.value) is type(reference_error.value)
    assert str(fused_error.value) == str(reference_error.value)


def _big_endian(values: np.ndarray) -> np.ndarray:
    return values.astype(">f8")


@pytest.mark.parametrize(
    "convert",
    [
        _big_endian,
        lambda v: v.tolist(),
        lambda v: v.astype(np.float32),
        lambda v: np.repeat(v, 2)[::2],  # a strided view
        lambda v: np.asfortranarray(v[None, :])[0],
        lambda v: v.astype(np.float128) if hasattr(np, "float128") else v.tolist(),
    ],
    ids=["big-endian", "list", "float32", "strided", "fortran-row", "longdouble"],
)
def test_arrays_from_other_sources_give_the_same_command(convert: object) -> None:
    model = arm_model("arm7")
    controller = _controller(model, "acceleration")
    q, qd = _states(model, 1, 6)[0]
    expected = controller.evaluate(0.3, q, qd)
    q_in, qd_in = convert(q), convert(qd)  # type: ignore[operator]
    got = controller.evaluate(0.3, q_in, qd_in)
    # a float32 state is another state: compare with the reference at the same input
    compare(controller, 0.3, q_in, qd_in)
    if not isinstance(q_in, np.ndarray) or q_in.dtype.itemsize >= 8:
        np.testing.assert_allclose(
            got, expected, rtol=0, atol=TOLERANCE * max(1, np.abs(expected).max())
        )


@pytest.mark.parametrize("bad", [math.nan, math.inf, 2e6])
def test_a_state_that_is_not_finite_or_in_range_is_refused_as_by_the_python_path(
    bad: float,
) -> None:
    model = arm_model("arm4")
    controller = _controller(model, "velocity")
    q = np.zeros(model.dof) + 0.3
    q[2] = bad
    raises_alike(controller, 0.3, q)


def test_a_time_that_is_not_a_float_is_read_by_the_python_path() -> None:
    model = arm_model("arm4")
    controller = _controller(model, "velocity")
    q, _ = _states(model, 1, 7)[0]
    assert not compare(controller, 0, q, None)  # an int: the Python path converts it
    assert compare(controller, np.float64(0.25), q, None)  # a float subclass is read


def test_the_state_after_a_fused_evaluation_is_the_state_at_q() -> None:
    model = arm_model("arm7")
    controller = _controller(model, "acceleration")
    q, qd = _states(model, 1, 8)[0]
    controller.evaluate(0.3, q, qd)
    assert controller.last_solution is None
    state = controller.state
    fresh = Configuration(model, q, qd)
    assert not state.q.flags.writeable and not state.qd.flags.writeable
    np.testing.assert_array_equal(state.q, q)
    np.testing.assert_array_equal(state.qd, qd)
    for name in ("tip_position", "tip_jacobian", "tip_jdot_qdot", "midpoint_positions"):
        np.testing.assert_allclose(getattr(state, name), getattr(fresh, name), rtol=0, atol=1e-13)
    assert abs(state.manipulability - fresh.manipulability) <= 1e-13
    q[0] += 1.0  # the caller's array is not the state's
    assert state.q[0] != q[0]


def test_the_step_is_made_again_when_the_tasks_change() -> None:
    controller, q, qd = _fused_arm4("acceleration", 9)
    task = controller.tasks[1]
    assert isinstance(task, PotentialTask)
    task.dissipation = (Dissipation(3.0),)
    assert compare(controller, 0.3, q, qd)  # the new k_D is read
    tip = controller.tasks[0]
    assert isinstance(tip, TipPositionTask)
    tip.c2 = 7.0
    assert compare(controller, 0.3, q, qd)
    task.potentials = (*task.potentials, PosturePotential(np.zeros(controller.model.dof), 1.0))
    assert not compare(controller, 0.3, q, qd)  # a potential the step does not have
    assert "PosturePotential" in controller.fused_reason


def test_what_the_step_does_not_cover_says_why() -> None:
    model = arm_model("arm4")
    chiaverini = _controller(model, "velocity", solver=PrioritySolver("chiaverini"))
    assert "exact priority solver" in chiaverini.fused_reason
    one_task = TaskPriorityController(model, [chiaverini.tasks[0]], "velocity")
    assert "tip task and one potential task" in one_task.fused_reason
    rng = np.random.default_rng(3)
    prismatic = load(random_planar_urdf(rng, 4, prismatic=True))
    assert "not revolute" in _controller(prismatic, "velocity").fused_reason
    for controller in (chiaverini, one_task):
        q, qd = _states(model, 1, 10)[0]
        assert not compare(controller, 0.3, q, qd)


def test_the_bench_rows_of_manipulability_are_fused() -> None:
    for level in LEVELS:
        controller = build_controller(arm_model("arm7"), level, "manipulability")
        assert controller.fused_reason == ""


def test_an_extension_built_from_other_source_or_pinocchio_is_refused() -> None:
    import pinocchio

    good = types.SimpleNamespace(ABI=fused.ABI, PINOCCHIO_VERSION=pinocchio.__version__)
    assert fused._out_of_date(good) is None  # type: ignore[arg-type]
    older = types.SimpleNamespace(ABI=fused.ABI - 1, PINOCCHIO_VERSION=pinocchio.__version__)
    assert "older source" in str(fused._out_of_date(older))  # type: ignore[arg-type]
    other = types.SimpleNamespace(ABI=fused.ABI, PINOCCHIO_VERSION="0.0.1")
    assert "Pinocchio 0.0.1" in str(fused._out_of_date(other))  # type: ignore[arg-type]


def test_without_the_extension_one_warning_and_the_python_path(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setattr(fused, "_module", None)
    monkeypatch.setattr(fused, "_missing", False)
    monkeypatch.setattr(fused, "MODULE", "toolkit.compiled._no_such_extension")
    model = arm_model("arm4")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        first = _controller(model, "velocity")
        second = _controller(model, "acceleration")
        q, qd = _states(model, 1, 11)[0]
        assert not compare(first, 0.3, q, qd)
        assert not compare(second, 0.3, q, qd)
    messages = [str(w.message) for w in caught if issubclass(w.category, RuntimeWarning)]
    assert len(messages) == 1 and "fused control step is not used" in messages[0]
    assert first.fused_reason == "the fused step's extension is not in use"


def test_the_extension_is_built_and_in_use() -> None:
    # make setup builds it; a fresh clone's tests run it (never a silent Python path)
    module = fused.extension()
    assert module is not None
    assert module.ABI == fused.ABI


def test_a_constant_set_in_place_is_read_again() -> None:
    # every watched constant the step reads: the next evaluation takes the new value
    controller, q, qd = _fused_arm4("acceleration", 12)
    task = controller.tasks[1]
    assert isinstance(task, PotentialTask)
    manipulability, limits = task.potentials
    changes = [
        (manipulability, "gain", 5.0),
        (limits, "gain", 0.0),
        (task.dissipation[0], "gain", 4.0),
        (task, "gain", 2.0),
        (controller.tasks[0], "gain", 3.0),
        (controller.tasks[0], "c1", 9.0),
        (limits, "q_max", np.full(controller.model.dof, 2.0)),  # checked and frozen again
    ]
    for target, name, value in changes:
        setattr(target, name, value)
        assert compare(controller, 0.3, q, qd), name  # fused again, with the new value


def test_a_new_path_replaces_the_old_one_without_comparing_arrays() -> None:
    controller, q, qd = _fused_arm4("acceleration", 13)
    tip = controller.tasks[0]
    assert isinstance(tip, TipPositionTask)
    tip.trajectory = straight_line((0.5, 0.3), (0.2, -0.3), 1.0)  # same class, other arrays
    assert compare(controller, 0.3, q, qd)
    with compiled.reference_path():
        controller.evaluate(0.3, q, qd)  # the reference path never plans


def test_an_unrelated_assignment_keeps_the_plan() -> None:
    model = arm_model("arm4")
    controller = _controller(model, "velocity")
    q, _ = _states(model, 1, 14)[0]
    controller.evaluate(0.3, q)
    step = controller._fused.step
    Dissipation(1.0).gain = 2.0  # another object's watched attribute: compared, kept
    _controller(model, "velocity")  # a new controller: the same
    assert compare(controller, 0.3, q, None)
    assert controller._fused.step is step


def test_a_controller_copies_and_pickles_after_a_fused_evaluation() -> None:
    import copy
    import pickle

    model = arm_model("arm4")
    controller = _controller(model, "acceleration")
    q, qd = _states(model, 1, 15)[0]
    expected = controller.evaluate(0.3, q, qd)
    for twin in (copy.deepcopy(controller), pickle.loads(pickle.dumps(controller))):
        np.testing.assert_allclose(twin.evaluate(0.3, q, qd), expected, rtol=0, atol=1e-12)
        assert twin.fused_reason == "" and twin.last_solution is None
        assert twin.state.data is not controller.state.data  # its own step, on its own data


def test_gravity_is_read_as_the_state_reads_it() -> None:
    model = _gravity_arm()
    controller = _controller(model, "acceleration")
    import pinocchio

    model.model.gravity = pinocchio.Motion.Zero()  # after the state was made: it compensates
    assert not np.any(model.model.gravity.linear) and controller.state.has_gravity
    for q, qd in _states(model, 3, 16):
        assert compare(controller, 0.3, q, qd)


def test_a_path_that_raises_and_a_bad_state_raise_as_the_python_path() -> None:
    class Refusing(CircularArc):
        def sample(self, t: float):  # type: ignore[no-untyped-def, override]
            raise ToolkitError("this path refuses every time")

    model = arm_model("arm4")
    arc = Refusing(np.array([0.2, 0.3]), 0.4, 0.0, 2.0, 1.5)
    controller = _controller(model, "velocity", path=arc)
    for q in (np.zeros(3), np.full(model.dof, np.nan), np.full(model.dof, 0.3)):
        raises_alike(controller, 0.3, q)
