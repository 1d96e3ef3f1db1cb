// Numeric IK fallback for 6R chains without a recognised closed form: Levenberg-Marquardt on the
// 6D TCP pose error from many deterministic seeds, distinct solutions kept, labelled by the
// geometric branch rules of ik.h.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "ik_internal.h"
#include "roboplace/core/random.h"

namespace roboplace::internal {
namespace {

constexpr int kRandomSeeds = 64;
constexpr int kMaxIterations = 100;
constexpr double kConverged = 1e-13;  // |6D error|, m and rad
constexpr double kDistinct = 1e-6;    // rad, largest joint difference of distinct solutions

// Seed of the random starts (splitmix64): the fallback returns the same answer on every call.
constexpr uint64_t kRandomSeedState = 0x5EED5EEDull;

// Levenberg-Marquardt from q; true when the pose error fell below kConverged.
bool Converge(const Robot& robot, const Isometry3& X_BT, JointVector* q) {
  KinematicState state;
  ForwardKinematics(robot, *q, &state);
  Eigen::Matrix<double, 6, 1> e = TcpPoseError(state, X_BT);
  double error = e.norm();
  double lambda = 1e-3;
  for (int i = 0; i < kMaxIterations && error >= kConverged; ++i) {
    const Jacobian J = TcpJacobian(state);
    const Jacobian H = J.transpose() * J;
    const Eigen::Matrix<double, 6, 1> g = J.transpose() * e;
    bool improved = false;
    while (!improved && lambda < 1e8) {
      Jacobian A = H;
      A.diagonal().array() += lambda * (1.0 + H.diagonal().array());
      const JointVector trial = *q + A.ldlt().solve(g);
      KinematicState trial_state;
      ForwardKinematics(robot, trial, &trial_state);
      const Eigen::Matrix<double, 6, 1> trial_e = TcpPoseError(trial_state, X_BT);
      const double trial_error = trial_e.norm();
      if (trial_error < error) {
        *q = trial;
        state = trial_state;
        e = trial_e;
        error = trial_error;
        lambda = std::max(lambda * 0.1, 1e-15);
        improved = true;
      } else {
        lambda *= 10.0;
      }
    }
    if (!improved) break;
  }
  return error < kConverged;
}

// The copy of q inside the limits nearest to the wrapped angle; false when a joint has none.
bool IntoLimits(const Robot& robot, JointVector* q) {
  for (int k = 0; k < kNumJoints; ++k) {
    const JointLimits& limits = robot.joint(k).limits;
    const double wrapped = Wrap((*q)[k]);
    double best = 0.0, best_distance = INFINITY;
    for (int n = -4; n <= 4; ++n) {
      const double candidate = wrapped + 2.0 * kPi * n;
      if (candidate < limits.lower - 1e-9 || candidate > limits.upper + 1e-9) continue;
      if (std::abs(candidate) < best_distance) {
        best = candidate;
        best_distance = std::abs(candidate);
      }
    }
    if (!(best_distance < INFINITY)) return false;
    (*q)[k] = best;
  }
  return true;
}

}  // namespace

IkBranch GeometricBranch(const Robot& robot, const KinematicState& state,
                         const KinematicState& zero_state) {
  const Vector3 p1 = zero_state.p_BJ[0];
  const Vector3 w1 = zero_state.w_BJ[0].normalized();
  const auto perpendicular = [&w1](const Vector3& v) -> Vector3 { return v - w1 * w1.dot(v); };
  // "Up" runs along axis 1 from the base towards joint 2.
  const Vector3 foot = p1 - w1 * w1.dot(p1);
  const double height = (zero_state.p_BJ[1] - foot).dot(w1);
  Vector3 up = w1;
  if (height < -1e-9 || (std::abs(height) <= 1e-9 && w1.z() < 0.0)) up = -w1;
  // "Forward" is where the wrist point lies at q = 0 (else joint 2, else base x), turned by q1.
  Vector3 forward0 = perpendicular(zero_state.p_BJ[4] - p1);
  if (forward0.norm() < 1e-6) forward0 = perpendicular(zero_state.p_BJ[1] - p1);
  if (forward0.norm() < 1e-6) forward0 = perpendicular(Vector3::UnitX());
  if (forward0.norm() < 1e-6) forward0 = perpendicular(Vector3::UnitY());
  const Vector3 forward = AxisAngleRotation(w1, state.q[0]) * forward0.normalized();

  const Vector3& S = state.p_BJ[1];
  const Vector3& E = state.p_BJ[2];
  const Vector3& W = state.p_BJ[4];
  IkBranch branch;
  branch.shoulder_front = (W - p1).dot(forward) >= 0.0;
  const double bend = (W - S).cross(E - S).dot(forward.cross(up));
  branch.elbow_up = branch.shoulder_front ? bend >= 0.0 : bend <= 0.0;
  branch.wrist_flip = Wrap(state.q[4]) < 0.0;
  return branch;
}

int NumericSolve(const Robot& robot, const Isometry3& X_BT, const JointVector* seed,
                 NumericSolution* out, int capacity) {
  const JointVector lower = robot.lower_limits(), upper = robot.upper_limits();
  const JointVector mid = 0.5 * (lower + upper);
  JointVector spread;
  for (int k = 0; k < kNumJoints; ++k) spread[k] = std::min(0.25 * (upper[k] - lower[k]), kPi / 2);

  KinematicState zero_state, state;
  ForwardKinematics(robot, JointVector::Zero(), &zero_state);
  uint64_t random_state = kRandomSeedState;
  int found = 0;
  const int seeds = (seed != nullptr ? 1 : 0) + kNumBranches + kRandomSeeds;
  for (int i = 0; i < seeds && found < capacity; ++i) {
    JointVector q;
    int index = seed != nullptr ? i - 1 : i;
    if (index < 0) {
      q = *seed;
    } else if (index < kNumBranches) {
      // The 8 sign patterns on joints 1, 3 and 5, which select the branches of common arms.
      q = mid;
      q[0] += (index & 4 ? -1.0 : 1.0) * spread[0];
      q[2] += (index & 2 ? -1.0 : 1.0) * spread[2];
      q[4] += (index & 1 ? -1.0 : 1.0) * spread[4];
    } else {
      for (int k = 0; k < kNumJoints; ++k) {
        q[k] = SplitMix64Uniform(&random_state, lower[k], upper[k]);
      }
    }
    if (!Converge(robot, X_BT, &q) || !IntoLimits(robot, &q)) continue;
    bool duplicate = false;
    for (int j = 0; j < found && !duplicate; ++j) {
      double distance = 0.0;
      for (int k = 0; k < kNumJoints; ++k) {
        distance = std::max(distance, std::abs(Wrap(q[k] - out[j].q[k])));
      }
      duplicate = distance < kDistinct;
    }
    if (duplicate) continue;
    ForwardKinematics(robot, q, &state);
    out[found].q = q;
    out[found].branch = GeometricBranch(robot, state, zero_state);
    ++found;
  }
  std::sort(out, out + found, [](const NumericSolution& a, const NumericSolution& b) {
    if (a.branch.index() != b.branch.index()) return a.branch.index() < b.branch.index();
    for (int k = 0; k < kNumJoints; ++k) {
      if (a.q[k] != b.q[k]) return a.q[k] < b.q[k];
    }
    return false;
  });
  return found;
}

}  // namespace roboplace::internal
