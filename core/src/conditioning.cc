#include "roboplace/core/conditioning.h"

#include <nlopt.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "roboplace/core/kinematics.h"
#include "roboplace/core/random.h"

namespace roboplace {

Jacobian NormalizedJacobian(const Jacobian& J, double characteristic_length) {
  Jacobian J_N = J;
  J_N.topRows<3>() /= characteristic_length;
  return J_N;
}

namespace {

// The extreme eigenvalues of the symmetric tridiagonal 6x6 matrix T (diagonal d, off-diagonal
// e), by Laguerre's method on p(s) = det(T - s I), from below the spectrum (s = 0: T is positive
// semi-definite) and from above it (Gershgorin's bound). p has only real roots, so from outside
// them the iteration moves monotonically to the nearest one, cubically once near. The moments
// S1 = sum 1/(lambda_j - s) = -p'/p and S2 = sum 1/(lambda_j - s)^2 come from the LDL^T pivots of
// T - s I and their derivatives in s; the pivots also tell when s has crossed the root through
// rounding (a pivot changes sign), and the search stops at the last s before.
void TridiagonalExtremes(const double* d, const double* e, double* lambda_min, double* lambda_max) {
  constexpr int n = 6;
  double e2[n];
  bool diagonal = true;
  double upper = -std::numeric_limits<double>::infinity();
  for (int k = 0; k < n; ++k) {
    e2[k] = k + 1 < n ? e[k] * e[k] : 0.0;
    diagonal = diagonal && e2[k] == 0.0;
    const double radius = (k > 0 ? std::abs(e[k - 1]) : 0.0) + (k + 1 < n ? std::abs(e[k]) : 0.0);
    upper = std::max(upper, d[k] + radius);
  }
  if (diagonal) {
    *lambda_min = std::max(*std::min_element(d, d + n), 0.0);
    *lambda_max = *std::max_element(d, d + n);
    return;
  }
  // One Laguerre step from s; false when a pivot has the wrong sign (s is past the root).
  auto step = [&](double s, double sign, double* next) {
    double q = d[0] - s, dq = -1.0, ddq = 0.0;
    if (!(sign * q > 0.0)) return false;
    double inverse = 1.0 / q;
    double s1 = -dq * inverse, s2 = (dq * dq - ddq * q) * inverse * inverse;
    for (int k = 1; k < n; ++k) {
      const double t = e2[k - 1] * inverse * inverse;
      const double ddq_k = t * (ddq - 2.0 * dq * dq * inverse);
      const double dq_k = -1.0 + t * dq;
      q = d[k] - s - e2[k - 1] * inverse;
      dq = dq_k, ddq = ddq_k;
      if (!(sign * q > 0.0)) return false;
      inverse = 1.0 / q;
      s1 -= dq * inverse;
      s2 += (dq * dq - ddq * q) * inverse * inverse;
    }
    const double root = std::sqrt(std::max(0.0, (n - 1) * (n * s2 - s1 * s1)));
    *next = s + n / (s1 + std::copysign(root, s1));
    return true;
  };
  // Both extremes at once (independent chains of divisions, which the processor overlaps). A
  // search ends when its step would cross the root or leave s as it is, and also once a step
  // is below 1e-8 of s after one at least 100 times larger: the convergence is then cubic, and
  // the error left about the cube of that step. (Near a multiple root it is only linear, steps
  // shrink slowly, and the search goes on to rounding.)
  double s[2] = {0.0, upper};
  const double sign[2] = {1.0, -1.0};
  double last_step[2] = {std::numeric_limits<double>::infinity(),
                         std::numeric_limits<double>::infinity()};
  bool done[2] = {false, false};
  for (int iteration = 0; iteration < 50 && !(done[0] && done[1]); ++iteration) {
    for (int side = 0; side < 2; ++side) {
      if (done[side]) continue;
      double next;
      if (!step(s[side], sign[side], &next) || !(sign[side] * (next - s[side]) >= 0.0)) {
        done[side] = true;
        continue;
      }
      const double change = std::abs(next - s[side]);
      const double size = std::abs(next);
      done[side] = change <= 2.0 * std::numeric_limits<double>::epsilon() * size ||
                   (change <= 1e-8 * size && change <= 0.01 * last_step[side]);
      last_step[side] = change;
      s[side] = next;
    }
  }
  *lambda_min = std::max(s[0], 0.0);
  *lambda_max = s[1];
}

// Extreme eigenvalues of the symmetric 6x6 Gram matrix G = J_N^T J_N, exactly (to rounding):
// Householder reduction to tridiagonal form (Golub & Van Loan, algorithm 8.3.1), then only the
// two extreme eigenvalues, by Laguerre's method (TridiagonalExtremes): cheaper than symmetric QR
// steps on the tridiagonal (all six eigenvalues), Eigen's general solver or a JacobiSVD of J_N
// (BM_ConditionNumber, docs/benchmarks.md).
void GramExtremes(const Jacobian& J_N, double* lambda_min, double* lambda_max) {
  constexpr int n = 6;
  Jacobian A = J_N.transpose() * J_N;
  // Unrolled (each step's loops then have constant bounds): the same operations in the same
  // order, fewer instructions.
#pragma GCC unroll 4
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

  TridiagonalExtremes(d, e, lambda_min, lambda_max);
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
  const Robot* robot = nullptr;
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
    for (int i = 0; i < 6; ++i) x[i] = UniformReal(rng, lower[i], upper[i]);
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
