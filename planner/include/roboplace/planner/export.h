// What a plan hands on to the cell: one URDF of the planned cell, and the joint paths of the
// execution check (docs/export.md).
//
// The cell URDF has a `world` link; each robot's own URDF is attached to it by a fixed joint at
// its planned base pose X_WB, every link, joint and material of it renamed with the robot's name
// as prefix ("link_1" of robot "guide" becomes "guide_link_1"); its tool is a fixed link
// ROBOT_tool on the tip link with the tool's shapes, and the TCP a frame link ROBOT_tcp at
// tool.X_FT; each environment object is a fixed link of its own name at its pose in W. The
// robots' XML is copied as written (visuals, collisions, inertials, limits, `package://` paths);
// only relative mesh paths become absolute `file://` ones, and elements that name joints outside
// the kinematic tree (transmission, gazebo, ros2_control) are left out.
//
// The joint paths are the configurations the execution check (verify.h) checked, sample by
// sample, with the branch or roll it fell back to where the plan's own failed.
//
// Usage:
//   const std::string urdf = CellUrdf(scene, plan);
//   for (const TrajectoryJointPath& path : RecordJointPaths(scene, plan))
//     JointPathCsv(path, 0);  // s, then robot 0's joints (rad)
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "roboplace/planner/plan.h"
#include "roboplace/planner/scene.h"

namespace roboplace::planner {

/// The name a link or joint `name` of robot r takes in the cell URDF: "ROBOT_name".
std::string CellName(const Scene& scene, int r, const std::string& name);
/// The cell URDF's TCP frame link of robot r ("ROBOT_tcp").
std::string CellTcpLink(const Scene& scene, int r);

/// The cell URDF of the plan (text). Throws std::runtime_error naming the file and element when
/// a robot's URDF cannot be read or two names of the cell collide, and std::invalid_argument
/// when the plan does not match the scene (robot count).
std::string CellUrdf(const Scene& scene, const PlanResult& plan);

/// One sample of the execution check: where along the insertion, and every joint.
struct JointSample {
  double s = 0.0;                       ///< 0 = entry, 1 = target.
  JointVector q = JointVector::Zero();  ///< rad, in the URDF's joint order (joint 1..6).
};

/// One robot's joint path on one trajectory.
struct RobotJointPath {
  std::string robot;
  std::vector<std::string> joint_names;  ///< As in the cell URDF (CellName).
  std::vector<JointSample> samples;      ///< One per sample of the check; guides hold still.
};

/// The joint paths of every robot on one trajectory, and how its check ended.
struct TrajectoryJointPath {
  std::string trajectory;
  /// The check passed; else `failure` says why, and the samples go on past the failure as far as
  /// every robot had a configuration (as the check's did).
  bool ok = false;
  std::string failure;                 ///< "" when ok; "what: detail" otherwise.
  std::string fallback;                ///< TrajectoryCheck::fallback: the branch/roll taken, or "".
  std::vector<RobotJointPath> robots;  ///< [robot], in scene order.
};

/// The joint paths of the plan's execution check (VerifyPlan's nominal check, without the
/// robustness samples), one per scene trajectory. Builds a collision world for the scene.
/// Throws std::invalid_argument when the plan does not match the scene.
std::vector<TrajectoryJointPath> RecordJointPaths(const Scene& scene, const PlanResult& plan);

/// CSV of robot r's path: a header "s,JOINT1,...,JOINT6", then one row per sample (rad).
std::string JointPathCsv(const TrajectoryJointPath& path, int r);
/// JSON of a trajectory's paths: {"trajectory", "ok", "failure", "fallback", "unit": "rad",
/// "robots": [{"robot", "joint_names", "samples": [{"s", "q"}]}]} (docs/export.md).
nlohmann::json JointPathToJson(const TrajectoryJointPath& path);

}  // namespace roboplace::planner
