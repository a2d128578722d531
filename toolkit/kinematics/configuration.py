r"""Kinematics and dynamics of one state (q, q̇), computed once and read many times.

Like pink's ``Configuration``: :meth:`Configuration.update` runs forward kinematics (with
q̇ and zero acceleration) and the joint Jacobians once; every other quantity is computed
on first use from that data and cached until the next update.

All positions are in plane coordinates (metres along e1, e2 of
:attr:`PlanarModel.plane`), all angles in radians about the plane normal.
"""

from __future__ import annotations

from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from toolkit.errors import ConfigurationError, InputError
from toolkit.kinematics.spatial import cross, point_jacobian_from_frame
from toolkit.model.planar_model import PlanarModel

if TYPE_CHECKING:
    from toolkit.collision.scene import CollisionScene, LinkObstacleDistances

_WORLD = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def _vector(values: npt.ArrayLike | None, n: int, what: str) -> np.ndarray:
    if values is None:
        return np.zeros(n)
    array = np.array(values, dtype=float).reshape(-1)
    if array.shape != (n,):
        raise ConfigurationError(f"{what} has {array.size} entries, expected {n} (one per joint)")
    if not np.all(np.isfinite(array)):
        raise ConfigurationError(f"{what} has non-finite entries: {array.tolist()}")
    array.setflags(write=False)
    return array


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
        if scene is not None and scene.model is not model:
            raise InputError("the collision scene was built for another model")
        self.model = model
        self.scene = scene
        self.data = model.model.createData()
        self.update(q, qd)

    def update(self, q: npt.ArrayLike, qd: npt.ArrayLike | None = None) -> None:
        """Move to a new state: forward kinematics and joint Jacobians, caches cleared.

        Raises:
            ConfigurationError: Wrong lengths or non-finite values.
        """
        n = self.model.dof
        self.q = _vector(q, n, "q")
        self.qd = _vector(qd, n, "qd")
        cache = self.__dict__
        for key in _CACHED:
            cache.pop(key, None)
        model, data = self.model.model, self.data
        pin.forwardKinematics(model, data, self.q, self.qd, np.zeros(n))
        pin.computeJointJacobians(model, data)
        pin.updateFramePlacements(model, data)

    # --- positions -----------------------------------------------------------------

    def frame_position(self, frame_id: int) -> np.ndarray:
        """Origin of a Pinocchio frame in plane coordinates [m]."""
        return self.model.plane.to_plane(self.data.oMf[frame_id].translation)

    def point_position(self, frame_id: int, point: npt.ArrayLike = (0.0, 0.0, 0.0)) -> np.ndarray:
        """A point given in a frame's coordinates [m], in plane coordinates [m]."""
        pose = self.data.oMf[frame_id]
        return self.model.plane.to_plane(
            pose.rotation @ np.asarray(point, float) + pose.translation
        )

    @cached_property
    def tip_position(self) -> np.ndarray:
        """r₁ = (x_tip, y_tip) of eq. (5.2) [m]."""
        return self.frame_position(self.model.tip_frame_id)

    @cached_property
    def tip_angle(self) -> float:
        """Orientation of the tip about the plane normal, relative to its pose at q = 0 [rad]."""
        e1, e2 = self.model.plane.basis.T
        rotation = self.data.oMf[self.model.tip_frame_id].rotation
        zero = self.model.tip_rotation_at_zero
        direction = rotation @ (zero.T @ e1)
        return float(np.arctan2(e2 @ direction, e1 @ direction))

    @cached_property
    def joint_positions(self) -> np.ndarray:
        """(n + 1, 2) every joint origin and the tip, in plane coordinates [m]."""
        points = [self.frame_position(i) for i in self.model.link_frame_ids]
        return np.array([*points, self.tip_position])

    @cached_property
    def midpoint_positions(self) -> np.ndarray:
        """(n, 2) the thesis's points p_i, midpoints of the links [m]."""
        return np.array([self.frame_position(i) for i in self.model.midpoint_frame_ids])

    # --- Jacobians -----------------------------------------------------------------

    def point_jacobian(
        self,
        frame_id: int,
        point: npt.ArrayLike = (0.0, 0.0, 0.0),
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
        # reshape: Pinocchio's bindings return a 1-D array when nv = 1
        J6 = pin.getFrameJacobian(self.model.model, self.data, frame_id, _WORLD).reshape(6, -1)
        offset = self.data.oMf[frame_id].rotation @ np.asarray(point, dtype=float)
        linear = point_jacobian_from_frame(J6, offset)
        plane = self.model.plane
        rows = plane.to_plane(linear)
        if orientation:
            rows = np.vstack([rows, plane.normal @ J6[3:]])
        return rows

    @cached_property
    def tip_jacobian(self) -> np.ndarray:
        """J₁ of the tip position, (2, n) [m/rad] (eqs. 4.3, 5.2)."""
        return self.point_jacobian(self.model.tip_frame_id)

    @cached_property
    def tip_jacobian_with_orientation(self) -> np.ndarray:
        """Jacobian of (x_tip, y_tip, φ_tip), (3, n)."""
        return self.point_jacobian(self.model.tip_frame_id, orientation=True)

    def point_jdot_qdot(
        self, frame_id: int, point: npt.ArrayLike = (0.0, 0.0, 0.0), orientation: bool = False
    ) -> np.ndarray:
        r"""J̇q̇ of a point fixed in a frame: its acceleration when q̈ = 0 (eq. 5.3).

        .. math:: \dot J \dot q = B^T (a_o + \alpha \times r + \omega \times (\omega \times r))

        Returns:
            (2,) [m/s²], or (3,) with the angular acceleration about the normal [rad/s²].
        """
        model, data = self.model.model, self.data
        acceleration = pin.getFrameClassicalAcceleration(model, data, frame_id, _WORLD)
        alpha = acceleration.angular
        local = np.asarray(point, dtype=float)
        if local.any():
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

    @cached_property
    def tip_jdot_qdot(self) -> np.ndarray:
        """J̇₁q̇ of the tip position [m/s²] (eqs. 5.3, 5.6)."""
        return self.point_jdot_qdot(self.model.tip_frame_id)

    def point_jacobian_derivative(
        self, frame_id: int, point: npt.ArrayLike = (0.0, 0.0, 0.0)
    ) -> np.ndarray:
        r"""∂J/∂q of a point fixed in a frame, planar and analytic: [:, j, k] = ∂J_j/∂q_k.

        With R the in-plane rotation by +90°, s_j = ±1 the sense of revolute axis j about
        the normal, o_j joint j's origin, a_j prismatic axis j (in the plane) and p the
        point, for joints j, k that move the point (columns of other joints are zero):

        .. math::
            \partial J_j/\partial q_k = \begin{cases}
              -s_j s_k (p - o_{\max(j,k)}) & j, k \text{ revolute} \\
              s_{\min} R\, a_{\max} & \text{one revolute (the lower index), one prismatic} \\
              0 & \text{otherwise}
            \end{cases}

        Returns:
            (2, n, n) [m/rad²], symmetric in its last two indices.
        """
        model, data, plane = self.model.model, self.data, self.model.plane
        n = self.model.dof
        body = int(model.frames[frame_id].parentJoint)
        pose = data.oMf[frame_id]
        p = plane.to_plane(pose.rotation @ np.asarray(point, dtype=float) + pose.translation)
        kinds = self.model.chain.joint_types
        origins = np.zeros((n, 2))
        senses = np.zeros(n)
        axes = np.zeros((n, 2))
        for j in range(n):
            joint_pose = data.oMi[j + 1]
            origins[j] = plane.to_plane(joint_pose.translation)
            axis_world = joint_pose.rotation @ self.model.chain.axes[j]
            senses[j] = np.sign(plane.normal @ axis_world)
            axes[j] = plane.to_plane(axis_world)
        dJ = np.zeros((2, n, n))
        for j in range(body):
            for k in range(j, body):
                low, high = j, k
                if kinds[low] == "revolute" and kinds[high] == "revolute":
                    value = -senses[low] * senses[high] * (p - origins[high])
                elif kinds[low] == "revolute":
                    value = senses[low] * np.array([-axes[high][1], axes[high][0]])
                else:
                    continue
                dJ[:, j, k] = value
                dJ[:, k, j] = value
        return dJ

    @cached_property
    def tip_jacobian_derivative(self) -> np.ndarray:
        """∂J₁/∂q of the tip, (2, n, n); see :meth:`point_jacobian_derivative`."""
        return self.point_jacobian_derivative(self.model.tip_frame_id)

    # --- manipulability ------------------------------------------------------------

    @cached_property
    def manipulability(self) -> float:
        """Yoshikawa's measure w = sqrt(det(J₁J₁ᵀ)) of the 2×n tip Jacobian (eq. 5.16) [m²].

        w = σ₁σ₂; for n = 1, J₁J₁ᵀ has rank 1 and w = 0.
        """
        sigma = self._tip_singular_values[1]
        return float(np.prod(sigma)) if sigma.size == 2 else 0.0

    @cached_property
    def _tip_singular_values(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        U, sigma, Vt = np.linalg.svd(self.tip_jacobian, full_matrices=False)
        return U, sigma, Vt

    @cached_property
    def manipulability_gradient(self) -> np.ndarray:
        r"""∂w/∂q [m²/rad], analytic (planar ∂J/∂q and the SVD of J₁).

        .. math:: \frac{\partial w}{\partial q_k}
            = \sum_i \Big(\prod_{l \ne i} \sigma_l\Big)
              u_i^T \frac{\partial J_1}{\partial q_k} v_i

        which equals w tr(J₁⁺ ∂J₁/∂q_k) where J₁ has full rank, and stays bounded at a
        singularity. There w = σ₁σ₂ is not differentiable (σ₂ ≥ 0 has a kink, and for
        n > 2 its singular vector v₂ is any unit vector of a null space of dimension
        n − 1); the formula then gives the derivative along the v₂ numpy returns, a
        bounded direction along which w rises at least at the rate |∂w/∂q|.
        """
        U, sigma, Vt = self._tip_singular_values
        dJ = self.tip_jacobian_derivative
        gradient = np.zeros(self.model.dof)
        if sigma.size < 2:  # n = 1: w = 0 for every q
            return gradient
        for i in range(sigma.size):
            others = float(np.prod(np.delete(sigma, i)))
            gradient += others * np.einsum("a,akb,b->k", U[:, i], dJ.transpose(0, 2, 1), Vt[i])
        return gradient

    # --- distances ----------------------------------------------------------------

    @cached_property
    def distances(self) -> LinkObstacleDistances:
        """Signed distance, witness points, normal and ∂d/∂q of every link–obstacle pair.

        Computed once per state by the :class:`~toolkit.collision.CollisionScene`.

        Raises:
            InputError: When the configuration was made without a scene.
        """
        if self.scene is None:
            raise InputError("this configuration has no collision scene (pass scene=...)")
        return self.scene.compute(self.data, self.q)

    # --- dynamics ------------------------------------------------------------------

    @cached_property
    def mass_matrix(self) -> np.ndarray:
        """M(q) by CRBA (eq. 3.37) [kg m²]."""
        M = pin.crba(self.model.model, self.data, self.q)
        return np.triu(M) + np.triu(M, 1).T

    @cached_property
    def gravity_torques(self) -> np.ndarray:
        """g(q) (eq. 3.47) [N m]; zero unless the model was loaded with gravity."""
        if not np.any(self.model.model.gravity.linear):
            return np.zeros(self.model.dof)
        return np.array(pin.computeGeneralizedGravity(self.model.model, self.data, self.q))

    @cached_property
    def nonlinear_effects(self) -> np.ndarray:
        """c(q, q̇) = C(q, q̇)q̇ by RNEA with zero acceleration, gravity excluded (3.43) [N m]."""
        n = self.model.dof
        tau = pin.rnea(self.model.model, self.data, self.q, self.qd, np.zeros(n))
        return np.array(tau) - self.gravity_torques


_CACHED = {
    name for name, value in vars(Configuration).items() if isinstance(value, cached_property)
}
