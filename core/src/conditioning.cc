#include "roboplace/core/conditioning.h"

#include <nlopt.h>

#include <Eigen/Eigenvalues>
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

// Extreme eigenvalues of the Gram matrix J^T J; exact (symmetric QR), no SVD.
void GramExtremes(const Jacobian& J_N, double* lambda_min, double* lambda_max) {
  const Jacobian G = J_N.transpose() * J_N;
  Eigen::SelfAdjointEigenSolver<Jacobian> solver;
  solver.compute(G, Eigen::EigenvaluesOnly);
  const auto& lambda = solver.eigenvalues();  // ascending
  *lambda_min = std::max(lambda[0], 0.0);
  *lambda_max = lambda[5];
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
