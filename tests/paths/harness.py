"""The whole control step, fused, against the Python reference: the cases and the comparison.

Each :class:`Case` names one controller and the states it is evaluated at; :func:`setup`
builds them, and :func:`compare` evaluates ``controller.evaluate(t, q, q̇)`` at each state
(the fused C++ step where it covers the controller and the state) and the Python
implementation, ``controller.solve(t, q, q̇).x`` inside
:func:`toolkit.compiled.reference_path`, and holds the commands x (θ̇ or θ̈) to

    max |x_fused − x_reference| ≤ 1e-10 · max(1, max |x_reference|),

while it counts the states at which the fused step answered. A controller the fused step
does not cover (``fused_reason`` says why) runs the Python implementation in both calls:
it is counted, and must answer at no state.

The families (:data:`CASES`):

- ``preset``: every preset × both levels × each obstacle potential of the benchmark
  (clearance, thesis, manipulability), with the joint-limit potential and, at acceleration
  level, the dissipation; the exact priority solver
  (:func:`toolkit.bench.evaluation.build_controller`);
- ``solver``: the controllers of the evaluation regression (``tests/regression_cases.py``):
  every preset × potential (thesis, clearance, manipulability, joint limits, none) × level ×
  solver (exact, Chiaverini's, damped first level), on the regression's states;
- ``hqp``: every preset × both levels, the hierarchical QP with the clearance constraint and
  the joint bounds above the tip task, p = −w below it;
- ``random``: four seeded random planar URDFs (tilted planes, fixed joints, one with a
  prismatic joint) × both levels × thesis and clearance;
- ``third-party``: every planar URDF of ``tests/data`` that loads × velocity level × each
  obstacle potential;
- ``hyper``: the shipped hyper-redundant worlds with self-contact on (every scenario of
  n ≤ 30, and the n = 100 horn at both levels), at q₀ and at perturbed states with a link
  near a wall.

The other states are drawn, seeded, on the reference path: a state the reference refuses
(outside a potential's domain) is not drawn, so the compiled path must evaluate every drawn
state.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import numpy as np

from tests import regression_cases
from tests.random_arms import random_planar_urdf
from toolkit import compiled
from toolkit.bench import evaluation
from toolkit.collision.scene import CollisionScene
from toolkit.description.presets import PRESETS
from toolkit.errors import ToolkitError
from toolkit.model.loader import load
from toolkit.model.planar_model import PlanarModel
from toolkit.potentials import (
    ClearancePotential,
    Dissipation,
    ManipulabilityPotential,
    symmetric_limits,
)
from toolkit.scenarios import build, load_scenario
from toolkit.scenarios.registry import hyper_names
from toolkit.simulation.controller import Level, TaskPriorityController
from toolkit.simulation.hqp_controller import HierarchicalController
from toolkit.tasks import ClearanceConstraint, JointBounds, PotentialTask, Task, TipPositionTask
from toolkit.trajectories.straight_line import straight_line

#: The bound on max |x_compiled − x_reference|, relative to max(1, max |x_reference|).
TOLERANCE = 1e-10
#: Time at which the controllers are evaluated [s].
TIME = 0.3
DATA = Path(__file__).parents[1] / "data"

LEVELS: tuple[Level, ...] = ("velocity", "acceleration")
#: The benchmark's obstacle potentials (each with the joint-limit potential).
POTENTIALS = evaluation.POTENTIALS
#: Seeds of the random planar URDFs, and their (joints, tilted plane, prismatic joint).
RANDOM_ARMS: dict[int, tuple[int, bool, bool]] = {
    11: (3, False, False),
    12: (5, True, False),
    13: (6, True, True),
    14: (12, True, False),
}
#: Third-party planar URDFs of ``tests/data`` that load. ``rrbot.urdf`` with its tip at
#: ``link2`` and ``cart_on_rail.urdf`` load too, but their in-plane reach is zero, and the
#: benchmark's obstacles are sized by the reach.
THIRD_PARTY = (
    "drake_pendulum.urdf",
    "drake_acrobot.urdf",
    "bullet_cart_pole.urdf",
    "swimmer_no_effort.urdf",
    "capsule_reacher.urdf",
    "unsupported_visual.urdf",
    "rrbot.urdf",
    "point_masses.urdf",
    "lifted_links.urdf",
    "example-robot-data/robots/planar_description/urdf/planar2.urdf",
)
#: The largest chain of the hyper-redundant family that runs every scenario, and the one
#: world of n = 100 that runs at both levels.
HYPER_SMALL = 30
HYPER_LARGE = ("hyper/horn100_priority_vel", "hyper/horn100_priority_acc")


@dataclass(frozen=True)
class Case:
    """One controller and how many states it is compared at.

    Attributes:
        id: The test id.
        family: ``preset``, ``solver``, ``hqp``, ``random``, ``third-party`` or ``hyper``.
        arm: A preset, ``random<seed>``, a file of ``tests/data`` or a scenario name.
        level: ``"velocity"`` or ``"acceleration"``.
        potential: The obstacle potential (the regression's potential in ``solver``; empty
            for ``hqp`` and ``hyper``, whose scenario or constraints say it).
        solver: ``exact``, ``chiaverini``, ``damped`` or ``hqp``.
        states: The number of states (q, q̇) compared.
    """

    id: str
    family: str
    arm: str
    level: Level
    potential: str = ""
    solver: str = "exact"
    states: int = 6


@dataclass(frozen=True)
class Setup:
    """A case built: its controller and the states it is compared at."""

    controller: TaskPriorityController
    states: tuple[tuple[np.ndarray, np.ndarray], ...]


@dataclass(frozen=True)
class Comparison:
    """What :func:`compare` found.

    Attributes:
        worst: The largest relative difference of ``evaluate`` from the reference.
        fused: The states at which ``evaluate`` took the fused step.
    """

    worst: float
    fused: int = 0


def _cases() -> list[Case]:
    cases: list[Case] = []
    for arm in PRESETS:
        for level in LEVELS:
            for potential in POTENTIALS:
                case_id = f"preset-{arm}-{level}-{potential}"
                cases.append(Case(case_id, "preset", arm, level, potential))
    for arm in regression_cases.PRESETS:
        for potential in regression_cases.POTENTIALS:
            for level in regression_cases.LEVELS:
                for solver in regression_cases.SOLVERS:
                    cases.append(
                        Case(
                            f"solver-{arm}-{level}-{potential}-{solver}",
                            "solver",
                            arm,
                            level,  # type: ignore[arg-type]
                            potential,
                            solver,
                            states=regression_cases.RANDOM_STATES + 1,
                        )
                    )
    for arm in PRESETS:
        for level in LEVELS:
            cases.append(Case(f"hqp-{arm}-{level}", "hqp", arm, level, "", "hqp"))
    for seed in RANDOM_ARMS:
        for level in LEVELS:
            for potential in ("thesis", "clearance"):
                case_id = f"random{seed}-{level}-{potential}"
                cases.append(Case(case_id, "random", f"random{seed}", level, potential))
    for name in THIRD_PARTY:
        for potential in POTENTIALS:
            label = Path(name).name.removesuffix(".urdf")
            case_id = f"third-party-{label}-{potential}"
            cases.append(Case(case_id, "third-party", name, "velocity", potential))
    for name in hyper_names():
        n = int("".join(ch for ch in name.split("/")[1].split("_")[0] if ch.isdigit()))
        if n <= HYPER_SMALL or name in HYPER_LARGE:
            level: Level = "velocity" if name.endswith("_vel") else "acceleration"
            solver = "hqp" if "_hqp_" in name else "exact"
            cases.append(Case(name.replace("/", "-"), "hyper", name, level, "", solver, 4))
    return cases


#: Every case, in the order of the families above.
CASES: tuple[Case, ...] = tuple(_cases())


def _third_party(name: str) -> PlanarModel:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # dialect warnings: tests/model/test_dialects.py
        return load(DATA / name)


def _random(seed: int) -> PlanarModel:
    n, tilted, prismatic = RANDOM_ARMS[seed]
    return load(
        random_planar_urdf(np.random.default_rng(seed), n, tilted=tilted, prismatic=prismatic)
    )


def _hqp_controller(model: PlanarModel, level: Level) -> HierarchicalController:
    """d ≥ 0.01 R and the joint bounds above the tip task, p = −w (and D at acceleration) below."""
    R = evaluation.reach(model)
    scene = CollisionScene(model, evaluation.obstacles_for(model))
    line = straight_line((0.45 * R, 0.2 * R), (0.3 * R, -0.3 * R), 1.0)
    dissipation = [Dissipation(0.5)] if level == "acceleration" else []
    tasks: list[Task] = [
        TipPositionTask(line),
        PotentialTask([ManipulabilityPotential(1.0)], dissipation, name="posture"),
    ]
    limits = symmetric_limits(model)
    constraints = [
        ClearanceConstraint(0.01 * R, watch=0.5 * R),
        JointBounds(-limits, limits, 0.01),
    ]
    return HierarchicalController(model, tasks, constraints, level, scene=scene)


def _drawn(
    controller: TaskPriorityController, count: int, seed: int, near: bool
) -> list[tuple[np.ndarray, np.ndarray]]:
    """:func:`toolkit.bench.evaluation.sample_states`, drawn on the reference path."""
    with compiled.reference_path():
        return evaluation.sample_states(controller, count, seed, near)


def _watched(controller: TaskPriorityController) -> float:
    """The farthest distance the controller reads [m]: d₀ of its clearance potential, or
    the watch distance of its clearance constraint."""
    for task in controller.tasks:
        for potential in getattr(task, "potentials", ()):
            if isinstance(potential, ClearancePotential):
                return potential.influence
    for constraint in getattr(controller, "constraints", ()):
        if isinstance(constraint, ClearanceConstraint):
            return constraint.watch
    raise AssertionError("the controller reads no clearance")


def _perturbed(
    controller: TaskPriorityController, q0: np.ndarray, qd0: np.ndarray, count: int, seed: int
) -> list[tuple[np.ndarray, np.ndarray]]:
    """(q₀, q̇₀) and ``count − 1`` states near it, each with a link near a wall.

    Each joint is moved by N(0, (0.2/√n)²) [rad] (the chain's shape changes by some ten
    degrees overall) and moves at q̇₀ + N(0, 0.1²) [rad/s]; a state is kept when the reference
    evaluates it and a link is within the distance the controller reads (:func:`_watched`)
    of a wall, so the clearance gradient or the constraint's rows act.

    The reference evaluates each kept state twice in a row: coal starts each query from the
    previous one's answer, so the second evaluation's rows differ from the first's by
    round-off. A state where the reference's own answer depends on round-off compares
    nothing. (Near a wall at acceleration level, daqp used to declare one of two such QPs
    infeasible, ``hyper/pipe20_hqp_acc``; its backend now retries those, see
    :class:`~toolkit.solver.qp_backends.DaqpBackend`.)
    """
    rng = np.random.default_rng(seed)
    n = q0.size
    within = _watched(controller)
    states = [(q0, qd0)]
    for _ in range(100 * count):
        if len(states) == count:
            break
        q = q0 + rng.normal(scale=0.2 / np.sqrt(n), size=n)
        qd = qd0 + rng.normal(scale=0.1, size=n)
        try:
            with compiled.reference_path():
                controller.solve(TIME, q, qd)
                controller.solve(TIME, q, qd)  # again, from coal's warm start (see above)
        except ToolkitError:
            continue
        if bool((controller.state.distances.distance < within).any()):
            states.append((q, qd))
    if len(states) < count:
        raise AssertionError(f"only {len(states)} of {count} states near q0 evaluate")
    return states


@cache
def _regression(arm: str) -> tuple[regression_cases.ArmCase, tuple[np.ndarray, np.ndarray]]:
    case = regression_cases.arm_case(arm)
    return case, regression_cases.states(case, 2200 + regression_cases.PRESETS.index(arm))


def setup(case: Case) -> Setup:
    """The case's controller and its states (seeded: the same every run)."""
    seed = sum(map(ord, case.id))
    if case.family == "solver":
        arm, (q, qd) = _regression(case.arm)
        controller = regression_cases.controller(arm, case.potential, case.level, case.solver)
        return Setup(controller, tuple(zip(q, qd, strict=True))[: case.states])
    if case.family == "hyper":
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # check_step's stable-step warning
            built = build(load_scenario(case.arm))
        hqp = isinstance(built.controller, HierarchicalController)
        if not built.scene.self_contact or (built.controller.level, hqp) != (
            case.level,
            case.solver == "hqp",
        ):
            raise AssertionError(f"{case.arm}: self-contact off, or not the case's level/solver")
        states = _perturbed(built.controller, built.q0, built.qd0, case.states, seed)
        return Setup(built.controller, tuple(states))
    if case.family == "hqp":
        model = evaluation.arm_model(case.arm)
        controller: TaskPriorityController = _hqp_controller(model, case.level)
        near = True
    else:
        if case.family == "random":
            model = _random(int(case.arm.removeprefix("random")))
        elif case.family == "third-party":
            model = _third_party(case.arm)
        else:
            model = evaluation.arm_model(case.arm)
        controller = evaluation.build_controller(model, case.level, case.potential)
        near = case.potential == "clearance"
    return Setup(controller, tuple(_drawn(controller, case.states, seed, near)))


def compare(
    controller: TaskPriorityController,
    states: Sequence[tuple[np.ndarray, np.ndarray]],
    what: str,
) -> Comparison:
    """``controller.evaluate(TIME, q, q̇)`` against the reference's ``solve(TIME, q, q̇).x``.

    ``evaluate`` takes the fused step (:mod:`toolkit.compiled.fused`) where it covers the
    controller and the state, and the Python implementation otherwise; the reference is the
    Python implementation inside :func:`toolkit.compiled.reference_path`.

    Raises:
        AssertionError: A difference above :data:`TOLERANCE` (relative to max(1, |x_ref|)).
    """
    if not states:
        raise AssertionError(f"{what}: no states")
    worst = 0.0
    fused = 0
    for k, (q, qd) in enumerate(states):
        with compiled.reference_path():
            reference = np.array(controller.solve(TIME, q, qd).x)
        command = np.array(controller.evaluate(TIME, q, qd))
        # the task-priority controller's record is None after the fused step only
        covered = getattr(controller, "fused_reason", None) == ""
        fused += covered and controller.last_solution is None
        scale = max(1.0, float(np.abs(reference).max(initial=0.0)))
        error = float(np.abs(command - reference).max(initial=0.0)) / scale
        if not (command.shape == reference.shape and error <= TOLERANCE):
            raise AssertionError(
                f"{what}, state {k}: evaluate differs from the reference by {error:.3g} "
                f"(relative; shapes {command.shape}, {reference.shape}; fused step: "
                f"{getattr(controller, 'fused_reason', 'n/a') or 'taken'})"
            )
        worst = max(worst, error)
    return Comparison(worst, fused)
