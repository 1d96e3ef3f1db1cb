// Helpers the plan report's sections share (internal): escaping, labels, badges, KPI tiles.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "format.h"
#include "roboplace/core/robot.h"
#include "roboplace/planner/plan.h"
#include "sections.h"

namespace roboplace::report::internal {

using planner::PlanStatus;
using planner::PoseRecord;
using planner::RobotRole;
using planner::TrajectoryCheck;
using planner::TrajectoryRecord;

struct JointMargin {
  double margin = 0.0;
  int joint = -1;
};

struct Term {
  std::string name;
  double value;
  const char* colour;
};

const char* RoleLabel(RobotRole role);

std::string Swatch(int r);

// Smallest distance to a limit over the joints of q, and which joint.
JointMargin SmallestJointMargin(const Robot& robot, const JointVector& q);

std::string PointLabel(const PoseRecord& pose, double length);

std::string StatusBadge(bool ok, const std::string& pass_text = "PASS",
                        const std::string& fail_text = "FAIL");

std::string RollText(const PlanContext& ctx, int r, int i);

// The stacked bar of Q's weighted terms.
std::string TermsBarSvg(const std::vector<Term>& terms, double total);

}  // namespace roboplace::report::internal
