#include "roboplace/core/urdf_loader.h"
// The chain: from the parsed URDF (urdf_parse.cc) the base-to-tip path of six revolute joints,
// fixed joints folded into the next origin, the links rigidly attached to each moving frame
// with their collision geometry (urdf_collision.cc), then the tool and the IK model.
#include <fmt/format.h>
#include <urdf_model/model.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <queue>
#include <set>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "input_checks.h"
#include "roboplace/core/ik.h"
#include "urdf_internal.h"

namespace roboplace {
namespace {

namespace fs = std::filesystem;
using internal::JoinNames;
using internal::ToIsometry;

const char* JointTypeName(int type) {
  switch (type) {
    case urdf::Joint::REVOLUTE:
      return "revolute";
    case urdf::Joint::CONTINUOUS:
      return "continuous";
    case urdf::Joint::PRISMATIC:
      return "prismatic";
    case urdf::Joint::FLOATING:
      return "floating";
    case urdf::Joint::PLANAR:
      return "planar";
    case urdf::Joint::FIXED:
      return "fixed";
    default:
      return "of unknown type";
  }
}

std::vector<std::string> LinkNames(const urdf::ModelInterface& model) {
  std::vector<std::string> names;
  for (const auto& [name, link] : model.links_) {
    names.push_back(name);
  }
  return names;
}

class Loader {
 public:
  Loader(const std::string& source, const RobotLoadOptions& options)
      : source_(source), options_(options), collision_(source, options) {}

  Robot Load(const std::string& xml) {
    internal::CheckRawUrdfXml(xml, source_);
    model_ = internal::ParseWithUrdfdom(xml, source_);
    const urdf::ModelInterface& model = *model_;

    const std::string base = options_.base_link.empty() ? RootName() : options_.base_link;
    if (!model.getLink(base)) {
      Fail(fmt::format("base link '{}' not found", base), true);
    }
    const std::string tip = options_.tip_link.empty() ? DefaultTip(base) : options_.tip_link;
    if (!model.getLink(tip)) {
      Fail(fmt::format("tip link '{}' not found", tip), true);
    }

    const std::vector<urdf::JointConstSharedPtr> path = PathFromBase(base, tip);
    const std::string chain = fmt::format("chain {} -> {}", base, tip);
    std::vector<std::string> revolute;
    for (const auto& joint : path) {
      if (joint->type == urdf::Joint::FIXED) {
        continue;
      }
      if (joint->type != urdf::Joint::REVOLUTE && joint->type != urdf::Joint::CONTINUOUS) {
        Fail(fmt::format("{}: joint '{}' is {}; only revolute joints are supported", chain,
                         joint->name, JointTypeName(joint->type)));
      }
      revolute.push_back(joint->name);
    }
    if (revolute.size() != kNumJoints) {
      Fail(fmt::format("{} has {} revolute joint{}{}; exactly 6 are needed", chain, revolute.size(),
                       revolute.size() == 1 ? "" : "s",
                       revolute.empty() ? "" : " (" + JoinNames(revolute) + ")"));
    }

    // Fold fixed joints into the next moving joint's origin, or into X_L6F after the last.
    std::array<ChainJoint, kNumJoints> joints;
    std::array<std::string, kNumJoints> moving_links;
    Isometry3 X_acc = Isometry3::Identity();
    int k = 0;
    for (const auto& joint : path) {
      const Isometry3 X_origin = ToIsometry(joint->parent_to_joint_origin_transform);
      if (joint->type == urdf::Joint::FIXED) {
        X_acc = X_acc * X_origin;
        continue;
      }
      joints[k] = MakeChainJoint(*joint, X_acc * X_origin);
      moving_links[k] = joint->child_link_name;
      X_acc = Isometry3::Identity();
      ++k;
    }
    const Isometry3 X_L6F = X_acc;

    std::set<std::string> on_chain = {base};
    for (const auto& joint : path) {
      on_chain.insert(joint->child_link_name);
    }
    std::vector<ChainLink> links = CollectLinks(base, moving_links, on_chain);

    Tool tool;
    if (!options_.tool_file.empty()) {
      tool = LoadToolYaml(options_.tool_file);
    }

    Robot robot(model.getName(), base, tip, std::move(joints), X_L6F, std::move(links),
                std::move(tool), source_);
    robot.set_ik_model(DeriveIkModel(robot));
    return robot;
  }

 private:
  [[noreturn]] void Fail(const std::string& what, bool list_links = false) const {
    std::string message = source_ + ": " + what;
    if (list_links && model_) {
      message += " (links: " + JoinNames(LinkNames(*model_)) + ")";
    }
    throw std::runtime_error(message);
  }

  std::string RootName() const {
    const urdf::LinkConstSharedPtr root = model_->getRoot();
    if (!root) {
      Fail("URDF has no root link");
    }
    return root->name;
  }

  // tool0 if present; else the single leaf below `base` that at least one moving joint separates
  // from it (leaves rigidly fixed to the base, like ROS-Industrial's `base`, cannot be a tip).
  std::string DefaultTip(const std::string& base) const {
    if (model_->getLink("tool0")) {
      return "tool0";
    }
    std::vector<std::string> leaves;
    std::vector<std::pair<urdf::LinkConstSharedPtr, bool>> stack = {{model_->getLink(base), false}};
    while (!stack.empty()) {
      const auto [link, moved] = stack.back();
      stack.pop_back();
      if (link->child_links.empty() && moved) {
        leaves.push_back(link->name);
      }
      for (const auto& joint : link->child_joints) {
        const urdf::LinkConstSharedPtr child = model_->getLink(joint->child_link_name);
        if (child) {
          stack.emplace_back(child, moved || joint->type != urdf::Joint::FIXED);
        }
      }
    }
    std::sort(leaves.begin(), leaves.end());
    if (leaves.empty()) {
      Fail(fmt::format("no 'tool0' link and no link below '{}' that a joint moves", base));
    }
    if (leaves.size() > 1) {
      Fail(
          fmt::format("no 'tool0' link and several leaf links below '{}' ({}); choose one as "
                      "the tip link",
                      base, JoinNames(leaves)));
    }
    return leaves.front();
  }

  std::vector<urdf::JointConstSharedPtr> PathFromBase(const std::string& base,
                                                      const std::string& tip) const {
    std::vector<urdf::JointConstSharedPtr> path;
    std::vector<std::string> walked = {tip};
    urdf::LinkConstSharedPtr link = model_->getLink(tip);
    while (link->name != base) {
      if (!link->parent_joint) {
        Fail(fmt::format("tip link '{}' is not below base link '{}' (from the tip up: {})", tip,
                         base, JoinNames(walked, " <- ")));
      }
      path.push_back(link->parent_joint);
      link = model_->getLink(link->parent_joint->parent_link_name);
      walked.push_back(link->name);
    }
    if (path.empty()) {
      Fail(fmt::format("tip link '{}' is the base link", tip));
    }
    std::reverse(path.begin(), path.end());
    return path;
  }

  ChainJoint MakeChainJoint(const urdf::Joint& joint, const Isometry3& X_PJ) const {
    const std::string where = fmt::format("joint '{}'", joint.name);
    ChainJoint out;
    out.name = joint.name;
    out.X_PJ = X_PJ;
    if (!IsFinite(X_PJ)) {
      Fail(where + ": origin is not finite");
    }
    const Vector3 axis(joint.axis.x, joint.axis.y, joint.axis.z);
    if (!axis.allFinite()) {
      Fail(fmt::format("{}: axis is not finite: ({} {} {})", where, axis.x(), axis.y(), axis.z()));
    }
    if (axis.norm() < 1e-9) {
      Fail(fmt::format("{}: axis xyz is zero: ({} {} {})", where, axis.x(), axis.y(), axis.z()));
    }
    out.axis = axis.normalized();
    out.continuous = joint.type == urdf::Joint::CONTINUOUS;
    if (joint.limits) {
      out.limits.velocity = joint.limits->velocity;
      if (!(out.limits.velocity >= 0.0) || !std::isfinite(out.limits.velocity)) {
        Fail(fmt::format("{}: velocity limit must be finite and >= 0, got {}", where,
                         joint.limits->velocity));
      }
    }
    if (out.continuous) {
      out.limits.lower = -kPi;
      out.limits.upper = kPi;
      return out;
    }
    // urdfdom fills missing lower/upper attributes with zeros.
    if (!joint.limits || (joint.limits->lower == 0.0 && joint.limits->upper == 0.0)) {
      Fail(where +
           " is revolute but has no position limits (lower = upper = 0); give <limit "
           "lower=\"...\" upper=\"...\"> in radians");
    }
    out.limits.lower = joint.limits->lower;
    out.limits.upper = joint.limits->upper;
    if (!(out.limits.lower < out.limits.upper)) {
      Fail(fmt::format("{}: lower limit {} is not below upper limit {}", where, out.limits.lower,
                       out.limits.upper));
    }
    return out;
  }

  // Every link rigidly attached (through fixed joints, in either direction) to the base or to a
  // moving link; links on the chain are kept even without geometry.
  std::vector<ChainLink> CollectLinks(const std::string& base,
                                      const std::array<std::string, kNumJoints>& moving_links,
                                      const std::set<std::string>& on_chain) {
    std::vector<ChainLink> links;
    std::set<std::string> seen;
    for (int frame = 0; frame <= kNumJoints; ++frame) {
      const std::string& start = frame == 0 ? base : moving_links[frame - 1];
      std::queue<std::pair<urdf::LinkConstSharedPtr, Isometry3>> queue;
      queue.emplace(model_->getLink(start), Isometry3::Identity());
      seen.insert(start);
      while (!queue.empty()) {
        const auto [link, X_AL] = queue.front();
        queue.pop();
        if (on_chain.count(link->name) || !link->collision_array.empty()) {
          links.push_back(ChainLink{link->name, frame, X_AL, collision_.Read(*link)});
        }
        for (const auto& joint : link->child_joints) {
          if (joint->type != urdf::Joint::FIXED || seen.count(joint->child_link_name)) {
            continue;
          }
          seen.insert(joint->child_link_name);
          queue.emplace(model_->getLink(joint->child_link_name),
                        X_AL * ToIsometry(joint->parent_to_joint_origin_transform));
        }
        const auto& up = link->parent_joint;
        if (up && up->type == urdf::Joint::FIXED && !seen.count(up->parent_link_name)) {
          seen.insert(up->parent_link_name);
          queue.emplace(model_->getLink(up->parent_link_name),
                        X_AL * ToIsometry(up->parent_to_joint_origin_transform).inverse());
        }
      }
    }
    return links;
  }

  const std::string& source_;
  const RobotLoadOptions& options_;
  urdf::ModelInterfaceSharedPtr model_;
  internal::CollisionReader collision_;
};
}  // namespace

Robot LoadRobotFromUrdf(const std::string& path, const RobotLoadOptions& options) {
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    throw std::runtime_error(path + ": URDF file not found");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in.is_open() || fs::is_directory(path, ec)) {
    throw std::runtime_error(path + ": cannot read URDF file");
  }
  std::ostringstream text;
  text << in.rdbuf();
  return LoadRobotFromUrdfString(text.str(), path, options);
}

Robot LoadRobotFromUrdfString(const std::string& xml, const std::string& source,
                              const RobotLoadOptions& options) {
  return Loader(source, options).Load(xml);
}

}  // namespace roboplace
