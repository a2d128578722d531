"""Checks on every accepted step: finite, bounded, inside the limits and the barriers.

The monitor reads the controller's :class:`~toolkit.kinematics.Configuration` after the
controller has been evaluated at the accepted state (that evaluation is the first stage of
the next step), so checking a step costs no kinematics of its own.

The signed distances of every link–obstacle and self pair come in one compiled call
(:class:`~toolkit.compiled.fused.FusedDistances`) where the scene has no broad-phase cutoff
and the extension runs: the numbers of the scene's own queries, which run instead
everywhere else (inside :func:`~toolkit.compiled.reference_path`, with a cutoff, at a state
whose answers the scene finds again in closed form).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from toolkit.collision.scene import CollisionScene
from toolkit.compiled.switch import reference_active
from toolkit.kinematics.configuration import Configuration
from toolkit.model.planar_model import PlanarModel
from toolkit.potentials.base import Potential
from toolkit.potentials.clearance import SelfPairDistances, keep_self_distances, self_distances
from toolkit.simulation.fused_plan import FusedDistances, fused_distances
from toolkit.simulation.result import SimulationStatus


def _finite(values: np.ndarray) -> bool:
    """Whether every entry is finite (a finite sum says so, unless the sum overflowed)."""
    return math.isfinite(values.sum()) or bool(np.isfinite(values).all())


@dataclass
class CollisionLog:
    """Collisions seen on accepted steps (true geometry), whether they stop the run or not.

    Attributes:
        first: (time, link, distance) of the first overlap, per obstacle name.
        minimum: The smallest distance seen on any accepted step, per obstacle name [m].
        self_first: (time, link i, link j, distance) of the first overlap of two links
            (self-contact), or ``None``.
        self_minimum: The smallest distance between two non-adjacent links seen on any
            accepted step [m] (+inf for a chain without self pairs).
        self_closest: (time, link i, link j) where that smallest distance was seen.
    """

    first: dict[str, tuple[float, str, float]] = field(default_factory=dict)
    minimum: dict[str, float] = field(default_factory=dict)
    self_first: tuple[float, str, str, float] | None = None
    self_minimum: float = math.inf
    self_closest: tuple[float, str, str] | None = None

    def copy(self) -> CollisionLog:
        """An independent copy (the simulator restores it when it rejects a step)."""
        return CollisionLog(
            dict(self.first),
            dict(self.minimum),
            self.self_first,
            self.self_minimum,
            self.self_closest,
        )

    def self_contact(self) -> dict[str, object]:
        """The self-contact record of a run, as the metrics read it.

        ``min_distance`` [m] (``None`` without self pairs), ``closest`` (time, link i,
        link j), ``first_contact`` (time, link i, link j, distance, or ``None``).
        """
        return {
            "min_distance": self.self_minimum if math.isfinite(self.self_minimum) else None,
            "closest": self.self_closest,
            "first_contact": self.self_first,
        }


class StepMonitor:
    """Decides whether an accepted state is valid.

    Args:
        model: The arm.
        scene: Obstacles (active and inactive), or None.
        potentials: Potentials whose domain the run must stay in.
        lower: Joint lower limits [rad] (−inf for none).
        upper: Joint upper limits [rad] (+inf for none).
        max_joint_speed: |θ̇_i| above this is a blow-up [rad per time unit].
        stop_on_collision: Stop when a link overlaps an *active* obstacle, or another link.

    Two links that are not adjacent are checked against each other on every accepted step
    (:func:`~toolkit.potentials.clearance.self_distances`: the distances a potential or
    constraint that avoids self-contact computed at that state, or computed here), whether
    the run avoids self-contact or not: a run never reports no contact while two links
    cross.
    """

    def __init__(
        self,
        model: PlanarModel,
        scene: CollisionScene | None,
        potentials: Sequence[Potential],
        lower: np.ndarray,
        upper: np.ndarray,
        max_joint_speed: float,
        stop_on_collision: bool,
    ) -> None:
        self.model = model
        self.scene = scene
        self.potentials = tuple(potentials)
        self.lower, self.upper = np.asarray(lower, float), np.asarray(upper, float)
        self.max_joint_speed = float(max_joint_speed)
        self.stop_on_collision = stop_on_collision
        self.collisions = CollisionLog()
        if scene is not None:
            self.collisions.minimum = {name: np.inf for name in scene.obstacle_names}
        #: The compiled query (None: none), made on the first check that may take it.
        self._query: FusedDistances | None = None
        self._query_made = False

    def _compiled(self, state: Configuration) -> None:
        """Keep every pair's d at the state by the compiled query, where it answers.

        The state then gives them to every reader at the state (its
        :attr:`~toolkit.kinematics.Configuration.signed_distances`,
        :func:`~toolkit.potentials.clearance.self_distances`): the potentials' domain
        checks and the collision log below. Where it does not answer, they compute them.
        """
        scene = self.scene
        if scene is None or not (scene.obstacles or len(scene.self_pairs)):
            return
        if scene.cutoff is not None or reference_active():
            return
        if not self._query_made:
            self._query, self._query_made = fused_distances(scene), True
        if self._query is None:
            return
        found = self._query.signed(state.data)
        if found is None:
            return
        obstacle, own = found
        state.keep_signed_distances(
            obstacle.reshape(len(scene.link_names), len(scene.obstacle_names))
        )
        keep_self_distances(state, SelfPairDistances(own))

    def check(self, t: float, state: Configuration, qd: np.ndarray) -> SimulationStatus | None:
        """None when the state at t is valid, else the status that says why not.

        Args:
            t: Time.
            state: The configuration, already updated at the state's q.
            qd: The joint velocities (at velocity level, the controller's output).
        """
        q = state.q
        if not (_finite(q) and _finite(qd)):
            return SimulationStatus("blow_up", "the state is not finite", t)
        fastest = int(np.argmax(np.abs(qd)))
        if abs(qd[fastest]) > self.max_joint_speed:
            name = self.model.joint_names[fastest]
            return SimulationStatus(
                "blow_up",
                f"joint '{name}' speed {qd[fastest]:.4g} exceeds {self.max_joint_speed:.4g}",
                t,
                f"joint '{name}'",
            )
        outside = (q <= self.lower) | (q >= self.upper)
        if outside.any():
            i = int(np.flatnonzero(outside)[0])
            name = self.model.joint_names[i]
            return SimulationStatus(
                "joint_limit",
                f"joint '{name}' at {q[i]:.6g} is outside "
                f"({self.lower[i]:.6g}, {self.upper[i]:.6g})",
                t,
                f"joint '{name}'",
            )
        self._compiled(state)
        for potential in self.potentials:
            found = potential.violations(state)
            if found:
                return SimulationStatus(
                    "barrier_crossed", "; ".join(str(v) for v in found), t, found[0].where
                )
        stop = None
        scene = self.scene
        if scene is not None and scene.obstacles:
            stop = self._check_collisions(t, state.signed_distances)
        if scene is not None and len(scene.self_pairs):
            crossed = self._check_self_contact(t, self_distances(state))
            stop = stop if stop is not None else crossed
        return stop

    def _check_self_contact(self, t: float, distance: np.ndarray) -> SimulationStatus | None:
        """The self pairs' d [m] at t: logged, and a stop where two links overlap."""
        k = int(np.argmin(distance))
        smallest = float(distance[k])
        scene: CollisionScene = self.scene  # type: ignore[assignment]
        log = self.collisions
        if smallest < log.self_minimum:
            i, j = (int(v) for v in scene.self_pairs[k])
            log.self_minimum = smallest
            log.self_closest = (t, scene.link_names[i], scene.link_names[j])
        if smallest >= 0.0:
            return None
        i, j = (int(v) for v in scene.self_pairs[k])
        first, second = scene.link_names[i], scene.link_names[j]
        if log.self_first is None:
            log.self_first = (t, first, second, smallest)
        if not self.stop_on_collision:
            return None
        return SimulationStatus(
            "collision",
            f"link '{first}' overlaps link '{second}' by {-smallest:.4g} m",
            t,
            f"links '{first}' and '{second}'",
        )

    def _check_collisions(self, t: float, distance: np.ndarray) -> SimulationStatus | None:
        """The (links, obstacles) d [m] at t: logged, and a stop at an active obstacle."""
        minima = distance.min(axis=0).tolist() if distance.shape[0] else [0.0] * distance.shape[1]
        scene: CollisionScene = self.scene  # type: ignore[assignment]
        stop = None
        smallest = self.collisions.minimum
        for k, name in enumerate(scene.obstacle_names):
            if minima[k] < smallest[name]:
                smallest[name] = minima[k]
            if minima[k] < 0.0:
                link = scene.link_names[int(np.argmin(distance[:, k]))]
                self.collisions.first.setdefault(name, (t, link, float(minima[k])))
                if self.stop_on_collision and scene.obstacles[k].active and stop is None:
                    stop = SimulationStatus(
                        "collision",
                        f"link '{link}' overlaps obstacle '{name}' by {-minima[k]:.4g} m",
                        t,
                        f"link '{link}' and obstacle '{name}'",
                    )
        return stop
