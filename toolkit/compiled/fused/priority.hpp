// The two-level exact priority solve of eqs. (4.17), (4.18) and (5.10) in closed form: a
// 2×n first level J₁ x = b₁, then x = b₂ (J₂ = I) in its null space,
//
//   x = J₁⁺b₁ + (I − J₁⁺J₁)(b₂ − J₁⁺b₁),  J₁⁺ = J₁ᵀ(J₁J₁ᵀ)⁻¹,
//
// with the branches of two_level_exact (step_kernels.c) and PrioritySolver
// (toolkit/solver/priority.py): anything that is not this closed form is left to the
// reference (a status other than SOLVED).
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

namespace fused {

enum Status {
  SOLVED = 0,
  NOT_CLOSED_FORM = 1,  // near-singular J₁ (the SVD pseudoinverse applies), or n < 2
  NOT_FINITE = 2,       // a non-finite row, target or solution
  DAMPED = 3,           // the damped pseudoinverse damps at this state
  OUTSIDE_DOMAIN = 4,   // a potential is outside its domain (the reference raises)
  SVD_WEIGHTS = 5,      // the manipulability gradient needs the SVD (w ≈ 0)
  NOT_TAKEN = 6,        // an argument the boundary does not read (the reference converts it)
};

struct PrioritySettings {
  double rcond = 1e-10;        // the pseudoinverse's relative cut-off
  double epsilon = -1.0;       // the damped inverse's σ threshold (< 0: not damped)
  double max_damping = 0.0;    // its largest λ
  double condition = 100.0;    // CLOSED_FORM_CONDITION of toolkit/solver/pseudoinverse.py
};

struct PriorityWork {
  std::vector<double> inverse, projector, x1;
  void resize(int n) {
    inverse.assign(2 * n, 0.0);
    projector.assign(n <= 2 ? n * n : 0, 0.0);  // formed for n = 2 only
    x1.assign(n, 0.0);
  }
};

// x (n) from J₁ (2, n, row-major), b₁ (2), b₂ (n).
inline Status two_level_exact(const std::vector<double> &J, const double b1[2],
                              const std::vector<double> &b2, int n, const PrioritySettings &s,
                              PriorityWork &work, double *x) {
  double total = b1[0] + b1[1];
  for (int j = 0; j < n; j++) total += J[j] + J[n + j] + b2[j];
  if (!std::isfinite(total)) return NOT_FINITE;
  double a = 0.0, b = 0.0, c = 0.0;
  for (int j = 0; j < n; j++) {
    a += J[j] * J[j];
    b += J[j] * J[n + j];
    c += J[n + j] * J[n + j];
  }
  const double half_trace = 0.5 * (a + c), spread = std::hypot(0.5 * (a - c), b);
  const double largest = half_trace + spread;
  if (n < 2 || !(std::isfinite(largest) && largest > 0.0)) return NOT_CLOSED_FORM;
  const double smallest = (a * c - b * b) / largest;
  if (!(smallest > largest / (s.condition * s.condition))) return NOT_CLOSED_FORM;
  const double s1 = std::sqrt(largest), s2 = std::sqrt(smallest);
  if (!(s2 > s.rcond * s1)) return NOT_CLOSED_FORM;
  if (s.epsilon >= 0.0 && s2 < s.epsilon) {
    const double ratio = s2 / s.epsilon;
    if ((1.0 - ratio * ratio) * s.max_damping * s.max_damping > 0.0) return DAMPED;
  }
  const double det = a * c - b * b, g00 = c / det, g01 = -b / det, g11 = a / det;
  std::vector<double> &inverse = work.inverse, &projector = work.projector, &x1 = work.x1;
  for (int j = 0; j < n; j++) {
    inverse[2 * j] = J[j] * g00 + J[n + j] * g01;
    inverse[2 * j + 1] = J[j] * g01 + J[n + j] * g11;
  }
  for (int j = 0; j < n; j++) x1[j] = inverse[2 * j] * b1[0] + inverse[2 * j + 1] * b1[1];
  if (n > 2) {
    // (I − J₁⁺J₁) v = v − J₁⁺(J₁ v) with v = b₂ − x₁: O(n), no projector formed. (For
    // n > 2 the projector has trace n − 2 ≥ 1, so its largest entry is at least 1/n and
    // the reference never takes it for round-off.)
    double u0 = 0.0, u1 = 0.0;
    for (int j = 0; j < n; j++) {
      const double v = b2[j] - x1[j];
      u0 += J[j] * v;
      u1 += J[n + j] * v;
    }
    double finite = 0.0;
    for (int i = 0; i < n; i++) {
      x[i] = x1[i] + ((b2[i] - x1[i]) - (inverse[2 * i] * u0 + inverse[2 * i + 1] * u1));
      finite += x[i];
    }
    return std::isfinite(finite) ? SOLVED : NOT_FINITE;
  }
  double largest_entry = 0.0;
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++) {
      const double value =
          (i == j ? 1.0 : 0.0) - (inverse[2 * i] * J[j] + inverse[2 * i + 1] * J[n + j]);
      projector[i * n + j] = value;
      largest_entry = std::max(largest_entry, std::fabs(value));
    }
  // No null space left: what remains is round-off.
  if (largest_entry < 1e-10) std::fill(projector.begin(), projector.end(), 0.0);
  double finite = 0.0;
  for (int i = 0; i < n; i++) {
    double step = 0.0;
    for (int j = 0; j < n; j++) step += projector[i * n + j] * (b2[j] - x1[j]);
    x[i] = x1[i] + step;
    finite += x[i];
  }
  return std::isfinite(finite) ? SOLVED : NOT_FINITE;
}

}  // namespace fused
