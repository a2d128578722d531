r"""Kinematics and dynamics of one state (q, q̇), computed once and read many times.

Like pink's ``Configuration``: :meth:`Configuration.update` runs forward kinematics (with
q̇ and zero acceleration) and the joint Jacobians once; every other quantity is computed
on first use from that data and cached until the next update.

All positions are in plane coordinates (metres along e1, e2 of
:attr:`PlanarModel.plane`), all angles in radians about the plane normal.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from toolkit.errors import ConfigurationError
from toolkit.model.planar_model import PlanarModel

_WORLD = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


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
    """

    def __init__(self, model: PlanarModel, q: npt.ArrayLike, qd: npt.ArrayLike | None = None):
        self.model = model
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
        for key in [k for k in self.__dict__ if k.startswith("_c_") or k in _CACHED]:
            del self.__dict__[key]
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
        zero = self._tip_rotation_at_zero
        direction = rotation @ (zero.T @ e1)
        return float(np.arctan2(e2 @ direction, e1 @ direction))

    @cached_property
    def _tip_rotation_at_zero(self) -> np.ndarray:
        data = self.model.model.createData()
        pin.framesForwardKinematics(self.model.model, data, np.zeros(self.model.dof))
        return np.array(data.oMf[self.model.tip_frame_id].rotation)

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
        J6 = pin.getFrameJacobian(self.model.model, self.data, frame_id, _WORLD)
        offset = self.data.oMf[frame_id].rotation @ np.asarray(point, dtype=float)
        linear = J6[:3] - _skew(offset) @ J6[3:]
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
        velocity = pin.getFrameVelocity(model, data, frame_id, _WORLD)
        offset = data.oMf[frame_id].rotation @ np.asarray(point, dtype=float)
        omega, alpha = velocity.angular, acceleration.angular
        linear = (
            acceleration.linear + np.cross(alpha, offset) + np.cross(omega, np.cross(omega, offset))
        )
        plane = self.model.plane
        result = plane.to_plane(linear)
        if orientation:
            result = np.append(result, plane.normal @ alpha)
        return result

    @cached_property
    def tip_jdot_qdot(self) -> np.ndarray:
        """J̇₁q̇ of the tip position [m/s²] (eqs. 5.3, 5.6)."""
        return self.point_jdot_qdot(self.model.tip_frame_id)

    # --- manipulability ------------------------------------------------------------

    @cached_property
    def manipulability(self) -> float:
        """Yoshikawa's measure w = sqrt(det(J₁J₁ᵀ)) of the 2×n tip Jacobian (eq. 5.16) [m²]."""
        J = self.tip_jacobian
        return float(np.sqrt(max(np.linalg.det(J @ J.T), 0.0)))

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
