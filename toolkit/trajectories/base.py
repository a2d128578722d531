"""What a tip task needs from a desired path: r_d(t), ṙ_d(t), r̈_d(t).

Every path of the package (a straight line, a circular arc, a polyline, a spline through
waypoints) is a geometric curve c(s), s ∈ [0, 1], run through by a timing law s(t)
(:mod:`toolkit.trajectories.timing`):

    r_d = c(s),  ṙ_d = c′(s) ṡ,  r̈_d = c″(s) ṡ² + c′(s) s̈.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np


@runtime_checkable
class Path(Protocol):
    """A desired tip path in plane coordinates, over ``duration``.

    Attributes:
        start: r_d(0) [m].
        end: r_d(T) [m].
        duration: T [time unit].
    """

    @property
    def start(self) -> np.ndarray:
        """r_d(0) [m]."""
        ...

    @property
    def end(self) -> np.ndarray:
        """r_d(T) [m]."""
        ...

    @property
    def duration(self) -> float:
        """T [time unit]."""
        ...

    def position(self, t: float) -> np.ndarray:
        """r_d(t) [m]."""
        ...

    def velocity(self, t: float) -> np.ndarray:
        """ṙ_d(t) [m per time unit]."""
        ...

    def acceleration(self, t: float) -> np.ndarray:
        """r̈_d(t) [m per time unit²]."""
        ...


#: r_d, ṙ_d, r̈_d at one time [m, m per time unit, m per time unit²].
Sample = tuple[np.ndarray, np.ndarray, np.ndarray]


class SampledPath:
    """A path whose r_d, ṙ_d and r̈_d come from one :meth:`sample` (one timing law call).

    The paths of the package derive from it; :meth:`position`, :meth:`velocity` and
    :meth:`acceleration` each take their part of the sample.
    """

    def sample(self, t: float) -> Sample:
        """(r_d, ṙ_d, r̈_d) at time t."""
        raise NotImplementedError

    def position(self, t: float) -> np.ndarray:
        """r_d(t) [m]."""
        return self.sample(t)[0]

    def velocity(self, t: float) -> np.ndarray:
        """ṙ_d(t) [m per time unit]."""
        return self.sample(t)[1]

    def acceleration(self, t: float) -> np.ndarray:
        """r̈_d(t) [m per time unit²]."""
        return self.sample(t)[2]


def sample(path: Path, t: float) -> Sample:
    """(r_d, ṙ_d, r̈_d) of any path at time t.

    Its ``sample`` where it has one (one timing law evaluation), its three methods otherwise
    (a path of a user's own that implements only :class:`Path`).
    """
    own = getattr(path, "sample", None)
    if own is not None:
        return own(t)
    return path.position(t), path.velocity(t), path.acceleration(t)
