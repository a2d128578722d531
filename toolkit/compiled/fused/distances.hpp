// Every signed distance the simulation's monitor reads on an accepted step
// (toolkit/simulation/monitor.py), in one call: the d of every link–obstacle pair, active
// obstacles and passive ones (CollisionScene.signed_distances of toolkit/collision/scene.py,
// link-major), and of every self pair (CollisionScene.self_signed_distances, i-major), for a
// scene without a broad-phase cutoff, where the reference computes every pair with coal.
//
// Each pair is Pinocchio's computeDistance with the scene's own distance requests
// (make_geometry_data), in geometry data of this query's own, after updateGeometryPlacements
// from the state's data (its forward kinematics): the same coal call on the same placements
// as the reference's computeDistances. Where the reference would take another branch, the
// query returns a status and the reference runs:
//   - a capsule placement that is not finite (the reference raises ConfigurationError);
//   - coal throwing, or an answer that fails the scene's checks (d not finite or |d| ≥ 10¹²,
//     a normal not unit; an obstacle pair's normal off the plane; for two coplanar capsules
//     a normal off the plane or d ≤ −(r_i + r_j) + pad, two crossing links): the reference
//     finds those again in closed form.
#pragma once

#include <pinocchio/algorithm/geometry.hpp>

#include <cmath>
#include <vector>

#include "clearance.hpp"

namespace fused {

// One self pair as the monitor's query checks it.
struct CheckedSelfPair {
  pin::PairIndex pair = 0;  // its collision pair in the self geometry model
  bool coplanar = true;     // both capsules in one plane
  double crossing = 0.0;    // r_i + r_j less the scene's padding [m]
};

struct SceneDistances {
  const pin::Model *model = nullptr;
  const pin::GeometryModel *geometry = nullptr;  // the scene's (owned by its Python object)
  pin::GeometryData *geometry_data = nullptr;    // the query's own (make_geometry_data)
  std::size_t obstacle_pairs = 0;                // L · O: the first collision pairs, link-major
  std::vector<int> capsules;                     // the capsules' geometry ids
  const pin::GeometryModel *self_geometry = nullptr;
  pin::GeometryData *self_data = nullptr;
  std::vector<int> self_capsules;                // the self model's capsules
  std::vector<CheckedSelfPair> self_pairs;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // the plane's normal

  static bool finite(const pin::SE3 &placement) {
    return placement.translation().allFinite() && placement.rotation().allFinite();
  }

  // d of every obstacle pair into `obstacle` (L · O) and of every self pair into `own` (P).
  Status compute(const pin::Data &data, double *obstacle, double *own) {
    if (obstacle_pairs) {
      pin::updateGeometryPlacements(*model, data, *geometry, *geometry_data);
      for (int c : capsules)
        if (!finite(geometry_data->oMg[c])) return NOT_FINITE;
    }
    if (!self_pairs.empty()) {
      pin::updateGeometryPlacements(*model, data, *self_geometry, *self_data);
      for (int c : self_capsules)
        if (!finite(self_data->oMg[c])) return NOT_FINITE;
    }
    for (std::size_t k = 0; k < obstacle_pairs; k++) {
      const coal::DistanceResult *result = nullptr;
      if (Clearance::distance(*geometry, *geometry_data, k, result) != SOLVED)
        return NOT_CLOSED_FORM;
      const double d = result->min_distance;
      if (!Clearance::plausible(d, result->normal, normal, true)) return NOT_CLOSED_FORM;
      obstacle[k] = d;
    }
    for (std::size_t k = 0; k < self_pairs.size(); k++) {
      const CheckedSelfPair &p = self_pairs[k];
      const coal::DistanceResult *result = nullptr;
      if (Clearance::distance(*self_geometry, *self_data, p.pair, result) != SOLVED)
        return NOT_CLOSED_FORM;
      const double d = result->min_distance;
      if (!Clearance::plausible(d, result->normal, normal, p.coplanar)) return NOT_CLOSED_FORM;
      if (p.coplanar && d <= -p.crossing) return NOT_CLOSED_FORM;
      own[k] = d;
    }
    return SOLVED;
  }
};

}  // namespace fused
