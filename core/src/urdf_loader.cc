#include "roboplace/core/urdf_loader.h"

#include <console_bridge/console.h>
#include <fmt/format.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <queue>
#include <set>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "input_checks.h"
#include "roboplace/core/ik.h"

namespace roboplace {
namespace {

namespace fs = std::filesystem;

std::string JoinNames(const std::vector<std::string>& names, const char* separator = ", ") {
  std::string text;
  for (const std::string& name : names) {
    text += (text.empty() ? "" : separator) + name;
  }
  return text;
}

// ---------------------------------------------------------------------------------------------
// Raw XML checks. urdfdom rejects some bad values with a console message that does not always
// say where they are, and accepts others silently; reading the XML ourselves first gives every
// message the element and the offending text.

class RawXmlChecker {
 public:
  explicit RawXmlChecker(const std::string& source) : source_(source) {}

  void Check(const std::string& xml) const {
    CheckUtf8(xml, source_);
    TiXmlDocument doc;
    doc.Parse(xml.c_str(), nullptr, TIXML_ENCODING_UTF8);
    if (doc.Error()) {
      throw std::runtime_error(fmt::format("{}: malformed XML at line {}, column {}: {}", source_,
                                           doc.ErrorRow(), doc.ErrorCol(), doc.ErrorDesc()));
    }
    const TiXmlElement* robot = doc.RootElement();
    if (robot == nullptr) {
      throw std::runtime_error(source_ + ": no XML element found");
    }
    if (robot->ValueStr() != "robot") {
      throw std::runtime_error(
          fmt::format("{}: root element is <{}>, expected <robot>", source_, robot->ValueStr()));
    }
    for (const TiXmlElement* e = robot->FirstChildElement(); e; e = e->NextSiblingElement()) {
      if (e->ValueStr() == "joint") {
        CheckJoint(*e);
      }
      if (e->ValueStr() == "link") {
        CheckLink(*e);
      }
    }
    CheckTree(*robot);
  }

 private:
  static std::string NameOf(const TiXmlElement& e) {
    const char* name = e.Attribute("name");
    return name ? name : "(unnamed)";
  }

  // A whitespace-separated list of `count` finite numbers, as URDF writes vectors.
  void CheckNumbers(const TiXmlElement& e, const char* attribute, int count,
                    const std::string& where) const {
    const char* text = e.Attribute(attribute);
    if (text == nullptr) {
      return;
    }
    std::istringstream tokens(text);
    std::string token;
    int n = 0;
    while (tokens >> token) {
      ++n;
      const char* begin = token.data();
      const char* end = token.data() + token.size();
      if (begin != end && *begin == '+') {
        ++begin;
      }
      double value = 0.0;
      const auto [ptr, ec] = std::from_chars(begin, end, value);
      if (ec == std::errc::result_out_of_range ||
          (ec == std::errc() && ptr == end && !std::isfinite(value))) {
        throw std::runtime_error(fmt::format("{}: {} {}: not a finite number: '{}' (in \"{}\")",
                                             source_, where, attribute, token, text));
      }
      if (ec != std::errc() || ptr != end) {
        throw std::runtime_error(fmt::format("{}: {} {}: not a number: '{}' (in \"{}\")", source_,
                                             where, attribute, token, text));
      }
      if (std::abs(value) > kMaxInputMagnitude) {
        throw std::runtime_error(
            fmt::format("{}: {} {}: out of range: magnitude above {:g}, got '{}' (in \"{}\")",
                        source_, where, attribute, kMaxInputMagnitude, token, text));
      }
    }
    if (n != count) {
      throw std::runtime_error(fmt::format("{}: {} {}: expected {} number{}, got {} (\"{}\")",
                                           source_, where, attribute, count, count > 1 ? "s" : "",
                                           n, text));
    }
  }

  void CheckOrigin(const TiXmlElement& parent, const std::string& where) const {
    for (const TiXmlElement* origin = parent.FirstChildElement("origin"); origin;
         origin = origin->NextSiblingElement("origin")) {
      CheckNumbers(*origin, "xyz", 3, where + " origin");
      CheckNumbers(*origin, "rpy", 3, where + " origin");
    }
  }

  void CheckJoint(const TiXmlElement& joint) const {
    const std::string where = "joint '" + NameOf(joint) + "'";
    CheckOrigin(joint, where);
    if (const TiXmlElement* axis = joint.FirstChildElement("axis")) {
      CheckNumbers(*axis, "xyz", 3, where + " axis");
    }
    const TiXmlElement* limit = joint.FirstChildElement("limit");
    if (limit != nullptr) {
      for (const char* attribute : {"lower", "upper", "velocity", "effort"}) {
        CheckNumbers(*limit, attribute, 1, where + " limit");
      }
    }
    const char* type = joint.Attribute("type");
    if (type != nullptr && std::string(type) == "revolute" && limit == nullptr) {
      throw std::runtime_error(
          fmt::format("{}: {} is revolute but has no <limit> element; give <limit lower=\"...\" "
                      "upper=\"...\" velocity=\"...\" effort=\"...\"/> (radians, rad/s)",
                      source_, where));
    }
  }

  // Every link is the child of at most one joint and the joints form no cycle. urdfdom refuses
  // a cycle only after building it out of shared pointers, which then leak; and a link with two
  // parents turns the tree into a graph whose walks repeat links.
  void CheckTree(const TiXmlElement& robot) const {
    std::map<std::string, std::pair<std::string, std::string>> parent_of;  // child: joint, parent
    for (const TiXmlElement* joint = robot.FirstChildElement("joint"); joint;
         joint = joint->NextSiblingElement("joint")) {
      const TiXmlElement* parent = joint->FirstChildElement("parent");
      const TiXmlElement* child = joint->FirstChildElement("child");
      const char* parent_link = parent ? parent->Attribute("link") : nullptr;
      const char* child_link = child ? child->Attribute("link") : nullptr;
      if (parent_link == nullptr || child_link == nullptr) {
        continue;  // urdfdom names the missing element.
      }
      const auto [it, inserted] =
          parent_of.emplace(child_link, std::make_pair(NameOf(*joint), std::string(parent_link)));
      if (!inserted) {
        throw std::runtime_error(fmt::format(
            "{}: link '{}' is the child of two joints ('{}' and '{}'); a URDF is a tree", source_,
            child_link, it->second.first, NameOf(*joint)));
      }
    }
    for (const auto& [start, unused] : parent_of) {
      std::vector<std::string> walked = {start};
      for (auto it = parent_of.find(start); it != parent_of.end();
           it = parent_of.find(it->second.second)) {
        walked.push_back(it->second.second);
        if (it->second.second == start) {
          throw std::runtime_error(fmt::format("{}: the joints form a cycle: {}; a URDF is a tree",
                                               source_, JoinNames(walked, " -> ")));
        }
        if (walked.size() > parent_of.size() + 1) {
          break;  // A cycle further up, reported when the walk starts on it.
        }
      }
    }
  }

  void CheckLink(const TiXmlElement& link) const {
    const std::string where = "link '" + NameOf(link) + "'";
    for (const char* part : {"visual", "collision", "inertial"}) {
      for (const TiXmlElement* e = link.FirstChildElement(part); e;
           e = e->NextSiblingElement(part)) {
        CheckOrigin(*e, where + " " + part);
      }
    }
  }

  const std::string& source_;
};

// ---------------------------------------------------------------------------------------------
// urdfdom reports parse errors through console_bridge; capture them for the exception instead
// of letting the library print (library code never prints).

class CapturingOutputHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char* /*filename*/,
           int /*line*/) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
      messages.push_back(text);
    }
  }
  std::vector<std::string> messages;
};

urdf::ModelInterfaceSharedPtr ParseWithUrdfdom(const std::string& xml, const std::string& source) {
  // console_bridge's handler is process-wide; serialise our use of it.
  static std::mutex mutex;
  std::lock_guard<std::mutex> lock(mutex);
  CapturingOutputHandler handler;
  const console_bridge::LogLevel previous_level = console_bridge::getLogLevel();
  if (previous_level > console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
    console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_WARN);
  }
  console_bridge::useOutputHandler(&handler);
  urdf::ModelInterfaceSharedPtr model;
  std::string exception_text;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    exception_text = e.what();
  }
  console_bridge::restorePreviousOutputHandler();
  console_bridge::setLogLevel(previous_level);
  if (model) {
    return model;
  }
  std::vector<std::string> reasons = handler.messages;
  if (!exception_text.empty()) {
    reasons.push_back(exception_text);
  }
  if (reasons.empty()) {
    reasons.push_back("no reason given");
  }
  throw std::runtime_error(source + ": not a valid URDF: " + JoinNames(reasons, "; "));
}

// ---------------------------------------------------------------------------------------------

Isometry3 ToIsometry(const urdf::Pose& pose) {
  Isometry3 X = Isometry3::Identity();
  X.linear() =
      Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
          .toRotationMatrix();
  X.translation() = Vector3(pose.position.x, pose.position.y, pose.position.z);
  return X;
}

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
      : source_(source), options_(options) {
    const fs::path parent = fs::path(source).parent_path();
    urdf_dir_ = parent.empty() ? fs::path(".") : parent;
  }

  Robot Load(const std::string& xml) {
    RawXmlChecker(source_).Check(xml);
    model_ = ParseWithUrdfdom(xml, source_);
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
          links.push_back(ChainLink{link->name, frame, X_AL, ReadCollision(*link)});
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

  std::vector<PlacedShape> ReadCollision(const urdf::Link& link) {
    std::vector<PlacedShape> shapes;
    for (std::size_t i = 0; i < link.collision_array.size(); ++i) {
      const urdf::Collision& collision = *link.collision_array[i];
      const std::string where = fmt::format("link '{}': collision[{}]", link.name, i);
      if (!collision.geometry) {
        Fail(where + ": no geometry");
      }
      PlacedShape placed;
      placed.X_LS = ToIsometry(collision.origin);
      Shape& shape = placed.shape;
      auto positive = [&](double value, const char* what) {
        if (!(value > 0.0) || !std::isfinite(value)) {
          Fail(fmt::format("{}: {} must be positive, got {}", where, what, value));
        }
        return value;
      };
      switch (collision.geometry->type) {
        case urdf::Geometry::SPHERE: {
          const auto& sphere = static_cast<const urdf::Sphere&>(*collision.geometry);
          shape.kind = ShapeKind::kSphere;
          shape.radius = positive(sphere.radius, "sphere radius");
          break;
        }
        case urdf::Geometry::BOX: {
          const auto& box = static_cast<const urdf::Box&>(*collision.geometry);
          shape.kind = ShapeKind::kBox;
          shape.size = Vector3(positive(box.dim.x, "box size x"), positive(box.dim.y, "box size y"),
                               positive(box.dim.z, "box size z"));
          break;
        }
        case urdf::Geometry::CYLINDER: {
          const auto& cylinder = static_cast<const urdf::Cylinder&>(*collision.geometry);
          shape.kind = ShapeKind::kCylinder;
          shape.radius = positive(cylinder.radius, "cylinder radius");
          shape.length = positive(cylinder.length, "cylinder length");
          break;
        }
        case urdf::Geometry::MESH: {
          if (options_.kinematics_only) {
            continue;
          }
          const auto& mesh = static_cast<const urdf::Mesh&>(*collision.geometry);
          shape.kind = ShapeKind::kMesh;
          shape.mesh = LoadMesh(mesh, where);
          break;
        }
        default:
          Fail(where + ": unsupported geometry type");
      }
      shapes.push_back(std::move(placed));
    }
    return shapes;
  }

  std::shared_ptr<const TriangleMesh> LoadMesh(const urdf::Mesh& mesh, const std::string& where) {
    const fs::path path = ResolveMesh(mesh.filename, where);
    const Vector3 scale(mesh.scale.x, mesh.scale.y, mesh.scale.z);
    const std::string key =
        fmt::format("{}|{}|{}|{}", path.string(), scale.x(), scale.y(), scale.z());
    if (auto it = meshes_.find(key); it != meshes_.end()) {
      return it->second;
    }
    std::shared_ptr<const TriangleMesh> loaded;
    try {
      loaded = std::make_shared<const TriangleMesh>(LoadTriangleMesh(path.string(), scale));
    } catch (const std::exception& e) {
      std::throw_with_nested(std::runtime_error(fmt::format(
          "{}: {}: cannot load collision mesh '{}': {}", source_, where, mesh.filename, e.what())));
    }
    meshes_[key] = loaded;
    return loaded;
  }

  // package://PKG/rest against each package path (a folder holding PKG, or PKG itself) then
  // ROS_PACKAGE_PATH; file:// and plain paths against the URDF's folder.
  fs::path ResolveMesh(const std::string& uri, const std::string& where) const {
    const std::string kPackage = "package://", kFile = "file://";
    if (uri.rfind(kPackage, 0) != 0) {
      fs::path path = uri.rfind(kFile, 0) == 0 ? fs::path(uri.substr(kFile.size())) : fs::path(uri);
      if (path.is_relative()) {
        path = urdf_dir_ / path;
      }
      if (!fs::is_regular_file(path)) {
        Fail(fmt::format("{}: collision mesh not found: {} (looked for {})", where, uri,
                         path.string()));
      }
      return path;
    }
    const std::string rest = uri.substr(kPackage.size());
    const std::size_t slash = rest.find('/');
    if (slash == std::string::npos || slash == 0 || slash + 1 == rest.size()) {
      Fail(fmt::format("{}: mesh '{}': expected package://PACKAGE/PATH", where, uri));
    }
    const std::string package = rest.substr(0, slash);
    const fs::path relative = fs::path(rest.substr(slash + 1)).lexically_normal();
    if (relative.has_root_path() || relative.empty() || *relative.begin() == "..") {
      Fail(fmt::format("{}: mesh '{}' escapes its package folder '{}'", where, uri, package));
    }
    std::vector<std::string> roots = options_.package_paths;
    if (const char* env = std::getenv("ROS_PACKAGE_PATH")) {
      std::istringstream entries(env);
      std::string entry;
      while (std::getline(entries, entry, ':')) {
        if (!entry.empty()) {
          roots.push_back(entry);
        }
      }
    }
    std::vector<std::string> searched;
    for (const std::string& root : roots) {
      fs::path root_dir = fs::path(root).lexically_normal();
      if (root_dir.filename().empty()) {
        root_dir = root_dir.parent_path();  // Trailing '/'.
      }
      std::vector<fs::path> candidates = {root_dir / package};
      if (root_dir.filename() == package) {
        candidates.push_back(root_dir);
      }
      for (const fs::path& package_dir : candidates) {
        if (!fs::is_directory(package_dir)) {
          continue;
        }
        fs::path path = package_dir / relative;
        searched.push_back(path.string());
        if (fs::is_regular_file(path)) {
          return path;
        }
      }
    }
    if (roots.empty()) {
      Fail(
          fmt::format("{}: collision mesh not found: {} (no package path given and "
                      "ROS_PACKAGE_PATH is unset; add a folder holding '{}')",
                      where, uri, package));
    }
    if (searched.empty()) {
      Fail(fmt::format("{}: collision mesh not found: {} (package '{}' is in none of: {})", where,
                       uri, package, JoinNames(roots)));
    }
    Fail(fmt::format("{}: collision mesh not found: {} (looked for {})", where, uri,
                     JoinNames(searched)));
  }

  const std::string& source_;
  const RobotLoadOptions& options_;
  fs::path urdf_dir_;
  urdf::ModelInterfaceSharedPtr model_;
  std::map<std::string, std::shared_ptr<const TriangleMesh>> meshes_;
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
