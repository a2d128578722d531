"""The simulator: tracking at the rate the gains set, statuses instead of NaN, the record."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

import toolkit
from toolkit.collision import CollisionScene
from toolkit.errors import InputError
from toolkit.obstacles import rectangle
from toolkit.potentials import (
    ClearancePotential,
    Dissipation,
    JointLimitPotential,
    ThesisObstaclePotential,
)
from toolkit.simulation import (
    ResultFileError,
    SimulationResult,
    SimulationSettings,
    Simulator,
    TaskPriorityController,
)
from toolkit.simulation.controller import ControllerSolution
from toolkit.simulation.hqp_controller import HierarchicalController
from toolkit.solver import DampedPseudoInverse, PrioritySolver
from toolkit.tasks import JointBounds, PotentialTask, TipPositionTask, TrackingTask
from toolkit.trajectories import straight_line

ARM3 = toolkit.load_preset("arm3")
ARM4 = toolkit.load_preset("arm4")


def _finite(result: SimulationResult) -> bool:
    arrays = [
        result.t,
        result.q,
        result.qd,
        result.tip,
        result.tip_desired,
        result.tracking_error,
        result.manipulability,
        result.min_distance_by_obstacle,
        *result.potentials.values(),
    ]
    return all(np.all(np.isfinite(a)) for a in arrays)


def _tip(model: toolkit.PlanarModel, q: np.ndarray) -> np.ndarray:
    return toolkit.Configuration(model, q).tip_position


def test_acceleration_level_error_follows_the_closed_loop() -> None:
    """From an initial error e₀ the tip error obeys ë + c₁ė + c₂e = 0 (5.4)."""
    q0 = toolkit.preset("arm4").q0_array
    start = _tip(ARM4, q0)
    e0 = np.array([0.02, -0.01])
    target = start + e0
    line = straight_line(target, target, 2.0)  # a fixed point: r_d is constant
    c1, c2 = 12.0, 20.0  # roots −2 and −10 [1/s]
    task = TipPositionTask(line, c1=c1, c2=c2)
    controller = TaskPriorityController(
        ARM4, [task, PotentialTask([], [Dissipation(1.0)])], "acceleration"
    )
    result = Simulator(controller, SimulationSettings(2.0, dt=1e-3, samples=200), line).run(q0)
    assert result.status.completed
    # e(t) = e₀ (5/4 e^{−2t} − 1/4 e^{−10t}) for ė(0) = 0.
    expected = np.outer(1.25 * np.exp(-2 * result.t) - 0.25 * np.exp(-10 * result.t), e0)
    error = result.tip_desired - result.tip
    assert np.max(np.abs(error - expected)) < 1e-6


def test_velocity_level_error_decays_at_the_gain() -> None:
    q0 = toolkit.preset("arm3").q0_array
    start = _tip(ARM3, q0)
    line = straight_line(start + [0.01, 0.02], start + [0.01, -0.3], 1.0, "linear")
    task = TipPositionTask(line, gain=8.0)
    controller = TaskPriorityController(ARM3, [task], "velocity")
    result = Simulator(controller, SimulationSettings(1.0, dt=1e-3, samples=100), line).run(q0)
    assert result.status.completed
    # ė = −K e exactly (the linear profile's ṙ_d is fed forward): e(t) = e₀ e^{−K t}.
    expected = math.hypot(0.01, 0.02) * np.exp(-8.0 * result.t)
    assert np.max(np.abs(result.tracking_error - expected)) < 1e-7


def test_rk4_and_adaptive_agree() -> None:
    q0 = toolkit.preset("arm4").q0_array
    line = straight_line(_tip(ARM4, q0), (1.1, 0.3), 1.0)
    results = []
    for integrator in ("rk4", "adaptive"):
        tasks = [
            TipPositionTask(line, c1=20, c2=100),
            PotentialTask(
                [JointLimitPotential(np.radians([180, 120, 120, 150]), 1.0)], [Dissipation(1.0)]
            ),
        ]
        controller = TaskPriorityController(ARM4, tasks, "acceleration")
        settings = SimulationSettings(1.0, dt=1e-3, samples=50, integrator=integrator)  # type: ignore[arg-type]
        results.append(Simulator(controller, settings, line).run(q0))
    assert all(r.status.completed for r in results)
    assert np.max(np.abs(results[0].q - results[1].q)) < 1e-6


def test_barrier_crossing_is_a_status_not_nan() -> None:
    """The tip is sent through a box: the clearance barrier must be crossed."""
    q0 = toolkit.preset("arm3").q0_array
    start = _tip(ARM3, q0)
    box = rectangle(start + [0.0, -0.4], (0.3, 0.2), name="wall")
    scene = CollisionScene(ARM3, [box])
    line = straight_line(start, start + [0.0, -0.8], 1.0)
    clearance = ClearancePotential(1e-4, 0.1)
    tasks = [TipPositionTask(line, c1=60, c2=900), PotentialTask([clearance], [Dissipation(5.0)])]
    controller = TaskPriorityController(ARM3, tasks, "acceleration", scene=scene)
    result = Simulator(
        controller, SimulationSettings(1.0, dt=1e-3, samples=100), line, [clearance]
    ).run(q0)
    assert result.status.code == "barrier_crossed"
    assert "wall" in result.status.where and 0.0 < result.status.time < 1.0
    assert result.rejected_steps > 0  # it tried smaller steps first
    assert _finite(result) and result.t[-1] <= result.status.time
    assert result.min_distance_by_obstacle.min() > 0.0  # every recorded state is valid


@pytest.mark.parametrize("integrator", ["rk4", "adaptive"])
def test_joint_limit_is_a_status(integrator: str) -> None:
    spec = toolkit.planar_arm("tight", (0.5, 0.5, 0.5), (1.0, 1.0, 1.0), q_max=0.6)
    model = toolkit.load_spec(spec)
    q0 = np.array([0.1, 0.2, 0.3])
    start = _tip(model, q0)
    line = straight_line(start, (0.4, 0.6), 1.0)  # needs far more bend than ±0.6 rad
    controller = TaskPriorityController(model, [TipPositionTask(line, gain=10.0)], "velocity")
    # Short samples and a coarse largest step: a step into the limit is halved up to
    # max_halvings times, each retry re-integrating its sample from the start.
    settings = SimulationSettings(1.0, dt=1e-2, samples=100, integrator=integrator)  # type: ignore[arg-type]
    result = Simulator(controller, settings, line).run(q0)
    assert result.status.code == "joint_limit"
    assert 0.0 < result.status.time < 1.0
    assert result.status.where.startswith("joint '")
    assert _finite(result) and np.all(np.abs(result.q) < 0.6)


class _Unstable:
    """A task with positive velocity feedback: θ̈ = +50 θ̇ grows without bound."""

    name = "unstable"

    def error(self, state, t):
        return np.zeros(state.model.dof)

    def jacobian(self, state):
        return np.eye(state.model.dof)

    def velocity_target(self, state, t):
        return np.zeros(state.model.dof)

    def acceleration_target(self, state, t):
        return 50.0 * state.qd


def test_blow_up_is_a_status() -> None:
    model = toolkit.load_spec(toolkit.planar_arm("free", (1.0, 1.0, 1.0), (1.0, 1.0, 1.0), 1e9))
    controller = TaskPriorityController(model, [_Unstable()], "acceleration")
    settings = SimulationSettings(1.0, dt=1e-3, samples=100, max_joint_speed=1e3)
    result = Simulator(controller, settings).run(np.zeros(3), [0.1, 0.0, 0.0])
    assert result.status.code == "blow_up"
    assert "joint1" in result.status.reason and 0.1 < result.status.time < 1.0
    assert _finite(result)


def test_a_failing_stage_is_caught() -> None:
    """The thesis potential evaluated with a midpoint inside an obstacle never yields a force."""
    q0 = toolkit.preset("arm3").q0_array
    start = _tip(ARM3, q0)
    obstacle = rectangle(start + [-0.2, -0.5], (0.6, 0.3), name="slab")
    potential = ThesisObstaclePotential([obstacle], 1e-6)
    line = straight_line(start, start + [0.0, -1.0], 1.0)
    controller = TaskPriorityController(
        ARM3,
        [TipPositionTask(line, c1=60, c2=900), PotentialTask([potential], [Dissipation(1.0)])],
        "acceleration",
    )
    result = Simulator(
        controller, SimulationSettings(1.0, dt=1e-3, samples=100), line, [potential]
    ).run(q0)
    assert result.status.code == "barrier_crossed" and "slab" in result.status.reason
    assert _finite(result)


def test_initial_state_must_be_valid() -> None:
    controller = TaskPriorityController(ARM3, [_Unstable()], "acceleration")
    limits = JointLimitPotential([0.1, 0.1, 0.1], 1.0)
    with pytest.raises(InputError, match="initial state"):
        Simulator(controller, SimulationSettings(1.0), potentials=[limits]).run([0.5, 0.0, 0.0])
    with pytest.raises(InputError, match="3 entries"):
        Simulator(controller, SimulationSettings(1.0)).run([0.0, 0.0])


def test_collisions_are_logged_and_stop_when_asked() -> None:
    q0 = toolkit.preset("arm3").q0_array
    start = _tip(ARM3, q0)
    scene = CollisionScene(ARM3, [rectangle(start + [0.0, -0.4], (0.3, 0.2), name="wall")])
    line = straight_line(start, start + [0.0, -0.8], 1.0)
    for stop in (False, True):
        controller = TaskPriorityController(
            ARM3, [TipPositionTask(line, gain=10.0)], "velocity", scene=scene
        )
        settings = SimulationSettings(1.0, dt=1e-3, samples=100, stop_on_collision=stop)
        result = Simulator(controller, settings, line).run(q0)
        assert "wall" in result.metadata["collisions"]
        assert result.metadata["min_distance_all_steps"]["wall"] < 0
        assert result.status.code == ("collision" if stop else "completed")


def test_damped_solver_through_a_singularity() -> None:
    """Velocity level along a line through the arm's stretched posture."""
    spec = toolkit.planar_arm("two", (0.5, 0.5), (1.0, 1.0))
    model = toolkit.load_spec(spec)
    q0 = np.array([0.0, 0.6])
    line = straight_line(_tip(model, q0), (1.2, 0.0), 1.0)  # beyond reach: ends stretched
    solver = PrioritySolver(inverse=DampedPseudoInverse(0.05, 0.1))
    controller = TaskPriorityController(
        model, [TipPositionTask(line, gain=5.0)], "velocity", solver=solver
    )
    result = Simulator(controller, SimulationSettings(1.0, dt=1e-3, samples=100), line).run(q0)
    assert result.status.completed and _finite(result)
    assert np.abs(result.qd).max() < 20.0


def test_result_round_trip_and_atomic_save(tmp_path: Path) -> None:
    q0 = toolkit.preset("arm3").q0_array
    line = straight_line(_tip(ARM3, q0), _tip(ARM3, q0) + [0.0, -0.2], 0.5)
    potential = JointLimitPotential(np.full(3, np.pi), 1.0)
    controller = TaskPriorityController(
        ARM3, [TipPositionTask(line, gain=5.0), PotentialTask([potential])], "velocity"
    )
    result = Simulator(
        controller, SimulationSettings(0.5, dt=1e-2, samples=10), line, [potential]
    ).run(q0, metadata={"name": "demo"})
    path = result.save(tmp_path / "run" / "result.npz")
    loaded = SimulationResult.load(path)
    assert np.array_equal(loaded.q, result.q) and np.array_equal(
        loaded.tip_desired, result.tip_desired
    )
    assert loaded.status == result.status and loaded.metadata["name"] == "demo"
    assert np.array_equal(loaded.potentials["joint_limits"], result.potentials["joint_limits"])
    with np.load(path) as data:
        assert {"t", "q", "qd", "tip", "tip_desired"} <= set(data.files)
    assert [p.name for p in path.parent.iterdir()] == ["result.npz"]  # no temporary left
    (tmp_path / "bad.npz").write_bytes(b"not a zip")
    with pytest.raises(ResultFileError):
        SimulationResult.load(tmp_path / "bad.npz")


def test_settings_refuse_a_run_that_would_never_end() -> None:
    with pytest.raises(InputError, match="would take"):
        SimulationSettings(1.0, dt=1e-12)
    with pytest.raises(InputError, match="dt must be"):
        SimulationSettings(1.0, dt=2.0)


def test_the_tip_task_is_the_tracking_loop() -> None:
    """The tip task gives (5.6) of the tip: the loop of TrackingTask, term for term."""
    line = straight_line(np.array([0.6, 0.4]), np.array([0.2, 0.9]), 2.0)
    task = TipPositionTask(line, gain=7.0, c1=30.0, c2=200.0)
    assert isinstance(task, TrackingTask) and task.name == "tip_position"
    rng = np.random.default_rng(3)
    for _ in range(5):
        q, qd, t = rng.uniform(-2, 2, 4), rng.uniform(-1, 1, 4), float(rng.uniform(0, 2))
        state = toolkit.Configuration(ARM4, q, qd)
        r, rd, rdd = line.position(t), line.velocity(t), line.acceleration(t)
        e, e_rate = r - state.tip_position, rd - state.tip_jacobian @ qd
        h = rdd - state.tip_jdot_qdot + 30.0 * e_rate + 200.0 * e
        assert np.array_equal(task.error(state, t), e)
        assert np.array_equal(task.error_rate(state, t), e_rate)
        assert np.array_equal(task.velocity_target(state, t), rd + 7.0 * e)
        assert np.array_equal(task.acceleration_target(state, t), h)


def test_solve_returns_the_command_and_what_each_level_misses() -> None:
    q, qd, t = toolkit.preset("arm4").q0_array, np.full(4, 0.1), 0.3
    start = _tip(ARM4, q)
    line = straight_line(start, start + [0.1, -0.1], 1.0)
    tasks = [TipPositionTask(line), PotentialTask([JointLimitPotential(np.full(4, np.pi), 1.0)])]
    controller = TaskPriorityController(ARM4, tasks, "acceleration")
    solution = controller.solve(t, q, qd)
    assert isinstance(solution, ControllerSolution) and solution.level == "acceleration"
    assert solution.details is not None and solution.names == ("tip_position", "potentials")
    assert solution.residuals == controller.last_solution.residuals  # type: ignore[union-attr]
    # evaluate: the same command, by the fused step (which keeps no record of the levels)
    np.testing.assert_allclose(controller.evaluate(t, q, qd), solution.x, rtol=0, atol=1e-10)
    assert controller.fused_reason == "" and controller.last_solution is None
    assert solution.residuals[0] < 1e-9 < solution.residuals[1]  # the tip met, then the rest
    with pytest.raises(dataclasses.FrozenInstanceError):
        solution.x = np.zeros(4)  # type: ignore[misc]

    bounds = JointBounds(ARM4.lower, ARM4.upper, dt=1e-2)
    hqp = HierarchicalController(ARM4, tasks[:1], [bounds], level="velocity")
    solution = hqp.solve(t, q)
    assert solution.level == "velocity" and solution.names == ("constraints", "tip_position")
    assert solution.residuals == tuple(s.norm for s in hqp.last_hqp.slacks)  # type: ignore[union-attr]
    assert max(solution.residuals) < 1e-8  # the bounds held and the tip met
    # evaluate: the same command, by the fused step (no row binds: no QP)
    np.testing.assert_allclose(hqp.evaluate(t, q), solution.x, rtol=0, atol=1e-10)
    assert hqp.fused_reason == "" and hqp.last_hqp is not None and hqp.last_hqp.qp_solves == 0


def test_the_simulator_takes_the_command_from_evaluate() -> None:
    # evaluate is the command alone (the fused step where it applies); solve also records
    # every level, for whoever reads that record: the simulator does not
    calls = {"evaluate": 0, "solve": 0}

    class Counted(TaskPriorityController):
        def evaluate(self, t: float, q: object, qd: object = None) -> np.ndarray:
            calls["evaluate"] += 1
            return super().evaluate(t, q, qd)  # type: ignore[arg-type]

        def solve(self, t: float, q: object, qd: object = None) -> ControllerSolution:
            calls["solve"] += 1
            return super().solve(t, q, qd)  # type: ignore[arg-type]

    q0 = toolkit.preset("arm3").q0_array
    line = straight_line(_tip(ARM3, q0), _tip(ARM3, q0) + [0.0, -0.1], 0.2)
    controller = Counted(ARM3, [TipPositionTask(line, gain=5.0)], "velocity")
    result = Simulator(controller, SimulationSettings(0.2, dt=1e-2, samples=4), line).run(q0)
    assert result.status.completed and result.steps == 20
    assert calls["evaluate"] >= 4 * 20  # every RK4 stage
    assert calls["solve"] == calls["evaluate"]  # not fused (one task): each evaluate solved
