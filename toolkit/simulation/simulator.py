r"""Integrate the controlled arm over a trajectory's duration, and never fail silently.

State: x = (q, q̇) with ẋ = (q̇, θ̈) at acceleration level; x = q with ẋ = θ̇ at velocity
level. Integrators: fixed-step classical RK4; the fixed-step linearly implicit ROS2
(``"implicit"``, acceleration level: the damping of the dynamic potential method, whose
rates grow as n³ in a hyper-redundant chain, is treated implicitly — see
:mod:`toolkit.simulation.rosenbrock` and :mod:`toolkit.simulation.stability`); or scipy's
adaptive steppers (those of ``solve_ivp``: RK45, DOP853, RK23, and the implicit BDF and
Radau with the Jacobian of :mod:`toolkit.simulation.stiffness`) or ROS2 with error control,
driven one accepted step at a time.

Every accepted step is checked (:class:`~toolkit.simulation.monitor.StepMonitor`): finite,
joint speeds bounded, joints inside their limits, every potential inside its domain, and
(optionally) no link overlapping an active obstacle. A step that fails — or whose
integrator stages leave a potential's domain or produce non-finite derivatives — is
rejected and retried as two half steps, down to ``dt / 2**max_halvings``; if it still fails
the run stops with a :class:`~toolkit.simulation.result.SimulationStatus` that says what
happened, when and where. The result holds the samples up to the last valid state: nothing
it contains is NaN or infinite.
"""

from __future__ import annotations

import math
import numbers
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
import numpy.typing as npt

from toolkit.errors import InputError, ToolkitError
from toolkit.potentials.base import Potential, PotentialDomainError
from toolkit.simulation.controller import TaskPriorityController
from toolkit.simulation.monitor import StepMonitor
from toolkit.simulation.result import SimulationResult, SimulationStatus
from toolkit.simulation.rosenbrock import AdaptiveROS2, ros2_step
from toolkit.simulation.stiffness import velocity_jacobian
from toolkit.simulation.threads import single_threaded_blas
from toolkit.trajectories.base import Path

#: Most integration steps a run may ask for (duration / dt).
MAX_STEPS = 10_000_000
#: The integrators of :class:`SimulationSettings`.
INTEGRATORS = ("rk4", "adaptive", "implicit")
#: The steppers of ``"adaptive"``: scipy's (BDF and Radau implicit, given the Jacobian of
#: :mod:`toolkit.simulation.stiffness`) and ROS2 with error control
#: (:class:`~toolkit.simulation.rosenbrock.AdaptiveROS2`).
METHODS = ("RK45", "DOP853", "RK23", "BDF", "Radau", "ROS2")
#: The implicit ones among :data:`METHODS`.
IMPLICIT_METHODS = ("BDF", "Radau", "ROS2")


@dataclass(frozen=True)
class SimulationSettings:
    """How to integrate.

    Attributes:
        duration: Simulated time [time unit].
        dt: RK4 or ROS2 step, or the largest adaptive step [time unit].
        integrator: ``"rk4"``, ``"adaptive"`` or ``"implicit"`` (ROS2, acceleration level).
        method: scipy method for ``"adaptive"`` (one of :data:`METHODS`).
        rtol: Relative tolerance of the adaptive integrator.
        atol: Absolute tolerance of the adaptive integrator.
        samples: Number of recorded intervals (the record has samples + 1 rows at most).
        max_halvings: How often a failing step may be halved before the run stops.
        max_joint_speed: Blow-up bound on |θ̇_i| [rad per time unit].
        stop_on_collision: Stop when a link overlaps an active obstacle.
    """

    duration: float
    dt: float = 1e-3
    integrator: Literal["rk4", "adaptive", "implicit"] = "rk4"
    method: str = "RK45"
    rtol: float = 1e-7
    atol: float = 1e-9
    samples: int = 500
    max_halvings: int = 8
    max_joint_speed: float = 1e4
    stop_on_collision: bool = False

    def __post_init__(self) -> None:
        for key in ("duration", "dt", "rtol", "atol", "max_joint_speed"):
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, numbers.Real):
                raise InputError(f"{key} must be a number, got {value!r}")
        for key in ("samples", "max_halvings"):
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, numbers.Integral):
                raise InputError(f"{key} must be a whole number, got {value!r}")
        if not (math.isfinite(self.duration) and self.duration > 0):
            raise InputError(f"duration must be positive, got {self.duration!r}")
        if not (math.isfinite(self.dt) and 0 < self.dt <= self.duration):
            raise InputError(f"dt must be in (0, duration], got {self.dt!r}")
        if self.duration / self.dt > MAX_STEPS:
            raise InputError(
                f"dt = {self.dt!r} would take {self.duration / self.dt:.3g} steps over the "
                f"duration {self.duration!r}; at most {MAX_STEPS:.0e} are allowed"
            )
        if self.integrator not in INTEGRATORS:
            raise InputError(
                f"integrator must be one of {', '.join(INTEGRATORS)}, got {self.integrator!r}"
            )
        if self.method not in METHODS:
            raise InputError(f"method must be one of {', '.join(METHODS)}, got {self.method!r}")
        if self.samples < 1 or self.max_halvings < 0:
            raise InputError("samples must be >= 1 and max_halvings >= 0")
        if self.samples > MAX_STEPS:  # at least one step per sample
            raise InputError(
                f"samples = {self.samples} is more than the {MAX_STEPS:.0e} steps allowed "
                "(each sample takes at least one step)"
            )
        for key in ("rtol", "atol", "max_joint_speed"):
            value = getattr(self, key)
            if not (math.isfinite(value) and value > 0):
                raise InputError(f"{key} must be positive and finite, got {value!r}")


def _stepper(method: str) -> type:
    """The stepper class ``method`` of scipy, imported on first use (or ours, ROS2).

    An RK4 run never needs scipy.integrate, whose import takes a good part of a second.
    """
    if method == "ROS2":
        return AdaptiveROS2
    import scipy.integrate

    return getattr(scipy.integrate, method)


class _StageError(Exception):
    """An integrator stage could not be evaluated (carries the status to report)."""

    def __init__(self, status: SimulationStatus) -> None:
        super().__init__(str(status))
        self.status = status


class _StopError(Exception):
    """The run cannot go on (carries the final status)."""

    def __init__(self, status: SimulationStatus) -> None:
        super().__init__(str(status))
        self.status = status


class Simulator:
    """Runs a :class:`TaskPriorityController` from an initial state.

    Args:
        controller: The controller (its level decides the state).
        settings: Integration settings.
        trajectory: The desired tip path, for the record (r_d, tracking error).
        potentials: Potentials whose domain is checked and whose values are recorded.
        lower: Joint lower limits checked on every step [rad] (default: the model's).
        upper: Joint upper limits [rad] (default: the model's).

    Raises:
        InputError: An implicit integrator (``"implicit"``, or BDF, Radau and ROS2) at
            velocity level, where the law has no damping term to treat implicitly.
    """

    def __init__(
        self,
        controller: TaskPriorityController,
        settings: SimulationSettings,
        trajectory: Path | None = None,
        potentials: Sequence[Potential] = (),
        lower: npt.ArrayLike | None = None,
        upper: npt.ArrayLike | None = None,
    ) -> None:
        implicit = settings.integrator == "implicit" or (
            settings.integrator == "adaptive" and settings.method in IMPLICIT_METHODS
        )
        if implicit and controller.level == "velocity":
            raise InputError(
                "the implicit integrators treat the acceleration level's damping implicitly; "
                "at velocity level use integrator 'rk4' or 'adaptive' with RK45, DOP853 or RK23"
            )
        self.controller = controller
        self.settings = settings
        self.trajectory = trajectory
        self.potentials = tuple(potentials)
        model = controller.model
        self.monitor = StepMonitor(
            model,
            controller.scene,
            [p for p in self.potentials if p.variable == "q"],
            model.lower if lower is None else np.asarray(lower, float),
            model.upper if upper is None else np.asarray(upper, float),
            settings.max_joint_speed,
            settings.stop_on_collision,
        )
        self.n = model.dof
        self.steps = 0
        self.rejected = 0
        self._qd = np.zeros(self.n)
        self._step = self._ros2 if settings.integrator == "implicit" else self._rk4
        #: (x, W_v) of the last step start, kept for the half steps of a rejected step.
        self._stiff: tuple[np.ndarray, np.ndarray] | None = None

    # --- the right-hand side -------------------------------------------------------

    def _derivative(self, t: float, x: np.ndarray) -> np.ndarray:
        n = self.n
        try:
            if self.controller.level == "velocity":
                dx = self.controller.evaluate(t, x)
            else:
                qdd = self.controller.evaluate(t, x[:n], x[n:])
                dx = np.concatenate([x[n:], qdd])
        except PotentialDomainError as error:
            raise _StageError(
                SimulationStatus("barrier_crossed", str(error), t, error.violations[0].where)
            ) from None
        except ToolkitError as error:
            raise _StageError(SimulationStatus("failed", str(error), t)) from None
        # a finite sum means finite entries; otherwise look entry by entry (an overflow)
        if not (math.isfinite(dx.sum()) or np.isfinite(dx).all()):
            raise _StageError(SimulationStatus("blow_up", "non-finite derivative", t))
        return dx

    def _check(self, t: float, x: np.ndarray) -> tuple[SimulationStatus | None, np.ndarray]:
        """Evaluate ẋ at (t, x) and check the state: (status or None, ẋ)."""
        try:
            dx = self._derivative(t, x)
        except _StageError as failure:
            return failure.status, np.zeros_like(x)
        qd = dx if self.controller.level == "velocity" else x[self.n :]
        self._qd = qd
        try:
            return self.monitor.check(t, self.controller.state, qd), dx
        except ToolkitError as error:
            return SimulationStatus("failed", str(error), t), dx

    # --- integrators ---------------------------------------------------------------

    def _rk4(self, t: float, x: np.ndarray, h: float, k1: np.ndarray) -> np.ndarray:
        f = self._derivative
        k2 = f(t + 0.5 * h, x + 0.5 * h * k1)
        k3 = f(t + 0.5 * h, x + 0.5 * h * k2)
        k4 = f(t + h, x + h * k3)
        return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)

    def _velocity_jacobian(self, t: float, x: np.ndarray) -> np.ndarray:
        """W_v ≈ ∂θ̈/∂θ̇ at (t, x) (:func:`~toolkit.simulation.stiffness.velocity_jacobian`).

        The controller's state is at x after the check of the step that reached x; after a
        rejected candidate it is evaluated at x again (the first half step reuses W_v).
        """
        known = self._stiff
        if known is not None and np.array_equal(known[0], x):
            return known[1]
        n, state = self.n, self.controller.state
        if not (np.array_equal(state.q, x[:n]) and np.array_equal(state.qd, x[n:])):
            self._derivative(t, x)
        W = velocity_jacobian(self.controller)
        self._stiff = (x.copy(), W)
        return W

    def _ros2(self, t: float, x: np.ndarray, h: float, k1: np.ndarray) -> np.ndarray:
        """One ROS2 step (:func:`~toolkit.simulation.rosenbrock.ros2_step`) from (t, x)."""
        return ros2_step(self._derivative, t, x, h, k1, self._velocity_jacobian(t, x))

    def _jacobian(self, t: float, x: np.ndarray) -> np.ndarray:
        """The 2n × 2n Jacobian [[0, I], [0, W_v]] for scipy's BDF and Radau."""
        n = self.n
        self._derivative(t, x)
        jacobian = np.zeros((2 * n, 2 * n))
        jacobian[:n, n:] = np.eye(n)
        jacobian[n:, n:] = velocity_jacobian(self.controller)
        return jacobian

    def _advance_rk4(
        self, t: float, x: np.ndarray, dx: np.ndarray, h: float, depth: int = 0
    ) -> tuple[np.ndarray, np.ndarray]:
        """One RK4 (or ROS2) step from (x, ẋ) at t, halved on failure: the new (x, ẋ)."""
        log = self.monitor.collisions.copy()
        try:
            candidate = self._step(t, x, h, dx)
            status, derivative = self._check(t + h, candidate)
        except _StageError as failure:
            status = failure.status
        if status is None:
            self.steps += 1
            return candidate, derivative
        if depth >= self.settings.max_halvings:
            raise _StopError(status)  # the log keeps what stopped the run
        self.monitor.collisions = log  # a rejected candidate's collisions do not count
        self.rejected += 1
        middle, middle_dx = self._advance_rk4(t, x, dx, 0.5 * h, depth + 1)
        return self._advance_rk4(t + 0.5 * h, middle, middle_dx, 0.5 * h, depth + 1)

    def _advance_adaptive(self, t0: float, t1: float, x: np.ndarray) -> np.ndarray:
        """Integrate from t0 to t1 with scipy's adaptive stepper, checking every step.

        The stepper is the one behind ``solve_ivp`` (RK45, DOP853 or RK23), driven one
        accepted step at a time so that each step's state is checked. When a step fails,
        the interval is integrated again from t0 with half the largest step.
        """
        max_step = min(self.settings.dt, t1 - t0)
        status: SimulationStatus | None = None
        stepper = _stepper(self.settings.method)
        options: dict[str, object] = {}
        if self.settings.method == "ROS2":
            options["jac"] = self._velocity_jacobian
            options["recoverable"] = (_StageError,)
        elif self.settings.method in IMPLICIT_METHODS:
            options["jac"] = self._jacobian
        for attempt in range(self.settings.max_halvings + 1):
            log = self.monitor.collisions.copy()
            try:
                solver = stepper(
                    self._derivative,
                    t0,
                    x,
                    t1,
                    max_step=max_step,
                    rtol=self.settings.rtol,
                    atol=self.settings.atol,
                    **options,
                )
                steps = 0
                while solver.status == "running":
                    message = solver.step()
                    if solver.status == "failed":
                        status = SimulationStatus(
                            "failed", f"{self.settings.method}: {message}", solver.t
                        )
                        break
                    status, derivative = self._check(solver.t, solver.y)
                    if status is not None:
                        break
                    if isinstance(solver, AdaptiveROS2):
                        solver.derivative = derivative  # the next step's first stage
                    steps += 1
                if status is None:
                    self.steps += steps
                    return np.array(solver.y)
            except _StageError as failure:
                status = failure.status
            if attempt < self.settings.max_halvings:
                self.monitor.collisions = log  # forget what the abandoned attempt saw
                self.rejected += 1
                max_step *= 0.5
        raise _StopError(status or SimulationStatus("failed", "adaptive step failed", t0))

    # --- the run -------------------------------------------------------------------

    def run(
        self,
        q0: npt.ArrayLike,
        qd0: npt.ArrayLike | None = None,
        progress: Callable[[float], None] | None = None,
        metadata: dict[str, object] | None = None,
    ) -> SimulationResult:
        """Simulate from (q₀, q̇₀) for the settings' duration, BLAS on one thread.

        Args:
            q0: Initial joint positions [rad].
            qd0: Initial joint velocities [rad per time unit] (acceleration level only).
            progress: Called with the fraction done after each sample.
            metadata: Stored in the result.

        Returns:
            The record; its status says whether the run completed and, if not, why.

        Raises:
            InputError: An initial state of the wrong size, not finite, or already
                outside a limit or a potential's domain.
        """
        with single_threaded_blas():
            return self._run(q0, qd0, progress, metadata)

    def _run(
        self,
        q0: npt.ArrayLike,
        qd0: npt.ArrayLike | None,
        progress: Callable[[float], None] | None,
        metadata: dict[str, object] | None,
    ) -> SimulationResult:
        settings, n = self.settings, self.n
        q0 = np.array(q0, dtype=float).reshape(-1)
        qd0 = np.zeros(n) if qd0 is None else np.array(qd0, dtype=float).reshape(-1)
        if q0.shape != (n,) or qd0.shape != (n,):
            raise InputError(f"q0 and qd0 need {n} entries each")
        x = q0 if self.controller.level == "velocity" else np.concatenate([q0, qd0])
        initial, dx = self._check(0.0, x)
        if initial is not None:
            raise InputError(f"the initial state is not valid: {initial.reason}")
        start = time.perf_counter()
        records: list[dict[str, object]] = [self._record(0.0)]
        sample_dt = settings.duration / settings.samples
        steps_per_sample = max(1, math.ceil(sample_dt / settings.dt - 1e-9))
        h = sample_dt / steps_per_sample
        status = SimulationStatus("completed", "", settings.duration)
        t = 0.0
        try:
            for k in range(settings.samples):
                t_next = (k + 1) * sample_dt
                if settings.integrator in ("rk4", "implicit"):
                    for j in range(steps_per_sample):
                        x, dx = self._advance_rk4(k * sample_dt + j * h, x, dx, h)
                else:
                    x = self._advance_adaptive(t, t_next, x)
                t = t_next
                # The last check of every advance evaluated the controller at the
                # accepted state: its configuration is at x, and the record reads it.
                records.append(self._record(t))
                if progress is not None:
                    progress(t / settings.duration)
        except _StopError as stop:
            status = stop.status
        return self._result(records, status, time.perf_counter() - start, metadata or {})

    def _record(self, t: float) -> dict[str, object]:
        state = self.controller.state
        desired = self.trajectory.position(t) if self.trajectory is not None else state.tip_position
        scene = self.monitor.scene
        minima = (
            state.signed_distances.min(axis=0)
            if scene is not None and scene.obstacles and scene.capsules
            else np.zeros(len(scene.obstacles) if scene is not None else 0)
        )
        return {
            "t": t,
            "q": np.array(state.q),
            "qd": np.array(self._qd),
            "tip": np.array(state.tip_position),
            "tip_desired": np.array(desired),
            "manipulability": state.manipulability,
            "min_distance": np.array(minima),
            "potentials": {p.name: p.value(state) for p in self.potentials},
        }

    def _result(
        self,
        records: list[dict[str, object]],
        status: SimulationStatus,
        wall_time: float,
        metadata: dict[str, object],
    ) -> SimulationResult:
        def stack(key: str) -> np.ndarray:
            return np.array([r[key] for r in records], dtype=float)

        tip, desired = stack("tip"), stack("tip_desired")
        names = self.monitor.scene.obstacle_names if self.monitor.scene is not None else ()
        log = self.monitor.collisions
        metadata = {
            **metadata,
            "collisions": {
                name: {"time": first[0], "link": first[1], "distance": first[2]}
                for name, first in log.first.items()
            },
            "min_distance_all_steps": {k: float(v) for k, v in log.minimum.items()},
            "settings": {
                "duration": self.settings.duration,
                "dt": self.settings.dt,
                "integrator": self.settings.integrator,
                "level": self.controller.level,
            },
        }
        return SimulationResult(
            t=stack("t"),
            q=stack("q"),
            qd=stack("qd"),
            tip=tip,
            tip_desired=desired,
            tracking_error=np.linalg.norm(desired - tip, axis=1),
            manipulability=stack("manipulability"),
            min_distance_by_obstacle=stack("min_distance").reshape(len(records), len(names)),
            obstacle_names=tuple(names),
            potentials={
                p.name: np.array([r["potentials"][p.name] for r in records])  # type: ignore[index]
                for p in self.potentials
            },
            status=status,
            steps=self.steps,
            rejected_steps=self.rejected,
            wall_time_s=wall_time,
            metadata=metadata,
        )
