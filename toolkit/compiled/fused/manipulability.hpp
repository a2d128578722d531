// Yoshikawa's manipulability w = sqrt(det(J₁J₁ᵀ)) of the planar tip Jacobian and its
// gradient ∂w/∂q for a chain of revolute joints (eq. 5.16 of the thesis): the operations of
// planar_manipulability and revolute_contraction (toolkit/kinematics/manipulability.py), as
// revolute_manipulability of step_kernels.c does them. No FMA (-ffp-contract=off).
#pragma once

#include <cmath>
#include <vector>

#include "planar_state.hpp"

namespace fused {

// Dekker's TwoProduct with Veltkamp's split 2²⁷ + 1: *p = fl(a b), *e its rounding error.
inline void two_product(double a, double b, double *p, double *e) {
  const double split = 134217729.0;
  const double product = a * b;
  double t = split * a;
  const double a_hi = t - (t - a), a_lo = a - a_hi;
  t = split * b;
  const double b_hi = t - (t - b), b_lo = b - b_hi;
  *p = product;
  *e = (((a_hi * b_hi - product) + a_hi * b_lo) + a_lo * b_hi) + a_lo * b_lo;
}

// w [m²] from error-free minors m_ij = x_i y_j − x_j y_i, summed over i < j in order.
inline double planar_manipulability(const std::vector<double> &J, int n) {
  double det = 0.0;
  for (int i = 0; i < n; i++)
    for (int j = i + 1; j < n; j++) {
      double p1, e1, p2, e2;
      two_product(J[i], J[n + j], &p1, &e1);
      two_product(J[j], J[n + i], &p2, &e2);
      const double minor = (p1 - p2) + (e1 - e2);
      det += minor * minor;
    }
  return std::sqrt(det);
}

// w for the weights, in O(n) where it is well conditioned: w² = ac − b² of J₁J₁ᵀ =
// [[a, b], [b, c]] loses about ε (a + c)² to cancellation, a relative error of w below
// 10⁻¹² where w² > 10⁻⁴ (a + c)²; below that the error-free minors (O(n²)) give w.
inline double weights_manipulability(const std::vector<double> &J, int n, double a, double b,
                                     double c) {
  const double gram = a * c - b * b, scale = (a + c) * (a + c);
  if (gram > 1e-4 * scale) return std::sqrt(gram);
  return planar_manipulability(J, n);
}

// ∂w/∂q [m²/rad] into `gradient` (n), with `own` (n) as work space. False where the
// reference takes the SVD for the weights W = adj(J₁J₁ᵀ)J₁/w (w ≤ 10⁻⁶ (a + c), or n < 2).
inline bool manipulability_gradient(const PlanarState &s, std::vector<double> &gradient,
                                    std::vector<double> &own) {
  const int n = s.n;
  const std::vector<double> &J = s.J;
  if (n < 2) return false;
  double a = 0.0, b = 0.0, c = 0.0;
  for (int j = 0; j < n; j++) {
    a += J[j] * J[j];
    b += J[j] * J[n + j];
    c += J[n + j] * J[n + j];
  }
  const double value = weights_manipulability(J, n, a, b, c);
  if (!(value > 1e-6 * (a + c))) return false;  // GRAM_THRESHOLD
  double below_x = 0.0, below_y = 0.0, above = 0.0;
  for (int j = 0; j < n; j++) {
    const double sense = s.w[j] > 0.0 ? 1.0 : (s.w[j] < 0.0 ? -1.0 : 0.0);
    const double wx = (c * J[j] - b * J[n + j]) / value;
    const double wy = (-b * J[j] + a * J[n + j]) / value;
    const double ax = sense * wx, ay = sense * wy;
    const double arm_x = s.tip[0] + s.w[j] * s.v[n + j], arm_y = s.tip[1] - s.w[j] * s.v[j];
    own[j] = ax * arm_x + ay * arm_y;
    below_x += ax;
    below_y += ay;
    gradient[j] = below_x * arm_x + below_y * arm_y;
  }
  for (int j = n - 1; j >= 0; j--) {
    const double sense = s.w[j] > 0.0 ? 1.0 : (s.w[j] < 0.0 ? -1.0 : 0.0);
    gradient[j] = -sense * (gradient[j] + above);
    above += own[j];
  }
  return true;
}

}  // namespace fused
