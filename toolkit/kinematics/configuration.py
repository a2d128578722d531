r"""Kinematics and dynamics of one state (q, q̇), computed once and read many times.

Like pink's ``Configuration``: :meth:`Configuration.update` runs forward kinematics (with
q̇ and zero acceleration) and the joint Jacobians once; every other quantity is computed
on first use from that data and cached until the next update.

All positions are in plane coordinates (metres along e1, e2 of
:attr:`PlanarModel.plane`), all angles in radians about the plane normal.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable
from typing import TYPE_CHECKING, TypeVar

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from toolkit import arrays
from toolkit.errors import InputError
from toolkit.kinematics import state_dynamics
from toolkit.kinematics.manipulability import (
    manipulability_weights,
    revolute_contraction,
    tip_gram,
    tip_manipulability,
)
from toolkit.kinematics.planar_jacobians import (
    joint_senses_origins,
    point_jacobian_derivative,
    points_jacobians,
)
from toolkit.kinematics.spatial import cross, point_jacobian_from_frame
from toolkit.kinematics.state_cache import (
    COMPUTED,
    state_property,
    state_property_names,
    state_vector,
)
from toolkit.model.planar_model import PlanarModel

if TYPE_CHECKING:
    from toolkit.collision.scene import CollisionScene, LinkObstacleDistances, NearPairs

_WORLD = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
#: The frame origin, the default point of :meth:`Configuration.point_jacobian` and co.
_ORIGIN = (0.0, 0.0, 0.0)

_T = TypeVar("_T")


class Configuration:
    """The arm at joint positions q [rad] and velocities q̇ [rad/s].

    Args:
        model: The loaded arm.
        q: Joint positions, one per joint [rad or m].
        qd: Joint velocities [rad/s or m/s]; default zero.
        scene: Obstacles for :attr:`distances` (true link–obstacle distances).
    """

    def __init__(
        self,
        model: PlanarModel,
        q: npt.ArrayLike,
        qd: npt.ArrayLike | None = None,
        scene: CollisionScene | None = None,
    ):
        if scene is not None and getattr(scene, "model", None) is not model:
            raise InputError(
                "the collision scene was built for another model"
                if hasattr(scene, "model")
                else f"scene must be a CollisionScene, got {type(scene).__name__}"
            )
        #: The state properties computed since the last update (what the next one clears).
        self.__dict__[COMPUTED] = []
        self.model = model
        self.scene = scene
        self.data = model.model.createData()
        # The dynamics algorithms get data of their own: ABA and RNEA write joint
        # velocities and accelerations, which the kinematics of update() must keep.
        self._dynamics = model.model.createData()
        #: Per-state results that other objects derive from this state (see :meth:`cached`).
        self._memo: dict[Hashable, object] = {}
        frames = model.model.frames
        #: Pinocchio joint each midpoint frame rides on (columns j < parent move it).
        self.midpoint_joints = np.array(
            [int(frames[i].parentJoint) for i in model.midpoint_frame_ids], dtype=int
        )
        #: [midpoint, 1, j]: whether joint j moves midpoint i (it comes before the point).
        moves = np.arange(model.dof)[None, :] < self.midpoint_joints[:, None]
        self._midpoint_moves = moves[:, None, :]
        #: Whether every joint is revolute (the O(n) manipulability gradient applies).
        self._revolute = np.array(
            [kind == "revolute" for kind in model.chain.joint_types], dtype=bool
        )
        self._all_revolute = bool(self._revolute.all())
        #: Whether the model has gravity (read once: pinocchio converts it on every access).
        self._gravity = bool(np.any(model.model.gravity.linear))
        self._n = model.dof
        self._zeros = np.zeros(self._n)
        self._zeros.setflags(write=False)
        self.update(q, qd)

    def update(self, q: npt.ArrayLike, qd: npt.ArrayLike | None = None) -> None:
        """Move to a new state: forward kinematics and joint Jacobians, caches cleared.

        Raises:
            ConfigurationError: Wrong lengths or non-finite values.
        """
        n = self._n
        self._adopt(state_vector(q, n, "q"), state_vector(qd, n, "qd"))
        model, data = self.model.model, self.data
        pin.forwardKinematics(model, data, self.q, self.qd, self._zeros)
        pin.computeJointJacobians(model, data)
        pin.updateFramePlacements(model, data)

    @property
    def has_gravity(self) -> bool:
        """Whether the model had gravity when the state was made (the dynamics compensate it)."""
        return self._gravity

    def _adopt(self, q: np.ndarray, qd: np.ndarray) -> None:
        """Move to a state whose kinematics are already in :attr:`data`: caches cleared.

        For the fused step (:mod:`toolkit.compiled.fused`), which computes the forward
        kinematics with q̇, the joint Jacobians and the frame placements of :meth:`update`
        on this state's own ``data`` in its call, and hands back q and q̇ as read-only
        float64 copies of n finite entries (what :meth:`update` would have made of them).

        Args:
            q: θ [rad or m], read-only, (n,).
            qd: θ̇ [rad/s or m/s], read-only, (n,).

        :meth:`update` moves with it, then computes the kinematics.
        """
        self.q = q
        self.qd = qd
        cache = self.__dict__
        computed: list[str] = cache[COMPUTED]
        for key in computed:
            cache.pop(key, None)
        computed.clear()
        self._memo.clear()

    def cached(self, key: Hashable, compute: Callable[[], _T]) -> _T:
        """``compute()`` once per state, kept until the next :meth:`update`.

        For what other objects derive from the state: a potential's domain check and its
        gradient share one evaluation this way.

        Args:
            key: Unique to the deriving object and quantity, e.g. ``(id(self), "contours")``.
            compute: Called without arguments on the first request after an update.
        """
        memo = self._memo
        if key in memo:
            return memo[key]  # type: ignore[return-value]
        value = compute()
        memo[key] = value
        return value

    # --- positions -----------------------------------------------------------------

    def frame_position(self, frame_id: int) -> np.ndarray:
        """Origin of a Pinocchio frame in plane coordinates [m]."""
        return self.model.plane.to_plane(self.data.oMf[frame_id].translation)

    def point_position(self, frame_id: int, point: npt.ArrayLike = (0.0, 0.0, 0.0)) -> np.ndarray:
        """A point given in a frame's coordinates [m], in plane coordinates [m]."""
        pose = self.data.oMf[frame_id]
        return self.model.plane.to_plane(pose.rotation @ _local_point(point) + pose.translation)

    @state_property
    def tip_position(self) -> np.ndarray:
        """r₁ = (x_tip, y_tip) of eq. (5.2) [m]."""
        return self.frame_position(self.model.tip_frame_id)

    @state_property
    def tip_angle(self) -> float:
        """Orientation of the tip about the plane normal, relative to its pose at q = 0 [rad]."""
        e1, e2 = self.model.plane.basis.T
        rotation = self.data.oMf[self.model.tip_frame_id].rotation
        zero = self.model.tip_rotation_at_zero
        direction = rotation @ (zero.T @ e1)
        return float(np.arctan2(e2 @ direction, e1 @ direction))

    @state_property
    def joint_positions(self) -> np.ndarray:
        """(n + 1, 2) every joint origin and the tip, in plane coordinates [m]."""
        points = [self.frame_position(i) for i in self.model.link_frame_ids]
        return np.array([*points, self.tip_position])

    @state_property
    def _midpoint_world(self) -> np.ndarray:
        """(n, 3) the midpoints in world coordinates [m]."""
        oMf = self.data.oMf
        return np.array([oMf[i].translation for i in self.model.midpoint_frame_ids]).reshape(-1, 3)

    @state_property
    def midpoint_positions(self) -> np.ndarray:
        """(n, 2) the thesis's points p_i, midpoints of the links [m].

        The positions of the model's midpoint frames, in plane coordinates.
        """
        return self._midpoint_world @ self.model.plane.basis

    # --- Jacobians -----------------------------------------------------------------

    def point_jacobian(
        self,
        frame_id: int,
        point: npt.ArrayLike = _ORIGIN,
        orientation: bool = False,
    ) -> np.ndarray:
        r"""Jacobian of a point fixed in a frame, in plane coordinates.

        .. math:: \dot r = J \dot q, \qquad J = B^T (J_v - [R p]_\times J_\omega)

        Args:
            frame_id: Pinocchio frame the point is fixed in.
            point: The point in the frame's coordinates [m].
            orientation: Add the row n·J_ω of the angular velocity about the normal.

        Returns:
            (2, n) [m/rad], or (3, n) with the orientation row [rad/rad].
        """
        J6 = np.asarray(
            pin.getFrameJacobian(self.model.model, self.data, frame_id, _WORLD)
        ).reshape(6, -1)
        local = None if point is _ORIGIN else _local_point(point)
        if local is not None and local.any():
            linear = point_jacobian_from_frame(J6, self.data.oMf[frame_id].rotation @ local)
        else:
            linear = J6[:3]
        plane = self.model.plane
        rows = plane.to_plane(linear)
        if orientation:
            rows = np.vstack([rows, plane.normal @ J6[3:]])
        return rows

    @state_property
    def _world_jacobian(self) -> np.ndarray:
        """(6, n) the joint Jacobian columns in the world frame (linear rows first).

        Pinocchio's ``data.J``: the spatial velocity, at the world origin, of each joint's
        unit motion.
        """
        return np.array(self.data.J).reshape(6, -1)

    @state_property
    def midpoint_jacobians(self) -> np.ndarray:
        r"""(n, 2, n) the Jacobian of every midpoint p_i, in plane coordinates [m/rad].

        From the world joint Jacobian (v_j, ω_j) of :meth:`update`, for the joints j that
        move the point (those before it on the chain):

        .. math:: J_{p}[:, j] = B^T (v_j + \omega_j \times p)
        """
        return points_jacobians(
            self._world_jacobian, self.model.plane, self._midpoint_world, self._midpoint_moves
        )

    @state_property
    def tip_jacobian(self) -> np.ndarray:
        """J₁ of the tip position, (2, n) [m/rad] (eqs. 4.3, 5.2)."""
        return self.point_jacobian(self.model.tip_frame_id)

    @state_property
    def tip_jacobian_with_orientation(self) -> np.ndarray:
        """Jacobian of (x_tip, y_tip, φ_tip), (3, n)."""
        return self.point_jacobian(self.model.tip_frame_id, orientation=True)

    def point_jdot_qdot(
        self, frame_id: int, point: npt.ArrayLike = _ORIGIN, orientation: bool = False
    ) -> np.ndarray:
        r"""J̇q̇ of a point fixed in a frame: its acceleration when q̈ = 0 (eq. 5.3).

        .. math:: \dot J \dot q = B^T (a_o + \alpha \times r + \omega \times (\omega \times r))

        Returns:
            (2,) [m/s²], or (3,) with the angular acceleration about the normal [rad/s²].
        """
        model, data = self.model.model, self.data
        acceleration = pin.getFrameClassicalAcceleration(model, data, frame_id, _WORLD)
        alpha = acceleration.angular
        local = None if point is _ORIGIN else _local_point(point)
        if local is not None and local.any():
            omega = pin.getFrameVelocity(model, data, frame_id, _WORLD).angular
            offset = data.oMf[frame_id].rotation @ local
            linear = acceleration.linear + cross(alpha, offset) + cross(omega, cross(omega, offset))
        else:
            linear = acceleration.linear
        plane = self.model.plane
        result = plane.to_plane(linear)
        if orientation:
            result = np.append(result, plane.normal @ alpha)
        return result

    @state_property
    def tip_jdot_qdot(self) -> np.ndarray:
        """J̇₁q̇ of the tip position [m/s²] (eqs. 5.3, 5.6)."""
        return self.point_jdot_qdot(self.model.tip_frame_id)

    def point_jacobian_derivative(
        self, frame_id: int, point: npt.ArrayLike = (0.0, 0.0, 0.0)
    ) -> np.ndarray:
        """∂J/∂q of a point fixed in a frame, planar and analytic: [:, j, k] = ∂J_j/∂q_k.

        The formula is :func:`~toolkit.kinematics.planar_jacobians.point_jacobian_derivative`.

        Args:
            frame_id: Pinocchio frame the point is fixed in.
            point: The point in the frame's coordinates [m].

        Returns:
            (2, n, n) [m/rad²], symmetric in its last two indices.
        """
        model, data, plane = self.model.model, self.data, self.model.plane
        body = int(model.frames[frame_id].parentJoint)
        pose = data.oMf[frame_id]
        p = plane.to_plane(pose.rotation @ _local_point(point) + pose.translation)
        return point_jacobian_derivative(
            self._world_jacobian, plane, p, body, self._revolute, self._joint_senses_origins
        )

    @state_property
    def _joint_senses_origins(self) -> tuple[np.ndarray, np.ndarray]:
        """(s, o): each joint's sense s_j = ±1 about the normal, and its origin o_j [m].

        (n,) and (n, 2) in plane coordinates, from its world Jacobian column (v_j, ω_j).
        """
        return joint_senses_origins(self._world_jacobian, self.model.plane)

    @state_property
    def tip_jacobian_derivative(self) -> np.ndarray:
        """∂J₁/∂q of the tip, (2, n, n); see :meth:`point_jacobian_derivative`."""
        return self.point_jacobian_derivative(self.model.tip_frame_id)

    # --- manipulability ------------------------------------------------------------

    @state_property
    def manipulability(self) -> float:
        """Yoshikawa's measure w = sqrt(det(J₁J₁ᵀ)) of the 2×n tip Jacobian (eq. 5.16) [m²].

        w = σ₁σ₂, by :func:`~toolkit.kinematics.manipulability.planar_manipulability`: a
        relative error of a few ε at any σ₂/σ₁, and w = 0 for n = 1 (J₁J₁ᵀ has rank 1).
        """
        return tip_manipulability(self.tip_jacobian)

    @state_property
    def _tip_gram(self) -> tuple[float, float, float, float] | None:
        """(a, b, c, w) of J₁J₁ᵀ = [[a, b], [b, c]] and w, or None (:func:`tip_gram`)."""
        return tip_gram(self.tip_jacobian, self.manipulability)

    @state_property
    def _tip_singular_values(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        U, sigma, Vt = np.linalg.svd(self.tip_jacobian, full_matrices=False)
        return U, sigma, Vt

    @state_property
    def manipulability_gradient(self) -> np.ndarray:
        r"""∂w/∂q [m²/rad], analytic (planar ∂J/∂q and W from J₁J₁ᵀ or the SVD of J₁).

        .. math:: \frac{\partial w}{\partial q_k}
            = \sum_i \Big(\prod_{l \ne i} \sigma_l\Big)
              u_i^T \frac{\partial J_1}{\partial q_k} v_i

        which equals w tr(J₁⁺ ∂J₁/∂q_k) where J₁ has full rank, and stays bounded at a
        singularity. There w = σ₁σ₂ is not differentiable (σ₂ ≥ 0 has a kink, and for
        n > 2 its singular vector v₂ is any unit vector of a null space of dimension
        n − 1); the formula then gives the derivative along the v₂ numpy returns, a
        bounded direction along which w rises at least at the rate |∂w/∂q|.

        Unlike w, the weights W = adj(J₁J₁ᵀ)J₁/w divide by w: they come from the Gram
        matrix where w > 10⁻⁶ (a + c) (σ₂/σ₁ ≳ 10⁻⁶) and from the SVD below
        (:func:`~toolkit.kinematics.manipulability.tip_gram`).
        """
        gram = self._tip_gram
        svd = None if gram is not None else self._tip_singular_values
        weights = manipulability_weights(self.tip_jacobian, gram, svd)
        if weights is None:  # n = 1: w = 0 for every q
            return np.zeros(self.model.dof)
        # ∂w/∂q_k = Σ W ⊙ ∂J/∂q_k
        if self._all_revolute:
            return revolute_contraction(weights, self.tip_position, self._joint_senses_origins)
        return np.einsum("ab,abk->k", weights, self.tip_jacobian_derivative)

    # --- distances (computed by the collision scene's one query) ---------------------

    @state_property
    def distances(self) -> LinkObstacleDistances:
        """Signed distance, witness points, normal and ∂d/∂q of every link–obstacle pair.

        Computed once per state by the :class:`~toolkit.collision.CollisionScene`.

        Raises:
            InputError: When the configuration was made without a scene.
        """
        if self.scene is None:
            raise InputError("this configuration has no collision scene (pass scene=...)")
        return self.scene.compute(self.data, self.q)

    @state_property
    def signed_distances(self) -> np.ndarray:
        """(L, O) the signed distance d of every link–obstacle pair [m] (:attr:`distances`).

        Read from :attr:`distances` when those were computed for this state; otherwise only
        the distances are computed (:meth:`CollisionScene.signed_distances`: the same coal
        queries, no witness points or gradients), for what needs d alone.

        Raises:
            InputError: When the configuration was made without a scene.
        """
        computed = self.__dict__.get("distances")
        if computed is not None:
            return computed.distance
        near = self._memo.get(_NEAR)
        if near is not None:
            return near.distance  # type: ignore[attr-defined]
        kept = self._memo.get(_SIGNED)
        if kept is not None:
            return kept  # type: ignore[return-value]
        if self.scene is None:
            raise InputError("this configuration has no collision scene (pass scene=...)")
        return self.scene.signed_distances(self.data)

    def knows_signed_distances(self) -> bool:
        """Whether :attr:`signed_distances` is known at this state without a query of its own.

        It is after :attr:`distances`, :meth:`near_distances` or
        :meth:`keep_signed_distances` at this state (or a first read of it).
        """
        cache = self.__dict__
        memo = self._memo
        return (
            "distances" in cache
            or "signed_distances" in cache
            or _NEAR in memo
            or (_SIGNED in memo)
        )

    def keep_signed_distances(self, distance: npt.ArrayLike) -> None:
        """Keep (L, O) d [m] computed elsewhere at this state as :attr:`signed_distances`.

        For what computed every pair's d at the state by the scene's own coal calls (the
        monitor's compiled query, :class:`~toolkit.compiled.fused.FusedDistances`), so that a
        reader of :attr:`signed_distances` at this state asks coal for nothing more. Kept
        until the next :meth:`update`; distances computed here before take precedence.

        Raises:
            InputError: No scene, or not (links, obstacles) real numbers.
        """
        if self.scene is None:
            raise InputError("this configuration has no collision scene (pass scene=...)")
        shape = (len(self.scene.link_names), len(self.scene.obstacle_names))
        self._memo[_SIGNED] = arrays.floats(
            distance,
            "the signed distances [m]",
            shape=shape,
            copy=True,
            writeable=False,
            error=InputError,
        )

    def near_distances(self, within: float) -> NearPairs:
        """Every pair's d and ∂d/∂q of the pairs with d < ``within`` (:meth:`CollisionScene.near`).

        Once per state and distance; what a clearance barrier of influence d₀ reads without
        the witness points of every pair. Its distances also serve :attr:`signed_distances`.

        Raises:
            InputError: When the configuration was made without a scene.
        """
        if self.scene is None:
            raise InputError("this configuration has no collision scene (pass scene=...)")
        memo = self._memo
        near = memo.get((_NEAR, within))
        if near is None:
            near = memo[(_NEAR, within)] = memo[_NEAR] = self.scene.near(self.data, within)
        return near  # type: ignore[return-value]

    # --- dynamics (computed by toolkit.kinematics.state_dynamics) --------------------

    @state_property
    def mass_matrix(self) -> np.ndarray:
        """M(q) by CRBA (eq. 3.37) [kg m²]."""
        return state_dynamics.mass_matrix(self.model.model, self._dynamics, self.q)

    @state_property
    def gravity_torques(self) -> np.ndarray:
        """g(q) (eq. 3.47) [N m]; zero unless the model was loaded with gravity."""
        if not self._gravity:
            return np.zeros(self.model.dof)
        return state_dynamics.gravity_torques(self.model.model, self._dynamics, self.q)

    @state_property
    def nonlinear_effects(self) -> np.ndarray:
        """c(q, q̇) = C(q, q̇)q̇ by RNEA with zero acceleration, gravity excluded (3.43) [N m]."""
        tau = state_dynamics.bias_torques(
            self.model.model, self._dynamics, self.q, self.qd, self._zeros
        )
        return tau - self.gravity_torques

    def free_acceleration(self, torque: npt.ArrayLike) -> np.ndarray:
        r"""q̈ = M⁻¹(q)(τ − c(q, q̇)), gravity excluded like :attr:`nonlinear_effects` [rad/s²].

        By the articulated-body algorithm (O(n), no M formed or factorised):
        ABA solves M q̈ + c + g = τ', here with τ' = τ + g.

        Args:
            torque: τ, one entry per joint [N m].
        """
        tau = arrays.vector(torque, "torque", self._n, error=InputError)
        if self._gravity:
            tau = tau + self.gravity_torques
        return state_dynamics.forward_dynamics(
            self.model.model, self._dynamics, self.q, self.qd, tau
        )


def _local_point(point: npt.ArrayLike) -> np.ndarray:
    """A point in a frame's coordinates (3 numbers [m]), by :func:`toolkit.arrays.vector`.

    Raises:
        InputError: Not 3 real numbers.
    """
    return arrays.vector(point, "point", 3, error=InputError)


#: The memo key of the last :meth:`Configuration.near_distances` (and, with the distance, of
#: each one).
_NEAR = ("configuration", "near_distances")
#: The memo key of distances kept by :meth:`Configuration.keep_signed_distances`.
_SIGNED = ("configuration", "signed_distances")

#: Every per-state quantity (what :meth:`Configuration.update` may have to clear).
CACHED = state_property_names(Configuration)
