/*
 * The arithmetic of the fused control step (fused_step.cpp and the headers beside this one),
 * in C99 that C++17 compiles, each function repeating the operations of the Python
 * implementation it stands for:
 *
 * - two_level_closed_form: the exact two-level priority solve of eqs. (4.17), (4.18),
 *   (5.10) in closed form, x = J₁⁺b₁ + (I − J₁⁺J₁)(b₂ − J₁⁺b₁), J₁⁺ = J₁ᵀ(J₁J₁ᵀ)⁻¹, with
 *   the branches of PrioritySolver (toolkit/solver/priority.py);
 * - planar_manipulability and revolute_manipulability_gradient: Yoshikawa's w of the 2×n
 *   tip Jacobian and its O(n) gradient for revolute joints (eq. 5.16;
 *   toolkit/kinematics/manipulability.py);
 * - joint_limit_gradient_into: ∂P_J/∂θ of eq. (5.13) (toolkit/potentials/joint_limits.py);
 * - rectangle_contour and circle_contour: the thesis's superquadric C_o and ∇C_o of eq. (5.15)
 *   (toolkit/potentials/thesis_obstacle.py).
 *
 * Matrices are row-major; no FMA (the step is compiled with -ffp-contract=off).
 */
#ifndef TOOLKIT_STEP_MATH_H
#define TOOLKIT_STEP_MATH_H

#include <math.h>
#include <stddef.h>

/* Statuses of the two-level solve (the step's Status: SOLVED, NOT_CLOSED_FORM, NOT_FINITE,
 * DAMPED). */
#define STEP_SOLVED 0
#define STEP_NOT_CLOSED_FORM 1
#define STEP_NOT_FINITE 2
#define STEP_DAMPED 3

/* x (n) from J₁ (2, n), b₁ (2), b₂ (n), and J₁⁺ into `inverse` (n, 2). With `projector`
 * (n, n) the null-space projector I − J₁⁺J₁ is formed (and zeroed where its largest entry
 * is below 10⁻¹⁰: no null space left, what remains is round-off), and `trace` gets its
 * trace; with projector NULL (n > 2 only: its trace n − 2 ≥ 1 keeps its largest entry
 * above 1/n, so it is never round-off) it is applied in O(n) as v − J₁⁺(J₁v). `x1` (n) is
 * work space; s1, s2 get σ₁ ≥ σ₂ of J₁. A near-singular J₁ (σ₁/σ₂ above `condition` or
 * σ₂ ≤ rcond σ₁), a damped inverse that damps (ε ≥ 0, σ₂ < ε, λ_max > 0) and a non-finite
 * number return another status than STEP_SOLVED: the caller's reference then runs. */
static inline int two_level_closed_form(const double *J, const double *b1, const double *b2,
                                        ptrdiff_t n, double rcond, double epsilon,
                                        double max_damping, double condition, double *x,
                                        double *inverse, double *projector, double *x1,
                                        double *s1, double *s2, double *trace) {
    double total = b1[0] + b1[1];
    for (ptrdiff_t j = 0; j < n; j++) total += J[j] + J[n + j] + b2[j];
    if (!isfinite(total)) return STEP_NOT_FINITE;
    double a = 0.0, b = 0.0, c = 0.0;
    for (ptrdiff_t j = 0; j < n; j++) {
        a += J[j] * J[j];
        b += J[j] * J[n + j];
        c += J[n + j] * J[n + j];
    }
    double half_trace = 0.5 * (a + c), spread = hypot(0.5 * (a - c), b);
    double largest = half_trace + spread;
    if (n < 2 || !(isfinite(largest) && largest > 0.0)) return STEP_NOT_CLOSED_FORM;
    double smallest = (a * c - b * b) / largest;
    if (!(smallest > largest / (condition * condition))) return STEP_NOT_CLOSED_FORM;
    *s1 = sqrt(largest);
    *s2 = sqrt(smallest);
    if (!(*s2 > rcond * *s1)) return STEP_NOT_CLOSED_FORM;
    if (epsilon >= 0.0 && *s2 < epsilon) {
        double ratio = *s2 / epsilon, lam2 = (1.0 - ratio * ratio) * max_damping * max_damping;
        if (lam2 > 0.0) return STEP_DAMPED;
    }
    double det = a * c - b * b, g00 = c / det, g01 = -b / det, g11 = a / det;
    for (ptrdiff_t j = 0; j < n; j++) {
        inverse[2 * j] = J[j] * g00 + J[n + j] * g01;
        inverse[2 * j + 1] = J[j] * g01 + J[n + j] * g11;
    }
    for (ptrdiff_t j = 0; j < n; j++) x1[j] = inverse[2 * j] * b1[0] + inverse[2 * j + 1] * b1[1];
    double finite = 0.0;
    if (projector == NULL) {
        double u0 = 0.0, u1 = 0.0;
        for (ptrdiff_t j = 0; j < n; j++) {
            double v = b2[j] - x1[j];
            u0 += J[j] * v;
            u1 += J[n + j] * v;
        }
        for (ptrdiff_t i = 0; i < n; i++) {
            x[i] = x1[i] + ((b2[i] - x1[i]) - (inverse[2 * i] * u0 + inverse[2 * i + 1] * u1));
            finite += x[i];
        }
        *trace = (double)(n - 2);
        return isfinite(finite) ? STEP_SOLVED : STEP_NOT_FINITE;
    }
    double largest_entry = 0.0;
    *trace = 0.0;
    for (ptrdiff_t i = 0; i < n; i++) {
        for (ptrdiff_t j = 0; j < n; j++) {
            double value =
                (i == j ? 1.0 : 0.0) - (inverse[2 * i] * J[j] + inverse[2 * i + 1] * J[n + j]);
            projector[i * n + j] = value;
            if (fabs(value) > largest_entry) largest_entry = fabs(value);
        }
        *trace += projector[i * n + i];
    }
    if (largest_entry < 1e-10) { /* no null space left: what remains is round-off */
        for (ptrdiff_t k = 0; k < n * n; k++) projector[k] = 0.0;
        *trace = 0.0;
    }
    for (ptrdiff_t i = 0; i < n; i++) {
        double step = 0.0;
        for (ptrdiff_t j = 0; j < n; j++) step += projector[i * n + j] * (b2[j] - x1[j]);
        x[i] = x1[i] + step;
        finite += x[i];
    }
    return isfinite(finite) ? STEP_SOLVED : STEP_NOT_FINITE;
}

/* Veltkamp's splitting constant 2^27 + 1 and Dekker's TwoProduct: *p = fl(a b), *e the
 * rounding error (p + e = a b exactly). The operations of _two_product in
 * toolkit/kinematics/manipulability.py, in the same order. */
static inline void two_product(double a, double b, double *p, double *e) {
    const double split = 134217729.0;
    double product = a * b;
    double t = split * a;
    double a_hi = t - (t - a);
    double a_lo = a - a_hi;
    t = split * b;
    double b_hi = t - (t - b);
    double b_lo = b - b_hi;
    *p = product;
    *e = (((a_hi * b_hi - product) + a_hi * b_lo) + a_lo * b_hi) + a_lo * b_lo;
}

/* w = sqrt(sum_{i<j} m_ij^2) of the (2, n) Jacobian J, each minor m_ij = x_i y_j − x_j y_i
 * from error-free products: planar_manipulability of toolkit/kinematics/manipulability.py
 * bit for bit (the same operations, the pairs summed in the same order (0,1), (0,2), ...,
 * (n-2, n-1)); tests/kinematics hold the two equal with ==. O(n²). */
static inline double planar_manipulability(const double *J, ptrdiff_t n) {
    double det = 0.0;
    for (ptrdiff_t i = 0; i < n; i++) {
        for (ptrdiff_t j = i + 1; j < n; j++) {
            double p1, e1, p2, e2;
            two_product(J[i], J[n + j], &p1, &e1);
            two_product(J[j], J[n + i], &p2, &e2);
            double minor = (p1 - p2) + (e1 - e2);
            det += minor * minor;
        }
    }
    return sqrt(det);
}

/* ∂w/∂q [m²/rad] of a revolute chain into `gradient` (n), from W = adj(J J^T) J / w with
 * J J^T = [[a, b], [b, c]] (a, b, c given), the in-plane joint motion (v (2, n), w_ (n,)),
 * the tip (2) and w = `value`; `own` (n) is work space. 0 (the caller takes the SVD for the
 * weights) where value ≤ 10⁻⁶ (a + c) (GRAM_THRESHOLD) or n < 2, else 1. */
static inline int revolute_manipulability_gradient(const double *J, const double *v,
                                                   const double *w_, const double *tip,
                                                   ptrdiff_t n, double a, double b, double c,
                                                   double value, double *gradient,
                                                   double *own) {
    if (n < 2 || !(value > 1e-6 * (a + c))) return 0;
    double below_x = 0.0, below_y = 0.0, above = 0.0;
    for (ptrdiff_t j = 0; j < n; j++) {
        double sense = w_[j] > 0.0 ? 1.0 : (w_[j] < 0.0 ? -1.0 : 0.0);
        double wx = (c * J[j] - b * J[n + j]) / value;
        double wy = (-b * J[j] + a * J[n + j]) / value;
        double ax = sense * wx, ay = sense * wy;
        double arm_x = tip[0] + w_[j] * v[n + j], arm_y = tip[1] - w_[j] * v[j];
        own[j] = ax * arm_x + ay * arm_y;
        below_x += ax;
        below_y += ay;
        gradient[j] = below_x * arm_x + below_y * arm_y;
    }
    for (ptrdiff_t j = n - 1; j >= 0; j--) {
        double sense = w_[j] > 0.0 ? 1.0 : (w_[j] < 0.0 ? -1.0 : 0.0);
        gradient[j] = -sense * (gradient[j] + above);
        above += own[j];
    }
    return 1;
}

/* The Gram entries a = Σ x_j², b = Σ x_j y_j, c = Σ y_j² of the (2, n) Jacobian J. */
static inline void tip_gram(const double *J, ptrdiff_t n, double *a, double *b, double *c) {
    *a = 0.0;
    *b = 0.0;
    *c = 0.0;
    for (ptrdiff_t j = 0; j < n; j++) {
        *a += J[j] * J[j];
        *b += J[j] * J[n + j];
        *c += J[n + j] * J[n + j];
    }
}

/* 2 k_J θ_i (θ_max,i² − θ_i²)⁻² into `gradient` for each finite θ_max,i (left as it is for
 * an infinite one); 0 (the reference reports the violation) where some |θ_i| ≥ θ_max,i,
 * before anything is written, else 1. */
static inline int joint_limit_gradient_into(const double *q, const double *q_max, ptrdiff_t n,
                                            double gain, double *gradient) {
    for (ptrdiff_t i = 0; i < n; i++)
        if (!(fabs(q[i]) < q_max[i])) return 0;
    for (ptrdiff_t i = 0; i < n; i++) {
        if (isfinite(q_max[i])) {
            double gap = q_max[i] * q_max[i] - q[i] * q[i];
            gradient[i] = 2.0 * gain * q[i] / (gap * gap);
        }
    }
    return 1;
}

/* C_o = s_x⁸ + s_y⁸ with s = Rᵀ(p − c)/(L/2, H/2) of a rectangle, and ∇C_o = R (8 s⁷/(L/2, H/2))
 * [1/m], at the offset (x, y) = p − c; R = [[r00, r01], [r10, r11]] (plane ← rectangle),
 * (hx, hy) = (2/L, 2/H) [1/m]. */
static inline void rectangle_contour(double x, double y, double r00, double r01, double r10,
                                     double r11, double hx, double hy, double *value,
                                     double *gx, double *gy) {
    double sx = (x * r00 + y * r10) * hx, sy = (x * r01 + y * r11) * hy;
    double sx2 = sx * sx, sy2 = sy * sy, sx4 = sx2 * sx2, sy4 = sy2 * sy2;
    *value = sx4 * sx4 + sy4 * sy4;
    double lx = 8.0 * sx4 * sx2 * sx * hx, ly = 8.0 * sy4 * sy2 * sy * hy;
    *gx = r00 * lx + r01 * ly;
    *gy = r10 * lx + r11 * ly;
}

/* C_o = ρ⁸, ρ² = |p − c|²/r², of a circle, and ∇C_o = 8 ρ⁶ (p − c)/r² [1/m], at the offset
 * (x, y) = p − c; inverse_r2 = 1/r² [1/m²]. */
static inline void circle_contour(double x, double y, double inverse_r2, double *value,
                                  double *gx, double *gy) {
    double rho2 = (x * x + y * y) * inverse_r2, rho4 = rho2 * rho2;
    *value = rho4 * rho4;
    double scale = 8.0 * rho4 * rho2 * inverse_r2;
    *gx = scale * x;
    *gy = scale * y;
}

#endif
