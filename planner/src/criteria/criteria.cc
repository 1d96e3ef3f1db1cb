#include "roboplace/planner/criteria.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "roboplace/core/conditioning.h"

namespace roboplace::planner {

double PoseConditionNumber(const KinematicState& state, double characteristic_length) {
  return ConditionNumber(NormalizedJacobian(TcpJacobian(state), characteristic_length));
}

JointVector JointLimitCoefficients(const JointVector& q, const JointVector& mid,
                                   const JointVector& half_range) {
  return ((q - mid).array() / half_range.array()).square().matrix();
}

JointVector JointLimitCoefficients(const Robot& robot, const JointVector& q) {
  const JointVector lower = robot.lower_limits(), upper = robot.upper_limits();
  return JointLimitCoefficients(q, 0.5 * (lower + upper), 0.5 * (upper - lower));
}

double PoseJointLimitAvoidance(const JointVector& k) {
  JointLimitAccumulator accumulator;
  accumulator.Add(k);
  return accumulator.Value();
}

void JointLimitAccumulator::Add(double k) {
  ++count_;
  const double delta = k - mean_;
  mean_ += delta / count_;
  m2_ += delta * (k - mean_);
}

void JointLimitAccumulator::Add(const JointVector& k) {
  for (int i = 0; i < kNumJoints; ++i) Add(k[i]);
}

double JointLimitAccumulator::mean() const { return mean_; }

double JointLimitAccumulator::std_dev() const {
  return count_ == 0 ? 0.0 : std::sqrt(std::max(0.0, m2_ / count_));
}

double SeparationCriterion(const Vector3& p_a, const Vector3& p_b) {
  const double d = (p_a - p_b).norm();
  return d > 0.0 ? 1.0 / d : std::numeric_limits<double>::infinity();
}

double Objective(const Weights& weights, const double* c, const double* phi, int robots, double e) {
  double sum_c = 0.0, sum_phi = 0.0;
  for (int r = 0; r < robots; ++r) {
    sum_c += c[r];
    sum_phi += phi[r];
  }
  return weights.k1 * sum_c + weights.k2 * sum_phi + weights.k3 * e;
}

}  // namespace roboplace::planner
