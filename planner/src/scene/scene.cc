// The scene's enums as text, lookups, and ValidateScene: every value a scene may hold.
#include "roboplace/planner/scene.h"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <filesystem>
#include <fstream>
#include <future>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "input_checks.h"
#include "io/sha256.h"
#include "roboplace/core/conditioning.h"
#include "roboplace/core/urdf_loader.h"
#include "yaml_reader.h"

namespace roboplace::planner {

const char* ToString(RobotRole role) {
  switch (role) {
    case RobotRole::kGuide:
      return "guide";
    case RobotRole::kInsert:
      return "insert";
  }
  return "unknown";
}

const char* ToString(SolverKind kind) {
  switch (kind) {
    case SolverKind::kAuto:
      return "auto";
    case SolverKind::kNelderMead:
      return "nelder-mead";
    case SolverKind::kCeres:
      return "ceres";
  }
  return "unknown";
}

int WorkerThreads(const PlanOptions& options) {
  if (options.threads > 0) return options.threads;
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

const char* ToString(RollMode mode) {
  switch (mode) {
    case RollMode::kPerRobot:
      return "per-robot";
    case RollMode::kPerTrajectory:
      return "per-trajectory";
  }
  return "unknown";
}

int Scene::FindRobot(const std::string& robot_name) const {
  for (size_t r = 0; r < robots.size(); ++r) {
    if (robots[r].name == robot_name) return static_cast<int>(r);
  }
  return -1;
}

int Scene::FindTrajectory(const std::string& trajectory_name) const {
  for (size_t i = 0; i < trajectories.size(); ++i) {
    if (trajectories[i].name == trajectory_name) return static_cast<int>(i);
  }
  return -1;
}

namespace {

void Check(bool ok, const std::string& source, const std::string& key, const std::string& what) {
  if (!ok) throw std::runtime_error(source + ": " + (key.empty() ? "" : key + ": ") + what);
}

}  // namespace

void ValidateScene(const Scene& scene) {
  const std::string& src = scene.source.empty() ? std::string("scene") : scene.source;
  const auto utf8 = [&](const std::string& text, const std::string& key) {
    Check(FindInvalidUtf8(text) == std::string::npos, src, key, "not valid UTF-8");
  };
  const auto bounded = [&](double value, const std::string& key) {
    Check(std::abs(value) <= kMaxInputMagnitude, src, key,
          fmt::format("out of range: magnitude above {:g}, got {}", kMaxInputMagnitude, value));
  };
  utf8(scene.name, "name");
  Check(!scene.robots.empty(), src, "robots", "at least one robot is needed");
  Check(!scene.trajectories.empty(), src, "trajectories", "at least one trajectory is needed");
  Check(IsFinite(scene.X_WP), src, "patient.X_WP", "not finite");
  for (int k = 0; k < 3; ++k) {
    bounded(scene.X_WP.translation()[k], fmt::format("patient.X_WP.xyz[{}]", k));
  }

  std::set<std::string> names;
  for (size_t r = 0; r < scene.robots.size(); ++r) {
    const SceneRobot& robot = scene.robots[r];
    const std::string key = fmt::format("robots[{}]", r);
    Check(!robot.name.empty(), src, key + ".name", "empty name");
    Check(robot.name.find('/') == std::string::npos, src, key + ".name",
          "must not contain '/', got '" + robot.name + "'");
    Check(names.insert(robot.name).second, src, key + ".name",
          "duplicate robot name '" + robot.name + "'");
    Check(robot.robot != nullptr, src, key, "robot '" + robot.name + "' is not loaded");
    utf8(robot.name, key + ".name");
    Check(std::isfinite(robot.base_z) && std::isfinite(robot.base_yaw), src, key + ".base",
          "not finite");
    bounded(robot.base_z, key + ".base.z");
    bounded(RadToDeg(robot.base_yaw), key + ".base.yaw_deg");
    Check(
        std::isfinite(robot.characteristic_length) && robot.characteristic_length > 0.0, src, key,
        fmt::format("characteristic length must be positive, got {}", robot.characteristic_length));
    const Bounds& b = scene.RobotBounds(static_cast<int>(r));
    Check(b.x_min < b.x_max && b.y_min < b.y_max, src,
          robot.bounds ? key + ".bounds" : std::string("bounds"),
          fmt::format("empty region x [{}, {}], y [{}, {}]", b.x_min, b.x_max, b.y_min, b.y_max));
    for (double value : {b.x_min, b.x_max, b.y_min, b.y_max}) {
      bounded(value, robot.bounds ? key + ".bounds" : std::string("bounds"));
    }
    if (robot.start) {
      const Vector2& s = *robot.start;
      Check(s.x() >= b.x_min && s.x() <= b.x_max && s.y() >= b.y_min && s.y() <= b.y_max, src,
            key + ".start",
            fmt::format("({}, {}) lies outside the allowed floor region x [{}, {}], y [{}, {}]",
                        s.x(), s.y(), b.x_min, b.x_max, b.y_min, b.y_max));
    }
  }

  std::set<std::string> trajectory_names;
  for (size_t i = 0; i < scene.trajectories.size(); ++i) {
    const Trajectory& t = scene.trajectories[i];
    const std::string key = fmt::format("trajectories[{}] ({})", i, t.name);
    Check(!t.name.empty(), src, fmt::format("trajectories[{}].name", i), "empty name");
    Check(trajectory_names.insert(t.name).second, src, key,
          "duplicate trajectory name '" + t.name + "'");
    utf8(t.name, fmt::format("trajectories[{}].name", i));
    Check(t.p_PE.allFinite() && t.p_PG.allFinite(), src, key, "entry or target not finite");
    for (int k = 0; k < 3; ++k) {
      bounded(t.p_PE[k], fmt::format("{}.entry[{}]", key, k));
      bounded(t.p_PG[k], fmt::format("{}.target[{}]", key, k));
    }
    Check((t.p_PG - t.p_PE).norm() > 1e-6, src, key, "entry equals target");
  }

  const Weights& w = scene.weights;
  for (const auto& [name, value] : {std::pair<const char*, double>{"k1", w.k1},
                                    {"k2", w.k2},
                                    {"k3", w.k3},
                                    {"k_clearance", w.k_clearance},
                                    {"clearance_margin", w.clearance_margin}}) {
    Check(std::isfinite(value) && value >= 0.0, src, std::string("weights.") + name,
          fmt::format("must be a finite number >= 0, got {}", value));
    bounded(value, std::string("weights.") + name);
  }
  Check(w.k1 > 0.0 || w.k2 > 0.0 || w.k3 > 0.0, src, "weights", "k1, k2, k3 are all zero");

  const PlanOptions& o = scene.options;
  Check(o.starts >= 1, src, "options.starts", fmt::format("must be at least 1, got {}", o.starts));
  Check(o.threads >= 0 && o.threads <= 256, src, "options.threads",
        fmt::format("must be 1 .. 256 or 0 (auto), got {}", o.threads));
  Check(o.insertion_samples >= 0, src, "options.insertion_samples",
        fmt::format("must not be negative, got {}", o.insertion_samples));
  Check(o.max_evaluations >= 10, src, "options.max_evaluations",
        fmt::format("must be at least 10, got {}", o.max_evaluations));

  const VerificationOptions& v = scene.verification;
  Check(std::isfinite(v.step) && v.step > 0.0, src, "verification.step",
        fmt::format("must be positive, got {}", v.step));
  if (o.planning_joint_margin) {
    // Less than the check asks would plan poses the check then refuses.
    Check(std::isfinite(*o.planning_joint_margin) && *o.planning_joint_margin >= v.joint_margin,
          src, "options.planning_joint_margin_deg",
          fmt::format("must be at least verification.joint_margin_deg ({:g}), got {:g}",
                      RadToDeg(v.joint_margin), RadToDeg(*o.planning_joint_margin)));
  }
  Check(v.robustness_samples >= 0, src, "verification.robustness_samples",
        fmt::format("must not be negative, got {}", v.robustness_samples));

  std::set<std::string> object_names;
  for (size_t i = 0; i < scene.environment.size(); ++i) {
    const EnvironmentObject& object = scene.environment[i];
    const std::string key = fmt::format("environment[{}]", i);
    utf8(object.name, key + ".name");
    Check(object_names.insert(object.name).second, src, key + ".name",
          "duplicate environment name '" + object.name + "'");
    Check(names.count(object.name) == 0, src, key + ".name",
          "'" + object.name + "' is also a robot name");
    Check(IsFinite(object.shape.X_LS), src, key + ".pose", "not finite");
    for (int k = 0; k < 3; ++k) {
      bounded(object.shape.X_LS.translation()[k], fmt::format("{}.pose.xyz[{}]", key, k));
    }
  }

  // "ROBOT/LINK", "ROBOT/tool" or an environment name.
  auto check_body = [&](const std::string& body, const std::string& key) {
    const size_t slash = body.find('/');
    if (slash == std::string::npos) {
      Check(object_names.count(body) > 0, src, key,
            "'" + body + "' is neither an environment object nor ROBOT/LINK");
      return;
    }
    const std::string robot_name = body.substr(0, slash), link = body.substr(slash + 1);
    const int r = scene.FindRobot(robot_name);
    Check(r >= 0, src, key, "unknown robot '" + robot_name + "' in '" + body + "'");
    if (link == "tool") return;
    bool found = false;
    for (const ChainLink& chain_link : scene.robots[r].robot->links()) {
      found = found || chain_link.name == link;
    }
    Check(found, src, key, "robot '" + robot_name + "' has no link '" + link + "'");
  };
  for (size_t i = 0; i < scene.allowed_contacts.size(); ++i) {
    const auto& [a, b] = scene.allowed_contacts[i];
    check_body(a, fmt::format("allowed_contacts[{}][0]", i));
    check_body(b, fmt::format("allowed_contacts[{}][1]", i));
  }
}

}  // namespace roboplace::planner
