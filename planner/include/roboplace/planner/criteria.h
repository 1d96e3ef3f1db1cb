// The paper's criteria (section 2, eqs. 1-9) as pure functions.
//
// Per pose: the condition number of the normalized TCP Jacobian (eqs. 1-2) and the joint-limit
// coefficients k_i = (dq_i / dq_i,max)^2 (eq. 4). Aggregates: the joint-limit avoidance
// phi = mean(k) + std(k) over all m x n coefficients of one robot, with the population standard
// deviation (eq. 3); the separation e = 1 / |p_J5,a - p_J5,b| (eq. 5); and the objective
// Q = k1 sum(c_r) + k2 sum(phi_r) + k3 e (eqs. 6-9, summed over robots; e already averaged over
// trajectories and summed over robot pairs by the caller). Nothing here allocates.
//
// Usage:
//   JointLimitAccumulator phi;
//   for (each pose of robot r) phi.Add(JointLimitCoefficients(robot, q));
//   double phi_r = phi.Value();
#pragma once

#include "roboplace/core/kinematics.h"
#include "roboplace/core/pose.h"
#include "roboplace/core/robot.h"
#include "roboplace/planner/scene.h"

namespace roboplace::planner {

/// c = sigma_max / sigma_min of diag(I/L, I) J_T(q) for the state's configuration (>= 1, +inf when
/// singular). `characteristic_length` L in metres.
double PoseConditionNumber(const KinematicState& state, double characteristic_length);

/// k_i = ((q_i - mid_i) / half_range_i)^2 for the six joints (eq. 4); 0 at mid-range, 1 at a limit.
JointVector JointLimitCoefficients(const Robot& robot, const JointVector& q);

/// Same from explicit mid-range and half-range vectors (rad); half ranges must be > 0.
JointVector JointLimitCoefficients(const JointVector& q, const JointVector& mid,
                                   const JointVector& half_range);

/// mean + population std of the six coefficients of one pose (phi of that pose alone).
double PoseJointLimitAvoidance(const JointVector& k);

/// Running mean + population standard deviation over many coefficients (eq. 3), by Welford's
/// stable one-pass update; order independent up to rounding, deterministic for a fixed order.
class JointLimitAccumulator {
 public:
  void Add(double k);
  void Add(const JointVector& k);
  void Clear() { count_ = 0, mean_ = 0.0, m2_ = 0.0; }
  int count() const { return count_; }
  double mean() const;
  /// Population standard deviation (divides by the count, not count - 1).
  double std_dev() const;
  /// phi = mean + std; 0 when empty.
  double Value() const { return mean() + std_dev(); }

 private:
  int count_ = 0;
  double mean_ = 0.0;
  double m2_ = 0.0;  ///< Sum of squared deviations from the running mean.
};

/// e = 1 / |p_a - p_b| of two joint-5 origins (same frame), 1/m; +inf when they coincide.
double SeparationCriterion(const Vector3& p_a, const Vector3& p_b);

/// Q = k1 * sum(c) + k2 * sum(phi) + k3 * e (eq. 6), the clearance term excluded.
double Objective(const Weights& weights, const double* c, const double* phi, int robots, double e);

}  // namespace roboplace::planner
