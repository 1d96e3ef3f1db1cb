// The REPL's scene edits: set weights|patient|robot and traj add|remove|edit. Each edits a copy
// that ApplyEdit validates before it becomes the scene.
#include <fmt/format.h>

#include <optional>
#include <string>
#include <vector>

#include "repl/session.h"
#include "roboplace/planner/placement.h"

namespace roboplace::app {

int ReplSession::Impl::RunSetWeights() {
  const std::vector<std::string> parts = SplitNumberWords(args_.values);
  if (parts.size() != 3) {
    throw BadInput(fmt::format("set weights: expected 3 numbers (K1 K2 K3), got {}", parts.size()));
  }
  return ApplyEdit("set weights", [&](Scene* scene) {
    try {
      scene->weights = ParseWeights(Join(parts, ","), scene->weights, "set weights");
    } catch (const std::runtime_error& e) {
      throw BadInput(e.what());
    }
    return fmt::format("weights: k1 {}, k2 {}, k3 {}", scene->weights.k1, scene->weights.k2,
                       scene->weights.k3);
  });
}

int ReplSession::Impl::RunSetPatient() {
  const std::vector<double> v =
      Numbers(args_.values, "set patient", {"X", "Y", "Z", "ROLL", "PITCH", "YAW"});
  return ApplyEdit("set patient", [&](Scene* scene) {
    scene->X_WP = MakePose(Vector3(v[0], v[1], v[2]),
                           Vector3(DegToRad(v[3]), DegToRad(v[4]), DegToRad(v[5])));
    return "patient X_WP: " + PoseText(scene->X_WP);
  });
}

int ReplSession::Impl::RunSetRobot() {
  const std::string what = "set robot " + args_.name + " " + args_.property;
  const int r = RequireRobot(RequireScene("set robot").scene, args_.name, "set robot");
  const std::vector<std::string> properties = {"base", "start",  "posture",
                                               "tool", "bounds", "role"};
  const std::string& property = args_.property;
  if (std::find(properties.begin(), properties.end(), property) == properties.end()) {
    throw BadInput(fmt::format("set robot: unknown property '{}'{} (expected {})", property,
                               DidYouMean(property, properties), Join(properties, ", ")));
  }
  const std::vector<std::string>& values = args_.values;
  const bool none = values.size() == 1 && values[0] == "none";
  if (property == "base") {
    const std::vector<double> v = Numbers(values, what, {"Z", "YAW"});
    return ApplyEdit(what, [&](Scene* scene) {
      SceneRobot& robot = scene->robots[r];
      robot.base_z = v[0];
      robot.base_yaw = DegToRad(v[1]);
      return fmt::format("robot {}: base z {:.4f} m, yaw {:.2f} deg", robot.name, robot.base_z,
                         RadToDeg(robot.base_yaw));
    });
  }
  if (property == "start") {
    const std::optional<std::vector<double>> v =
        none ? std::nullopt : std::optional(Numbers(values, what, {"X", "Y"}));
    return ApplyEdit(what, [&](Scene* scene) {
      SceneRobot& robot = scene->robots[r];
      if (v) {
        robot.start = planner::Vector2((*v)[0], (*v)[1]);
      } else {
        robot.start.reset();
      }
      return fmt::format("robot {}: start {}", robot.name,
                         robot.start
                             ? fmt::format("({:.4f}, {:.4f}) m", robot.start->x(), robot.start->y())
                             : std::string("none"));
    });
  }
  if (property == "bounds") {
    const std::optional<std::vector<double>> v =
        none ? std::nullopt
             : std::optional(Numbers(values, what, {"XMIN", "XMAX", "YMIN", "YMAX"}));
    return ApplyEdit(what, [&](Scene* scene) {
      SceneRobot& robot = scene->robots[r];
      if (v) {
        robot.bounds = planner::Bounds{(*v)[0], (*v)[1], (*v)[2], (*v)[3]};
      } else {
        robot.bounds.reset();
      }
      return fmt::format("robot {}: bounds {}{}", robot.name, BoundsText(scene->RobotBounds(r)),
                         robot.bounds ? "" : " (the scene's)");
    });
  }
  if (values.size() != 1) {
    throw BadInput(fmt::format("{}: expected one value, got {}", what, values.size()));
  }
  if (property == "posture") {
    planner::PostureChoice posture;
    if (values[0] != "auto") {
      try {
        posture.branch = ParseIkBranch(values[0]);
      } catch (const std::exception&) {
        throw BadInput(fmt::format(
            "{}: expected 'auto' or shoulder/elbow/wrist words such as 'front/up/noflip' "
            "(front|back, up|down, flip|noflip), got '{}'",
            what, values[0]));
      }
      posture.automatic = false;
    }
    return ApplyEdit(what, [&](Scene* scene) {
      scene->robots[r].posture = posture;
      return fmt::format("robot {}: posture {}", scene->robots[r].name, PostureText(posture));
    });
  }
  if (property == "role") {
    if (values[0] != "guide" && values[0] != "insert") {
      throw BadInput(fmt::format("{}: expected 'guide' or 'insert', got '{}'", what, values[0]));
    }
    return ApplyEdit(what, [&](Scene* scene) {
      scene->robots[r].role =
          values[0] == "guide" ? planner::RobotRole::kGuide : planner::RobotRole::kInsert;
      return fmt::format("robot {}: role {}", scene->robots[r].name, values[0]);
    });
  }
  // tool FILE | none: the robot is reloaded with the new tool (its IK model and L change).
  std::string tool_path;
  if (!none) {
    std::error_code ec;
    tool_path = std::filesystem::absolute(ExpandHome(values[0]), ec).lexically_normal().string();
    if (!std::filesystem::is_regular_file(tool_path, ec)) {
      throw BadInput(fmt::format("{}: file not found: {}", what, values[0]));
    }
  }
  Scene with_tool = RequireScene(what).scene;
  try {
    planner::SetRobotTool(&with_tool, r, tool_path);
  } catch (const std::exception&) {
    std::throw_with_nested(BadInput(what + ": cannot load the robot with this tool"));
  }
  return ApplyEdit(what, [&](Scene* scene) {
    *scene = std::move(with_tool);
    const SceneRobot& robot = scene->robots[r];
    return fmt::format("robot {}: tool {} (L {:.4f} m)", robot.name,
                       tool_path.empty() ? std::string("none") : tool_path,
                       robot.characteristic_length);
  });
}

int ReplSession::Impl::RunTrajAdd() {
  const std::vector<double> v =
      Numbers(args_.values, "traj add " + args_.name, {"EX", "EY", "EZ", "TX", "TY", "TZ"});
  const Scene& current = RequireScene("traj add").scene;
  if (current.FindTrajectory(args_.name) >= 0) {
    throw BadInput(
        fmt::format("traj add: trajectory '{}' exists already (traj edit changes it)", args_.name));
  }
  return ApplyEdit("traj add " + args_.name, [&](Scene* scene) {
    Trajectory t;
    t.name = args_.name;
    t.p_PE = Vector3(v[0], v[1], v[2]);
    t.p_PG = Vector3(v[3], v[4], v[5]);
    scene->trajectories.push_back(t);
    return fmt::format(
        "added trajectory {}: entry {} target {} (patient frame, m), length {:.4f} m", t.name,
        Vec3(t.p_PE), Vec3(t.p_PG), (t.p_PG - t.p_PE).norm());
  });
}

int ReplSession::Impl::RunTrajRemove() {
  const int i = RequireTrajectory(RequireScene("traj remove").scene, args_.name, "traj remove");
  return ApplyEdit("traj remove " + args_.name, [&](Scene* scene) {
    scene->trajectories.erase(scene->trajectories.begin() + i);
    return fmt::format("removed trajectory {} ({} left)", args_.name, scene->trajectories.size());
  });
}

int ReplSession::Impl::RunTrajEdit() {
  const std::string what = "traj edit " + args_.name;
  const int i = RequireTrajectory(RequireScene("traj edit").scene, args_.name, "traj edit");
  if (args_.entry.empty() && args_.target.empty() && args_.new_name.empty()) {
    throw BadInput(what + ": nothing to change; give --entry X Y Z, --target X Y Z or --name NEW");
  }
  std::optional<Vector3> entry, target;
  if (!args_.entry.empty()) {
    const std::vector<double> v = Numbers(args_.entry, what + " --entry", {"X", "Y", "Z"});
    entry = Vector3(v[0], v[1], v[2]);
  }
  if (!args_.target.empty()) {
    const std::vector<double> v = Numbers(args_.target, what + " --target", {"X", "Y", "Z"});
    target = Vector3(v[0], v[1], v[2]);
  }
  if (!args_.new_name.empty() && args_.new_name != args_.name &&
      RequireScene(what).scene.FindTrajectory(args_.new_name) >= 0) {
    throw BadInput(fmt::format("{} --name: trajectory '{}' exists already", what, args_.new_name));
  }
  return ApplyEdit(what, [&](Scene* scene) {
    Trajectory& t = scene->trajectories[i];
    if (entry) t.p_PE = *entry;
    if (target) t.p_PG = *target;
    if (!args_.new_name.empty()) t.name = args_.new_name;
    return fmt::format("trajectory {}: entry {} target {} (patient frame, m), length {:.4f} m",
                       t.name, Vec3(t.p_PE), Vec3(t.p_PG), (t.p_PG - t.p_PE).norm());
  });
}

}  // namespace roboplace::app
