"""The hierarchical QP's velocity step fused: the least-squares steps where no row binds.

Where none of the constraints' rows (clearance with self pairs, joint bounds) binds, the HQP
takes each level's least-squares step (toolkit/solver/hqp.py) and the fused step computes
them in closed form; where a row binds, or is within round-off of its limit, the Python
implementation runs and solves the QP. Either way ``evaluate`` equals the Python
implementation to 1e-10, and ``last_hqp`` is the record ``solve`` would have made.
"""

from __future__ import annotations

import numpy as np
import pytest

from tests.compiled.fused_controllers import TOLERANCE
from tests.paths.harness import _hqp_controller
from toolkit import compiled
from toolkit.bench.evaluation import TIME, arm_model, reach
from toolkit.collision.scene import CollisionScene
from toolkit.errors import InputError, ToolkitError
from toolkit.kinematics import Configuration
from toolkit.obstacles import circle
from toolkit.potentials import ManipulabilityPotential
from toolkit.scenarios import build, load_scenario
from toolkit.simulation.hqp_controller import HierarchicalController, SlackRecord
from toolkit.solver import HierarchicalQP
from toolkit.tasks import ClearanceConstraint, JointBounds, PotentialTask, TipPositionTask
from toolkit.trajectories.straight_line import straight_line


def _evaluated(controller: HierarchicalController, q: np.ndarray, qd: np.ndarray) -> bool:
    """``evaluate`` at (q, q̇) against ``solve`` on the Python implementation, its record too.

    Returns whether the fused step answered (its record is then made when asked for).
    """
    x = controller.evaluate(TIME, q, qd)
    fused = controller._fused_command is not None
    record = controller.last_hqp
    assert record is not None and (record.x is x or np.array_equal(record.x, x))
    with compiled.reference_path():
        reference = controller.solve(TIME, q, qd)
    expected = controller.last_hqp
    assert expected is not None
    scale = max(1.0, float(np.abs(reference.x).max()))
    assert float(np.abs(x - reference.x).max()) <= TOLERANCE * scale
    assert record.qp_solves == expected.qp_solves
    for mine, theirs in zip(record.slacks, expected.slacks, strict=True):
        assert mine.name == theirs.name
        assert abs(mine.norm - theirs.norm) <= TOLERANCE * max(1.0, theirs.scale)
    return fused


def _states(model_name: str, count: int, seed: int) -> list[tuple[np.ndarray, np.ndarray]]:
    model = arm_model(model_name)
    rng = np.random.default_rng(seed)
    return [
        (
            np.clip(rng.uniform(-2.0, 2.0, model.dof), 0.9 * model.lower, 0.9 * model.upper),
            rng.normal(size=model.dof),
        )
        for _ in range(count)
    ]


@pytest.mark.parametrize("arm", ["arm3", "arm4", "arm7"])
def test_the_velocity_step_is_fused_where_no_row_binds(arm: str) -> None:
    controller = _hqp_controller(arm_model(arm), "velocity")
    assert controller.fused_reason == ""
    solved = []
    for q, qd in _states(arm, 16, 5):
        fused = _evaluated(controller, q, qd)
        record = controller.last_hqp
        assert record is not None
        solved.append(record.qp_solves)
        # the step answers exactly where the Python implementation solves no QP
        assert fused == (record.qp_solves == 0)
    assert 0 in solved and max(solved) >= 1  # both kinds of state are drawn


@pytest.mark.parametrize("arm", ["arm4", "arm7"])
def test_clearance_rows_that_bind_are_never_left_out(arm: str) -> None:
    """Only clearance rows: the pairs the step skips (their rows cannot bind) never hide one
    that does; the step answers exactly where the Python HQP solves no QP."""
    model = arm_model(arm)
    R = reach(model)
    obstacles = [
        circle((0.5 * R, 0.3 * R), 0.08 * R, "near"),
        circle((-0.2 * R, 0.5 * R), 0.1 * R, "far"),
    ]
    line = straight_line((0.45 * R, 0.2 * R), (0.3 * R, -0.3 * R), 0.3)
    controller = HierarchicalController(
        model,
        [TipPositionTask(line)],
        [ClearanceConstraint(0.02 * R, gamma=2.0, watch=0.6 * R)],
        "velocity",
        scene=CollisionScene(model, obstacles),
    )
    assert controller.fused_reason == ""
    solved = []
    for q, qd in _states(arm, 24, 11):
        try:
            fused = _evaluated(controller, q, qd)
        except ToolkitError:  # a link inside an obstacle: both paths refuse it
            continue
        record = controller.last_hqp
        assert record is not None
        assert fused == (record.qp_solves == 0)
        solved.append(record.qp_solves)
    assert solved.count(0) >= 3 and sum(s > 0 for s in solved) >= 3


def test_without_a_posture_task_the_step_is_the_tip_level_alone() -> None:
    model = arm_model("arm7")
    R = reach(model)
    scene = CollisionScene(model, [circle((0.8 * R, 0.6 * R), 0.05 * R)])
    line = straight_line((0.45 * R, 0.2 * R), (0.3 * R, -0.3 * R), 1.0)
    controller = HierarchicalController(
        model,
        [TipPositionTask(line)],
        [ClearanceConstraint(0.01 * R, watch=0.5 * R)],
        "velocity",
        scene=scene,
    )
    assert controller.fused_reason == ""
    assert sum(_evaluated(controller, q, qd) for q, qd in _states("arm7", 8, 2)) >= 4


def test_a_bound_the_tip_step_breaks_goes_to_the_qp() -> None:
    model = arm_model("arm4")
    line = straight_line((0.5, 0.3), (0.2, -0.3), 0.2)  # fast: the least-squares step is large
    tight = np.full(4, 0.05)
    controller = HierarchicalController(
        model,
        [TipPositionTask(line)],
        [JointBounds(-np.full(4, 3.0), np.full(4, 3.0), 0.01, velocity_limit=tight)],
        "velocity",
    )
    assert controller.fused_reason == ""
    q, qd = np.array([0.3, 0.6, -0.4, 0.5]), np.zeros(4)
    assert not _evaluated(controller, q, qd)  # the QP decided it
    record = controller.last_hqp
    assert record is not None and record.qp_solves >= 1
    assert float(np.abs(record.x).max()) <= 0.05 * (1 + 1e-8)
    loose = JointBounds(-np.full(4, 3.0), np.full(4, 3.0), 0.01, velocity_limit=np.full(4, 1e3))
    controller.constraints = (loose,)  # replaced: the step is made again, and now answers
    assert _evaluated(controller, q, qd)


def test_a_link_inside_the_safe_distance_goes_to_the_qp() -> None:
    model = arm_model("arm4")
    q, qd = np.array([0.3, 0.6, -0.4, 0.5]), np.zeros(4)
    state = Configuration(model, q)
    elbow, start = state.joint_positions[2], state.tip_position
    centre = elbow + [0.0, 0.06]
    for _ in range(3):  # move the obstacle until the nearest link is 1 cm from it
        scene = CollisionScene(model, [circle(centre, 0.05)])
        gap = float(Configuration(model, q, scene=scene).distances.distance.min())
        centre = centre + [0.0, 0.01 - gap]
    assert abs(gap - 0.01) < 1e-3
    line = straight_line(start, start + [-0.002, 0.001], 10.0)  # slow, from the tip: no push
    controller = HierarchicalController(
        model,
        [TipPositionTask(line), PotentialTask([ManipulabilityPotential(1.0)], name="posture")],
        [ClearanceConstraint(0.03, watch=0.3)],  # d < d_s: level 0 binds at q̇ = 0
        "velocity",
        scene=scene,
    )
    assert controller.fused_reason == ""
    assert not _evaluated(controller, q, qd)
    assert controller.last_hqp is not None and controller.last_hqp.qp_solves >= 1
    controller.constraints[0].d_safe = 0.001  # set in place: seen, and the rows now hold
    assert _evaluated(controller, q, qd)


def test_self_pairs_in_the_watch_give_rows_and_are_fused() -> None:
    built = build(load_scenario("hyper/horn10_hqp_vel"))
    controller = built.controller
    assert isinstance(controller, HierarchicalController) and built.scene.self_contact
    constraint = next(c for c in controller.constraints if isinstance(c, ClearanceConstraint))
    n = built.q0.size
    qd = np.zeros(n)
    watched = fused = 0
    for bend in np.linspace(0.2, 0.6, 9):  # the chain curls onto itself
        curled = np.r_[built.q0[0], np.full(n - 1, bend)]
        controller.solve(TIME, curled, qd)
        rows = constraint.self_rows(controller.state).size
        taken = _evaluated(controller, curled, qd)
        watched += rows > 0
        fused += taken and rows > 0
    assert watched >= 3 and fused >= 1  # self rows acted in the fused step
    assert _evaluated(controller, built.q0, built.qd0)


def test_the_slack_record_reads_the_fused_command() -> None:
    built = build(load_scenario("hyper/horn10_hqp_vel"))
    controller = built.controller
    assert isinstance(controller, HierarchicalController)
    record = next(p for p in built.potentials if isinstance(p, SlackRecord))
    controller.evaluate(TIME, built.q0, built.qd0)
    assert controller._fused_command is not None
    fused = record.value(controller.state)
    with compiled.reference_path():
        controller.evaluate(TIME, built.q0, built.qd0)
    assert abs(fused - record.value(controller.state)) <= 1e-12
    assert fused <= 1e-12  # the tip level is met: no row binds


def test_constants_set_in_place_make_the_step_again() -> None:
    controller = _hqp_controller(arm_model("arm7"), "velocity")
    q, qd = next((q, qd) for q, qd in _states("arm7", 16, 5) if _evaluated(controller, q, qd))
    clearance, bounds = controller.constraints
    assert isinstance(clearance, ClearanceConstraint) and isinstance(bounds, JointBounds)
    for change in (
        lambda: setattr(clearance, "gamma", 2.0),
        lambda: setattr(clearance, "watch", 0.2 * reach(controller.model)),
        lambda: setattr(bounds, "gamma", 50.0),
        lambda: setattr(bounds, "upper", np.full(7, 2.5)),
        lambda: setattr(controller.hqp, "tolerance", 1e-7),
        lambda: setattr(controller, "hqp", HierarchicalQP(tolerance=1e-8)),
    ):
        change()
        _evaluated(controller, q, qd)  # equal to the reference whichever path answered
        assert controller.fused_reason == ""


def test_what_the_fused_step_does_not_cover_says_why() -> None:
    model = arm_model("arm4")
    line = straight_line((0.5, 0.3), (0.2, -0.3), 1.0)
    bounds = JointBounds(-np.full(4, 3.0), np.full(4, 3.0), 0.01)
    cases = {
        "velocity level only": HierarchicalController(
            model, [TipPositionTask(line)], [bounds], "acceleration"
        ),
        "torque": HierarchicalController(
            model,
            [TipPositionTask(line)],
            [JointBounds(-np.full(4, 3.0), np.full(4, 3.0), 0.01, torque_limit=5.0)],
            "velocity",
        ),
        "rank tolerance": HierarchicalController(
            model, [TipPositionTask(line)], [bounds], "velocity", HierarchicalQP(rcond=0.05)
        ),
        "broad-phase cutoff": HierarchicalController(
            model,
            [TipPositionTask(line)],
            [ClearanceConstraint(0.01, watch=0.3)],
            "velocity",
            scene=CollisionScene(model, [circle((0.6, 0.6), 0.05)], cutoff=0.2),
        ),
    }
    for words, controller in cases.items():
        assert words in controller.fused_reason, (words, controller.fused_reason)
        q, qd = np.array([0.3, 0.6, -0.4, 0.5]), np.zeros(4)
        controller.evaluate(TIME, q, qd)
        assert controller._fused_command is None and controller.last_hqp is not None


def test_the_bounds_and_constraints_set_again_are_checked_copied_and_frozen() -> None:
    model = arm_model("arm4")
    line = straight_line((0.5, 0.3), (0.2, -0.3), 0.2)
    bounds = JointBounds(-np.full(4, 3.0), np.full(4, 3.0), 0.01, velocity_limit=np.full(4, 1e3))
    controller = HierarchicalController(model, [TipPositionTask(line)], [bounds], "velocity")
    q, qd = np.array([0.3, 0.6, -0.4, 0.5]), np.zeros(4)
    assert _evaluated(controller, q, qd)
    limit = np.full(4, 1e3)
    bounds.velocity_limit = limit  # a copy, read-only: changing it in place is refused
    assert bounds.velocity_limit is not limit and not bounds.velocity_limit.flags.writeable
    with pytest.raises(ValueError, match="read-only"):
        bounds.velocity_limit[:] = 0.05
    bounds.velocity_limit = 0.05  # one value for every joint, as the constructor takes it
    assert not _evaluated(controller, q, qd)  # now the tip's step breaks it: the QP
    bounds.lower = [-3.0, -3.0, -3.0, -3.0]  # a list, as the constructor takes it
    assert isinstance(bounds.lower, np.ndarray) and not bounds.lower.flags.writeable
    with pytest.raises(InputError, match="below upper"):
        bounds.upper = np.full(4, -4.0)
    bounds.velocity_limit = None
    assert _evaluated(controller, q, qd)
    controller.constraints = []  # a tuple is kept: appending to the list given is not possible
    assert controller.constraints == ()
    with pytest.raises(InputError, match="is not a constraint"):
        controller.constraints = [bounds, "bounds"]  # type: ignore[list-item]
    controller.tasks = [TipPositionTask(line)]
    assert isinstance(controller.tasks, tuple)


def test_the_record_of_a_fused_evaluation_is_of_its_own_state() -> None:
    controller = _hqp_controller(arm_model("arm7"), "velocity")
    states = [(q, qd) for q, qd in _states("arm7", 16, 5) if _evaluated(controller, q, qd)]
    (q, qd), (other, other_qd) = states[:2]
    with compiled.reference_path():
        controller.solve(TIME, q, qd)
    expected = controller.last_hqp
    assert expected is not None
    controller.evaluate(TIME, q, qd)
    controller.state.update(other, other_qd)  # moved before the record is read
    record = controller.last_hqp
    assert record is not None and np.array_equal(controller.state.q, other)  # moved back
    for mine, theirs in zip(record.slacks, expected.slacks, strict=True):
        assert abs(mine.norm - theirs.norm) <= TOLERANCE * max(1.0, theirs.scale)
    controller.evaluate(TIME, q, qd)
    controller.constraints[0].gamma = 3.0  # a constant set since: no record of then
    assert controller.last_hqp is None
