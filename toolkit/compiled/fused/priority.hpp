// The two-level exact priority solve of eqs. (4.17), (4.18) and (5.10) in closed form: a
// 2×n first level J₁ x = b₁, then x = b₂ (J₂ = I) in its null space,
//
//   x = J₁⁺b₁ + (I − J₁⁺J₁)(b₂ − J₁⁺b₁),  J₁⁺ = J₁ᵀ(J₁J₁ᵀ)⁻¹,
//
// by two_level_closed_form (step_math.h), with the branches of PrioritySolver
// (toolkit/solver/priority.py): anything that is not this closed form is left to the
// reference (a status other than SOLVED).
#pragma once

#include <vector>

#include "step_math.h"

namespace fused {

enum Status {
  SOLVED = STEP_SOLVED,
  NOT_CLOSED_FORM = STEP_NOT_CLOSED_FORM,  // near-singular J₁ (the SVD applies), or n < 2
  NOT_FINITE = STEP_NOT_FINITE,            // a non-finite row, target or solution
  DAMPED = STEP_DAMPED,                    // the damped pseudoinverse damps at this state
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

// x (n) from J₁ (2, n, row-major), b₁ (2), b₂ (n): two_level_closed_form of
// step_math.h, with the projector applied in O(n) for n > 2.
inline Status two_level_exact(const std::vector<double> &J, const double b1[2],
                              const std::vector<double> &b2, int n, const PrioritySettings &s,
                              PriorityWork &work, double *x) {
  double s1, s2, trace;
  double *projector = n > 2 ? nullptr : work.projector.data();
  return static_cast<Status>(two_level_closed_form(
      J.data(), b1, b2.data(), n, s.rcond, s.epsilon, s.max_damping, s.condition, x,
      work.inverse.data(), projector, work.x1.data(), &s1, &s2, &trace));
}

}  // namespace fused
