#include "roboplace/core/robot.h"

#include <utility>

#include "roboplace/core/ik.h"

namespace roboplace {

Robot::Robot(std::string name, std::string base_link, std::string tip_link,
             std::array<ChainJoint, kNumJoints> joints, Isometry3 X_L6F,
             std::vector<ChainLink> links, Tool tool, std::string source)
    : name_(std::move(name)),
      base_link_(std::move(base_link)),
      tip_link_(std::move(tip_link)),
      joints_(std::move(joints)),
      X_L6F_(std::move(X_L6F)),
      links_(std::move(links)),
      tool_(std::move(tool)),
      source_(std::move(source)) {}

JointVector Robot::lower_limits() const {
  JointVector q;
  for (int k = 0; k < kNumJoints; ++k) q[k] = joints_[k].limits.lower;
  return q;
}

JointVector Robot::upper_limits() const {
  JointVector q;
  for (int k = 0; k < kNumJoints; ++k) q[k] = joints_[k].limits.upper;
  return q;
}

bool Robot::WithinLimits(const JointVector& q, double tolerance) const {
  for (int k = 0; k < kNumJoints; ++k) {
    if (!(q[k] >= joints_[k].limits.lower - tolerance &&
          q[k] <= joints_[k].limits.upper + tolerance)) {
      return false;
    }
  }
  return true;
}

Robot Robot::WithTool(Tool tool) const {
  Robot copy = *this;
  copy.tool_ = std::move(tool);
  copy.ik_model_ = DeriveIkModel(copy);
  return copy;
}

}  // namespace roboplace
