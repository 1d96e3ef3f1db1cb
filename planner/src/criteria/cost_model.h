// The cost model's internals (internal): its constants, the robot and slot models and the
// workspace that one evaluation fills (CostModel::RobotModel, SlotModel, Workspace).
#pragma once

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <random>

#include "roboplace/core/conditioning.h"
#include "roboplace/core/ik.h"
#include "roboplace/core/kinematics.h"
#include "roboplace/core/random.h"
#include "roboplace/planner/collision_world.h"
#include "roboplace/planner/cost.h"
#include "roboplace/planner/criteria.h"

namespace roboplace::planner::criteria {

constexpr int kBranches = 8;
constexpr double kNoLimit = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kTwoPi = 2.0 * kPi;
/// Condition numbers above this count as this: a pose that close to a singularity is as bad as
/// one at it, and the cap keeps Q finite (+inf at an exact singularity).
constexpr double kConditionCap = 1e3;
/// J5 distances below this count as this (1 mm), so e stays finite.
constexpr double kMinSeparation = 1e-3;
/// Largest joint change between consecutive poses of one insertion on one branch; more is a
/// jump (a wrist flip through a singularity, or a 2 pi unwinding), not a continuous motion.
constexpr double kMaxJointStep = DegToRad(60.0);
/// Joint positions this far (rad) outside a limit count as inside (round-off of the IK).
constexpr double kLimitTolerance = 1e-12;
/// Upper bound of the clearance penalty used in Q.
constexpr double kClearanceCap = 1e3;
/// Violation charged for a pose where the branch has no solution although the wrist centre lies
/// inside the reach shell (a branch-specific limit of the arm's reach), in the violation's units.
constexpr double kMissingBranchViolation = 0.1;
/// Weight of the pull towards the middle of the reach shell of a pose without a solution.
constexpr double kShellPull = 0.05;
/// Q of infeasible variables: offset + kPerFailure * failing pairs + kPerViolation * violation.
constexpr double kPerFailure = 10.0;
constexpr double kPerViolation = 100.0;

// std::nearbyint(x), without its library call where |x| < 0.5 (the common case here: the IK's
// angles are wrapped to (-pi, pi], and so are mid-ranges and references mostly).
inline double NearestTurns(double x) {
  return std::abs(x) < 0.5 ? std::copysign(0.0, x) : std::nearbyint(x);
}

// How far v lies outside [lo, hi] (0 inside).
inline double LimitExcess(double v, double lo, double hi) {
  return v < lo ? lo - v : (v > hi ? v - hi : 0.0);
}

// Picks the copy q + 2 pi n of one joint inside [lo, hi] nearest `reference`; returns the
// distance (rad) of the nearest copy to the interval when none fits (then *out is that copy).
// Joints whose range is narrower than 2 pi have at most one copy inside: the one nearest the
// mid-range, found directly.
inline double SelectTurn(double q, double lo, double hi, bool wide, double reference, double mid,
                         double* out) {
  if (!wide) {
    const double v = q + kTwoPi * NearestTurns((mid - q) / kTwoPi);
    *out = v;
    const double excess = LimitExcess(v, lo, hi);
    return excess <= kLimitTolerance ? 0.0 : excess;
  }
  const double n0 = NearestTurns((reference - q) / kTwoPi);
  // The copy nearest the reference, inside the limits and nearer than pi (less a margin for
  // rounding): every other copy is at least pi away, so the search below would pick it too.
  {
    const double v = q + (n0 + 0.0) * kTwoPi;  // as the search computes its dn = 0
    const double excess = LimitExcess(v, lo, hi);
    if (excess <= kLimitTolerance && std::abs(v - reference) < kPi - 1e-9) {
      *out = v;
      return 0.0;
    }
  }
  double best = 0.0, best_gap = std::numeric_limits<double>::infinity();
  double best_outside = 0.0, best_excess = std::numeric_limits<double>::infinity();
  for (int dn = -2; dn <= 2; ++dn) {
    const double v = q + (n0 + dn) * kTwoPi;
    const double excess = LimitExcess(v, lo, hi);
    if (excess <= kLimitTolerance) {
      const double gap = std::abs(v - reference);
      if (gap < best_gap) best_gap = gap, best = v;
    } else if (excess < best_excess) {
      best_excess = excess, best_outside = v;
    }
  }
  if (best_gap < std::numeric_limits<double>::infinity()) {
    *out = best;
    return 0.0;
  }
  *out = best_outside;
  return best_excess;
}

}  // namespace roboplace::planner::criteria

namespace roboplace::planner {

using namespace criteria;  // NOLINT(google-build-using-namespace): the cost model's own parts.

struct CostModel::RobotModel {
  const Robot* robot = nullptr;
  double L = 1.0;
  Matrix3 R_BW = Matrix3::Identity();
  double z = 0.0;
  double footprint = 0.0;  ///< FootprintRadius: two bases nearer than the sum overlap.
  JointVector lower, upper, mid, half_range;
  /// The limits shrunk by the verification's joint margin: a pose is usable inside these only.
  JointVector usable_lower, usable_upper;
  std::array<bool, kNumJoints> wide{};  ///< Usable range of at least 2 pi: several turns fit.
  Vector3 p_TJ5 = Vector3::Zero();
  // Reach shell of the wrist centre (joint-5 origin) about the shoulder (joint-2 origin), which
  // turns with joint 1 about its axis (point axis_point, direction axis) at radius shoulder_radius
  // and height shoulder_height along it.
  Vector3 axis_point = Vector3::Zero(), axis = Vector3::UnitZ();
  double shoulder_radius = 0.0, shoulder_height = 0.0;
  double shell_min = 0.0, shell_max = 0.0;  ///< m, sampled |p_J5 - p_J2|.

  /// Distance of the wrist point p_BW from the shoulder, the shoulder turned towards it (front)
  /// or away from it (back), whichever is closer to the shell; and how far outside the shell.
  double ShellDistance(const Vector3& p_BW, double* from_shoulder) const {
    double front = 0.0, back = 0.0;
    ShoulderDistances(p_BW, &front, &back);
    auto outside = [&](double d) {
      return std::max(0.0, d - shell_max) + std::max(0.0, shell_min - d);
    };
    const bool use_front = outside(front) <= outside(back);
    *from_shoulder = use_front ? front : back;
    return outside(*from_shoulder);
  }
  /// Distances of the point p_BW from the nearest and the farthest point of the shoulder's
  /// circle about joint 1's axis.
  void ShoulderDistances(const Vector3& p_BW, double* front, double* back) const {
    const Vector3 v = p_BW - axis_point;
    const double h = v.dot(axis);
    const double rho = (v - h * axis).norm();
    const double dz = h - shoulder_height;
    *front = std::hypot(rho - shoulder_radius, dz);
    *back = std::hypot(rho + shoulder_radius, dz);
  }
  bool flip_invariant = false;  ///< Wrist flip leaves c and p_J5 unchanged (spherical wrist).
  /// The joint-5 origin is fixed in the TCP frame (at p_TJ5) whatever q is: at every tool roll
  /// about a trajectory's axis it lies on one circle about that axis (CannotReach).
  bool wrist_centre_fixed = false;
  bool automatic = true;
  int fixed_branch = 0;
  bool guide = true;
};

struct CostModel::SlotModel {
  int robot = 0;
  int trajectory = 0;
  int roll_index = 0;     ///< Into x.
  int first_pose = 0;     ///< Index of its first pose among all poses.
  std::vector<double> s;  ///< Points along the trajectory, 0 = entry, 1 = target.
};

// Scratch of one thread. Sized at construction; Evaluate never allocates (IkResult vectors keep
// their capacity after the first call).
class CostModel::Workspace {
 public:
  std::vector<IkResult> ik;                           ///< [point of the current slot]
  std::vector<Isometry3> X_BT;                        ///< [point]
  std::vector<std::array<JointVector, kBranches>> q;  ///< [point][branch] selected turns
  std::vector<std::array<double, kBranches>> c;       ///< [point][branch], NaN = not computed
  std::vector<std::array<Vector3, kBranches>> p_BJ5;  ///< [point][branch]
  std::vector<std::array<double, kBranches>> phi;     ///< [point][branch]
  std::vector<std::array<int, kBranches>> raw;        ///< [point][branch] solution index or -1
  KinematicState state;
  IkOptions ik_options;

  // Per pose (all slots): the chosen solution.
  std::vector<JointVector> pose_q;
  std::vector<double> pose_c, pose_phi;
  std::vector<Vector3> pose_p_WJ5;
  std::vector<int> pose_branch;
  std::vector<char> pose_reachable;
  // Per slot.
  std::vector<char> slot_ok;
  std::vector<double> slot_violation;
  std::vector<int> slot_branch;
  std::vector<std::string> slot_failure;  ///< Only filled when recording.
  /// The base position and roll the slot's entries above were computed for: a slot asked again
  /// with the same ones is not recomputed (NaN: none yet).
  std::vector<std::array<double, 3>> slot_inputs;
  std::vector<Isometry3> X_WB;
  std::vector<PoseSolution> solutions;
  std::unique_ptr<ClearanceTerm::Scratch> clearance_scratch;
  CostBreakdown breakdown;
  std::vector<double> trajectory_c, trajectory_phi;  ///< [robot], EvaluateTrajectory's terms.

  // SelectGridRolls: every pair at every grid roll, and the combinations' ordering.
  struct RollEntry {
    bool ok = false;
    double violation = 0.0;
    double own = 0.0;                 ///< Clearance penalty of the robot's own pairs (Q's units).
    double own_touching = 0.0;        ///< Its lower bound with contacts as touching (-1: not yet).
    bool own_contact = false;         ///< Whether that bound met a contact (else it is `own`).
    double c = 0.0;                   ///< Mean over the pair's poses.
    double phi = 0.0;                 ///< mean + std over the pair's poses.
    Vector3 p_WJ5 = Vector3::Zero();  ///< At the entry.
  };
  int table_grid = 0;
  /// [slot] the base position its table rows were computed at (NaN: none): the rows of a robot
  /// whose base has not moved since are kept, their own penalties with them.
  std::vector<std::array<double, 2>> table_base;
  std::vector<RollEntry> table;      ///< [slot * grid + k]
  std::vector<JointVector> table_q;  ///< [(slot * grid + k) * max_points + point]
  std::vector<double> robot_c, robot_phi, robot_violation;  ///< [robot * grid + k] (per robot)
  std::vector<int> robot_failures;                          ///< [robot * grid + k] (per robot)
  std::vector<double> robot_own;                            ///< [robot * grid + k] (per robot)
  std::vector<std::pair<double, int>> combinations;         ///< (Q without clearance, code)
  std::vector<std::pair<double, int>> deferred;             ///< (lower bound of Q, code)
  /// Three robots or more, one trajectory's combinations: the penalty of the pairs between
  /// robots a < b at their grid rolls, [((a * n + b) * grid + k_a) * grid + k_b], -1 until known.
  std::vector<double> between_two;
  std::vector<int> digits;                 ///< [robot] grid index
  std::vector<double> combo_c, combo_phi;  ///< [robot]
  int max_points = 1;
};

}  // namespace roboplace::planner
