// Reading a scene from YAML: its robots (URDF, tool, cached by checksum), trajectories,
// environment and options, with messages naming the file, the key and the value.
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
#include "roboplace/planner/scene.h"
#include "yaml_reader.h"

namespace roboplace::planner {
namespace fs = std::filesystem;

namespace {

// A loaded robot with its tool and characteristic length, shared by every scene that uses the
// same URDF and tool files (same paths and same bytes): loading derives and verifies the IK model
// and L is a global optimisation, both worth doing once per process.
// Path as recorded in input_checksums: relative to the scene's folder, '/' separated.
std::string InputName(const fs::path& scene_folder, const std::string& path) {
  const fs::path absolute = fs::absolute(path).lexically_normal();
  const fs::path folder = fs::absolute(scene_folder).lexically_normal();
  const fs::path relative = absolute.lexically_relative(folder);
  return relative.empty() ? absolute.generic_string() : relative.generic_string();
}

// The folder the relative paths and input names of the scene read from `source` are anchored
// at (absolute): the file's folder, or the working directory.
fs::path SceneFolder(const std::string& source) {
  const fs::path folder = fs::path(source).parent_path();
  return folder.empty() ? fs::current_path() : fs::absolute(folder);
}

// A robot with its tool, and its characteristic length, computed on a thread of its own (the
// dearest part of loading a scene: the robots of a scene are computed at the same time).
struct LoadedRobot {
  std::shared_ptr<const Robot> robot;
  std::shared_future<double> characteristic_length;
};

LoadedRobot LoadRobotCached(const std::string& urdf_path, const std::string& urdf_sha,
                            const std::string& tool_path, const std::string& tool_sha,
                            bool collision_meshes) {
  static std::mutex mutex;
  static std::map<std::string, LoadedRobot> cache;
  const std::string key = urdf_path + "\n" + urdf_sha + "\n" + tool_path + "\n" + tool_sha +
                          (collision_meshes ? "" : "\nno meshes");
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (auto it = cache.find(key); it != cache.end()) return it->second;
  }
  RobotLoadOptions options;
  options.tool_file = tool_path;
  options.kinematics_only = !collision_meshes;
  LoadedRobot loaded;
  loaded.robot = std::make_shared<const Robot>(LoadRobotFromUrdf(urdf_path, options));
  loaded.characteristic_length = std::async(std::launch::async, [robot = loaded.robot] {
                                   return ComputeCharacteristicLength(*robot).length;
                                 }).share();
  std::lock_guard<std::mutex> lock(mutex);
  return cache.emplace(key, loaded).first->second;
}

// Reads one scene document. Every message is "FILE: KEY.PATH: problem, got VALUE".
class SceneReader : public YamlReader {
 public:
  SceneReader(std::string source, fs::path folder)
      : YamlReader(std::move(source)), folder_(std::move(folder)) {}

  // Absolute, normalised path of a file named relative to the scene file; must exist.
  std::string File(const YAML::Node& node, const std::string& key) const {
    const std::string name = String(node, key);
    const fs::path path = (folder_ / fs::path(name)).lexically_normal();
    std::error_code ec;
    if (!fs::exists(path, ec)) Fail(key, "file not found: " + path.string());
    if (fs::is_directory(path, ec)) Fail(key, "is a folder, expected a file: " + path.string());
    return path.string();
  }

  Bounds ReadBounds(const YAML::Node& node, const std::string& key) const {
    ExpectMap(node, key);
    CheckKeys(node, key, {"x", "y"});
    Bounds bounds;
    if (node["x"]) std::tie(bounds.x_min, bounds.x_max) = Range(node["x"], key + ".x");
    if (node["y"]) std::tie(bounds.y_min, bounds.y_max) = Range(node["y"], key + ".y");
    return bounds;
  }

  PostureChoice ReadPosture(const YAML::Node& node, const std::string& key) const {
    PostureChoice posture;
    if (node.IsScalar()) {
      const std::string& text = node.Scalar();
      if (text == "auto") return posture;
      try {
        posture.branch = ParseIkBranch(text);
      } catch (const std::exception&) {
        Fail(key,
             "expected 'auto', 'front/up/noflip' or {shoulder, elbow, wrist}, got '" + text + "'");
      }
      posture.automatic = false;
      return posture;
    }
    ExpectMap(node, key);
    CheckKeys(node, key, {"shoulder", "elbow", "wrist"});
    auto word = [&](const char* name, const char* yes, const char* no, bool fallback) {
      if (!node[name]) return fallback;
      const std::string value = String(node[name], key + "." + name);
      if (value == yes) return true;
      if (value == no) return false;
      Fail(key + "." + name,
           fmt::format("expected '{}' or '{}', got '{}'", yes, no, node[name].Scalar()));
    };
    posture.automatic = false;
    posture.branch.shoulder_front = word("shoulder", "front", "back", true);
    posture.branch.elbow_up = word("elbow", "up", "down", true);
    posture.branch.wrist_flip = word("wrist", "flip", "noflip", false);
    return posture;
  }

  // The robot at `node`; its characteristic length left to *length (LoadedRobot).
  SceneRobot ReadRobot(const YAML::Node& node, const std::string& key, Scene* scene,
                       std::shared_future<double>* length) const {
    ExpectMap(node, key);
    CheckKeys(node, key,
              {"name", "urdf", "tool", "role", "base", "start", "posture", "bounds", "collision"});
    SceneRobot robot;
    if (!node["name"]) Fail(key, "missing key 'name'");
    robot.name = String(node["name"], key + ".name");
    if (!node["urdf"]) Fail(key, "missing key 'urdf'");
    robot.urdf_path = File(node["urdf"], key + ".urdf");
    if (node["tool"]) robot.tool_path = File(node["tool"], key + ".tool");
    if (!node["role"]) Fail(key, "missing key 'role' (guide or insert)");
    const std::string role = String(node["role"], key + ".role");
    if (role == "guide") {
      robot.role = RobotRole::kGuide;
    } else if (role == "insert") {
      robot.role = RobotRole::kInsert;
    } else {
      Fail(key + ".role", "expected 'guide' or 'insert', got '" + role + "'");
    }
    if (const YAML::Node base = node["base"]) {
      ExpectMap(base, key + ".base");
      CheckKeys(base, key + ".base", {"z", "yaw_deg"});
      if (base["z"]) robot.base_z = Number(base["z"], key + ".base.z");
      if (base["yaw_deg"])
        robot.base_yaw = DegToRad(Number(base["yaw_deg"], key + ".base.yaw_deg"));
    }
    if (const YAML::Node start = node["start"]) {
      ExpectMap(start, key + ".start");
      CheckKeys(start, key + ".start", {"x", "y"});
      if (!start["x"] || !start["y"]) Fail(key + ".start", "needs both x and y");
      robot.start =
          Vector2(Number(start["x"], key + ".start.x"), Number(start["y"], key + ".start.y"));
    }
    if (node["posture"]) robot.posture = ReadPosture(node["posture"], key + ".posture");
    if (node["bounds"]) robot.bounds = ReadBounds(node["bounds"], key + ".bounds");
    if (node["collision"]) {
      const std::string collision = String(node["collision"], key + ".collision");
      if (collision != "urdf" && collision != "primitives") {
        Fail(key + ".collision",
             "expected 'urdf' (all of its collision geometry) or 'primitives' (its meshes "
             "skipped), got '" +
                 collision + "'");
      }
      robot.collision_meshes = collision == "urdf";
    }

    const std::string urdf_sha = Checksum(robot.urdf_path, key + ".urdf", scene);
    const std::string tool_sha =
        robot.tool_path.empty() ? "" : Checksum(robot.tool_path, key + ".tool", scene);
    LoadedRobot loaded;
    try {
      loaded = LoadRobotCached(robot.urdf_path, urdf_sha, robot.tool_path, tool_sha,
                               robot.collision_meshes);
    } catch (const std::exception& e) {
      std::throw_with_nested(std::runtime_error(
          fmt::format("{}: {}: cannot load robot '{}': {}", source(), key, robot.name, e.what())));
    }
    robot.robot = loaded.robot;
    *length = loaded.characteristic_length;
    // Collision meshes of the URDF are inputs of the plan too.
    for (const ChainLink& link : robot.robot->links()) {
      for (const PlacedShape& placed : link.collision) {
        if (placed.shape.kind == ShapeKind::kMesh && placed.shape.mesh &&
            !placed.shape.mesh->source.empty()) {
          Checksum(placed.shape.mesh->source, key + ".urdf", scene);
        }
      }
    }
    return robot;
  }

  Trajectory ReadTrajectory(const YAML::Node& node, const std::string& key, int index) const {
    ExpectMap(node, key);
    CheckKeys(node, key, {"name", "entry", "target"});
    Trajectory trajectory;
    trajectory.name =
        node["name"] ? String(node["name"], key + ".name") : fmt::format("T{}", index + 1);
    if (!node["entry"]) Fail(key, "missing key 'entry'");
    if (!node["target"]) Fail(key, "missing key 'target'");
    trajectory.p_PE = Vector(node["entry"], key + ".entry");
    trajectory.p_PG = Vector(node["target"], key + ".target");
    return trajectory;
  }

  Weights ReadWeights(const YAML::Node& node, const std::string& key) const {
    ExpectMap(node, key);
    CheckKeys(node, key, {"k1", "k2", "k3", "k_clearance", "clearance_margin"});
    Weights weights;
    if (node["k1"]) weights.k1 = NonNegative(node["k1"], key + ".k1");
    if (node["k2"]) weights.k2 = NonNegative(node["k2"], key + ".k2");
    if (node["k3"]) weights.k3 = NonNegative(node["k3"], key + ".k3");
    if (node["k_clearance"]) {
      weights.k_clearance = NonNegative(node["k_clearance"], key + ".k_clearance");
    }
    if (node["clearance_margin"]) {
      weights.clearance_margin = NonNegative(node["clearance_margin"], key + ".clearance_margin");
    }
    return weights;
  }

  PlanOptions ReadOptions(const YAML::Node& node, const std::string& key) const {
    ExpectMap(node, key);
    CheckKeys(node, key,
              {"solver", "starts", "seed", "roll", "threads", "insertion_samples",
               "max_evaluations", "replans", "clearance_meshes", "planning_joint_margin_deg"});
    PlanOptions options;
    if (node["solver"]) {
      const std::string solver = String(node["solver"], key + ".solver");
      if (solver == "auto") {
        options.solver = SolverKind::kAuto;
      } else if (solver == "nelder-mead") {
        options.solver = SolverKind::kNelderMead;
      } else if (solver == "ceres") {
        options.solver = SolverKind::kCeres;
      } else {
        Fail(key + ".solver", "expected 'auto', 'nelder-mead' or 'ceres', got '" + solver + "'");
      }
    }
    if (node["starts"]) {
      options.starts = static_cast<int>(Integer(node["starts"], key + ".starts", 1, 100000));
    }
    if (node["seed"]) {
      options.seed = static_cast<unsigned>(Integer(node["seed"], key + ".seed", 0, 4294967295LL));
    }
    if (node["roll"]) {
      const std::string roll = String(node["roll"], key + ".roll");
      if (roll == "per-robot") {
        options.roll = RollMode::kPerRobot;
      } else if (roll == "per-trajectory") {
        options.roll = RollMode::kPerTrajectory;
      } else {
        Fail(key + ".roll", "expected 'per-robot' or 'per-trajectory', got '" + roll + "'");
      }
    }
    if (node["threads"]) {
      const YAML::Node& threads = node["threads"];
      options.threads = threads.IsScalar() && threads.Scalar() == "auto"
                            ? 0
                            : static_cast<int>(Integer(threads, key + ".threads", 1, 256));
    }
    if (node["insertion_samples"]) {
      options.insertion_samples =
          static_cast<int>(Integer(node["insertion_samples"], key + ".insertion_samples", 0, 1000));
    }
    if (node["max_evaluations"]) {
      options.max_evaluations = static_cast<int>(
          Integer(node["max_evaluations"], key + ".max_evaluations", 10, 100000000));
    }
    if (node["replans"]) {
      options.replans = static_cast<int>(Integer(node["replans"], key + ".replans", 0, 100));
    }
    if (node["clearance_meshes"]) {
      const std::string meshes = String(node["clearance_meshes"], key + ".clearance_meshes");
      if (meshes != "hull" && meshes != "cover" && meshes != "exact") {
        Fail(key + ".clearance_meshes",
             "expected 'hull', 'cover' or 'exact', got '" + meshes + "'");
      }
      options.clearance_meshes = meshes == "exact"   ? PlanOptions::ClearanceMeshes::kExact
                                 : meshes == "cover" ? PlanOptions::ClearanceMeshes::kCover
                                                     : PlanOptions::ClearanceMeshes::kHull;
    }
    if (node["planning_joint_margin_deg"]) {
      options.planning_joint_margin = DegToRad(
          NonNegative(node["planning_joint_margin_deg"], key + ".planning_joint_margin_deg"));
    }
    return options;
  }

  VerificationOptions ReadVerification(const YAML::Node& node, const std::string& key) const {
    ExpectMap(node, key);
    CheckKeys(node, key,
              {"step", "joint_margin_deg", "max_joint_step_deg", "max_condition_number",
               "clearance_margin", "robustness_samples", "robustness_translation",
               "robustness_rotation_deg"});
    VerificationOptions v;
    if (node["step"]) v.step = Positive(node["step"], key + ".step");
    if (node["joint_margin_deg"]) {
      v.joint_margin = DegToRad(NonNegative(node["joint_margin_deg"], key + ".joint_margin_deg"));
    }
    if (node["max_joint_step_deg"]) {
      v.max_joint_step =
          DegToRad(Positive(node["max_joint_step_deg"], key + ".max_joint_step_deg"));
    }
    if (node["max_condition_number"]) {
      v.max_condition_number = Number(node["max_condition_number"], key + ".max_condition_number");
      if (!(v.max_condition_number >= 1.0)) {
        Fail(key + ".max_condition_number",
             "must be at least 1, got " + node["max_condition_number"].Scalar());
      }
    }
    if (node["clearance_margin"]) {
      v.clearance_margin = NonNegative(node["clearance_margin"], key + ".clearance_margin");
    }
    if (node["robustness_samples"]) {
      v.robustness_samples = static_cast<int>(
          Integer(node["robustness_samples"], key + ".robustness_samples", 0, 1000000));
    }
    if (node["robustness_translation"]) {
      v.robustness_translation =
          NonNegative(node["robustness_translation"], key + ".robustness_translation");
    }
    if (node["robustness_rotation_deg"]) {
      v.robustness_rotation =
          DegToRad(NonNegative(node["robustness_rotation_deg"], key + ".robustness_rotation_deg"));
    }
    return v;
  }

  EnvironmentObject ReadObject(const YAML::Node& node, const std::string& key, Scene* scene) const {
    ExpectMap(node, key);
    CheckKeys(node, key, {"name", "box", "sphere", "cylinder", "capsule", "mesh", "pose"});
    EnvironmentObject object;
    if (!node["name"]) Fail(key, "missing key 'name'");
    object.name = String(node["name"], key + ".name");
    static constexpr const char* kKinds[] = {"box", "sphere", "cylinder", "capsule", "mesh"};
    std::string found;
    for (const char* kind : kKinds) {
      if (!node[kind]) continue;
      if (!found.empty()) {
        Fail(key, "holds two shapes ('" + found + "' and '" + kind + "'); give one per object");
      }
      found = kind;
    }
    if (found.empty()) Fail(key, "needs one shape key: box, sphere, cylinder, capsule or mesh");
    const std::string shape_key = key + "." + found;
    const YAML::Node shape_node = node[found];
    Shape& shape = object.shape.shape;
    if (found != "mesh") {
      shape = PrimitiveShape(found, shape_node, shape_key);
    } else {
      ExpectMap(shape_node, shape_key);
      CheckKeys(shape_node, shape_key, {"file", "scale"});
      shape.kind = ShapeKind::kMesh;
      const std::string file = File(Required(shape_node, shape_key, "file"), shape_key + ".file");
      const Vector3 scale = shape_node["scale"]
                                ? Vector(shape_node["scale"], shape_key + ".scale", true)
                                : Vector3::Ones();
      Checksum(file, shape_key + ".file", scene);
      object.mesh_file = file;
      object.mesh_scale = scale;
      try {
        shape.mesh = std::make_shared<const TriangleMesh>(LoadTriangleMesh(file, scale));
      } catch (const std::exception& e) {
        std::throw_with_nested(std::runtime_error(
            fmt::format("{}: {}: cannot load mesh: {}", source(), shape_key + ".file", e.what())));
      }
    }
    if (node["pose"]) object.shape.X_LS = Pose(node["pose"], key + ".pose");
    return object;
  }

  Landmark ReadLandmark(const YAML::Node& node, const std::string& key) const {
    ExpectMap(node, key);
    CheckKeys(node, key, {"name", "xy"});
    if (!node["name"])
      Fail(key, "missing key 'name' (what the point is, e.g. 'head end of table')");
    if (!node["xy"]) Fail(key, "missing key 'xy' (the point's x and y in the world frame, m)");
    const YAML::Node& xy = node["xy"];
    if (!xy.IsSequence() || xy.size() != 2) {
      Fail(key + ".xy", "expected [x, y] (m), got " + Describe(xy));
    }
    Landmark landmark;
    landmark.name = String(node["name"], key + ".name");
    landmark.p_W = Vector2(Number(xy[0], key + ".xy[0]"), Number(xy[1], key + ".xy[1]"));
    return landmark;
  }

  std::pair<std::string, std::string> ReadContact(const YAML::Node& node,
                                                  const std::string& key) const {
    if (!node.IsSequence() || node.size() != 2) {
      Fail(key, "expected a pair [A, B], got " + Describe(node));
    }
    return {String(node[0], key + "[0]"), String(node[1], key + "[1]")};
  }

  Scene Read(const YAML::Node& root, const std::string& text) const {
    if (!root.IsDefined() || root.IsNull()) Fail("", "empty scene file");
    ExpectMap(root, "");
    CheckKeys(root, "",
              {"name", "robots", "patient", "trajectories", "weights", "bounds", "options",
               "verification", "environment", "allowed_contacts", "landmark"});
    Scene scene;
    scene.source = source();
    scene.name = root["name"] ? String(root["name"], "name") : fs::path(source()).stem().string();
    scene.input_checksums[RelativeName(source())] = Sha256Hex(text);

    // Options first: nothing else depends on them, but a bad option should not wait for robots.
    if (root["options"]) scene.options = ReadOptions(root["options"], "options");
    if (root["weights"]) scene.weights = ReadWeights(root["weights"], "weights");
    if (root["bounds"]) scene.bounds = ReadBounds(root["bounds"], "bounds");
    if (root["verification"]) {
      scene.verification = ReadVerification(root["verification"], "verification");
    }
    if (const YAML::Node patient = root["patient"]) {
      ExpectMap(patient, "patient");
      CheckKeys(patient, "patient", {"X_WP"});
      if (patient["X_WP"]) scene.X_WP = Pose(patient["X_WP"], "patient.X_WP");
    }
    if (root["landmark"]) scene.landmark = ReadLandmark(root["landmark"], "landmark");
    if (!root["trajectories"]) Fail("", "missing key 'trajectories'");
    ExpectList(root["trajectories"], "trajectories");
    for (size_t i = 0; i < root["trajectories"].size(); ++i) {
      scene.trajectories.push_back(ReadTrajectory(
          root["trajectories"][i], fmt::format("trajectories[{}]", i), static_cast<int>(i)));
    }
    if (const YAML::Node environment = root["environment"]) {
      ExpectList(environment, "environment");
      for (size_t i = 0; i < environment.size(); ++i) {
        scene.environment.push_back(
            ReadObject(environment[i], fmt::format("environment[{}]", i), &scene));
      }
    }
    if (!root["robots"]) Fail("", "missing key 'robots'");
    ExpectList(root["robots"], "robots");
    std::vector<std::shared_future<double>> lengths(root["robots"].size());
    for (size_t r = 0; r < root["robots"].size(); ++r) {
      scene.robots.push_back(
          ReadRobot(root["robots"][r], fmt::format("robots[{}]", r), &scene, &lengths[r]));
    }
    for (size_t r = 0; r < lengths.size(); ++r) {
      try {
        scene.robots[r].characteristic_length = lengths[r].get();
      } catch (const std::exception& e) {
        std::throw_with_nested(std::runtime_error(fmt::format(
            "{}: robots[{}]: cannot compute the characteristic length of robot '{}': {}", source(),
            r, scene.robots[r].name, e.what())));
      }
    }
    if (const YAML::Node contacts = root["allowed_contacts"]) {
      ExpectList(contacts, "allowed_contacts");
      for (size_t i = 0; i < contacts.size(); ++i) {
        scene.allowed_contacts.push_back(
            ReadContact(contacts[i], fmt::format("allowed_contacts[{}]", i)));
      }
    }
    return scene;
  }

 private:
  std::string RelativeName(const std::string& path) const { return InputName(folder_, path); }

  std::string Checksum(const std::string& path, const std::string& key, Scene* scene) const {
    try {
      std::string sha = Sha256FileHex(path);
      scene->input_checksums[RelativeName(path)] = sha;
      return sha;
    } catch (const std::exception& e) {
      Fail(key, e.what());
    }
  }

  fs::path folder_;
};

}  // namespace

Scene LoadSceneFromString(const std::string& yaml, const std::string& source) {
  CheckUtf8(yaml, source);
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(fmt::format("{}: line {}, column {}: YAML syntax error: {}", source,
                                         e.mark.line + 1, e.mark.column + 1, e.msg));
  }
  Scene scene = SceneReader(source, SceneFolder(source)).Read(root, yaml);
  ValidateScene(scene);
  return scene;
}

void SetRobotTool(Scene* scene, int robot, const std::string& tool_path) {
  SceneRobot& target = scene->robots.at(robot);
  const fs::path folder = SceneFolder(scene->source);
  // The robot is read again: its URDF must still be the file the scene was loaded with.
  const std::string urdf_sha = Sha256FileHex(target.urdf_path);
  const auto recorded = scene->input_checksums.find(InputName(folder, target.urdf_path));
  if (recorded != scene->input_checksums.end() && recorded->second != urdf_sha) {
    throw std::runtime_error(fmt::format(
        "{}: changed since the scene was loaded (SHA-256 {}... then, {}... now); load the scene "
        "again",
        target.urdf_path, recorded->second.substr(0, 8), urdf_sha.substr(0, 8)));
  }
  const std::string tool_sha = tool_path.empty() ? "" : Sha256FileHex(tool_path);
  const LoadedRobot loaded =
      LoadRobotCached(target.urdf_path, urdf_sha, tool_path, tool_sha, target.collision_meshes);
  const double length = loaded.characteristic_length.get();
  const std::string old_tool = target.tool_path;
  target.tool_path = tool_path;
  target.robot = loaded.robot;
  target.characteristic_length = length;
  // The inputs: the new tool file in, the old one out unless another robot still uses it.
  if (!old_tool.empty()) {
    const bool used = std::any_of(scene->robots.begin(), scene->robots.end(),
                                  [&](const SceneRobot& r) { return r.tool_path == old_tool; });
    if (!used) scene->input_checksums.erase(InputName(folder, old_tool));
  }
  if (!tool_path.empty()) scene->input_checksums[InputName(folder, tool_path)] = tool_sha;
}

Scene LoadScene(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw std::runtime_error(path + ": scene file not found");
  std::ifstream in(path, std::ios::binary);
  if (!in.is_open() || fs::is_directory(path, ec)) {
    throw std::runtime_error(path + ": cannot read scene file");
  }
  std::ostringstream text;
  text << in.rdbuf();
  return LoadSceneFromString(text.str(), path);
}

}  // namespace roboplace::planner
