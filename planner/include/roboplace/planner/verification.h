// Proof that a plan executes: every trajectory simulated with full-link clearance from FCL.
//
// The guide robot holds at the entry; the insertion robot is sampled at most every
// VerificationOptions::step from entry to target on one continuous IK branch. At every sample
// the check requires an IK solution, joints inside limits by a margin, no joint jump, the
// condition number under a threshold and clearance above a margin for robot-robot,
// robot-environment and self pairs (allowed contacts and adjacent links excepted).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "roboplace/planner/placement.h"
#include "roboplace/planner/scene.h"

namespace roboplace::planner {

/// Smallest distance found between two bodies, with their names ("guide/link_3", "table").
struct ClearanceRecord {
  double distance = 0.0;  ///< m; negative or 0 when in contact.
  std::string body_a;
  std::string body_b;
  double s = 0.0;  ///< Where along the insertion, 0 = entry, 1 = target.
};

struct TrajectoryCheck {
  std::string name;
  bool ok = false;
  std::string failure;        ///< "" when ok; otherwise what failed first, e.g. "collision".
  std::string detail;         ///< Human-readable: which links, which joint, which value.
  double failure_s = 0.0;     ///< Where along the insertion the first failure happened (0..1).
  std::string failure_robot;  ///< Robot of a kinematic failure ("" for clearance failures).
  int failure_joint = -1;     ///< 0..5 for "joint jump" and "joint limit", else -1.
  /// The offending value: rad for joint failures (the step, or the joint position), the
  /// condition number, or the clearance in m.
  double failure_value = 0.0;
  std::vector<std::string> failure_bodies;  ///< The two bodies of a collision/clearance failure.
  int samples = 0;  ///< Insertion samples evaluated (entry and target included).
  ClearanceRecord min_clearance;
  std::vector<JointVector> min_clearance_q;  ///< Configurations of every robot at that sample.
  double j5_distance = 0.0;                  ///< m, min over samples and robot pairs.
  double worst_condition_number = 0.0;
  double min_joint_margin = 0.0;  ///< rad, smallest distance to a joint limit.
  std::vector<std::pair<double, double>> clearance_profile;  ///< (s, clearance m) per sample.
  /// When the plan's own branches and rolls fail the trajectory and another IK branch (or, with a
  /// roll per trajectory, another roll on the 30 degree grid) of one robot executes it, the check
  /// is that one's, and this says what was taken ("instrument: branch back/up/noflip, roll
  /// 60.0 deg"); "" otherwise.
  std::string fallback;
  /// With a fallback: the first failure on the plan's own choice ("collision: ...").
  std::string planned_failure;
};

struct RobustnessResult {
  int samples = 0;
  double executable_fraction = 0.0;  ///< Perturbed patient poses whose every trajectory passes.
  /// m, over all samples: exact on primitives and convex meshes, a lower bound where a concave
  /// mesh was measured by its hull.
  double worst_min_clearance = 0.0;
  double translation = 0.0;   ///< m, the +- range used.
  double rotation = 0.0;      ///< rad, the +- range used.
  std::string worst_failure;  ///< "" when all pass.
};

struct VerificationResult {
  std::vector<TrajectoryCheck> trajectories;
  double execution_rate = 0.0;  ///< Passing trajectories / all.
  ClearanceRecord min_clearance;
  std::optional<RobustnessResult> robustness;
  bool all_pass() const { return execution_rate >= 1.0; }
};

}  // namespace roboplace::planner
