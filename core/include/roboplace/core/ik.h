// Inverse kinematics of a Robot's TCP: every valid joint solution for a pose, labelled by branch.
//
// Closed form for OPW and UR geometries (see ik_model.h), a numeric fallback otherwise. Returns
// each of up to 8 branches that lies inside the joint limits and, when `all_turns` is set, the
// q_k +- 2 pi copies that also fit wide joint ranges. Solutions never contain NaN; at a wrist
// singularity a valid solution is returned (q4 chosen as in the seed or 0) and `singular` set.
//
// Usage:
//   IkResult result;                              // reuse: no heap allocation after warm-up
//   InverseKinematics(robot, X_BT, {}, &result);
//   for (const IkSolution& s : result.solutions) ... s.q, ToString(s.branch)
#pragma once

#include <string>
#include <vector>

#include "roboplace/core/ik_model.h"
#include "roboplace/core/pose.h"
#include "roboplace/core/robot.h"

namespace roboplace {

/// The posture of a solution. For OPW arms: shoulder front/back is whether the wrist centre is
/// in front of joint 1's axis along the arm's x direction; elbow up/down; wrist flip is the sign
/// of theta5. UR arms use the same three binary choices of their closed form.
struct IkBranch {
  bool shoulder_front = true;
  bool elbow_up = true;
  bool wrist_flip = false;
  /// 0..7: shoulder_front ? 0 : 4 + elbow_up ? 0 : 2 + wrist_flip ? 1 : 0.
  int index() const { return (shoulder_front ? 0 : 4) + (elbow_up ? 0 : 2) + (wrist_flip ? 1 : 0); }
  static IkBranch FromIndex(int index);
  bool operator==(const IkBranch&) const = default;
};
/// "front/up/noflip" style label.
std::string ToString(const IkBranch& branch);
/// Parses "front/up/noflip" (any order of the three words); throws std::invalid_argument.
IkBranch ParseIkBranch(const std::string& text);

struct IkSolution {
  JointVector q = JointVector::Zero();
  IkBranch branch;
};

struct IkOptions {
  bool all_turns = true;   ///< Also return q_k +- 2 pi copies inside wide limits.
  double limit_tolerance = 1e-9;  ///< rad; solutions this far outside limits are still accepted.
};

struct IkResult {
  std::vector<IkSolution> solutions;  ///< Ordered by branch index, then by turn copies.
  bool singular = false;  ///< A wrist or shoulder singularity was met.
  bool numeric = false;   ///< Produced by the numeric fallback.
};

/// All solutions for the TCP pose X_BT (in the robot base frame). `result` is cleared first.
void InverseKinematics(const Robot& robot, const Isometry3& X_BT, const IkOptions& options,
                       IkResult* result);

/// Detects the geometry of robot's chain, derives the closed-form model and verifies it against
/// forward kinematics on random configurations; falls back to kNumeric with a note.
IkModel DeriveIkModel(const Robot& robot);

}  // namespace roboplace
