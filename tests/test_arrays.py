"""The same values give the same result, whatever dtype, byte order or layout carries them.

Every public function and class of the analysis, kinematics, potentials, tasks and solver
packages (and the paths and obstacles) that takes arrays of numbers is listed in
:data:`CASES`; :func:`test_every_public_array_argument_is_in_the_property` fails when one
that takes an array (an annotation naming ``ArrayLike`` or ``ndarray``) is not. For each,
hypothesis draws the values (float32-exact, sometimes whole numbers) and, for every array
argument on its own, a carrier: float64, big-endian float64, float32 (either order), int64
(either order) or int32 where the values are whole, a list or a tuple; C order, Fortran
order, negative strides, every other entry of a larger array, an unaligned buffer, a
read-only array or a masked array with nothing masked. The result equals the float64,
C-order result bit for bit, and no array the library hands back is in the other byte order.
Values that are not real numbers (complex, strings, booleans, objects, a masked entry) are an
``InputError`` naming the argument.
"""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import math
import sys
import zlib
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Any

import hypothesis.extra.numpy as hnp
import numpy as np
import pytest
from hypothesis import HealthCheck, given, seed, settings
from hypothesis import strategies as st
from matplotlib.figure import Figure

import toolkit
from toolkit import analysis, arrays, linalg
from toolkit.collision.scene import CollisionScene
from toolkit.errors import ConfigurationError, InputError, ToolkitError
from toolkit.kinematics import Configuration
from toolkit.obstacles import Circle, Polygon, Rectangle, circle, polygon, rectangle
from toolkit.potentials import JointLimitPotential, PosturePotential, ThesisObstaclePotential
from toolkit.potentials import contour as obstacle_contour
from toolkit.solver import (
    DampedPseudoInverse,
    HierarchicalQP,
    PrioritySolver,
    PseudoInverse,
    QuadraticProgram,
    TaskRows,
)
from toolkit.solver.qp_backends import backend
from toolkit.tasks import (
    ClearanceConstraint,
    JointBounds,
    JointReferenceTask,
    PlanarPoseTask,
    PointTask,
)
from toolkit.trajectories import (
    CircularArc,
    JointPath,
    Polyline,
    Spline,
    StraightLine,
    straight_line,
)

ARM3 = toolkit.load_preset("arm3")
ARM4 = toolkit.load_preset("arm4")
Q4 = np.array([0.3, -0.5, 0.7, 0.4])
QD4 = np.array([0.2, -0.1, 0.3, -0.4])
Q3 = np.array([0.4, 0.8, -0.6])
GEOMETRY4 = analysis.PlanarChainGeometry.from_model(ARM4)
OBSTACLES = (circle([0.9, 0.9], 0.2, "disc"), rectangle([1.2, -0.3], [0.3, 0.4], 0.2, "box"))
PATH = straight_line([1.5, 0.5], [1.2, 0.9], 2.0)

# --- carriers of the same values --------------------------------------------------------

_OTHER = ">" if sys.byteorder == "little" else "<"
#: dtype carriers of float values: name → dtype (None: a list or a tuple).
FLOAT_KINDS: dict[str, Any] = {
    "float64": np.dtype(np.float64),
    "float64, other byte order": np.dtype(np.float64).newbyteorder(_OTHER),
    "float32": np.dtype(np.float32),
    "float32, other byte order": np.dtype(np.float32).newbyteorder(_OTHER),
    "int64": np.dtype(np.int64),
    "int64, other byte order": np.dtype(np.int64).newbyteorder(_OTHER),
    "int32": np.dtype(np.int32),
    "list": None,
    "tuple": None,
}
#: dtype carriers of integer indices.
INDEX_KINDS = {k: v for k, v in FLOAT_KINDS.items() if not k.startswith("float")}
LAYOUTS = (
    "C order",
    "Fortran order",
    "negative strides",
    "every other entry",
    "unaligned",
    "read-only",
    "masked, nothing masked",
)


def _tuples(values: object) -> object:
    return tuple(_tuples(v) for v in values) if isinstance(values, list) else values


def carry(native: np.ndarray, kind: str, layout: str) -> object:
    """The values of ``native`` in another carrier (the same values, exactly)."""
    if kind in ("list", "tuple"):
        listed = native.tolist()
        return _tuples(listed) if kind == "tuple" else listed
    dtype = FLOAT_KINDS[kind]
    carried = native.astype(dtype)
    if not np.array_equal(carried.astype(native.dtype), native):  # not exact in this dtype
        carried = native.astype(FLOAT_KINDS["float64, other byte order"])
    if layout == "Fortran order":
        return np.asfortranarray(carried)
    if layout == "negative strides" and carried.ndim:
        flip = (slice(None, None, -1),) * carried.ndim
        return np.ascontiguousarray(carried[flip])[flip]
    if layout == "every other entry" and carried.ndim:
        wide = np.zeros((*carried.shape[:-1], 2 * carried.shape[-1]), carried.dtype)
        wide[..., ::2] = carried
        return wide[..., ::2]
    if layout == "unaligned":
        raw = np.zeros(carried.nbytes + 1, np.uint8)
        shifted = raw[1:].view(carried.dtype).reshape(carried.shape)
        shifted[...] = carried
        return shifted
    if layout == "read-only":
        frozen = carried.copy()
        frozen.setflags(write=False)
        return frozen
    if layout == "masked, nothing masked":
        return np.ma.masked_array(carried, mask=np.zeros(carried.shape, dtype=bool))
    return np.ascontiguousarray(carried)


# --- the public entry points ----------------------------------------------------------


@dataclass(frozen=True)
class Argument:
    """One array argument: its shape and range, its name in messages, its default values."""

    shape: tuple[int, ...]
    low: float
    high: float
    message: str
    default: np.ndarray
    drawn: bool = True  # False: only the carrier is drawn, the values stay the default
    index: bool = False  # integer indices

    def values(self) -> st.SearchStrategy[np.ndarray]:
        """float32-exact values in [low, high], or whole numbers there."""
        if not self.drawn:
            return st.just(self.default)
        exact = st.floats(self.low, self.high, width=32, allow_subnormal=False)
        whole = st.integers(math.ceil(self.low), math.floor(self.high)).map(float)
        if self.index:
            return hnp.arrays(
                np.int64, self.shape, elements=st.integers(int(self.low), int(self.high))
            )
        strategies = [hnp.arrays(np.float64, self.shape, elements=exact)]
        if math.ceil(self.low) <= math.floor(self.high):
            strategies.append(hnp.arrays(np.float64, self.shape, elements=whole))
        return st.one_of(strategies)


def arg(
    shape: tuple[int, ...],
    low: float,
    high: float,
    message: str,
    default: object,
    *,
    drawn: bool = True,
    index: bool = False,
) -> Argument:
    values = np.array(default, dtype=np.int64 if index else np.float64)
    assert values.shape == shape
    return Argument(shape, low, high, message, values, drawn, index)


@dataclass(frozen=True)
class Case:
    """A public entry point: its array arguments and a call that returns what to compare.

    Attributes:
        name: The test id.
        covers: The public callables it exercises (``module.name`` or ``module.Class.method``).
        arguments: The array arguments by keyword of ``call``.
        call: Computes the result from the arguments.
        refuses: Whether its arguments go through :mod:`toolkit.arrays` (refusals tested).
        examples: Hypothesis examples.
    """

    name: str
    covers: tuple[str, ...]
    arguments: dict[str, Argument]
    call: Callable[..., object]
    refuses: bool = True
    examples: int = 30
    defaults: dict[str, np.ndarray] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "defaults", {k: a.default for k, a in self.arguments.items()})


def _state(q: object = Q4, qd: object = QD4, model: toolkit.PlanarModel = ARM4) -> Configuration:
    return Configuration(model, q, qd)


def _summary(state: Configuration) -> tuple[object, ...]:
    return (
        state.q,
        state.qd,
        state.tip_position,
        state.tip_jacobian,
        state.midpoint_positions,
        state.midpoint_jacobians,
        state.manipulability,
        state.manipulability_gradient,
        state.tip_jdot_qdot,
        state.mass_matrix,
        state.nonlinear_effects,
    )


def _update(q: object, qd: object) -> object:
    state = _state(np.zeros(4), None)
    state.update(q, qd)
    return _summary(state)


def _points(point: object) -> object:
    state, frame = _state(), ARM4.frame_id("link2")
    return (
        state.point_position(frame, point),
        state.point_jacobian(frame, point, True),
        state.point_jdot_qdot(frame, point, True),
        state.point_jacobian_derivative(frame, point),
    )


def _ellipse(record: analysis.Ellipse) -> object:
    return (record.centre, record.semi_axes, record.directions, record.limits, record.q)


def _drawn(at: object) -> object:
    patch = analysis.draw_ellipse(
        analysis.velocity_ellipse(_state()), Figure().add_subplot(), 0.5, at
    )
    return (np.array(patch.center), patch.width, patch.height, patch.angle)


def _polytope(upper: object, lower: object, direction: object) -> object:
    found = analysis.velocity_polytope(_state(), upper=upper, lower=lower)
    return (found.vertices, found.lower, found.upper, found.support(direction))


def _velocity_polygon() -> analysis.Polytope:
    return analysis.velocity_polytope(_state(), upper=[1.0, 2.0, 3.0, 1.5])


def _batch(record: analysis.BatchKinematics) -> object:
    return (
        record.q,
        record.tip_position,
        record.tip_angle,
        record.jacobian,
        record.manipulability,
        record.singular_values,
    )


def _geometry(
    origins: object, tip: object, senses: object, axes: object, lower: object, upper: object
) -> object:
    geometry = analysis.PlanarChainGeometry(origins, tip, senses, axes, lower, upper)  # type: ignore[arg-type]
    return _batch(analysis.batch_kinematics(geometry, np.array([Q4, -Q4])))


def _lengths(lengths: object) -> object:
    geometry = analysis.PlanarChainGeometry.from_lengths(lengths)
    return (geometry.origins, geometry.tip, _batch(analysis.batch_kinematics(geometry, [Q3, -Q3])))


def _motion(record: analysis.SelfMotion) -> object:
    return (record.point, record.q, record.manipulability, record.tip_error, record.closed)


def _maximum(record: analysis.ManipulabilityMaximum) -> object:
    return (record.value, record.q)


def _joint_limits(q_max: object) -> object:
    potential, state = JointLimitPotential(q_max, 0.3), _state()
    return (potential.q_max, potential.value(state), potential.gradient(state))


def _posture(reference: object) -> object:
    potential, state = PosturePotential(reference, 2.0), _state()
    return (potential.reference, potential.value(state), potential.gradient(state))


def _contour(point: object) -> object:
    return tuple(obstacle_contour(o, point) for o in OBSTACLES)  # type: ignore[arg-type]


def _thesis(disc_center: object, box_center: object, box_size: object) -> object:
    obstacles = [circle(disc_center, 0.2), rectangle(box_center, box_size, 0.3)]
    potential = ThesisObstaclePotential(obstacles, 0.01)
    state = _state(np.array([0.1, 0.2, 0.1, 0.2]))
    return (potential.contours(state), potential.violations(state) or potential.gradient(state))


def _bounds(lower: object, upper: object, velocity_limit: object, torque_limit: object) -> object:
    bounds = JointBounds(lower, upper, 0.01, velocity_limit, torque_limit)
    state = _state()
    return (bounds.velocity_rows(state, 0.0), bounds.acceleration_rows(state, 0.0))


def _point_task(target: object, point: object, desired: object, actual: object) -> object:
    task = PointTask(ARM4, "link3", target, point)
    state = _state()
    return (
        task.value(state),
        task.jacobian(state),
        task.velocity_target(state, 0.5),
        task.acceleration_target(state, 0.5),
        task.difference(desired, actual),  # type: ignore[arg-type]
    )


def _pose_difference(desired: object, actual: object) -> object:
    return PlanarPoseTask(PATH, 0.2, 0.8).difference(desired, actual)  # type: ignore[arg-type]


def _curvatures(links: object, obstacles: object) -> object:
    # A scene of its own: coal starts each query from the last one's guess, which moves the
    # witness points of a scene queried before by a few 1e-17 m.
    state = Configuration(ARM4, Q4, QD4, scene=CollisionScene(ARM4, OBSTACLES))
    return ClearanceConstraint().curvatures(state, links, obstacles)  # type: ignore[arg-type]


def _kept_distances(distance: object) -> object:
    state = Configuration(ARM4, Q4, QD4, scene=CollisionScene(ARM4, OBSTACLES))
    state.keep_signed_distances(distance)  # type: ignore[arg-type]
    return state.signed_distances


def _self_curvatures(rows: object) -> object:
    scene = CollisionScene(ARM4, OBSTACLES, self_contact=True)
    state = Configuration(ARM4, Q4, QD4, scene=scene)
    return ClearanceConstraint().self_curvatures(state, rows)  # type: ignore[arg-type]


def _solution(found: Any) -> object:
    return (
        found.x,
        [(i.inverse, i.singular_values, i.damping, i.rank) for i in found.inversions],
        found.projector,
        found.residuals,
    )


def _priority(J: object, b1: object, identity: object, b2: object) -> object:
    levels = [TaskRows(J, b1, "tip"), TaskRows(identity, b2, "posture")]  # type: ignore[arg-type]
    exact = PrioritySolver().solve(levels, 4)
    damped = PrioritySolver(first_inverse=DampedPseudoInverse(0.5, 0.1)).solve(levels, 4)
    chiaverini = PrioritySolver("chiaverini").solve(levels, 4)
    return (_solution(exact), _solution(damped), _solution(chiaverini))


def _inverses(matrix: object) -> object:
    return tuple(
        (i.inverse, i.singular_values, i.damping, i.rank)
        for i in (PseudoInverse()(matrix), DampedPseudoInverse(0.5, 0.1)(matrix))  # type: ignore[arg-type]
    )


def _hqp(found: Any) -> object:
    return (found.x, [(s.equality, s.inequality, s.scale) for s in found.slacks])


def _hqp_build(A: object, b: object, G: object, h: object, lower: object, upper: object) -> object:
    level = TaskRows.build(4, A, b, G=G, h=h, lower=lower, upper=upper, name="task")  # type: ignore[arg-type]
    posture = TaskRows.build(4, linalg.identity(4), -Q4, name="posture")
    return _hqp(HierarchicalQP().solve([level, posture], 4))


def _hqp_rows(A: object, b: object, G: object, h: object, lower: object, upper: object) -> object:
    level = TaskRows(A, b, "task", G=G, h=h, lower=lower, upper=upper)  # type: ignore[arg-type]
    return _hqp(HierarchicalQP().solve([level], 4))


def _qp(P: object, c: object, G: object, h: object, y: object) -> object:
    problem = QuadraticProgram(P, c, G, h)  # type: ignore[arg-type]
    return (backend("daqp").solve(problem), problem.violation(y))  # type: ignore[arg-type]


def _path(path: Any) -> object:
    return (path.start, path.end, *(path.sample(t) for t in (0.0, 0.7, 1.3, 2.0)))


def _shapes(disc: object, box: object, size: object, vertices: object, point: object) -> object:
    shapes = (
        Circle(disc, 0.3),  # type: ignore[arg-type]
        circle(disc, 0.3),
        Rectangle(box, size, 0.4),  # type: ignore[arg-type]
        rectangle(box, size, 0.4),
        Polygon(vertices),  # type: ignore[arg-type]
        polygon(vertices),
    )
    return tuple((s.vertices(), s.contains(point), s.coal_shape()[1]) for s in shapes)


SPD = np.array([[4.0, 1.0, 0.0], [1.0, 3.0, 0.5], [0.0, 0.5, 2.0]])
J24 = [[1.0, 0.5, -0.25, 0.75], [0.0, 1.0, 0.5, -0.5]]
A_ROWS = [[1.0, 0.5, 0.0, -0.5], [0.25, -1.0, 0.75, 0.0]]
G_ROWS = [[1.0, 1.0, 0.0, 0.0], [0.0, -1.0, 1.0, 0.5], [0.5, 0.0, 0.0, 1.0]]
#: The arguments of a level of rows, shared by ``TaskRows`` and ``TaskRows.build``.
TASK_ROWS_ARGS = {
    "A": arg((2, 4), -2.0, 2.0, "level 'task' A", A_ROWS),
    "b": arg((2,), -1.0, 1.0, "level 'task' b", [0.5, -0.25]),
    "G": arg((3, 4), -2.0, 2.0, "level 'task' G", G_ROWS),
    "h": arg((3,), -0.5, 1.0, "level 'task' h", [0.25, 0.0, 0.5]),
    "lower": arg((4,), -2.0, -0.5, "level 'task' lower", [-1.0, -0.5, -2.0, -1.0]),
    "upper": arg((4,), 0.5, 2.0, "level 'task' upper", [1.0, 0.5, 2.0, 1.0]),
}

CASES: tuple[Case, ...] = (
    Case(
        "Configuration",
        ("toolkit.kinematics.Configuration",),
        {"q": arg((4,), -1.5, 1.5, "q", Q4), "qd": arg((4,), -3.0, 3.0, "qd", QD4)},
        lambda q, qd: _summary(_state(q, qd)),
    ),
    Case(
        "Configuration.update",
        ("toolkit.kinematics.Configuration.update",),
        {"q": arg((4,), -1.5, 1.5, "q", Q4), "qd": arg((4,), -3.0, 3.0, "qd", QD4)},
        _update,
    ),
    Case(
        "Configuration points",
        (
            "toolkit.kinematics.Configuration.point_position",
            "toolkit.kinematics.Configuration.point_jacobian",
            "toolkit.kinematics.Configuration.point_jdot_qdot",
            "toolkit.kinematics.Configuration.point_jacobian_derivative",
        ),
        {"point": arg((3,), -1.0, 1.0, "point", [0.25, -0.5, 0.0])},
        _points,
    ),
    Case(
        "Configuration.keep_signed_distances",
        ("toolkit.kinematics.Configuration.keep_signed_distances",),
        {
            "distance": arg(
                (4, 2),
                -0.5,
                2.0,
                "the signed distances [m]",
                [[0.5, 1.0], [0.25, 0.75], [1.5, -0.1], [2.0, 0.0]],
            )
        },
        _kept_distances,
    ),
    Case(
        "Configuration.free_acceleration",
        ("toolkit.kinematics.Configuration.free_acceleration",),
        {"torque": arg((4,), -10.0, 10.0, "torque", [1.0, -2.0, 0.5, 3.0])},
        lambda torque: _state().free_acceleration(torque),
    ),
    Case(
        "ellipses",
        (
            "toolkit.analysis.velocity_ellipse",
            "toolkit.analysis.force_ellipse",
            "toolkit.analysis.acceleration_ellipse",
        ),
        {
            "speeds": arg((4,), 0.5, 4.0, "velocity limits", [1.0, 2.0, 0.5, 3.0]),
            "torques": arg((4,), 0.5, 40.0, "torque limits", [10.0, 8.0, 4.0, 2.0]),
        },
        lambda speeds, torques: (
            _ellipse(analysis.velocity_ellipse(_state(), speeds)),
            _ellipse(analysis.force_ellipse(_state(), torques)),
            _ellipse(analysis.acceleration_ellipse(_state(), torques)),
        ),
    ),
    Case(
        "draw_ellipse",
        ("toolkit.analysis.draw_ellipse",),
        {"at": arg((2,), -2.0, 2.0, "at", [0.5, -0.25])},
        _drawn,
        examples=6,
    ),
    Case(
        "velocity_polytope",
        ("toolkit.analysis.velocity_polytope", "toolkit.analysis.Polytope.support"),
        {
            "upper": arg((4,), 1.0, 4.0, "joint velocity bounds (upper)", [1.0, 2.0, 3.0, 1.5]),
            "lower": arg(
                (4,), -4.0, -0.5, "joint velocity bounds (lower)", [-1.0, -2.0, -0.5, -1.5]
            ),
            "direction": arg((2,), -1.0, 1.0, "direction", [0.5, 1.0]),
        },
        _polytope,
    ),
    Case(
        "force_polytope",
        ("toolkit.analysis.force_polytope",),
        {
            "upper": arg((4,), 1.0, 20.0, "joint torque bounds (upper)", [10.0, 8.0, 4.0, 2.0]),
            "lower": arg(
                (4,), -20.0, -1.0, "joint torque bounds (lower)", [-10.0, -6.0, -4.0, -3.0]
            ),
        },
        lambda upper, lower: analysis.force_polytope(_state(), upper=upper, lower=lower).vertices,
    ),
    Case(
        "zonogon_vertices",
        ("toolkit.analysis.zonogon_vertices",),
        {
            "generators": arg(
                (4, 2), -2.0, 2.0, "generators", [[1, 0], [0.5, 0.5], [0, 1], [-1, 2]]
            ),
            "centre": arg((2,), -1.0, 1.0, "centre", [0.25, -0.5]),
        },
        analysis.zonogon_vertices,
    ),
    Case(
        "PlanarChainGeometry",
        ("toolkit.analysis.PlanarChainGeometry",),
        {
            key: arg(np.shape(value), 0.0, 0.0, f"chain geometry {key}", value, drawn=False)
            for key, value in (
                ("origins", GEOMETRY4.origins),
                ("tip", GEOMETRY4.tip),
                ("senses", GEOMETRY4.senses),
                ("axes", GEOMETRY4.axes),
                ("lower", GEOMETRY4.lower),
                ("upper", GEOMETRY4.upper),
            )
        },
        _geometry,
    ),
    Case(
        "PlanarChainGeometry.from_lengths",
        ("toolkit.analysis.PlanarChainGeometry.from_lengths",),
        {"lengths": arg((3,), 0.125, 2.0, "link lengths", [1.0, 0.5, 0.25])},
        _lengths,
    ),
    Case(
        "batch_kinematics",
        ("toolkit.analysis.batch_kinematics", "toolkit.analysis.planar_forward"),
        {"q": arg((5, 4), -3.0, 3.0, "configurations", np.outer(np.arange(5) - 2.0, Q4))},
        lambda q: (
            _batch(analysis.batch_kinematics(ARM4, q)),
            analysis.planar_forward(GEOMETRY4, q),  # type: ignore[arg-type]
        ),
    ),
    Case(
        "planar_singular_values",
        ("toolkit.analysis.planar_singular_values",),
        {"J": arg((3, 2, 4), -2.0, 2.0, "Jacobians", np.stack([J24, J24, np.zeros((2, 4))]))},
        analysis.planar_singular_values,  # type: ignore[arg-type]
    ),
    Case(
        "maximum_manipulability_at",
        ("toolkit.analysis.maximum_manipulability_at",),
        {"point": arg((2,), 0.25, 1.0, "the tip point", [0.75, 0.5])},
        lambda point: _maximum(analysis.maximum_manipulability_at(ARM3, point, starts=1)),
        examples=4,
    ),
    Case(
        "correct_to_point",
        ("toolkit.analysis.correct_to_point",),
        {
            "q": arg((3,), -2.0, 2.0, "q", Q3),
            "point": arg((2,), 0.25, 1.0, "a tip point", [0.75, 0.5]),
        },
        lambda q, point: analysis.correct_to_point(_state(Q3, None, ARM3), q, point),
    ),
    Case(
        "trace_self_motion",
        ("toolkit.analysis.trace_self_motion",),
        {
            "q_start": arg((3,), -2.0, 2.0, "q", Q3),
            "direction": arg((3,), -1.0, 1.0, "direction", [1.0, -0.5, 0.25]),
        },
        lambda q_start, direction: _motion(
            analysis.trace_self_motion(ARM3, q_start, 0.05, 8, direction)
        ),
        examples=6,
    ),
    Case(
        "sample_self_motion",
        ("toolkit.analysis.sample_self_motion",),
        {"q_start": arg((3,), -2.0, 2.0, "q", Q3)},
        lambda q_start: _motion(analysis.sample_self_motion(ARM3, q_start, count=4)),
        examples=6,
    ),
    Case(
        "three_link_self_motion",
        ("toolkit.analysis.three_link_self_motion",),
        {
            "point": arg((2,), 0.25, 1.0, "a tip point", [0.75, 0.5]),
            "angles": arg((7,), -3.0, 3.0, "angles", [-3, -2, -1, 0, 1, 2, 3]),
        },
        lambda point, angles: tuple(
            _motion(m) for m in analysis.three_link_self_motion(ARM3, point, angles=angles)
        ),
    ),
    Case(
        "null_space_ascent",
        ("toolkit.analysis.null_space_ascent",),
        {"q_start": arg((3,), -2.0, 2.0, "q", Q3)},
        lambda q_start: _maximum(analysis.null_space_ascent(ARM3, q_start, iterations=4)),
        examples=6,
    ),
    Case(
        "local_maximum_at",
        ("toolkit.analysis.local_maximum_at",),
        {
            "point": arg((2,), 0.25, 1.0, "a tip point", [0.75, 0.5]),
            "q_start": arg((3,), -2.0, 2.0, "q", Q3),
        },
        lambda point, q_start: _maximum(analysis.local_maximum_at(ARM3, point, q_start)),
        examples=4,
    ),
    Case(
        "link_ratio_study",
        ("toolkit.analysis.link_ratio_study",),
        {
            "ratios": arg(
                (2, 3), 0.0, 0.0, "ratios", [[0.5, 0.25, 0.25], [0.25, 0.5, 0.25]], drawn=False
            )
        },
        lambda ratios: dataclasses.astuple(analysis.link_ratio_study(1.0, ratios, 2000, 7)),
        examples=4,
    ),
    Case(
        "acceleration_polytope and holds_posture",
        ("toolkit.analysis.acceleration_polytope", "toolkit.analysis.holds_posture"),
        {
            "upper": arg((4,), 1.0, 20.0, "joint torque bounds (upper)", [10.0, 8.0, 4.0, 2.0]),
            "lower": arg((4,), -20.0, -1.0, "joint torque bounds (lower)", [-10, -6, -4, -3]),
        },
        lambda upper, lower: (
            analysis.acceleration_polytope(_state(), upper=upper, lower=lower).vertices,
            dataclasses.astuple(analysis.holds_posture(_state(), upper=upper, lower=lower)),
        ),
    ),
    Case(
        "capacity_map",
        ("toolkit.analysis.capacity_map",),
        {
            "upper": arg((4,), 1.0, 20.0, "joint torque bounds (upper)", [10.0, 8.0, 4.0, 2.0]),
            "lower": arg((4,), -20.0, -1.0, "joint torque bounds (lower)", [-10, -6, -4, -3]),
        },
        lambda upper, lower: dataclasses.astuple(
            analysis.capacity_map(ARM4, "force", upper, lower, samples=60, cells=4)
        ),
        examples=4,
    ),
    Case(
        "draw_polytope and inscribed_circle",
        ("toolkit.analysis.draw_polytope", "toolkit.analysis.inscribed_circle"),
        {
            "at": arg((2,), -2.0, 2.0, "at", [0.5, -0.25]),
            "centre": arg((2,), -0.5, 0.5, "centre", [0.0, 0.0]),
        },
        lambda at, centre: (
            analysis.draw_polytope(_velocity_polygon(), Figure().add_subplot(), 0.5, at).get_xy(),
            dataclasses.astuple(analysis.inscribed_circle(_velocity_polygon(), centre)),
        ),
        examples=6,
    ),
    Case(
        "pose_ellipse",
        ("toolkit.analysis.pose_ellipse",),
        {"limits": arg((4,), 0.5, 4.0, "limits", [1.0, 2.0, 0.5, 3.0])},
        lambda limits: tuple(
            _ellipse(analysis.pose_ellipse(_state(), kind, limits, length_scale=0.5))
            for kind in ("velocity", "force", "acceleration")
        ),
    ),
    Case(
        "zonotope_vertices",
        ("toolkit.analysis.zonotope_vertices",),
        {
            "generators": arg(
                (4, 3), -2.0, 2.0, "generators", [[1, 0, 0], [0.5, 0.5, 0], [0, 1, 1], [-1, 2, 0.5]]
            ),
            "centre": arg((3,), -1.0, 1.0, "centre", [0.25, -0.5, 0.0]),
        },
        analysis.zonotope_vertices,
    ),
    Case(
        "JointLimitPotential",
        ("toolkit.potentials.JointLimitPotential",),
        {"q_max": arg((4,), 1.0, 4.0, "joint limits θ_max", [2.0, 1.5, 1.0, 2.5])},
        _joint_limits,
    ),
    Case(
        "PosturePotential",
        ("toolkit.potentials.PosturePotential",),
        {"reference": arg((4,), -3.0, 3.0, "the posture reference", [0.5, -1.0, 0.0, 2.0])},
        _posture,
    ),
    Case(
        "contour",
        ("toolkit.potentials.contour",),
        {"point": arg((2,), -2.0, 2.0, "point", [0.5, 0.25])},
        _contour,
    ),
    Case(
        "ThesisObstaclePotential",
        ("toolkit.potentials.ThesisObstaclePotential",),
        {
            "disc_center": arg((2,), -2.0, 2.0, "center", [0.0, 1.5]),
            "box_center": arg((2,), -2.0, 2.0, "center", [1.5, -1.0]),
            "box_size": arg((2,), 0.125, 1.0, "size", [0.5, 0.25]),
        },
        _thesis,
    ),
    Case(
        "JointBounds",
        ("toolkit.tasks.JointBounds",),
        {
            "lower": arg((4,), -3.0, -1.0, "joint bounds lower", [-2.0, -1.5, -1.5, -2.0]),
            "upper": arg((4,), 1.0, 3.0, "joint bounds upper", [2.0, 1.5, 1.5, 2.0]),
            "velocity_limit": arg((4,), 0.5, 5.0, "joint bounds velocity_limit", [1, 2, 3, 4]),
            "torque_limit": arg((4,), 1.0, 50.0, "joint bounds torque_limit", [40, 30, 20, 10]),
        },
        _bounds,
    ),
    Case(
        "PointTask",
        ("toolkit.tasks.PointTask", "toolkit.tasks.TrackingTask.difference"),
        {
            "target": arg((2,), -1.0, 1.0, "target", [0.5, 0.75]),
            "point": arg((3,), -0.5, 0.5, "point", [0.25, 0.0, 0.0]),
            "desired": arg((2,), -1.0, 1.0, "desired", [0.5, 0.5]),
            "actual": arg((2,), -1.0, 1.0, "actual", [0.25, -0.5]),
        },
        _point_task,
    ),
    Case(
        "JointReferenceTask.difference",
        ("toolkit.tasks.JointReferenceTask.difference",),
        {
            "desired": arg((4,), -1.0, 1.0, "desired", [0.5, 0.75, -0.25, 0.1]),
            "actual": arg((4,), -1.0, 1.0, "actual", [0.25, -0.5, 0.3, 0.0]),
        },
        lambda desired, actual: JointReferenceTask(JointPath(np.zeros((1, 4)), 1.0)).difference(
            desired, actual
        ),
    ),
    Case(
        "PlanarPoseTask.difference",
        ("toolkit.tasks.PlanarPoseTask.difference",),
        {
            "desired": arg((3,), -4.0, 4.0, "the desired pose", [0.5, 0.5, 3.0]),
            "actual": arg((3,), -4.0, 4.0, "the pose", [0.25, -0.5, -3.0]),
        },
        _pose_difference,
    ),
    Case(
        "ClearanceConstraint.curvatures",
        ("toolkit.tasks.ClearanceConstraint.curvatures",),
        {
            "links": arg((3,), 0, 3, "links", [0, 2, 3], index=True),
            "obstacles": arg((3,), 0, 1, "obstacles", [1, 0, 1], index=True),
        },
        _curvatures,
    ),
    Case(
        "ClearanceConstraint.self_curvatures",
        ("toolkit.tasks.ClearanceConstraint.self_curvatures",),
        {"rows": arg((3,), 0, 2, "rows", [0, 2, 1], index=True)},
        _self_curvatures,
    ),
    Case(
        "PrioritySolver",
        ("toolkit.solver.TaskRows", "toolkit.solver.PrioritySolver.solve"),
        {
            "J": arg((2, 4), -2.0, 2.0, "level 'tip' A", J24),
            "b1": arg((2,), -1.0, 1.0, "level 'tip' b", [0.5, -0.25]),
            "identity": arg((4, 4), 0.0, 0.0, "level 'posture' A", np.eye(4), drawn=False),
            "b2": arg((4,), -1.0, 1.0, "level 'posture' b", [0.25, 0.5, -0.5, 0.0]),
        },
        _priority,
    ),
    Case(
        "pseudoinverses",
        ("toolkit.solver.PseudoInverse.__call__", "toolkit.solver.DampedPseudoInverse.__call__"),
        {"matrix": arg((3, 4), -2.0, 2.0, "the matrix to invert", [*J24, [0.5, 0.5, 0.5, 0.5]])},
        _inverses,
    ),
    Case(
        "TaskRows.build",
        ("toolkit.solver.TaskRows.build", "toolkit.solver.HierarchicalQP.solve"),
        TASK_ROWS_ARGS,
        _hqp_build,
    ),
    Case(
        "TaskRows",
        ("toolkit.solver.TaskRows", "toolkit.solver.HierarchicalQP.solve"),
        TASK_ROWS_ARGS,
        _hqp_rows,
    ),
    Case(
        "QuadraticProgram",
        ("toolkit.solver.QuadraticProgram", "toolkit.solver.QuadraticProgram.violation"),
        {
            "P": arg((3, 3), 0.0, 0.0, "QP P", SPD, drawn=False),
            "c": arg((3,), -2.0, 2.0, "QP c", [1.0, -0.5, 0.25]),
            "G": arg((2, 3), -1.0, 1.0, "QP G", [[1.0, 0.0, 1.0], [0.0, -1.0, 0.5]]),
            "h": arg((2,), 0.0, 1.0, "QP h", [0.5, 0.25]),
            "y": arg((3,), -1.0, 1.0, "y", [0.5, 0.5, 0.5]),
        },
        _qp,
        refuses=False,  # violation(y) is numpy arithmetic on y; the record's arrays are refused
    ),
    Case(
        "straight lines",
        ("toolkit.trajectories.StraightLine", "toolkit.trajectories.straight_line"),
        {
            "start": arg((2,), -2.0, 2.0, "start", [1.5, 0.5]),
            "end": arg((2,), -2.0, 2.0, "end", [1.0, -0.5]),
        },
        lambda start, end: (
            _path(StraightLine(start, end, 2.0)),  # type: ignore[arg-type]
            _path(straight_line(start, end, 2.0, "trapezoidal")),
        ),
    ),
    Case(
        "CircularArc",
        ("toolkit.trajectories.CircularArc",),
        {"center": arg((2,), -2.0, 2.0, "center", [0.5, 0.25])},
        lambda center: _path(CircularArc(center, 0.5, 0.0, 2.0, 2.0)),  # type: ignore[arg-type]
    ),
    Case(
        "JointPath",
        ("toolkit.trajectories.JointPath",),
        {
            "waypoints": arg(
                (3, 4),
                -1.0,
                1.0,
                "joint path waypoints",
                [[0, 0, 0, 0], [0.5, 0.2, -0.1, 0.3], [1, 0.4, 0.2, -0.2]],
            )
        },
        lambda waypoints: tuple(
            tuple(JointPath(waypoints, 2.0, interpolation=kind).sample(t))  # type: ignore[arg-type]
            for kind in ("linear", "spline")
            for t in (0.0, 0.7, 1.3, 2.0)
        ),
    ),
    Case(
        "Polyline and Spline",
        ("toolkit.trajectories.Polyline", "toolkit.trajectories.Spline"),
        {"waypoints": arg((4, 2), -2.0, 2.0, "waypoints", [[0, 0], [1, 0.5], [1.5, 1], [1, 2]])},
        lambda waypoints: (
            _path(Polyline(waypoints, 2.0)),  # type: ignore[arg-type]
            _path(Spline(waypoints, 2.0)),  # type: ignore[arg-type]
        ),
    ),
    Case(
        "obstacles",
        (
            "toolkit.obstacles.Circle",
            "toolkit.obstacles.circle",
            "toolkit.obstacles.Circle.contains",
            "toolkit.obstacles.Rectangle",
            "toolkit.obstacles.rectangle",
            "toolkit.obstacles.Rectangle.contains",
            "toolkit.obstacles.Polygon",
            "toolkit.obstacles.polygon",
            "toolkit.obstacles.Polygon.contains",
        ),
        {
            "disc": arg((2,), -2.0, 2.0, "center", [0.5, 0.25]),
            "box": arg((2,), -2.0, 2.0, "center", [1.0, -1.0]),
            "size": arg((2,), 0.125, 2.0, "size", [0.5, 1.0]),
            "vertices": arg((3, 2), 0.0, 0.0, "vertices", [[0, 0], [1, 0], [0, 1]], drawn=False),
            "point": arg((2,), -2.0, 2.0, "point", [0.25, 0.25]),
        },
        _shapes,
    ),
)

#: Records the library builds and returns (their arrays are its own, never an input).
RESULT_RECORDS = {
    "toolkit.analysis.BatchKinematics",
    "toolkit.analysis.DesignMeasure",
    "toolkit.analysis.DesignRow",
    "toolkit.analysis.Ellipse",
    "toolkit.analysis.InertiaEllipse",
    "toolkit.analysis.InscribedCircle",
    "toolkit.analysis.PoseEllipse",
    "toolkit.analysis.PostureHold",
    "toolkit.analysis.LinkRatioStudy",
    "toolkit.analysis.ManipulabilityMaximum",
    "toolkit.analysis.ManipulabilityMeasures",
    "toolkit.analysis.Polytope",
    "toolkit.analysis.SelfMotion",
    "toolkit.analysis.WorkspaceMap",
    "toolkit.solver.HQPSolution",
    "toolkit.solver.Inversion",
    "toolkit.solver.LevelSlack",
    "toolkit.solver.PrioritySolution",
}

#: The packages whose public names the property must cover.
PACKAGES = (
    "toolkit.analysis",
    "toolkit.kinematics",
    "toolkit.potentials",
    "toolkit.tasks",
    "toolkit.solver",
    "toolkit.trajectories",
    "toolkit.obstacles",
)


def _takes_arrays(function: Callable[..., object]) -> bool:
    try:
        parameters = inspect.signature(function).parameters.values()
    except (TypeError, ValueError):
        return False
    return any(
        "ArrayLike" in str(p.annotation) or "ndarray" in str(p.annotation) for p in parameters
    )


def public_array_callables() -> Iterator[str]:
    """Every public function, class and method of :data:`PACKAGES` that takes an array."""
    for package in PACKAGES:
        module = importlib.import_module(package)
        for name in module.__all__:
            value = getattr(module, name)
            if inspect.isclass(value):
                if getattr(value, "_is_protocol", False):
                    continue  # an interface: its implementations are listed
                if _takes_arrays(value):
                    yield f"{package}.{name}"
                for member, attribute in vars(value).items():
                    if member.startswith("_") and member != "__call__":
                        continue
                    function = getattr(attribute, "__func__", attribute)
                    if inspect.isfunction(function) and _takes_arrays(function):
                        yield f"{package}.{name}.{member}"
            elif callable(value) and _takes_arrays(value):
                yield f"{package}.{name}"


def test_every_public_array_argument_is_in_the_property() -> None:
    covered = {name for case in CASES for name in case.covers}
    missing = sorted(set(public_array_callables()) - covered - RESULT_RECORDS)
    assert not missing, f"public callables taking arrays, not in CASES: {missing}"
    assert "toolkit.analysis.velocity_polytope" in covered  # the scan finds what it should


# --- comparing results ----------------------------------------------------------------


def leaves(value: object, where: str = "result") -> Iterator[tuple[str, object]]:
    """Every array and number of a result, with where it is."""
    if isinstance(value, np.ndarray):
        yield where, value
    elif dataclasses.is_dataclass(value) and not isinstance(value, type):
        for item in dataclasses.fields(value):
            yield from leaves(getattr(value, item.name), f"{where}.{item.name}")
    elif isinstance(value, (tuple, list)):
        for index, item in enumerate(value):
            yield from leaves(item, f"{where}[{index}]")
    else:
        yield where, value


def assert_same(result: object, native: object) -> None:
    """Bit for bit the same arrays and numbers, and no array in the other byte order."""
    got, want = list(leaves(result)), list(leaves(native))
    assert [w for w, _ in got] == [w for w, _ in want]
    for (where, a), (_, b) in zip(got, want, strict=True):
        if isinstance(b, np.ndarray):
            assert isinstance(a, np.ndarray) and a.shape == b.shape, where
            assert a.dtype.isnative, f"{where}: dtype {a.dtype} is not in native byte order"
            assert a.dtype == b.dtype, f"{where}: dtype {a.dtype}, expected {b.dtype}"
            assert a.tobytes() == b.tobytes(), f"{where}: {a} differs from {b}"
        elif isinstance(b, float):
            assert isinstance(a, float) and np.float64(a).tobytes() == np.float64(b).tobytes(), (
                f"{where}: {a!r} != {b!r}"
            )
        else:
            assert type(a) is type(b) and a == b, f"{where}: {a!r} != {b!r}"


def outcome(call: Callable[[], object]) -> tuple[str, object]:
    """``("value", result)`` or ``("error", its type)`` for a ToolkitError."""
    try:
        return "value", call()
    except ToolkitError as error:
        return "error", type(error)


@pytest.mark.parametrize("case", CASES, ids=[case.name for case in CASES])
def test_the_same_values_in_any_carrier_give_the_same_result(case: Case) -> None:
    # Every case from a seed of its own: the inner function is the same code for every case,
    # so the derandomized seed (a digest of that code) would be one for all of them.
    @seed(zlib.crc32(case.name.encode()))
    @settings(
        max_examples=case.examples,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    )
    @given(data=st.data())
    def check(data: st.DataObject) -> None:
        native = {key: data.draw(a.values(), label=key) for key, a in case.arguments.items()}
        carried = {}
        for key, argument in case.arguments.items():
            kinds = INDEX_KINDS if argument.index else FLOAT_KINDS
            kind = data.draw(st.sampled_from(sorted(kinds)), label=f"{key} dtype")
            layout = data.draw(st.sampled_from(LAYOUTS), label=f"{key} layout")
            carried[key] = carry(native[key], kind, layout)
        want = outcome(lambda: case.call(**native))
        got = outcome(lambda: case.call(**carried))
        assert got[0] == want[0], f"{got} where float64 C-order gives {want}"
        if want[0] == "error":
            assert got[1] is want[1]
        else:
            assert_same(got[1], want[1])

    check()


@pytest.mark.parametrize("case", CASES, ids=[case.name for case in CASES])
def test_every_carrier_of_the_default_values_gives_the_same_result(case: Case) -> None:
    """Every dtype and every layout, each on every argument at once.

    The systematic half of the property (hypothesis draws its examples from a pool that
    depends on what the process has imported, so the carriers it picks vary with the tests
    run before it): every carrier is tried here, whatever ran before.
    """
    want = outcome(lambda: case.call(**case.defaults))
    for kind in FLOAT_KINDS:
        for layout in LAYOUTS:
            carried = {
                key: carry(value, kind if kind in INDEX_KINDS or not a.index else "int64", layout)
                for (key, value), a in zip(
                    case.defaults.items(), case.arguments.values(), strict=True
                )
            }
            got = outcome(lambda: case.call(**carried))  # noqa: B023 (called here)
            where = f"{kind}, {layout}"
            assert got[0] == want[0], f"{where}: {got} where float64 C order gives {want}"
            if want[0] == "error":
                assert got[1] is want[1], where
            else:
                assert_same(got[1], want[1])


def test_a_big_endian_q_is_read_as_its_values() -> None:
    """The regression: arm4 at ``q.astype(">f8")`` had q = [4.7e-62, -1.5e-180, …]."""
    q = np.array([0.1, 0.2, 0.3, 0.4])
    for big in (q.astype(">f8"), q.astype(">f8")[::-1][::-1], q.astype(">f4").astype(">f8")):
        same = np.array(big, dtype=np.float64)
        state, native = Configuration(ARM4, big, big), Configuration(ARM4, same, same)
        assert state.q.dtype == np.float64 and state.q.dtype.isnative
        assert state.q.tolist() == big.tolist() and state.qd.tolist() == big.tolist()
        assert_same(_summary(state), _summary(native))
    # the same arm from the top-level names, as the issue has it
    state = toolkit.Configuration(toolkit.load_preset("arm4"), q=q.astype(">f8"))
    assert state.q.tolist() == [0.1, 0.2, 0.3, 0.4]


@pytest.mark.parametrize("name", ["daqp", "quadprog", "proxsuite", "osqp"])
def test_a_qp_of_read_only_arrays_is_solved_by_every_backend(name: str) -> None:
    """daqp and quadprog refused read-only buffers ("buffer source array is read-only")."""
    frozen = [SPD, np.array([1.0, -0.5, 0.25]), np.array([[1.0, 0.0, 1.0]]), np.array([0.5])]
    problem = QuadraticProgram(*(_frozen(v) for v in frozen))
    writable = QuadraticProgram(*(v.copy() for v in frozen))
    solver = backend(name)
    assert np.allclose(solver.solve(problem), solver.solve(writable), atol=1e-6)
    assert all(not getattr(problem, key).flags.writeable for key in "PcGh")


def _frozen(value: np.ndarray) -> np.ndarray:
    copy = value.copy()
    copy.setflags(write=False)
    return copy


def test_a_single_identity_level_keeps_the_daqp_guess() -> None:
    """The shared identity (read-only) as a level's only rows still reaches DAQP."""
    from toolkit.solver.daqp_hierarchy import DaqpHierarchy

    level = TaskRows(linalg.identity(4), -Q4, "posture")
    x = DaqpHierarchy().solve_x([level], 4)
    assert np.allclose(x, -Q4, atol=1e-9)


# --- refusals -------------------------------------------------------------------------

REFUSING = [(case, key) for case in CASES if case.refuses for key in case.arguments]


def _not_numbers(values: np.ndarray) -> dict[str, object]:
    objects = values.astype(object)
    objects.flat[0] = None
    mask = np.zeros(values.shape, dtype=bool)
    mask.flat[0] = True
    masked = np.ma.masked_array(values, mask=mask)
    return {
        "complex": values.astype(complex),
        "complex list": (values + 0j).tolist(),
        "strings": values.astype(str),
        "string list": values.astype(str).tolist(),
        "booleans": values != 0,
        "objects": objects,
        "a masked entry": masked,
    }


@pytest.mark.parametrize(
    ("case", "key"), REFUSING, ids=[f"{case.name}-{key}" for case, key in REFUSING]
)
def test_values_that_are_not_real_numbers_are_refused_naming_the_argument(
    case: Case, key: str
) -> None:
    argument = case.arguments[key]
    for what, bad in _not_numbers(argument.default).items():
        given = {**case.defaults, key: bad}
        with pytest.raises(InputError) as caught:
            case.call(**given)
        assert argument.message in str(caught.value), (what, str(caught.value))


def test_configuration_refusals_are_configuration_errors() -> None:
    with pytest.raises(ConfigurationError, match="q must be 4 numbers, got complex numbers"):
        Configuration(ARM4, Q4.astype(complex))
    with pytest.raises(ConfigurationError, match="qd must be 4 numbers, got booleans"):
        Configuration(ARM4, Q4, Q4 > 0)


# --- the helper itself ----------------------------------------------------------------


def test_a_normal_array_passes_through_and_a_kept_one_is_a_private_copy() -> None:
    values = np.array([1.0, 2.0, 3.0])
    assert arrays.floats(values, "x", error=InputError) is values
    kept = arrays.floats(values, "x", copy=True, writeable=False, error=InputError)
    assert kept is not values and not np.shares_memory(kept, values)
    assert not kept.flags.writeable and values.flags.writeable
    values[0] = 9.0
    assert kept[0] == 1.0
    swapped = values.astype(">f8")
    converted = arrays.floats(swapped, "x", error=InputError)
    assert arrays.is_normal(converted) and converted.tolist() == values.tolist()
    assert arrays.floats(3.5, "x", error=InputError).shape == ()
    readonly = values.copy()
    readonly.setflags(write=False)
    assert arrays.floats(readonly, "x", error=InputError, writeable=False) is readonly


def test_the_helper_says_what_was_wrong() -> None:
    with pytest.raises(InputError, match=r"x has shape \(3,\), expected \(any, 2\)"):
        arrays.matrix([1.0, 2.0, 3.0], "x", None, 2, error=InputError)
    with pytest.raises(InputError, match="x has 3 entries, expected 2"):
        arrays.vector([1.0, 2.0, 3.0], "x", 2, error=InputError)
    with pytest.raises(InputError, match="x has non-finite entries"):
        arrays.vector([1.0, math.nan], "x", finite=True, error=InputError)
    with pytest.raises(InputError, match=r"x must be real numbers, got .*not a regular array"):
        arrays.floats([[1.0], [1.0, 2.0]], "x", error=InputError)
    with pytest.raises(InputError, match="x must be real numbers, got datetimes"):
        arrays.floats(np.array(["2020-01-01"], dtype="datetime64[D]"), "x", error=InputError)
    assert not arrays.is_normal(np.ones((2, 2), order="F"))
    assert not arrays.is_normal(np.ma.masked_array(np.ones(2)))
