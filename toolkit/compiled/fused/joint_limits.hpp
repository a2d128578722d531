// The joint-limit barrier's gradient ∂P_J/∂θ_i = 2 k_J θ_i (θ_max,i² − θ_i²)⁻² of eq. (5.13)
// (toolkit/potentials/joint_limits.py), by joint_limit_gradient_into (step_math.h).
#pragma once

#include <vector>

#include "step_math.h"

namespace fused {

// k_J ∂P_J/∂θ into `term` (n, zeroed by the caller: an infinite θ_max,i leaves its 0);
// false (the reference reports the violation) when some |θ_i| ≥ θ_max,i.
inline bool joint_limit_gradient(const double *q, const std::vector<double> &q_max,
                                 double gain, std::vector<double> &term) {
  const ptrdiff_t n = static_cast<ptrdiff_t>(q_max.size());
  return joint_limit_gradient_into(q, q_max.data(), n, gain, term.data()) != 0;
}

}  // namespace fused
