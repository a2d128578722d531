// The planar state of one (q, q̇): the in-plane joint motion and the tip's position and
// Jacobian, from Pinocchio's world joint Jacobian (toolkit/kinematics/configuration.py;
// eqs. 4.3, 5.2 of the thesis).
//
// Planar conventions (toolkit/kinematics/planar_jacobians.py): v (2, n) and w (n,) are the
// in-plane linear and normal angular parts of the world joint Jacobian, so the Jacobian of a
// plane point p has columns v_j + w_j (−p₂, p₁) for the joints that move it.
#pragma once

#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/multibody/data.hpp>
#include <pinocchio/multibody/model.hpp>

#include <vector>

namespace fused {

namespace pin = pinocchio;

// The plane: B (3, 2) its in-plane basis, N (3,) its normal.
struct Plane {
  Eigen::Matrix<double, 3, 2> basis;
  Eigen::Vector3d normal;

  // Bᵀ x [m]: a world vector in plane coordinates.
  void to_plane(const Eigen::Vector3d &x, double out[2]) const {
    for (int row = 0; row < 2; row++)
      out[row] = basis(0, row) * x[0] + basis(1, row) * x[1] + basis(2, row) * x[2];
  }
};

struct PlanarState {
  int n = 0;
  std::vector<double> v;  // (2, n) row-major [m/rad]
  std::vector<double> w;  // (n,) [rad/rad]
  std::vector<double> J;  // (2, n) row-major, the tip Jacobian J₁ [m/rad]
  double tip[2] = {0.0, 0.0};  // r₁ [m]

  void resize(int size) {
    n = size;
    v.assign(2 * n, 0.0);
    w.assign(n, 0.0);
    J.assign(2 * n, 0.0);
  }

  // Forward kinematics with q̇, the joint Jacobians and the frame placements (what
  // Configuration.update computes), then v, w, r₁ and J₁.
  void compute(const pin::Model &model, pin::Data &data, const Plane &plane,
               pin::FrameIndex tip_frame, const Eigen::VectorXd &q, const Eigen::VectorXd &qd,
               const Eigen::VectorXd &zeros) {
    pin::forwardKinematics(model, data, q, qd, zeros);
    pin::computeJointJacobians(model, data);
    pin::updateFramePlacements(model, data);
    plane.to_plane(data.oMf[tip_frame].translation(), tip);
    const auto &J6 = data.J;
    const auto &B = plane.basis;
    const auto &N = plane.normal;
    for (int j = 0; j < n; j++) {
      for (int row = 0; row < 2; row++)
        v[row * n + j] = B(0, row) * J6(0, j) + B(1, row) * J6(1, j) + B(2, row) * J6(2, j);
      w[j] = N[0] * J6(3, j) + N[1] * J6(4, j) + N[2] * J6(5, j);
      J[j] = v[j] - tip[1] * w[j];
      J[n + j] = v[n + j] + tip[0] * w[j];
    }
  }
};

}  // namespace fused
