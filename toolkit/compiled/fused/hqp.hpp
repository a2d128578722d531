// The hierarchical QP's constraint level at velocity level, where none of its rows binds
// (toolkit/solver/hqp.py, toolkit/simulation/hqp_controller.py).
//
// The HQP solves level 0 (the constraints: inequality rows G q̇ ≤ h only), then the tip task
// J₁ q̇ = v₁ (CLIK), then, if there is one, the posture task q̇ = ṙ₂ (J₂ = I). Each level
// first takes its least-squares step and keeps it when every inequality row it holds is
// met within its room, tol · max(1, |h|); only where a step breaks a row is a QP solved.
// With a rank-2 tip Jacobian the steps are the closed forms of the priority solve:
//
//   level 0: q̇ = 0, which meets G q̇ ≤ h + room iff h + room ≥ 0; the rows are then held
//            at max(h, 0) + room;
//   level 1: q̇₁ = J₁⁺v₁;
//   level 2: q̇ = q̇₁ + (I − J₁⁺J₁)(ṙ₂ − q̇₁) (4.17);   without it q̇ = q̇₁, the least-norm
//            step in what is left free,
//
// each held to G q̇ ≤ max(h, 0) + room. The rows (toolkit/tasks/clearance_constraint.py,
// toolkit/tasks/joint_bounds.py):
//
//   clearance, per watched pair (d < watch, and d < s_ij for a self pair):
//       −∂d/∂q q̇ ≤ γ (d − d_s)
//   joint bounds: q̇ ≤ min(γ_q (q_max − q), q̇_max),  −q̇ ≤ −max(−γ_q (q − q_min), −q̇_max)
//
// The steps do not depend on the rows, so they are computed first, and a clearance pair is
// asked of coal only where its row could bind them: |ḋ| is at most S, the speed bound of
// the link's points under max(|q̇₁|, |q̇|) (Clearance::speed_bound), so a pair whose
// bounding circles are g apart with γ(g − d_s) > S holds its row whatever its d (and, with
// g > d_s, passes level 0 too); its row is left out of the test, not out of the HQP's
// record, which the Python implementation makes.
//
// Every branch the closed form does not decide is left to the reference: a row that binds
// (the QP), a row within round-off of its limit (where the two computations of q̇ could
// decide it differently), a pair with d ≤ 0 or a coal answer the scene would not accept, a
// tip Jacobian with σ₁ above the HQP's largest entry or not well conditioned.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "clearance.hpp"
#include "priority.hpp"

namespace fused {

struct HQP {
  bool on = false;
  bool posture = false;           // a posture (potential) task below the tip task
  double tolerance = 1e-9;        // HierarchicalQP.tolerance
  double max_entry = 1e150;       // MAX_ENTRY of toolkit/solver/rows.py
  // The clearance constraint (its pairs with d₀ₖ = min(watch, s_ij)).
  bool clearance_on = false;
  Clearance clearance;
  double gamma = 10.0, d_safe = 0.01;
  // The joint bounds.
  bool bounds_on = false;
  std::vector<double> lower, upper, speed;  // q_min, q_max [rad], q̇_max (empty: none)
  double bounds_gamma = 1.0;                // γ_q [1/s]
  // Work: the clearance rows G (m, n), every row's limit (clearance rows, then the bounds'
  // n upper and n lower rows).
  int n = 0;
  std::size_t m = 0;
  std::vector<double> G, held, speeds, origins;

  void resize(int size) {
    n = size;
    held.clear();
  }

  // The rows at q that could bind q̇₁ or q̇ (n each; the same where there is no posture
  // task), and level 0's test; NOT_CLOSED_FORM where a row binds at q̇ = 0.
  Status rows(const pin::Model &model, const pin::Data &data, const Plane &plane,
              const double *q, const double *x1, const double *x) {
    held.clear();
    m = 0;
    if (clearance_on) {
      speeds.resize(static_cast<std::size_t>(n));
      origins.resize(3 * static_cast<std::size_t>(n));
      for (int k = 0; k < n; k++) {
        speeds[k] = std::max(std::fabs(x1[k]), std::fabs(x[k]));
        const auto &o = data.oMi[static_cast<std::size_t>(k) + 1].translation();
        for (int c = 0; c < 3; c++) origins[3 * k + c] = o[c];
      }
      clearance.speeds = speeds.data();
      clearance.origins = origins.data();
      clearance.speed_gamma = gamma;
      clearance.speed_safe = d_safe;
      const Status status = clearance.collect(model, data, plane, 1.0);
      if (status != SOLVED) return status;
      m = clearance.acting.size();
      G.assign(m * static_cast<std::size_t>(n), 0.0);
      for (std::size_t k = 0; k < m; k++) {
        const Acting &a = clearance.acting[k];
        double *row = &G[k * static_cast<std::size_t>(n)];
        Clearance::pair_row(a, data.J, n, row);
        for (int j = 0; j < n; j++) row[j] = -row[j];  // −∂d/∂q
        const Status status = hold(gamma * (a.d - d_safe));
        if (status != SOLVED) return status;
      }
    }
    if (bounds_on) {
      for (int i = 0; i < n; i++) {
        double high = bounds_gamma * (upper[i] - q[i]);
        if (!speed.empty()) high = std::min(high, speed[i]);
        const Status status = hold(high);
        if (status != SOLVED) return status;
      }
      for (int i = 0; i < n; i++) {
        double low = -bounds_gamma * (q[i] - lower[i]);
        if (!speed.empty()) low = std::max(low, -speed[i]);
        const Status status = hold(-low);
        if (status != SOLVED) return status;
      }
    }
    return SOLVED;
  }

  // Whether J₁'s largest singular value is within the HQP's largest entry (σ₁² ≤ a + c).
  bool seen(const std::vector<double> &J) const {
    double a = 0.0, c = 0.0;
    for (int j = 0; j < n; j++) {
      a += J[j] * J[j];
      c += J[n + j] * J[n + j];
    }
    return a + c <= max_entry * max_entry;
  }

  // G x ≤ held on every row; NOT_CLOSED_FORM where a row breaks it or is within round-off.
  Status feasible(const double *x) const {
    for (std::size_t k = 0; k < m; k++) {
      const double *row = &G[k * static_cast<std::size_t>(n)];
      double value = 0.0, size = 0.0;
      for (int j = 0; j < n; j++) {
        value += row[j] * x[j];
        size += std::fabs(row[j] * x[j]);
      }
      if (!decided(value, held[k], size)) return NOT_CLOSED_FORM;
    }
    if (bounds_on) {
      for (int i = 0; i < n; i++) {
        if (!decided(x[i], held[m + i], std::fabs(x[i]))) return NOT_CLOSED_FORM;
        if (!decided(-x[i], held[m + n + i], std::fabs(x[i]))) return NOT_CLOSED_FORM;
      }
    }
    return SOLVED;
  }

 private:
  // Level 0 with h: q̇ = 0 meets the row iff h + room ≥ 0; the row is then held at
  // max(h, 0) + room.
  Status hold(double h) {
    const double room = tolerance * std::max(1.0, std::fabs(h));
    if (!std::isfinite(h) || !decided(0.0, h + room, 0.0)) return NOT_CLOSED_FORM;
    held.push_back(std::max(h, 0.0) + room);
    return SOLVED;
  }

  // value ≤ limit, and not within round-off of it (`size`: the sum of the terms' sizes).
  static bool decided(double value, double limit, double size) {
    const double band = 1e-11 * (1.0 + std::fabs(limit) + size);
    return value <= limit - band;
  }
};

}  // namespace fused
