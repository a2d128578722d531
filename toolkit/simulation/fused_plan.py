"""Which controllers the fused step covers, and the constants it is made of.

:func:`plan` reads a :class:`~toolkit.simulation.TaskPriorityController` and gives the
constants of its fused step (:class:`toolkit.compiled.fused.FusedStep`), or says why there is
none. The step covers the thesis's stack:

- a :class:`~toolkit.tasks.TipPositionTask` first, on any path (a
  :class:`~toolkit.trajectories.StraightLine` is sampled in the step, another path in
  Python), then one :class:`~toolkit.tasks.PotentialTask` whose potentials are any of
  :class:`~toolkit.potentials.ManipulabilityPotential`,
  :class:`~toolkit.potentials.JointLimitPotential`,
  :class:`~toolkit.potentials.ThesisObstaclePotential` and
  :class:`~toolkit.potentials.ClearancePotential` (its link–obstacle pairs and, where the
  scene avoids self-contact, its link–link pairs; a broad-phase cutoff of none or at least
  d₀), with :class:`~toolkit.potentials.Dissipation`
  at acceleration level;
- the exact :class:`~toolkit.solver.PrioritySolver` with the SVD pseudoinverse, or a damped
  one on the first level;
- an arm of revolute joints at either level, with or without gravity;
- or, for the :class:`~toolkit.simulation.hqp_controller.HierarchicalController` at velocity
  level, the tip task and optionally one potential task of those potentials below the
  constraints' level (a :class:`~toolkit.tasks.ClearanceConstraint`, with the scene's
  self pairs, and :class:`~toolkit.tasks.JointBounds` without torque limits): the step
  takes the levels' least-squares steps where no row binds, and the Python implementation
  solves the QP where one does.

:class:`FusedPlan` keeps a controller's step for the objects and constants it was read
from, and makes it again when they change.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from toolkit.compiled.fused import (
    CLEARANCE,
    JOINT_LIMITS,
    LAWS,
    MANIPULABILITY,
    THESIS,
    FusedDistances,
    FusedStep,
    extension,
)
from toolkit.kinematics.state_cache import MAX_STATE
from toolkit.potentials.clearance import ClearancePotential
from toolkit.potentials.dissipation import Dissipation
from toolkit.potentials.joint_limits import JointLimitPotential
from toolkit.potentials.manipulability import ManipulabilityPotential
from toolkit.potentials.thesis_obstacle import ThesisObstaclePotential
from toolkit.solver.hqp import HierarchicalQP
from toolkit.solver.priority import PrioritySolver, closed_form_damping
from toolkit.solver.pseudoinverse import CLOSED_FORM_CONDITION, PseudoInverse
from toolkit.solver.rows import MAX_ENTRY
from toolkit.tasks.clearance_constraint import ClearanceConstraint
from toolkit.tasks.joint_bounds import JointBounds
from toolkit.tasks.potential_task import PotentialTask
from toolkit.tasks.tip_position import TipPositionTask
from toolkit.trajectories.straight_line import StraightLine
from toolkit.trajectories.timing import TRAPEZOID_RAMP
from toolkit.watched import generation

if TYPE_CHECKING:
    from toolkit.collision.scene import CollisionScene
    from toolkit.simulation.controller import TaskPriorityController
    from toolkit.simulation.hqp_controller import HierarchicalController


def plan(controller: TaskPriorityController) -> tuple[tuple[object, ...], str]:
    """The step's constants for ``controller`` and ``""``, or ``()`` and why it is not fused.

    Returns:
        ``(spec, "")`` where the fused step computes what the controller computes, or
        ``((), reason)``: "the solver is chiaverini" and the like.
    """
    # they import this module
    from toolkit.simulation.controller import TaskPriorityController
    from toolkit.simulation.hqp_controller import HierarchicalController

    hqp: tuple[object, ...] | None = None
    tasks = controller.tasks
    tip: object
    potentials: object
    if type(controller) is HierarchicalController:
        assert isinstance(controller, HierarchicalController)
        hqp, reason = _hqp_payload(controller)
        if reason:
            return (), reason
        rcond, epsilon, max_damping = controller.hqp.rcond, -1.0, 0.0
        if not tasks or type(tasks[0]) is not TipPositionTask or len(tasks) > 2:
            return (), "the HQP's tasks are not the tip task and at most one potential task"
        tip = tasks[0]
        potentials = tasks[1] if len(tasks) == 2 else PotentialTask([])
        if type(potentials) is not PotentialTask:
            return (), "the HQP's second task is not a potential task"
    elif type(controller) is not TaskPriorityController:
        return (), f"{type(controller).__name__} is not the task-priority controller"
    else:
        solver = controller.solver
        if type(solver) is not PrioritySolver or solver.strategy != "exact":
            return (), "the solver is not the exact priority solver"
        if type(solver.inverse) is not PseudoInverse:
            return (), "the null-space levels are not inverted by the SVD pseudoinverse"
        first = solver.first_inverse
        damping = closed_form_damping(first)
        if damping is None:
            return (), f"the first level is inverted by {type(first).__name__}"
        rcond, epsilon, max_damping = damping
        if len(tasks) != 2 or type(tasks[0]) is not TipPositionTask:
            return (), "the stack is not the tip task and one potential task"
        tip, potentials = tasks
        if type(potentials) is not PotentialTask:
            return (), "the second task is not a potential task"
    assert isinstance(tip, TipPositionTask) and isinstance(potentials, PotentialTask)
    model = controller.model
    pinocchio_model = model.model
    if pinocchio_model.nq != pinocchio_model.nv or not all(
        kind == "revolute" for kind in model.chain.joint_types
    ):
        return (), "the arm has a joint that is not revolute"
    if model.dof < 2:
        return (), "the arm has one joint (the tip task leaves no null space to solve in)"
    terms: list[tuple[int, float, object]] = []
    for potential in potentials.potentials:
        if type(potential) is ManipulabilityPotential:
            terms.append((MANIPULABILITY, float(potential.gain), None))
        elif type(potential) is JointLimitPotential and potential.q_max.size == model.dof:
            terms.append((JOINT_LIMITS, float(potential.gain), potential.q_max.tolist()))
        elif type(potential) is ThesisObstaclePotential:
            terms.append((THESIS, float(potential.gain), _thesis_payload(controller, potential)))
        elif type(potential) is ClearancePotential:
            payload, reason = _clearance_payload(controller, potential.influence)
            if reason:
                return (), reason
            terms.append((CLEARANCE, float(potential.gain), payload))
        else:
            return (), f"the potential {type(potential).__name__} is not in the fused step"
    dissipations = []
    for dissipation in potentials.dissipation:
        if type(dissipation) is not Dissipation:
            return (), f"the dissipation {type(dissipation).__name__} is not in the fused step"
        dissipations.append(float(dissipation.gain))
    line = None
    path = tip.trajectory
    if type(path) is StraightLine:
        start, end = path.start.tolist(), path.end.tolist()
        line = (*start, *end, float(path.duration), float(LAWS[path.profile]), TRAPEZOID_RAMP)
    plane = model.plane
    spec: tuple[object, ...] = (
        0 if controller.level == "velocity" else 1,
        int(model.tip_frame_id),
        np.asarray(plane.basis, dtype=float).reshape(-1).tolist(),
        np.asarray(plane.normal, dtype=float).tolist(),
        (tip.gain, tip.c1, tip.c2),
        line,
        float(potentials.gain),
        tuple(terms),
        tuple(dissipations),
        int(controller.state.has_gravity),
        (float(rcond), float(epsilon), float(max_damping), CLOSED_FORM_CONDITION),
        float(MAX_STATE),
    )
    if hqp is not None:
        spec += (hqp,)
    return spec, ""


def _hqp_payload(controller: HierarchicalController) -> tuple[tuple[object, ...], str]:
    """The HQP's payload (``hqp_payload`` of ``fused_step.cpp``) and ``""``, or why not.

    (tolerance, MAX_ENTRY, whether a posture task follows the tip task, the clearance
    constraint: None or (γ, d_s, the clearance payload with d₀ = watch), the joint bounds:
    None or (q_min, q_max, γ_q, q̇_max or None)).
    """
    solver = controller.hqp
    if type(solver) is not HierarchicalQP:
        return (), f"the HQP solver is a {type(solver).__name__}"
    if controller.level != "velocity":
        return (), "the HQP's step is fused at velocity level only (its acceleration rows are not)"
    if not solver.rcond < 1.0 / CLOSED_FORM_CONDITION:
        return (), "the HQP's rank tolerance is not below the closed form's conditioning"
    clearance: tuple[object, ...] | None = None
    bounds: tuple[object, ...] | None = None
    n = controller.model.dof
    for constraint in controller.constraints:
        if type(constraint) is ClearanceConstraint and clearance is None:
            payload, reason = _clearance_payload(controller, constraint.watch)
            if reason:
                return (), reason
            clearance = (float(constraint.gamma), float(constraint.d_safe), payload)
        elif type(constraint) is JointBounds and constraint.torque_limit is not None:
            return (), "the HQP's joint bounds have torque limits (not in the fused step)"
        elif type(constraint) is JointBounds and bounds is None and constraint.lower.size == n:
            speed = constraint.velocity_limit
            bounds = (
                constraint.lower.tolist(),
                constraint.upper.tolist(),
                float(constraint.gamma),
                None if speed is None else speed.tolist(),
            )
        else:
            return (), (
                f"the HQP's constraint {type(constraint).__name__} is not in the fused step "
                "(one clearance constraint and one joint bounds are)"
            )
    posture = len(controller.tasks) == 2
    return (float(solver.tolerance), MAX_ENTRY, posture, clearance, bounds), ""


def _thesis_payload(
    controller: TaskPriorityController, potential: ThesisObstaclePotential
) -> tuple[tuple[int, ...], tuple[int, ...], tuple[tuple[float, ...], ...]]:
    """(midpoint frames, their joints, contour constants) of a thesis obstacle term (``THESIS``).

    The midpoints are the positions of the midpoint frames, which the reference reads
    (:attr:`~toolkit.kinematics.Configuration.midpoint_positions`); the constants are
    :meth:`~toolkit.potentials.ThesisObstaclePotential.contour_constants`.
    """
    frames = tuple(int(i) for i in controller.model.midpoint_frame_ids)
    joints = tuple(int(j) for j in controller.state.midpoint_joints)
    return frames, joints, potential.contour_constants()


def _clearance_payload(
    controller: TaskPriorityController, influence: float
) -> tuple[tuple[object, ...], str]:
    """The payload of a clearance term (``CLEARANCE``) and ``""``, or ``()`` and why not.

    ``influence`` is d₀ of the clearance potential, or the watch distance of the clearance
    constraint (its pairs are those within it).

    (the scene's geometry model, geometry data of the step's own with the scene's distance
    requests, d₀, and per (link, active obstacle) pair, link-major: its collision pair, the
    link's joint, the capsule's bounding radius, the obstacle's bounding centre and radius;
    then, for a scene that avoids self-contact and has self pairs, its self geometry model,
    geometry data of the step's own, and per self pair
    :meth:`~toolkit.collision.scene.CollisionScene.self_pair_bounds`). A scene whose
    broad-phase cutoff is below d₀ is not fused: its skipped pairs would act with a zero
    gradient. At or above d₀ it skips only pairs that cannot act (d > cutoff ≥ d₀, and a
    self pair acts only below min(d₀, s_ij) ≤ d₀), which the step does not compute either.
    """
    scene = controller.state.scene
    if scene is None:
        return (), "the clearance potential or constraint has no collision scene"
    if scene.cutoff is not None and scene.cutoff < influence:
        return (), "the scene's broad-phase cutoff is below the clearance influence distance"
    geometry = scene.geometry_model
    pairs = tuple(tuple(float(v) for v in row) for row in scene.obstacle_pair_bounds())
    payload: tuple[object, ...] = (
        geometry,
        scene.make_geometry_data(),
        float(influence),
        pairs,
    )
    if scene.self_contact and len(scene.self_pairs):
        own = scene.self_geometry_model
        rows = tuple(tuple(float(v) for v in row) for row in scene.self_pair_bounds())
        payload += (own, scene.make_geometry_data(own), rows)
    return payload, ""


def distances_plan(scene: CollisionScene) -> tuple[tuple[object, ...], str]:
    """The constants of a scene's distance query (:class:`FusedDistances`) and ``""``, or why not.

    (the plane's normal, the scene's geometry model, geometry data of the query's own with
    the scene's distance requests, L · O, the self geometry model, geometry data of its
    own, and per self pair (its collision pair, whether both capsules lie in one plane,
    r_i + r_j less the broad phase's padding), from
    :meth:`~toolkit.collision.scene.CollisionScene.self_pair_bounds`). A scene with a
    broad-phase cutoff is not covered: the pairs it skips get lower bounds, not coal's d.
    """
    if scene.cutoff is not None:
        return (), "the scene has a broad-phase cutoff (its skipped pairs get lower bounds)"
    own = scene.self_geometry_model
    rows = tuple((int(r[0]), int(r[8]), float(r[9])) for r in scene.self_pair_bounds())
    spec: tuple[object, ...] = (
        tuple(float(v) for v in scene.model.plane.normal),
        scene.geometry_model,
        scene.make_geometry_data(),
        len(scene.capsules) * len(scene.obstacles),
        own,
        scene.make_geometry_data(own),
        rows,
    )
    return spec, ""


def fused_distances(scene: CollisionScene) -> FusedDistances | None:
    """The scene's distance query where :func:`distances_plan` covers it and the extension runs.

    Whether a call may take it (:func:`~toolkit.compiled.switch.reference_active`, the
    scene's cutoff now) is for the caller to ask at each call.
    """
    module = extension()
    if module is None:
        return None
    spec, _ = distances_plan(scene)
    return FusedDistances(module, scene.model.model, spec) if spec else None


def _key(controller: TaskPriorityController) -> tuple[list[object], tuple[object, ...]]:
    """What the step's constants were read from: the objects, and the scalars read off them.

    The objects (state, tasks, solver and its inverters, the scene, each task, its path,
    potentials and dissipations, and each of those) are compared by identity, never by
    ``==`` (a path holds arrays); the scalars (level, strategy, the scene's cutoff and
    self-contact, gains, c₁, c₂, d₀, θ_max) by value.
    """
    solver = controller.solver
    state = controller.state
    scene = state.scene
    objects: list[object] = [state, controller.tasks, solver, scene]
    objects += [getattr(solver, "inverse", None), getattr(solver, "first_inverse", None)]
    numbers: list[object] = [controller.level, getattr(solver, "strategy", None)]
    hqp = getattr(controller, "hqp", None)
    if hqp is not None:  # the HierarchicalController's solver and constraints
        constraints = getattr(controller, "constraints", ())
        objects += [hqp, constraints, *constraints]
        numbers += [getattr(hqp, "rcond", None), getattr(hqp, "tolerance", None)]
        for constraint in constraints:
            for name in ("d_safe", "gamma", "watch", "dt"):
                numbers.append(getattr(constraint, name, None))
            for name in ("lower", "upper", "velocity_limit", "torque_limit"):
                array = getattr(constraint, name, None)
                numbers.append(array.tobytes() if isinstance(array, np.ndarray) else array)
    if scene is not None:
        numbers += [scene.cutoff, scene.self_contact]
    for task in controller.tasks:
        values = getattr(task, "__dict__", {})
        terms = (*values.get("potentials", ()), *values.get("dissipation", ()))
        objects += [task, values.get("trajectory"), values.get("potentials")]
        objects.append(values.get("dissipation"))
        numbers += [values.get("gain"), values.get("c1"), values.get("c2")]
        for term in terms:
            objects.append(term)
            numbers += [getattr(term, "gain", None), getattr(term, "influence", None)]
            q_max = getattr(term, "q_max", None)
            numbers.append(q_max.tobytes() if isinstance(q_max, np.ndarray) else q_max)
    return objects, tuple(numbers)


class FusedPlan:
    """A controller's fused step, kept for the tasks and solver it was made for.

    Attributes:
        step: The :class:`FusedStep`, or None where it does not apply.
        reason: Why not ("" where it applies).
    """

    def __init__(self) -> None:
        self.step: FusedStep | None = None
        self.reason = "not planned yet"
        # The objects the plan was read from (kept alive, so that no other object can take
        # an id of theirs), their ids, and the scalars.
        self._objects: list[object] = []
        self._ids: tuple[int, ...] | None = None
        self._numbers: tuple[object, ...] = ()
        self._generation = -1  # of toolkit.watched when the plan was made or last confirmed

    def __getstate__(self) -> dict[str, object]:
        """A copy (pickle, deepcopy) holds no step: it is made again on its first evaluation."""
        return {"reason": "not planned yet"}

    def __setstate__(self, state: dict[str, object]) -> None:
        """Restore a copy: unplanned (see :meth:`__getstate__`)."""
        self.__init__()  # type: ignore[misc]

    def current(self, controller: TaskPriorityController) -> bool:
        """Whether the plan was made for the controller's tasks, solver and constants now.

        One comparison while no watched attribute was set since (:mod:`toolkit.watched`);
        after one was (on any object), the objects and scalars the plan was read from are
        compared, and the plan is kept where they are the same.
        """
        if self._generation == generation():
            return True
        if self._ids is None:
            return False
        objects, numbers = _key(controller)
        if tuple(map(id, objects)) == self._ids and numbers == self._numbers:
            self._generation = generation()
            return True
        return False

    def plan(self, controller: TaskPriorityController) -> None:
        """Make the step for the controller as it is (or say why there is none)."""
        self._generation = generation()
        self._objects, self._numbers = _key(controller)
        self._ids = tuple(map(id, self._objects))
        self.step = None
        module = extension()
        if module is None:
            self.reason = "the fused step's extension is not in use"
            return
        spec, self.reason = plan(controller)
        if spec:
            tip = controller.tasks[0]
            assert isinstance(tip, TipPositionTask)
            sample = None if spec[5] is not None else tip.desired
            self.step = FusedStep(module, controller.state, spec, sample)
