// The clearance barrier on coal's signed distances (toolkit/potentials/clearance.py,
// toolkit/collision/scene.py): the link–obstacle pairs, and the link–link (self) pairs of a
// scene that avoids self-contact,
//
//   ∂P_c/∂q = Σ_{pairs: d < d₀ₖ} −η (1/d − 1/d₀ₖ)/d² ∂d/∂q
//
// with d₀ₖ = d₀ for an obstacle pair, min(d₀, s_ij) for a self pair (s_ij its distance with
// every joint at zero), and
//
//   obstacle pair:  ∂d/∂q = −nᵀ J_{p₁}(q)                 (p₁ on the link, n towards the obstacle)
//   self pair:      ∂d/∂q = nᵀ (J_{p_j}(q) − J_{p_i}(q))   (p_i coal's witness on link i,
//                                                          p_j = p_i + d n, n from i to j)
//
// J_p from the world joint Jacobian: −(n·v_k + (p × n)·ω_k) for the joints k before the
// link's joint (_point_gradients of scene.py); the self pair's row is the one of p_i
// on link i less the one of p_j on link j (_self_gradients of scene.py). The terms are summed
// in the reference's order: the obstacle pairs link-major, then the self pairs i-major.
//
// Each pair is computed by Pinocchio's computeDistance with the scene's own distance requests
// (make_geometry_data), in geometry data of the step's own (one for the obstacle pairs, one
// for the self pairs). A pair whose bounding circles (a capsule's centre and half-length plus
// radius; an obstacle's centre and farthest vertex) are d₀ₖ or more apart cannot act
// (d ≥ that gap) and is not computed. The pairs that could act are found without a test per
// pair: per link, the obstacles are sorted by their centres' x, and only those whose x lies
// within the link's bound + the largest obstacle bound + d₀ are tested; the links are sorted
// by their centres' x at every call, and only the self pairs whose centres' x are within
// both bounds + d₀ are tested (a sweep along x; |Δx| above that bound puts the circles more
// than d₀ apart). Where the reference would take another branch — an answer that fails the
// scene's checks (not finite, |d| ≥ 10¹², a normal not unit; off the plane for an obstacle
// pair or for two coplanar capsules; two coplanar capsules crossing: d ≤ −(r_i + r_j) + pad;
// the closed form of the scene applies), coal throwing — the step returns NOT_CLOSED_FORM;
// a pair with d ≤ 0 is OUTSIDE_DOMAIN.
#pragma once

#include <pinocchio/algorithm/geometry.hpp>
#include <pinocchio/collision/distance.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "planar_state.hpp"
#include "priority.hpp"

namespace fused {

// One (link, active obstacle) pair of the scene's geometry model.
struct ClearancePair {
  pin::PairIndex pair = 0;    // its collision pair (link-major: link · O + obstacle)
  int joint = 0;              // the link's Pinocchio joint (columns < it move the link)
  double link_bound = 0.0;    // the capsule's half-length plus radius [m]
  double cx = 0.0, cy = 0.0;  // the obstacle's bounding centre in the plane [m]
  double bound = 0.0;         // its bounding radius [m]
};

// One self pair (i, j), i < j − 1, of the scene's self geometry model.
struct SelfPair {
  pin::PairIndex pair = 0;        // its collision pair in the self geometry model
  int first = 0, second = 0;      // the geometry ids of capsules i and j there
  int joint_i = 0, joint_j = 0;   // the links' Pinocchio joints
  double bound_i = 0.0, bound_j = 0.0;  // the capsules' half-length plus radius [m]
  double reach = 0.0;             // d₀ₖ = min(d₀, s_ij) [m]
  bool coplanar = true;           // both capsules in one plane
  double crossing = 0.0;          // r_i + r_j less the scene's padding [m]
};

// A pair that acts, kept until the terms are summed in the reference's order.
struct Acting {
  std::size_t key = 0;            // obstacle pairs: their position; self pairs: P_O + index
  double d = 0.0;                 // the signed distance [m]
  double weight = 0.0;            // −η (1/d − 1/d₀ₖ)/d² [J/m]
  int joint_i = 0, joint_j = 0;   // the joints before which p_i (and p_j) move
  bool self = false;
  double normal[3] = {0.0, 0.0, 0.0};
  double point_i[3] = {0.0, 0.0, 0.0};  // p₁, or p_i
  double point_j[3] = {0.0, 0.0, 0.0};  // p_j = p_i + d n (self pairs)
  bool operator<(const Acting &other) const { return key < other.key; }
};

struct Clearance {
  const pin::GeometryModel *geometry = nullptr;  // the scene's (owned by its Python object)
  pin::GeometryData *geometry_data = nullptr;    // the step's own (make_geometry_data)
  double influence = 0.15;                       // d₀ [m]
  std::vector<ClearancePair> pairs;
  // The self pairs (none: the scene does not avoid self-contact, or has none).
  const pin::GeometryModel *self_geometry = nullptr;
  pin::GeometryData *self_data = nullptr;
  std::vector<SelfPair> self_pairs;
  // Pairs that cannot bind a constraint row γ(d − d_s) ≥ −ḋ (hqp.hpp), skipped where
  // `speeds` is set: |ḋ| is at most the speed bound S of the link's points (of both links, a
  // self pair), so a pair with γ(gap − d_s) > S is never tight.
  const double *speeds = nullptr;   // (n) an upper bound of |q̇_k| per column, or null
  const double *origins = nullptr;  // (n, 3) the origin of the joint of each column [m]
  double speed_gamma = 0.0, speed_safe = 0.0;   // γ [1/s], d_s [m]
  static constexpr double IMPLAUSIBLE = 1e12;    // _IMPLAUSIBLE of scene.py [m]
  static constexpr double IN_PLANE = 1e-3;       // _IN_PLANE of scene.py

  // Made by prepare(): per link (the pairs' links, in order) its range of `pairs`, the
  // positions in it sorted by the obstacle's x, and the largest obstacle bound.
  struct LinkRange {
    std::size_t begin = 0, end = 0;
    double largest = 0.0;
  };
  std::vector<LinkRange> ranges;
  std::vector<std::size_t> by_x;   // positions into `pairs`, sorted by cx within each range
  std::vector<double> sorted_cx;   // cx of by_x
  double obstacle_scale = 0.0;     // the largest |c_x| + |c_y| + bound of an obstacle [m]
  // Self pairs: the self model's capsules (geometry ids), their bounds, the table of pairs.
  std::vector<int> capsules;
  std::vector<double> capsule_bound;
  std::vector<int> capsule_joint;  // the Pinocchio joint that carries each capsule
  std::vector<double> capsule_speed;  // S of each capsule at this call (< 0: not yet)
  std::vector<int> table;          // [a · C + b]: the self pair of capsules a < b, or −1
  double largest_capsule = 0.0;
  // Work.
  std::vector<double> centre;      // (C, 2) the capsules' centres in the plane [m]
  std::vector<int> order;          // the capsules sorted by centre x
  std::vector<Acting> acting;

  // Makes the search structures (after the pairs are set).
  void prepare() {
    ranges.clear();
    for (std::size_t k = 0; k < pairs.size(); k++) {
      const std::size_t link = geometry->collisionPairs[pairs[k].pair].first;
      if (ranges.empty() || geometry->collisionPairs[pairs[ranges.back().begin].pair].first != link)
        ranges.push_back({k, k, 0.0});
      ranges.back().end = k + 1;
      ranges.back().largest = std::max(ranges.back().largest, pairs[k].bound);
      obstacle_scale = std::max(
          obstacle_scale, std::fabs(pairs[k].cx) + std::fabs(pairs[k].cy) + pairs[k].bound);
    }
    by_x.resize(pairs.size());
    sorted_cx.resize(pairs.size());
    for (const LinkRange &r : ranges) {
      for (std::size_t k = r.begin; k < r.end; k++) by_x[k] = k;
      std::sort(by_x.begin() + r.begin, by_x.begin() + r.end,
                [this](std::size_t a, std::size_t b) { return pairs[a].cx < pairs[b].cx; });
      for (std::size_t k = r.begin; k < r.end; k++) sorted_cx[k] = pairs[by_x[k]].cx;
    }
    capsules.clear();
    capsule_bound.clear();
    table.clear();
    if (self_pairs.empty()) return;
    int count = 0;
    for (const SelfPair &p : self_pairs) count = std::max(count, std::max(p.first, p.second) + 1);
    capsule_bound.assign(count, 0.0);
    capsule_joint.assign(count, 0);
    capsule_speed.assign(count, -1.0);
    std::vector<bool> used(count, false);
    for (const SelfPair &p : self_pairs) {
      capsule_bound[p.first] = p.bound_i;
      capsule_bound[p.second] = p.bound_j;
      capsule_joint[p.first] = p.joint_i;
      capsule_joint[p.second] = p.joint_j;
      used[p.first] = used[p.second] = true;
    }
    for (int c = 0; c < count; c++)
      if (used[c]) {
        capsules.push_back(c);
        largest_capsule = std::max(largest_capsule, capsule_bound[c]);
      }
    table.assign(static_cast<std::size_t>(count) * count, -1);
    for (std::size_t k = 0; k < self_pairs.size(); k++) {
      const int a = std::min(self_pairs[k].first, self_pairs[k].second);
      const int b = std::max(self_pairs[k].first, self_pairs[k].second);
      table[static_cast<std::size_t>(a) * count + b] = static_cast<int>(k);
    }
    centre.assign(2 * static_cast<std::size_t>(count), 0.0);
    order = capsules;
  }

  // coal's answer of one pair; NOT_CLOSED_FORM when coal throws.
  static Status distance(const pin::GeometryModel &model, pin::GeometryData &data,
                         pin::PairIndex pair, const coal::DistanceResult *&result) {
    try {
      result = &pin::computeDistance(model, data, pair);
    } catch (const std::exception &) {
      return NOT_CLOSED_FORM;
    }
    return SOLVED;
  }

  // Whether the normal is unit [and in the plane, where asked]: the scene's checks.
  static bool plausible(double d, const coal::Vec3s &normal, const Eigen::Vector3d &N,
                        bool in_plane) {
    const double norm = std::sqrt(normal[0] * normal[0] + normal[1] * normal[1] +
                                  normal[2] * normal[2]);
    if (!(std::isfinite(d) && std::fabs(d) < IMPLAUSIBLE && std::fabs(norm - 1.0) < 1e-6))
      return false;
    return !in_plane ||
           std::fabs(normal[0] * N[0] + normal[1] * N[1] + normal[2] * N[2]) <= IN_PLANE;
  }

  // S = Σ_k |q̇_k| (|c − o_k| + bound) [m/s] over the columns k that move a body of joint
  // `joint` (k < joint): every point within `bound` of c moves at most that fast.
  double speed_bound(const Eigen::Vector3d &c, double bound, int joint) const {
    double total = 0.0;
    for (int k = 0; k < joint; k++) {
      const double *o = origins + 3 * k;
      const double dx = c[0] - o[0], dy = c[1] - o[1], dz = c[2] - o[2];
      total += speeds[k] * (std::sqrt(dx * dx + dy * dy + dz * dz) + bound);
    }
    return total;
  }

  // Whether a pair at least `gap` apart whose points move at most `speed` can bind its row.
  bool may_bind(double gap, double speed) const {
    return !(speed_gamma * (gap - speed_safe) > speed * (1.0 + 1e-9) + 1e-12);
  }

  Status obstacle_pairs(const Plane &plane, double margin) {
    const Eigen::Vector3d &N = plane.normal;
    for (const LinkRange &r : ranges) {
      const ClearancePair &head = pairs[r.begin];
      const pin::CollisionPair &link_pair = geometry->collisionPairs[head.pair];
      double center[2];
      plane.to_plane(geometry_data->oMg[link_pair.first].translation(), center);
      const double window = head.link_bound + r.largest + influence + margin;
      double speed = -1.0;  // S of the link, computed for the first pair that needs it
      const int top = std::min(head.joint, static_cast<int>(n_columns));
      const auto first = sorted_cx.begin() + r.begin, last = sorted_cx.begin() + r.end;
      for (auto it = std::lower_bound(first, last, center[0] - window);
           it != last && *it <= center[0] + window; ++it) {
        const std::size_t k = by_x[static_cast<std::size_t>(it - sorted_cx.begin())];
        const ClearancePair &p = pairs[k];
        const double dx = p.cx - center[0], dy = p.cy - center[1];
        const double gap = std::sqrt(dx * dx + dy * dy) - p.link_bound - p.bound;
        const double pad = 1e-9 * (1.0 + std::fabs(center[0]) + std::fabs(center[1]) +
                                   std::fabs(p.cx) + std::fabs(p.cy) + p.link_bound + p.bound);
        if (gap - pad >= influence) continue;  // d ≥ gap ≥ d₀: the pair does not act
        if (speeds) {
          if (speed < 0.0)
            speed = speed_bound(geometry_data->oMg[link_pair.first].translation(), head.link_bound,
                                top);
          if (!may_bind(gap - pad, speed)) continue;  // its row holds whatever d is
        }
        const coal::DistanceResult *result = nullptr;
        if (distance(*geometry, *geometry_data, p.pair, result) != SOLVED) return NOT_CLOSED_FORM;
        const double d = result->min_distance;
        const coal::Vec3s &normal = result->normal;
        if (!plausible(d, normal, N, true)) return NOT_CLOSED_FORM;
        if (!(d > 0.0)) return OUTSIDE_DOMAIN;
        if (!(d < influence)) continue;
        Acting a;
        a.key = k;
        a.d = d;
        a.weight = -gain_ * (1.0 / d - 1.0 / influence) / (d * d);
        a.joint_i = p.joint;
        const coal::Vec3s &point = result->nearest_points[0];
        for (int c = 0; c < 3; c++) {
          a.normal[c] = normal[c];
          a.point_i[c] = point[c];
        }
        acting.push_back(a);
      }
    }
    return SOLVED;
  }

  // S of a capsule of the self model at this call.
  double self_speed(int c) {
    if (capsule_speed[c] < 0.0)
      capsule_speed[c] = speed_bound(self_data->oMg[c].translation(), capsule_bound[c],
                                     std::min(capsule_joint[c], static_cast<int>(n_columns)));
    return capsule_speed[c];
  }

  Status self_contact(const Plane &plane, double margin) {
    const Eigen::Vector3d &N = plane.normal;
    std::fill(capsule_speed.begin(), capsule_speed.end(), -1.0);
    const std::size_t count = capsule_bound.size();
    for (int c : capsules) plane.to_plane(self_data->oMg[c].translation(), &centre[2 * c]);
    // The order of the last call is nearly sorted: insertion sort.
    for (std::size_t k = 1; k < order.size(); k++) {
      const int c = order[k];
      std::size_t m = k;
      for (; m > 0 && centre[2 * order[m - 1]] > centre[2 * c]; m--) order[m] = order[m - 1];
      order[m] = c;
    }
    for (std::size_t u = 0; u < order.size(); u++) {
      const int a = order[u];
      const double xa = centre[2 * a], ya = centre[2 * a + 1];
      const double window = capsule_bound[a] + largest_capsule + influence + margin;
      for (std::size_t w = u + 1; w < order.size() && centre[2 * order[w]] - xa <= window; w++) {
        const int b = order[w];
        const int index = table[static_cast<std::size_t>(std::min(a, b)) * count + std::max(a, b)];
        if (index < 0) continue;
        const SelfPair &p = self_pairs[static_cast<std::size_t>(index)];
        const double xb = centre[2 * b], yb = centre[2 * b + 1];
        const double dx = xb - xa, dy = yb - ya;
        const double gap = std::sqrt(dx * dx + dy * dy) - p.bound_i - p.bound_j;
        const double pad = 1e-9 * (1.0 + std::fabs(xa) + std::fabs(ya) + std::fabs(xb) +
                                   std::fabs(yb) + p.bound_i + p.bound_j);
        if (gap - pad >= p.reach) continue;  // d ≥ gap ≥ d₀ₖ: the pair does not act
        if (speeds && !may_bind(gap - pad, self_speed(a) + self_speed(b))) continue;
        const coal::DistanceResult *result = nullptr;
        if (distance(*self_geometry, *self_data, p.pair, result) != SOLVED) return NOT_CLOSED_FORM;
        const double d = result->min_distance;
        const coal::Vec3s &normal = result->normal;
        if (!plausible(d, normal, N, p.coplanar)) return NOT_CLOSED_FORM;
        if (p.coplanar && d <= -p.crossing) return NOT_CLOSED_FORM;  // two crossing links
        if (!(d > 0.0)) return OUTSIDE_DOMAIN;
        if (!(d < p.reach)) continue;
        Acting act;
        act.key = pairs.size() + static_cast<std::size_t>(index);
        act.d = d;
        act.weight = -gain_ * (1.0 / d - 1.0 / p.reach) / (d * d);
        act.self = true;
        act.joint_i = p.joint_i;
        act.joint_j = p.joint_j;
        const coal::Vec3s &point = result->nearest_points[0];
        for (int c = 0; c < 3; c++) {
          act.normal[c] = normal[c];
          act.point_i[c] = point[c];
          act.point_j[c] = point[c] + d * normal[c];  // p₂ = p₁ + d n, as the scene forms it
        }
        acting.push_back(act);
      }
    }
    return SOLVED;
  }

  // The pairs within d₀ₖ into `acting`, in the reference's order (obstacle pairs
  // link-major, then the self pairs), with the weights of gain η [J m²].
  Status collect(const pin::Model &model, const pin::Data &data, const Plane &plane,
                 double gain) {
    gain_ = gain;
    n_columns = static_cast<std::size_t>(model.nv);
    acting.clear();
    pin::updateGeometryPlacements(model, data, *geometry, *geometry_data);
    // Far above any bound's rounding (the pads of the per-pair tests are 1e-9 of the scale).
    double scale = obstacle_scale;
    if (!self_pairs.empty()) {
      pin::updateGeometryPlacements(model, data, *self_geometry, *self_data);
      for (int c : capsules) {
        const auto &x = self_data->oMg[c].translation();
        scale = std::max(scale, std::fabs(x[0]) + std::fabs(x[1]) + std::fabs(x[2]));
      }
      scale += largest_capsule;
    }
    for (const LinkRange &r : ranges) {
      const auto &x = geometry_data->oMg[geometry->collisionPairs[pairs[r.begin].pair].first]
                          .translation();
      scale = std::max(scale, std::fabs(x[0]) + std::fabs(x[1]) + std::fabs(x[2]) +
                                  pairs[r.begin].link_bound);
    }
    const double margin = 4e-9 * (1.0 + 2.0 * scale);
    Status status = obstacle_pairs(plane, margin);
    if (status != SOLVED) return status;
    if (!self_pairs.empty()) {
      status = self_contact(plane, margin);
      if (status != SOLVED) return status;
    }
    std::sort(acting.begin(), acting.end());
    return SOLVED;
  }

  // ∂d/∂q [m/rad] of one acting pair into `row` (n): −(n·v_k + (p × n)·ω_k) of the joints k
  // before the link's joint (obstacle pairs), the row of p_i less the row of p_j (self
  // pairs); returns how many leading entries are not zero.
  static int pair_row(const Acting &a, const pin::Data::Matrix6x &J, int n, double *row) {
    // p × n, as numpy's cross.
    const double *nm = a.normal;
    const double *p = a.point_i;
    const double c0 = p[1] * nm[2] - p[2] * nm[1];
    const double c1 = p[2] * nm[0] - p[0] * nm[2];
    const double c2 = p[0] * nm[1] - p[1] * nm[0];
    const int top_i = a.joint_i < n ? a.joint_i : n;
    if (!a.self) {
      for (int j = 0; j < top_i; j++) {
        const double linear = nm[0] * J(0, j) + nm[1] * J(1, j) + nm[2] * J(2, j);
        const double angular = c0 * J(3, j) + c1 * J(4, j) + c2 * J(5, j);
        row[j] = -(linear + angular);
      }
      return top_i;
    }
    const double *q = a.point_j;
    const double e0 = q[1] * nm[2] - q[2] * nm[1];
    const double e1 = q[2] * nm[0] - q[0] * nm[2];
    const double e2 = q[0] * nm[1] - q[1] * nm[0];
    const int top_j = a.joint_j < n ? a.joint_j : n;
    const int top = std::max(top_i, top_j);
    for (int j = 0; j < top; j++) {
      const double linear = nm[0] * J(0, j) + nm[1] * J(1, j) + nm[2] * J(2, j);
      const double lower = j < top_i ? -(linear + (c0 * J(3, j) + c1 * J(4, j) + c2 * J(5, j)))
                                     : 0.0;
      const double upper = j < top_j ? -(linear + (e0 * J(3, j) + e1 * J(4, j) + e2 * J(5, j)))
                                     : 0.0;
      row[j] = lower - upper;
    }
    return top;
  }

  // Adds ∂P_c/∂q [J/rad] (gain η [J m²]) to `total` (n).
  Status add_gradient(const pin::Model &model, const pin::Data &data, const Plane &plane,
                      double gain, std::vector<double> &total) {
    const Status status = collect(model, data, plane, gain);
    if (status != SOLVED) return status;
    const int n = model.nv;
    row_.resize(static_cast<std::size_t>(n));
    for (const Acting &a : acting) {
      const int top = pair_row(a, data.J, n, row_.data());
      for (int j = 0; j < top; j++) total[j] += a.weight * row_[j];
    }
    return SOLVED;
  }

 private:
  double gain_ = 1.0;
  std::size_t n_columns = 0;
  std::vector<double> row_;
};

}  // namespace fused
