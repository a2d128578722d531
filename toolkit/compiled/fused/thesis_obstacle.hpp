// The thesis's obstacle potential P_o = k_o Σ_i Σ_o (C_o(p_i) − 1)⁻¹ at the link midpoints
// p_i and its gradient (eqs. 5.12, 5.15; toolkit/potentials/thesis_obstacle.py):
//
//   ∂P_o/∂θ = −k_o Σ_i Σ_o (C_o − 1)⁻² ∇C_oᵀ J_{p_i}
//
// with the superquadric C_o = Σ s⁸, s = Rᵀ(p − c)/(L/2, H/2) of a rectangle and
// C_o = (|p − c|²/r²)⁴ of a circle, by rectangle_contour and circle_contour
// (step_math.h). p_i are the positions of the midpoint frames (what the reference reads),
// J_{p_i} has the columns v_j + w_j (−p₂, p₁) of the joints before the frame's joint.
// No FMA (-ffp-contract=off).
#pragma once

#include <pinocchio/multibody/data.hpp>

#include <vector>

#include "step_math.h"
#include "planar_state.hpp"

namespace fused {

// One active obstacle of the potential, in the column order of the reference.
struct Contour {
  bool circle = false;
  double cx = 0.0, cy = 0.0;                        // centre c [m]
  double r00 = 1.0, r01 = 0.0, r10 = 0.0, r11 = 1.0;  // R, plane ← rectangle (rectangle)
  double hx = 1.0, hy = 1.0;                        // 2/L, 2/H [1/m] (rectangle)
  double inverse_r2 = 1.0;                          // 1/r² [1/m²] (circle)

  // C_o(p) and ∇C_o(p) [1/m] at the plane point (x, y), by the functions of step_math.h.
  void evaluate(double px, double py, double *value, double *gx, double *gy) const {
    if (circle)
      circle_contour(px - cx, py - cy, inverse_r2, value, gx, gy);
    else
      rectangle_contour(px - cx, py - cy, r00, r01, r10, r11, hx, hy, value, gx, gy);
  }
};

struct ThesisObstacle {
  std::vector<pin::FrameIndex> frames;  // the midpoint frames, one per link
  std::vector<int> parents;             // the Pinocchio joint each rides on (columns < it move it)
  std::vector<Contour> contours;        // the active obstacles
  // Work: C_o and ∇C_o of every midpoint and obstacle, the midpoints.
  std::vector<double> values, gradients, points;

  void resize() {
    const std::size_t count = frames.size(), obstacles = contours.size();
    values.assign(count * obstacles, 0.0);
    gradients.assign(2 * count * obstacles, 0.0);
    points.assign(2 * count, 0.0);
  }

  // Adds ∂P_o/∂θ [J/rad] to `total` (n); false (outside the domain, the reference raises)
  // when some C_o ≤ 1 (or is not a number).
  bool add_gradient(const pin::Data &data, const Plane &plane, const PlanarState &s,
                    double gain, std::vector<double> &total) {
    const std::size_t count = frames.size(), obstacles = contours.size();
    if (obstacles == 0) return true;
    for (std::size_t i = 0; i < count; i++) {
      plane.to_plane(data.oMf[frames[i]].translation(), &points[2 * i]);
      for (std::size_t k = 0; k < obstacles; k++) {
        const std::size_t at = i * obstacles + k;
        contours[k].evaluate(points[2 * i], points[2 * i + 1], &values[at], &gradients[2 * at],
                             &gradients[2 * at + 1]);
      }
    }
    for (double value : values)
      if (!(value > 1.0)) return false;
    const int n = s.n;
    for (std::size_t i = 0; i < count; i++) {
      double fx = 0.0, fy = 0.0;
      for (std::size_t k = 0; k < obstacles; k++) {
        const std::size_t at = i * obstacles + k;
        const double gap = values[at] - 1.0, weight = gain / (gap * gap);
        fx += weight * gradients[2 * at];
        fy += weight * gradients[2 * at + 1];
      }
      const double px = points[2 * i], py = points[2 * i + 1];
      const int top = parents[i] < n ? parents[i] : n;
      for (int j = 0; j < top; j++)
        total[j] -= fx * (s.v[j] - py * s.w[j]) + fy * (s.v[n + j] + px * s.w[j]);
    }
    return true;
  }
};

}  // namespace fused
