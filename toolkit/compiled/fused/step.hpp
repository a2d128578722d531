// One control step of the task-priority controller, fused: the tip task (5.6 / CLIK) first,
// the potential task (4.18 / 5.9) in its null space, solved in closed form (4.17, 5.10); or,
// for the hierarchical QP at velocity level, the same levels below the constraints' rows
// where no row binds (hqp.hpp).
//
// The step the Python objects make from many calls: TaskPriorityController.solve with a
// TipPositionTask, a PotentialTask and the exact PrioritySolver
// (toolkit/simulation/controller.py). Every branch the closed form does not cover (a state
// outside a potential's domain, a near-singular tip Jacobian, a damped inverse that damps, a
// non-finite number) returns a status instead of a result, and the caller runs the Python
// path, which raises what it raises or takes the other branch.
#pragma once

#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/rnea.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "clearance.hpp"
#include "hqp.hpp"
#include "joint_limits.hpp"
#include "manipulability.hpp"
#include "planar_state.hpp"
#include "priority.hpp"
#include "thesis_obstacle.hpp"
#include "time_law.hpp"

namespace fused {

enum Level { VELOCITY = 0, ACCELERATION = 1 };

// One potential of the potential task, a function of q.
struct Term {
  enum Kind { MANIPULABILITY = 0, JOINT_LIMITS = 1, THESIS = 2, CLEARANCE = 3 };
  int kind = MANIPULABILITY;
  double gain = 1.0;           // k of p = −k w, k_J of P_J, k_o of P_o, or η of P_c
  std::vector<double> q_max;   // θ_max [rad] (JOINT_LIMITS)
  ThesisObstacle thesis;       // the midpoints and active obstacles (THESIS)
  Clearance clearance;         // the scene's obstacle and self pairs, d₀ (CLEARANCE)
};

struct Step {
  const pin::Model *model = nullptr;  // the arm's model (owned by its Python object)
  pin::Data *data = nullptr;          // the state's kinematics (Configuration.data)
  pin::Data dynamics;                 // ABA's and RNEA's own data
  Plane plane;
  pin::FrameIndex tip_frame = 0;
  int level = ACCELERATION;
  int n = 0;
  bool gravity = false;               // the model has gravity (compensated as the reference)
  // The tip task: K (velocity), c₁, c₂ (acceleration) of (5.4).
  double K = 10.0, c1 = 50.0, c2 = 100.0;
  bool has_line = false;              // r_d(t) sampled here; else given by the caller
  StraightLine line;
  // The potential task: ṙ₂ = −k ∂P/∂θ, or τ = −(∂P/∂θ + ∂D/∂θ̇).
  double potential_gain = 1.0;
  std::vector<Term> terms;
  std::vector<double> dissipations;   // k_D of each D (5.14)
  PrioritySettings settings;
  // The hierarchical QP's constraints (hqp.on: the controller is the HQP's).
  HQP hqp;
  // Work.
  PlanarState state;
  PriorityWork work;
  Eigen::VectorXd q, qd, zeros, tau;
  std::vector<double> gradient, term, own, b2;

  void resize(int size) {
    n = size;
    dynamics = pin::Data(*model);
    state.resize(n);
    work.resize(n);
    q.setZero(n);
    qd.setZero(n);
    zeros.setZero(n);
    tau.setZero(n);
    gradient.assign(n, 0.0);
    term.assign(n, 0.0);
    own.assign(n, 0.0);
    b2.assign(n, 0.0);
    hqp.resize(n);
  }

  // Σ ∂P/∂θ of the potentials, in their order [J/rad].
  Status potential_gradient() {
    std::fill(gradient.begin(), gradient.end(), 0.0);
    for (Term &t : terms) {
      if (t.kind == Term::MANIPULABILITY) {
        if (!manipulability_gradient(state, term, own)) return SVD_WEIGHTS;
        for (int j = 0; j < n; j++) gradient[j] += -t.gain * term[j];
        continue;
      }
      std::fill(term.begin(), term.end(), 0.0);
      if (t.kind == Term::JOINT_LIMITS) {
        if (!joint_limit_gradient(q.data(), t.q_max, t.gain, term)) return OUTSIDE_DOMAIN;
      } else if (t.kind == Term::THESIS) {
        if (!t.thesis.add_gradient(*data, plane, state, t.gain, term)) return OUTSIDE_DOMAIN;
      } else {
        const Status status = t.clearance.add_gradient(*model, *data, plane, t.gain, term);
        if (status != SOLVED) return status;
      }
      for (int j = 0; j < n; j++) gradient[j] += term[j];
    }
    return SOLVED;
  }

  // x = θ̇ (velocity) or θ̈ (acceleration) at time t for the state in q, qd; `desired` is
  // (r_d, ṙ_d, r̈_d) or null to sample the line.
  Status evaluate(double t, const double *desired_given, double *x) {
    double desired[6];
    if (desired_given == nullptr)
      line.sample(t, desired);
    else
      std::copy(desired_given, desired_given + 6, desired);
    state.compute(*model, *data, plane, tip_frame, q, qd, zeros);
    double b1[2];
    if (level == VELOCITY) {
      // v = ṙ_d + K (r_d − r) (CLIK).
      for (int r = 0; r < 2; r++) b1[r] = desired[2 + r] + K * (desired[r] - state.tip[r]);
      if (hqp.on) {
        // The levels' least-squares steps (they do not depend on the constraints' rows):
        // the tip level's q̇₁, then with the posture level q̇.
        Status status = SOLVED;
        if (hqp.posture) {
          status = potential_gradient();
          if (status != SOLVED) return status;
          for (int j = 0; j < n; j++) b2[j] = -potential_gain * gradient[j];
        } else {
          std::fill(b2.begin(), b2.end(), 0.0);
        }
        if (!hqp.seen(state.J)) return NOT_CLOSED_FORM;
        status = two_level_exact(state.J, b1, b2, n, settings, work, x);
        if (status != SOLVED) return status;
        const double *x1 = work.x1.data();
        if (!hqp.posture) std::copy(work.x1.begin(), work.x1.end(), x);
        // The rows that could bind either, held at level 0 (a row that binds at q̇ = 0
        // needs the QP), and both steps tested against them.
        status = hqp.rows(*model, *data, plane, q.data(), x1, x);
        if (status != SOLVED) return status;
        status = hqp.feasible(x1);
        if (status != SOLVED || !hqp.posture) return status;
        return hqp.feasible(x);
      }
      const Status status = potential_gradient();
      if (status != SOLVED) return status;
      for (int j = 0; j < n; j++) b2[j] = -potential_gain * gradient[j];
      return two_level_exact(state.J, b1, b2, n, settings, work, x);
    }
    // h₁ = r̈_d − J̇₁θ̇ + c₁(ṙ_d − J₁θ̇) + c₂(r_d − r₁) (5.6).
    const pin::Motion a =
        pin::getFrameClassicalAcceleration(*model, *data, tip_frame, pin::LOCAL_WORLD_ALIGNED);
    double jdq[2];
    plane.to_plane(a.linear(), jdq);
    for (int r = 0; r < 2; r++) {
      double velocity = 0.0;
      for (int j = 0; j < n; j++) velocity += state.J[r * n + j] * qd[j];
      b1[r] = desired[4 + r] - jdq[r] + c1 * (desired[2 + r] - velocity) +
              c2 * (desired[r] - state.tip[r]);
    }
    const Status status = potential_gradient();
    if (status != SOLVED) return status;
    // r̈₂ = M⁻¹(τ − c) with τ = −(∂P/∂θ + Σ ∂D/∂θ̇) (5.9), by ABA.
    for (int j = 0; j < n; j++) {
      double force = gradient[j];
      for (double kd : dissipations) force = force + kd * qd[j];
      tau[j] = -force;
    }
    using Ref = Eigen::Ref<const Eigen::VectorXd>;
    if (gravity) tau += pin::computeGeneralizedGravity(*model, dynamics, Ref(q));
    pin::aba(*model, dynamics, Ref(q), Ref(qd), Ref(tau));
    for (int j = 0; j < n; j++) b2[j] = dynamics.ddq[j];
    return two_level_exact(state.J, b1, b2, n, settings, work, x);
  }
};

}  // namespace fused
