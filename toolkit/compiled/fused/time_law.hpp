// r_d, ṙ_d, r̈_d of a straight line at time t (toolkit/trajectories/straight_line.py and
// timing.py; eqs. 4.21–4.24 of the thesis): r = r₀ + (r_f − r₀) s(t) with the timing law s.
#pragma once

namespace fused {

enum TimingLaw { CUBIC = 0, LINEAR = 1, TRAPEZOIDAL = 2 };

// The fraction α of the duration spent accelerating by "trapezoidal" (TRAPEZOID_RAMP).
struct StraightLine {
  double start[2] = {0.0, 0.0}, end[2] = {0.0, 0.0};
  double duration = 1.0;  // T [time unit]
  int law = CUBIC;
  double ramp = 0.25;

  // s, ds/dt [1/time unit], d²s/dt² [1/time unit²] at time t (timing.timing).
  void timing(double t, double s[3]) const {
    const double T = duration;
    if (t < 0.0 || t > T) {
      s[0] = t < 0.0 ? 0.0 : 1.0;
      s[1] = s[2] = 0.0;
      return;
    }
    const double tau = t / T;
    if (law == LINEAR) {
      s[0] = tau;
      s[1] = 1.0 / T;
      s[2] = 0.0;
      return;
    }
    if (law == CUBIC) {
      s[0] = 3 * (tau * tau) - 2 * (tau * tau * tau);
      s[1] = (6 * tau - 6 * (tau * tau)) / T;
      s[2] = (6 - 12 * tau) / (T * T);
      return;
    }
    const double alpha = ramp, speed = 1.0 / ((1.0 - alpha) * T), a = speed / (alpha * T);
    const double rise = alpha * T;
    if (t < rise) {
      s[0] = 0.5 * a * t * t;
      s[1] = a * t;
      s[2] = a;
    } else if (t <= T - rise) {
      s[0] = speed * (t - 0.5 * rise);
      s[1] = speed;
      s[2] = 0.0;
    } else {
      const double left = T - t;
      s[0] = 1.0 - 0.5 * a * left * left;
      s[1] = a * left;
      s[2] = -a;
    }
  }

  // desired = (r_d, ṙ_d, r̈_d) [m, m per time unit, m per time unit²].
  void sample(double t, double desired[6]) const {
    double s[3];
    timing(t, s);
    for (int k = 0; k < 2; k++) {
      const double span = end[k] - start[k];
      desired[k] = start[k] + span * s[0];
      desired[2 + k] = span * s[1];
      desired[4 + k] = span * s[2];
    }
  }
};

}  // namespace fused
