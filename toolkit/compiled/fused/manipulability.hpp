// The gradient ∂w/∂q of Yoshikawa's manipulability w = sqrt(det(J₁J₁ᵀ)) of the planar tip
// Jacobian for a chain of revolute joints (eq. 5.16 of the thesis), by the formula of
// step_math.h, with w in O(n) where that is exact enough.
#pragma once

#include <cmath>
#include <vector>

#include "step_math.h"
#include "planar_state.hpp"

namespace fused {

// w for the weights, in O(n) where it is well conditioned: w² = ac − b² of J₁J₁ᵀ =
// [[a, b], [b, c]] loses about ε (a + c)² to cancellation, a relative error of w below
// 10⁻¹² where w² > 10⁻⁴ (a + c)²; below that the error-free minors (O(n²)) give w.
inline double weights_manipulability(const std::vector<double> &J, int n, double a, double b,
                                     double c) {
  const double gram = a * c - b * b, scale = (a + c) * (a + c);
  if (gram > 1e-4 * scale) return std::sqrt(gram);
  return planar_manipulability(J.data(), n);
}

// ∂w/∂q [m²/rad] into `gradient` (n), with `own` (n) as work space: the formula
// revolute_manipulability_gradient of step_math.h on w of weights_manipulability.
// False where the reference takes the SVD for the weights (w ≤ 10⁻⁶ (a + c), or n < 2).
inline bool manipulability_gradient(const PlanarState &s, std::vector<double> &gradient,
                                    std::vector<double> &own) {
  const int n = s.n;
  if (n < 2) return false;
  double a, b, c;
  tip_gram(s.J.data(), n, &a, &b, &c);
  const double value = weights_manipulability(s.J, n, a, b, c);
  return revolute_manipulability_gradient(s.J.data(), s.v.data(), s.w.data(), s.tip, n, a, b, c,
                                          value, gradient.data(), own.data()) != 0;
}

}  // namespace fused
