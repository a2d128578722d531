r"""A joint path q_d(t) through waypoints: what a joint-space reference task tracks.

A planner's path is a list of configurations q₀ … q_{K−1} (each n joint values [rad]).
:class:`JointPath` runs through them over ``duration``, by one of two interpolations:

- ``"linear"``: straight segments in joint space, each run rest to rest by the timing law
  (:mod:`toolkit.trajectories.timing`) over a share of T proportional to its length
  ‖q_{k+1} − q_k‖ (as :class:`~toolkit.trajectories.curves.Polyline` does for the tip).
  On segment k, with s = s(t − t_k; t_{k+1} − t_k),

  .. math:: q_d = q_k + (q_{k+1} - q_k)\,s, \quad \dot q_d = (q_{k+1} - q_k)\,\dot s,
            \quad \ddot q_d = (q_{k+1} - q_k)\,\ddot s

  The path is exactly the segments a sampling-based planner checked, and q̇_d is
  continuous (zero at every waypoint); q̈_d jumps at the waypoints (finite).
- ``"spline"``: scipy's ``CubicSpline`` through the waypoints, parametrised by the chord
  length in joint space normalised to [0, 1], ``bc_type = "natural"``, run by the timing law
  s(t) over T (as :class:`~toolkit.trajectories.curves.Spline`): smooth (q̈_d continuous),
  but between waypoints it leaves the planner's segments.

Before t = 0 the path rests at q₀ and after T at q_{K−1}. One waypoint is a constant
reference (a posture held). A :class:`JointPath` is a :class:`~toolkit.trajectories.base.Path`
whose points have n coordinates instead of two.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Literal

import numpy as np
import numpy.typing as npt

from toolkit import arrays
from toolkit.errors import InputError
from toolkit.trajectories.base import Sample, SampledPath
from toolkit.trajectories.bounds import MAX_ANGLE
from toolkit.trajectories.timing import Law, check_timing, positions, timing

if TYPE_CHECKING:
    from scipy.interpolate import CubicSpline

#: The interpolations of a :class:`JointPath`.
INTERPOLATIONS = ("linear", "spline")
#: Least joint-space step between consecutive waypoints [rad] (a shorter one is a repeat).
MIN_STEP = 1e-12

Interpolation = Literal["linear", "spline"]


def _waypoints(values: npt.ArrayLike) -> np.ndarray:
    """(K, n) finite joint values within ±:data:`~toolkit.trajectories.bounds.MAX_ANGLE`, read-only.

    Raises:
        InputError: Not a (K, n) array of numbers, not finite, out of range, or two
            consecutive waypoints equal.
    """
    points = arrays.matrix(values, "joint path waypoints", copy=True, finite=True, error=InputError)
    if points.shape[0] < 1 or points.shape[1] < 1:
        raise InputError(
            f"joint path waypoints must be K ≥ 1 configurations of n ≥ 1 joints, got shape "
            f"{points.shape}"
        )
    largest = float(np.abs(points).max())
    if largest > MAX_ANGLE:
        raise InputError(
            f"joint path waypoints must lie within ±{MAX_ANGLE:.6g} rad, got a value of "
            f"{largest:.6g}"
        )
    steps = np.linalg.norm(np.diff(points, axis=0), axis=1)
    if steps.size and float(steps.min()) < MIN_STEP:
        k = int(np.argmin(steps))
        raise InputError(
            f"joint path waypoints {k} and {k + 1} are {steps[k]:.3g} rad apart; consecutive "
            f"waypoints must differ by at least {MIN_STEP:g} rad (drop the repeat)"
        )
    points.setflags(write=False)
    return points


def _frozen(values: np.ndarray) -> np.ndarray:
    values = np.array(values, dtype=float)
    values.setflags(write=False)
    return values


@dataclass(frozen=True)
class JointPath(SampledPath):
    """A joint path q_d(t) through ``waypoints`` over ``duration`` (module docstring).

    Attributes:
        waypoints: (K, n), K ≥ 1 configurations [rad].
        duration: T [time unit].
        profile: The timing law (of every segment for ``"linear"``, of s for ``"spline"``).
        interpolation: ``"linear"`` or ``"spline"``.
        start: q_d(0) [rad].
        end: q_d(T) [rad].
        times: (K,) the times the path passes its waypoints [time unit] (``"linear"``:
            t_k ∝ the joint-space length up to waypoint k; ``"spline"``: where the timing
            law reaches each knot).

    Raises:
        InputError: Waypoints that are not K × n finite numbers within range, repeated
            consecutive waypoints, a duration out of range, or an unknown profile or
            interpolation.
    """

    waypoints: np.ndarray
    duration: float
    profile: Law = "cubic"
    interpolation: Interpolation = "linear"
    start: np.ndarray = field(init=False)
    end: np.ndarray = field(init=False)
    times: np.ndarray = field(init=False, repr=False)
    _knots: np.ndarray = field(init=False, repr=False)
    _spline: CubicSpline | None = field(init=False, repr=False)

    def __post_init__(self) -> None:
        points = _waypoints(self.waypoints)
        object.__setattr__(self, "waypoints", points)
        check_timing(self.duration, self.profile)
        object.__setattr__(self, "duration", float(self.duration))
        if self.interpolation not in INTERPOLATIONS:
            raise InputError(
                f"joint path interpolation must be one of {', '.join(INTERPOLATIONS)}, got "
                f"{self.interpolation!r}"
            )
        lengths = np.linalg.norm(np.diff(points, axis=0), axis=1)
        total = float(lengths.sum())
        knots = np.concatenate([[0.0], np.cumsum(lengths)]) / total if total > 0 else np.zeros(1)
        if np.any(np.diff(knots) <= 0.0):
            k = int(np.argmin(np.diff(knots)))
            raise InputError(
                f"joint path waypoints: the step from waypoint {k} to {k + 1} is too short "
                "beside the path's whole length (its share of the length rounds to 0)"
            )
        object.__setattr__(self, "_knots", _frozen(knots))
        spline = None
        if self.interpolation == "spline" and points.shape[0] >= 2:
            from scipy.interpolate import CubicSpline  # a few tenths of a second: when used

            spline = CubicSpline(knots, points, bc_type="natural")
        object.__setattr__(self, "_spline", spline)
        object.__setattr__(self, "times", _frozen(self._knot_times(knots)))
        object.__setattr__(self, "start", _frozen(points[0]))
        object.__setattr__(self, "end", _frozen(points[-1]))

    def _knot_times(self, knots: np.ndarray) -> np.ndarray:
        """When the path passes each waypoint [time unit]."""
        if self.interpolation == "linear" or knots.size < 2:
            return knots * self.duration
        grid = np.linspace(0.0, self.duration, 4097)
        reached = positions(grid, self.duration, self.profile)
        return np.interp(knots, reached, grid)

    @property
    def dof(self) -> int:
        """N, the number of joints."""
        return int(self.waypoints.shape[1])

    @property
    def length(self) -> float:
        """Σ‖q_{k+1} − q_k‖, the path's length in joint space [rad]."""
        return float(np.linalg.norm(np.diff(self.waypoints, axis=0), axis=1).sum())

    def sample(self, t: float) -> Sample:
        """(q_d, q̇_d, q̈_d) at time t [rad, rad per time unit, rad per time unit²]."""
        points = self.waypoints
        if points.shape[0] == 1:
            zero = np.zeros(points.shape[1])
            return points[0].copy(), zero, zero.copy()
        if self._spline is not None:
            s, ds, dds = timing(t, self.duration, self.profile)
            spline = self._spline
            c, dc, ddc = spline(s), spline(s, 1), spline(s, 2)
            return np.asarray(c, dtype=float), dc * ds, ddc * ds * ds + dc * dds
        times = self.times
        k = int(np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 2))
        a, b = points[k], points[k + 1]
        s, ds, dds = timing(t - times[k], times[k + 1] - times[k], self.profile)
        return a + (b - a) * s, (b - a) * ds, (b - a) * dds


def hold(q: npt.ArrayLike, duration: float) -> JointPath:
    """The constant reference q_d(t) = q over ``duration`` (a posture held) [rad].

    Raises:
        InputError: ``q`` not finite numbers, or the duration out of range.
    """
    point = arrays.vector(q, "the posture to hold", copy=True, finite=True, error=InputError)
    return JointPath(point.reshape(1, -1), duration)
