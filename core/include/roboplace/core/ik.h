// Inverse kinematics of a Robot's TCP: every valid joint solution for a pose, labelled by branch.
//
// Closed form for OPW and UR geometries (see ik_model.h), a numeric fallback otherwise. Returns
// each of up to 8 branches that lies inside the joint limits and, when `all_turns` is set, the
// q_k +- 2 pi copies that also fit wide joint ranges. Solutions never contain NaN; at a wrist
// singularity a valid solution is returned (q4, or q6 for UR arms, chosen as in the seed or 0),
// at a shoulder singularity q1 likewise, and `singular` is set. An unreachable pose gives no
// solutions. The closed forms allocate nothing on the heap once
// `result->solutions` has grown to its largest size (it is cleared, not freed); the numeric
// fallback is orders of magnitude slower (BM_InverseKinematics, docs/benchmarks.md).
//
// Usage:
//   IkResult result;                              // reuse: no heap allocation after warm-up
//   InverseKinematics(robot, X_BT, {}, &result);
//   for (const IkSolution& s : result.solutions) ... s.q, ToString(s.branch)
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "roboplace/core/ik_model.h"
#include "roboplace/core/pose.h"
#include "roboplace/core/robot.h"

namespace roboplace {

/// The posture of a solution: three binary choices, stable for a given robot and documented here
/// exactly. They are read in the arm plane of the model's canonical frames (ik_model.h): "up" is
/// the direction of axis 1 pointing from the base towards joint 2, "forward" the horizontal
/// direction in which the arm reaches at theta2 = 0 (OPW: +x_C turned by theta1, the side of
/// axis 2 when a1 > 0, else of the wrist centre at q = 0; UR: -x_1 of DH frame 1, the direction
/// of the upper arm at theta2 = 0).
///  - shoulder_front: the wrist point (OPW: wrist centre; UR: where axes 5 and 6 meet) lies on
///    the forward side of axis 1; back = reaching backwards over the shoulder.
///  - elbow_up: the elbow (axis 3) lies above the line from the shoulder (axis 2) to the wrist
///    (OPW: wrist centre; UR: axis 4), seen in the arm plane with forward to the right for front
///    solutions and mirrored (forward to the left) for back solutions; in canonical angles
///    sin(theta3 + atan2(a2, c3)) > 0 (OPW) or sin(theta3) > 0 (UR) in front, < 0 at the back.
///  - wrist_flip: canonical theta5 < 0 (theta5 = sign5 * q5 + offset5 wrapped to (-pi, pi]); for
///    KUKA KR6 this is A5 < 0. The flip partner of an OPW solution is (theta4 + pi, -theta5,
///    theta6 + pi); at theta5 = 0 exactly both keep their label by that relation.
/// The numeric fallback applies the same rules to the chain itself: axis 1, joint 2's origin
/// (shoulder), joint 3's origin (elbow), joint 5's origin (wrist point), forward = the wrist
/// point's horizontal direction at q = 0 turned by q1, and flip = q5 < 0; a general 6R chain may
/// then give several solutions with the same label.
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
  bool all_turns = true;          ///< Also return q_k +- 2 pi copies inside wide limits.
  double limit_tolerance = 1e-9;  ///< rad; solutions this far outside limits are still accepted.
  /// Joint angles that fill the angles a singularity leaves free (q1 at the shoulder, q4 at an OPW
  /// wrist, q6 at a UR wrist); the numeric fallback also starts from it. Default: those angles 0.
  std::optional<JointVector> seed;
};

struct IkResult {
  /// Ordered by branch index, then by turn copies (lexicographic in q1..q6, ascending). Each
  /// branch gives at most one base solution (its angles wrapped to (-pi, pi], else the copy
  /// nearest to that inside the limits); with all_turns every combination of 2 pi copies inside
  /// the limits follows it.
  std::vector<IkSolution> solutions;
  /// A returned solution lies within 1e-9 (rad or m) of a wrist (theta5 = 0 or pi), shoulder
  /// (wrist point on axis 1, or on the cylinder of radius b or d4 about it) or elbow (arm
  /// fully stretched or folded) singularity.
  bool singular = false;
  bool numeric = false;  ///< Produced by the numeric fallback.
};

/// All solutions for the TCP pose X_BT (in the robot base frame). `result` is cleared first.
void InverseKinematics(const Robot& robot, const Isometry3& X_BT, const IkOptions& options,
                       IkResult* result);

/// Detects the geometry of robot's chain, derives the closed-form model and verifies it against
/// forward kinematics on random configurations; falls back to kNumeric with a note.
IkModel DeriveIkModel(const Robot& robot);

}  // namespace roboplace
