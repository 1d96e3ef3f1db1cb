#include "roboplace/core/conditioning.h"

#include <nlopt.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "roboplace/core/kinematics.h"

namespace roboplace {

Jacobian NormalizedJacobian(const Jacobian& J, double characteristic_length) {
  Jacobian J_N = J;
  J_N.topRows<3>() /= characteristic_length;
  return J_N;
}

namespace {

// Extreme eigenvalues of the symmetric 6x6 Gram matrix G = J_N^T J_N, exactly (to rounding):
// Householder reduction to tridiagonal form, then implicit symmetric QR steps with a Wilkinson
// shift (Golub & Van Loan, algorithms 8.3.1 and 8.3.3), eigenvalues only. About 1 us, against
// 1.5 us for Eigen's general solver and 5 us for a JacobiSVD of J_N.
void GramExtremes(const Jacobian& J_N, double* lambda_min, double* lambda_max) {
  constexpr int n = 6;
  Jacobian A = J_N.transpose() * J_N;
  for (int k = 0; k < n - 2; ++k) {
    double tail = 0.0;  // |A(k+2:n, k)|^2
    for (int i = k + 2; i < n; ++i) tail += A(i, k) * A(i, k);
    if (tail == 0.0) continue;  // Column already tridiagonal.
    const double x0 = A(k + 1, k);
    const double norm = std::sqrt(x0 * x0 + tail);
    // Householder vector v (v[k+1] = 1) with (I - beta v v^T) x = |x| e1, cancellation-free.
    const double v0 = x0 <= 0.0 ? x0 - norm : -tail / (x0 + norm);
    const double beta = 2.0 * v0 * v0 / (tail + v0 * v0);
    double v[n] = {};
    v[k + 1] = 1.0;
    for (int i = k + 2; i < n; ++i) v[i] = A(i, k) / v0;
    // A22 <- P A22 P = A22 - v w^T - w v^T with p = beta A22 v, w = p - (beta p.v / 2) v.
    double p[n] = {};
    for (int i = k + 1; i < n; ++i) {
      double s = 0.0;
      for (int j = k + 1; j < n; ++j) s += A(i, j) * v[j];
      p[i] = beta * s;
    }
    double pv = 0.0;
    for (int i = k + 1; i < n; ++i) pv += p[i] * v[i];
    for (int i = k + 1; i < n; ++i) p[i] -= 0.5 * beta * pv * v[i];
    for (int i = k + 1; i < n; ++i) {
      for (int j = k + 1; j <= i; ++j) {
        A(i, j) -= v[i] * p[j] + p[i] * v[j];
        A(j, i) = A(i, j);
      }
    }
    A(k + 1, k) = A(k, k + 1) = norm;
    for (int i = k + 2; i < n; ++i) A(i, k) = A(k, i) = 0.0;
  }
  double d[n], e[n];
  for (int i = 0; i < n; ++i) d[i] = A(i, i);
  for (int i = 0; i + 1 < n; ++i) e[i] = A(i + 1, i);
  e[n - 1] = 0.0;

  constexpr double kEpsilon = std::numeric_limits<double>::epsilon();
  auto negligible = [&](int i) { return std::abs(e[i]) <= kEpsilon * (std::abs(d[i]) + std::abs(d[i + 1])); };
  int end = n - 1;
  for (int iteration = 0; end > 0 && iteration < 30 * n; ++iteration) {
    while (end > 0 && negligible(end - 1)) {
      e[end - 1] = 0.0;
      --end;
    }
    if (end == 0) break;
    int start = end - 1;
    while (start > 0 && !negligible(start - 1)) --start;
    // Wilkinson shift from the trailing 2x2 block.
    const double half_gap = 0.5 * (d[end - 1] - d[end]);
    const double e2 = e[end - 1] * e[end - 1];
    const double root = std::sqrt(half_gap * half_gap + e2);
    const double mu = d[end] - e2 / (half_gap + (half_gap >= 0.0 ? root : -root));
    double x = d[start] - mu;
    double z = e[start];
    for (int k = start; k < end; ++k) {
      // Givens rotation that zeroes z against x (sqrt, not hypot: hypot costs 3x, and the
      // entries of a Gram matrix of a Jacobian are far from overflow).
      const double r = std::sqrt(x * x + z * z);
      const double c = r > 0.0 ? x / r : 1.0;
      const double s = r > 0.0 ? -z / r : 0.0;
      const double dk = d[k], dk1 = d[k + 1], ek = e[k];
      d[k] = c * c * dk - 2.0 * c * s * ek + s * s * dk1;
      d[k + 1] = s * s * dk + 2.0 * c * s * ek + c * c * dk1;
      e[k] = c * s * (dk - dk1) + (c * c - s * s) * ek;
      if (k > start) e[k - 1] = c * e[k - 1] - s * z;
      x = e[k];
      if (k + 1 < end) {
        z = -s * e[k + 1];
        e[k + 1] = c * e[k + 1];
      }
    }
  }
  *lambda_min = std::max(*std::min_element(d, d + n), 0.0);
  *lambda_max = *std::max_element(d, d + n);
}

}  // namespace

double ConditionNumber(const Jacobian& J_N) {
  double lmin, lmax;
  GramExtremes(J_N, &lmin, &lmax);
  if (!(lmax > 0.0)) return std::numeric_limits<double>::infinity();
  // Below this ratio the smallest eigenvalue is rounding noise: the Jacobian is singular.
  if (lmin <= lmax * 1e-15) return std::numeric_limits<double>::infinity();
  return std::sqrt(lmax / lmin);
}

double InverseConditionNumber(const Jacobian& J_N) {
  double lmin, lmax;
  GramExtremes(J_N, &lmin, &lmax);
  if (!(lmax > 0.0) || lmin <= lmax * 1e-15) return 0.0;
  return std::sqrt(lmin / lmax);
}

namespace {

struct LengthSearch {
  const Robot* robot;
  KinematicState state;
};

// Variables: q2..q6 (q1 does not change the condition number) and log(L).
double LengthObjective(unsigned n, const double* x, double* grad, void* data) {
  auto* search = static_cast<LengthSearch*>(data);
  JointVector q;
  q[0] = 0.0;
  for (int k = 1; k < kNumJoints; ++k) q[k] = x[k - 1];
  ForwardKinematics(*search->robot, q, &search->state);
  const double L = std::exp(x[5]);
  const double inverse = InverseConditionNumber(NormalizedJacobian(TcpJacobian(search->state), L));
  // Minimise c = 1/inverse; use 1 - 1/c (bounded, smooth) to keep the simplex well scaled.
  return 1.0 - inverse;
}

}  // namespace

CharacteristicLength ComputeCharacteristicLength(const Robot& robot,
                                                 const CharacteristicLengthOptions& options) {
  LengthSearch search{&robot, {}};
  std::vector<double> lower(6), upper(6);
  for (int k = 1; k < kNumJoints; ++k) {
    lower[k - 1] = robot.joint(k).limits.lower;
    upper[k - 1] = robot.joint(k).limits.upper;
  }
  lower[5] = std::log(0.01);
  upper[5] = std::log(10.0);

  std::mt19937 rng(options.seed);
  CharacteristicLength best;
  double best_value = std::numeric_limits<double>::infinity();
  for (int start = 0; start < options.starts; ++start) {
    std::vector<double> x(6);
    for (int i = 0; i < 6; ++i) {
      std::uniform_real_distribution<double> u(lower[i], upper[i]);
      x[i] = u(rng);
    }
    if (start == 0) x[5] = std::log(0.3);
    nlopt_opt opt = nlopt_create(NLOPT_LN_SBPLX, 6);
    nlopt_set_lower_bounds(opt, lower.data());
    nlopt_set_upper_bounds(opt, upper.data());
    nlopt_set_min_objective(opt, LengthObjective, &search);
    nlopt_set_xtol_abs1(opt, 1e-9);
    nlopt_set_ftol_abs(opt, 1e-13);
    nlopt_set_maxeval(opt, options.max_evaluations);
    double value = 0.0;
    nlopt_optimize(opt, x.data(), &value);
    nlopt_destroy(opt);
    if (value < best_value) {
      best_value = value;
      best.length = std::exp(x[5]);
      best.q.setZero();
      for (int k = 1; k < kNumJoints; ++k) best.q[k] = x[k - 1];
    }
  }
  KinematicState state;
  ForwardKinematics(robot, best.q, &state);
  best.condition_number = ConditionNumber(NormalizedJacobian(TcpJacobian(state), best.length));
  return best;
}

}  // namespace roboplace
