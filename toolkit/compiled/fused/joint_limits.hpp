// The joint-limit barrier P_J = k_J Σ 1/(θ_max,i² − θ_i²) of eq. (5.13) and its gradient
// ∂P_J/∂θ_i = 2 k_J θ_i (θ_max,i² − θ_i²)⁻² (toolkit/potentials/joint_limits.py).
#pragma once

#include <cmath>
#include <vector>

namespace fused {

// Adds k ∂P_J/∂θ to `total`; false (the reference reports the violation) when some
// |θ_i| ≥ θ_max,i. An infinite θ_max,i adds nothing.
inline bool add_joint_limit_gradient(const double *q, const std::vector<double> &q_max,
                                     double gain, std::vector<double> &total) {
  const int n = static_cast<int>(q_max.size());
  for (int i = 0; i < n; i++)
    if (!(std::fabs(q[i]) < q_max[i])) return false;
  for (int i = 0; i < n; i++) {
    if (!std::isfinite(q_max[i])) continue;
    const double gap = q_max[i] * q_max[i] - q[i] * q[i];
    total[i] += 2.0 * gain * q[i] / (gap * gap);
  }
  return true;
}

}  // namespace fused
