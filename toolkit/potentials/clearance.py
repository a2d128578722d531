r"""Clearance potential on the true signed distance of whole links (FIRAS-style).

.. math::
    P_c = \sum_{i,o:\ d_{io} < d_0} \tfrac12 \eta \Big(\frac1{d_{io}} - \frac1{d_0}\Big)^2
        + \sum_{i<j-1:\ d_{ij} < d_{0,ij}} \tfrac12 \eta
          \Big(\frac1{d_{ij}} - \frac1{d_{0,ij}}\Big)^2,
    \qquad \frac{\partial P_c}{\partial q} = -\sum \eta \Big(\frac1{d} - \frac1{d_0}\Big)
    \frac{1}{d^2} \frac{\partial d}{\partial q}

d_io is coal's signed distance between link i's capsule and active obstacle o (the whole
link, not its midpoint) and ∂d/∂q comes from the witness point and normal (see
:mod:`toolkit.collision.scene`). d_ij, the second sum, is the distance between the capsules
of two links i and j that are not adjacent (j − i ≥ 2): it is there when the scene avoids
self-contact (``self_contact`` of :class:`~toolkit.collision.scene.CollisionScene`), with ∂d/∂q =
nᵀ(J_{p_j} − J_{p_i}) (both links move). Its influence distance is
d_{0,ij} = min(d₀, s_ij), s_ij the pair's distance with every joint at zero
(:attr:`~toolkit.collision.scene.CollisionScene.self_rest_distances`): on a hyper-redundant
chain d₀ exceeds a link's length, and links i and i + 2 of the straight chain are one link
length apart (less their radii) — a barrier reaching farther would act on every bend of the
chain, not only on links about to meet. The potential and its gradient vanish (with zero
slope) beyond the influence distance and grow without bound as d → 0; d ≤ 0 (touching or
overlapping) is outside the domain and is reported as a violation.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal, Protocol

import numpy as np

from toolkit.errors import InputError
from toolkit.potentials.base import Violation, as_floats, require_domain, require_gain
from toolkit.watched import Watched

if TYPE_CHECKING:
    from toolkit.kinematics.configuration import Configuration

#: The key under which a state keeps its self pairs' distances (:func:`self_distances`).
SELF_DISTANCES = ("clearance", "self_distances")


class _HasSelfDistance(Protocol):
    @property
    def self_distance(self) -> np.ndarray: ...


class SelfPairDistances:
    """The self pairs' distances of a state [m], as :func:`self_distances` keeps them.

    For :func:`keep_self_distances`, where they were computed without the obstacle pairs.
    """

    __slots__ = ("self_distance",)

    def __init__(self, distance: np.ndarray) -> None:
        self.self_distance = distance


def keep_self_distances(state: Configuration, holder: _HasSelfDistance) -> None:
    """Keep ``holder.self_distance`` (read when asked) as the state's self-pair distances.

    What computed them with the obstacle pairs (:meth:`CollisionScene.near
    <toolkit.collision.scene.CollisionScene.near>`, :meth:`compute
    <toolkit.collision.scene.CollisionScene.compute>`) hands them on, so that
    :func:`self_distances` (the monitor) asks coal for nothing more at that state.
    """
    state.cached(SELF_DISTANCES, lambda: holder)


def self_distances(state: Configuration) -> np.ndarray:
    """(P,) the signed distance of every self pair at the state [m], once per state.

    The pairs of :attr:`~toolkit.collision.scene.CollisionScene.self_pairs`, exact below the
    scene's cutoff; computed here unless a potential or constraint already did
    (:func:`keep_self_distances`).

    Raises:
        InputError: When the configuration has no collision scene.
    """
    scene = state.scene
    if scene is None:
        raise InputError("self-contact needs a configuration with a collision scene")
    holder = state.cached(
        SELF_DISTANCES, lambda: SelfPairDistances(scene.self_signed_distances(state.data))
    )
    return holder.self_distance


class ClearancePotential(Watched):
    """FIRAS barrier on the true link–obstacle (and link–link) distances, summed over pairs.

    Args:
        gain: η [J m²].
        influence: d₀, the distance beyond which an obstacle (a link) exerts nothing [m].
    """

    name = "clearance"
    variable: Literal["q", "qd"] = "q"

    _watched = frozenset({"gain", "influence"})

    def __init__(self, gain: float, influence: float = 0.15) -> None:
        distance = as_floats(influence, "the influence distance d0")
        if distance.shape != () or not (np.isfinite(distance) and distance > 0.0):
            raise InputError(f"the influence distance d0 must be positive [m], got {influence!r}")
        self.gain = require_gain(gain, "the clearance gain η")
        self.influence = float(influence)
        self._scene: object = None
        self._mask = np.zeros(0, dtype=bool)

    def _active(self, state: Configuration) -> np.ndarray:
        scene = state.scene
        if scene is None:
            raise InputError("the clearance potential needs a configuration with a collision scene")
        if self._scene is not scene:  # a scene's obstacles never change: one mask per scene
            self._mask = np.array([o.active for o in scene.obstacles], dtype=bool)
            self._scene = scene
        return self._mask

    def violations(self, state: Configuration) -> tuple[Violation, ...]:
        """Active pairs with d <= 0 (touching or overlapping), self pairs included."""
        active = self._active(state)
        scene = state.scene
        # every pair's d tells whether any touches: what the monitor's compiled query kept at
        # the state, or the pairs within d₀ (read for the gradient anyway), which give every
        # pair's d; only then is every pair read in full, for the names
        if not state.knows_signed_distances():
            near = state.near_distances(self.influence)
            if scene is not None and scene.self_contact:
                keep_self_distances(state, near)
        distance = state.signed_distances
        touching = bool(np.any((distance <= 0.0) & active[None, :]))
        if scene is not None and scene.self_contact and len(scene.self_pairs):
            touching = touching or bool(np.any(self_distances(state) <= 0.0))
        if not touching:
            return ()
        distances = state.distances
        touching_pairs = (distances.distance <= 0.0) & active[None, :]
        found = [
            Violation(
                self.name,
                f"link '{distances.link_names[i]}' and obstacle '{distances.obstacle_names[k]}'",
                float(distances.distance[i, k]),
                0.0,
            )
            for i, k in zip(*np.nonzero(touching_pairs), strict=True)
        ]
        mine = distances.self_contact
        if mine is not None and scene is not None:
            names = scene.link_names
            for p in np.flatnonzero(mine.distance <= 0.0):
                i, j = mine.pairs[p]
                found.append(
                    Violation(
                        self.name,
                        f"links '{names[int(i)]}' and '{names[int(j)]}'",
                        float(mine.distance[p]),
                        0.0,
                    )
                )
        return tuple(found)

    def _near(self, state: Configuration) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """d, ∂d/∂q and the influence distance of the pairs that act: obstacles, then self.

        An active obstacle pair acts closer than d₀; a self pair closer than d₀ and than its
        distance with every joint at zero (:attr:`CollisionScene.self_rest_distances
        <toolkit.collision.scene.CollisionScene.self_rest_distances>`), which is then its own
        influence distance. From :meth:`Configuration.near_distances
        <toolkit.kinematics.Configuration.near_distances>`: the witness points and gradients
        of the pairs within d₀ only.
        """
        active = self._active(state)
        scene = state.scene
        n = state.model.dof
        near = state.near_distances(self.influence)
        if scene is not None and scene.self_contact:
            keep_self_distances(state, near)
        keep = active[near.rows % active.size] if active.size else np.zeros(0, dtype=bool)
        d, gradient = near.row_distance[keep], near.gradient[keep]
        influence = np.full(d.size, self.influence)
        if near.self_rows.size:
            reach = np.minimum(self.influence, scene.self_rest_distances[near.self_rows])  # type: ignore[union-attr]
            acting = near.self_row_distance < reach
            d = np.concatenate([d, near.self_row_distance[acting]])
            gradient = np.vstack([gradient.reshape(-1, n), near.self_gradient[acting]])
            influence = np.concatenate([influence, reach[acting]])
        return d, gradient, influence

    def value(self, state: Configuration) -> float:
        """P_c [J]."""
        require_domain(self, state)
        d, _, d0 = self._near(state)
        return 0.5 * self.gain * float(np.sum((1.0 / d - 1.0 / d0) ** 2))

    def gradient(self, state: Configuration) -> np.ndarray:
        """∂P_c/∂q [J/rad]."""
        require_domain(self, state)
        d, dd_dq, d0 = self._near(state)
        weights = -self.gain * (1.0 / d - 1.0 / d0) / d**2
        return weights @ dd_dq if d.size else np.zeros(state.model.dof)
