// Loading a Robot from a URDF file with urdfdom.
//
// The serial chain runs from `base_link` (default: the URDF's root link) to `tip_link` (default:
// `tool0` if present, else the single leaf that a joint moves; leaves fixed to the base, like
// ROS-Industrial's `base`, do not count). It must hold exactly six revolute (or continuous)
// joints; fixed joints are folded into the next joint's origin. Collision geometry of every link
// rigidly attached to the chain is read: box, cylinder, sphere and meshes (through assimp), with
// `package://NAME/...` resolved against each `package_paths` entry and ROS_PACKAGE_PATH, and
// relative paths against the URDF's folder. Bad input throws std::runtime_error naming the file,
// the element and the value.
#pragma once

#include <string>
#include <vector>

#include "roboplace/core/robot.h"

namespace roboplace {

/// Every member has an initializer, so `{.kinematics_only = true}` names only what it sets
/// (without -Wmissing-field-initializers).
struct RobotLoadOptions {
  std::string base_link{};                   ///< "" = the root link.
  std::string tip_link{};                    ///< "" = tool0, else the single leaf.
  std::vector<std::string> package_paths{};  ///< Folders holding ROS packages.
  bool kinematics_only = false;              ///< Skip collision meshes (missing ones are fine).
  std::string tool_file{};                   ///< Tool YAML; "" = no tool (TCP = tip link).
};

/// Loads, validates and derives the IK model. Throws std::runtime_error on bad input.
Robot LoadRobotFromUrdf(const std::string& path, const RobotLoadOptions& options = {});

/// Same, from XML text; `source` names it in messages and anchors relative paths.
Robot LoadRobotFromUrdfString(const std::string& xml, const std::string& source,
                              const RobotLoadOptions& options = {});

}  // namespace roboplace
