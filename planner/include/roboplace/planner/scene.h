// A planning scene: the robots, the patient frame, the stereotactic trajectories, the weights of
// the objective, the floor bounds, the environment for collision checks and the options.
//
// Read from YAML by LoadScene (format in docs/scene-format.md). Lengths in metres and angles in
// radians once loaded; the file takes degrees in `*_deg` keys. The loaded scene owns its robots
// (URDF + tool), shared immutably so that copies of a scene (REPL undo, sweeps) are cheap.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "roboplace/core/geometry.h"
#include "roboplace/core/ik.h"
#include "roboplace/core/pose.h"
#include "roboplace/core/robot.h"

namespace roboplace::planner {

using Vector2 = Eigen::Vector2d;

enum class RobotRole {
  kGuide,   ///< Holds its tool at each trajectory's entry point.
  kInsert,  ///< Moves its tool linearly from entry to target.
};
const char* ToString(RobotRole role);

/// Which IK branch a robot uses: chosen per trajectory by the cost (automatic), or one fixed.
struct PostureChoice {
  bool automatic = true;
  IkBranch branch;  ///< Used when !automatic.
};

struct Bounds {
  double x_min = -1.5, x_max = 1.5;  ///< m, floor region allowed for the bases.
  double y_min = -1.5, y_max = 1.5;
};

struct SceneRobot {
  std::string name;
  std::string urdf_path;  ///< Absolute, resolved against the scene file.
  std::string tool_path;  ///< Absolute; "" = no tool.
  RobotRole role = RobotRole::kGuide;
  double base_z = 0.0;           ///< m, fixed height of the base in W.
  double base_yaw = 0.0;         ///< rad, fixed yaw of the base about W's z.
  std::optional<Vector2> start;  ///< Initial guess of the base x, y in W (m).
  PostureChoice posture;
  /// Floor region allowed for this robot's base (scene key robots[i].bounds); when absent the
  /// scene's `bounds` apply. Our addition: keeps each cart on its side of the table.
  std::optional<Bounds> bounds;
  /// Scene key robots[i].collision: true ("urdf", the default) loads all of the URDF's collision
  /// geometry; false ("primitives") skips its meshes, for a URDF whose mesh files are not at
  /// hand: the clearance term and the verification then see the tool and the links' primitive
  /// shapes (boxes, cylinders, spheres) only.
  bool collision_meshes = true;
  std::shared_ptr<const Robot> robot;  ///< Loaded URDF with its tool and IK model.
  double characteristic_length = 0.0;  ///< L of robot + tool, m (computed at load, cached).
};

/// A straight stereotactic trajectory in the patient frame P.
struct Trajectory {
  std::string name;
  Vector3 p_PE = Vector3::Zero();  ///< Entry point in P, m.
  Vector3 p_PG = Vector3::Zero();  ///< Target point in P, m.
};

/// Weights of Q = k1 sum(c) + k2 sum(phi) + k3 e (+ k4 clearance term, our addition).
struct Weights {
  double k1 = 0.1;
  double k2 = 0.6;
  double k3 = 0.3;
  /// Weight of the full-link clearance penalty; 0 is the paper's formulation (J5 distance only).
  double k_clearance = 100.0;
  double clearance_margin = 0.02;  ///< m; clearances below this are penalised when k_clearance > 0.
};

enum class SolverKind { kAuto, kNelderMead, kCeres };
const char* ToString(SolverKind kind);
enum class RollMode { kPerRobot, kPerTrajectory };
const char* ToString(RollMode mode);

struct PlanOptions {
  SolverKind solver = SolverKind::kAuto;
  int starts = 8;     ///< Multi-start count for kAuto.
  unsigned seed = 1;  ///< Seed of every random choice: same seed, same plan.
  RollMode roll = RollMode::kPerRobot;
  /// Worker threads of the starts, the hops and the robustness check (results do not depend on
  /// it); 0 (key value `auto`): one per hardware thread (WorkerThreads).
  int threads = 0;
  int insertion_samples = 0;   ///< Extra poses between entry and target in the criteria.
  int max_evaluations = 4000;  ///< Per local search.
  /// Plans again, up to this many times, when the execution check fails a plan the search found
  /// reachable: round r (0, 1, ...) plans with seed + r, and the first plan that passes is kept
  /// (PlanAndVerify). 0, or weights.k_clearance 0: one plan, as the search gives it.
  int replans = 3;
  /// How the clearance term of Q sees mesh links (key clearance_meshes): by their convex hulls
  /// (`hull`, the default: GJK on the hull, much faster, never more clearance than the meshes), by
  /// the convex pieces of their covers where a hull lies loose (`cover`: closer to the meshes,
  /// slower), or exactly (`exact`: a BVH of every triangle). The verification always measures the
  /// meshes.
  enum class ClearanceMeshes { kHull, kCover, kExact };
  ClearanceMeshes clearance_meshes = ClearanceMeshes::kHull;
  /// rad, the distance from every joint limit a pose must keep to count as reachable in the
  /// criteria and the branch rule (key planning_joint_margin_deg); unset: the verification's
  /// joint_margin. A larger one leaves room for registration error: a plan whose joint sits at
  /// the verification's margin fails the check once the patient moves the least bit that way.
  std::optional<double> planning_joint_margin;
};

/// The worker threads options.threads asks for: itself, or with 0 (`auto`) the hardware threads
/// (at least 1).
int WorkerThreads(const PlanOptions& options);

/// Thresholds of the execution check (verification.h). Scene key `verification`.
struct VerificationOptions {
  double step = 0.001;                         ///< m, insertion sampling step (at most).
  double joint_margin = DegToRad(2.0);         ///< rad, required distance from every joint limit.
  double max_joint_step = DegToRad(5.0);       ///< rad per sample, larger is a jump (wrist flip).
  double max_condition_number = 100.0;         ///< Worst allowed normalized condition number.
  double clearance_margin = 0.005;             ///< m, minimum allowed distance between bodies.
  int robustness_samples = 32;                 ///< Perturbed patient poses to re-check (0 = off).
  double robustness_translation = 0.002;       ///< m, +- per axis.
  double robustness_rotation = DegToRad(2.0);  ///< rad, +- per axis.
};

/// An obstacle in the world frame: table, head, frame, lamp...
struct EnvironmentObject {
  std::string name;
  PlacedShape shape;                     ///< X_LS is the pose of the shape in W.
  std::string mesh_file{};               ///< kMesh: absolute path of the file ("" otherwise).
  Vector3 mesh_scale = Vector3::Ones();  ///< kMesh: scale applied at load.
};

/// A point on the floor the staff measure the carts from (the floor sheet's origin, export.md).
struct Landmark {
  std::string name;               ///< What it is, e.g. "head end of the table".
  Vector2 p_W = Vector2::Zero();  ///< m, x and y in W.
};

struct Scene {
  std::string name;
  std::string source;  ///< Path of the scene file ("" when built in code).
  std::vector<SceneRobot> robots;
  Isometry3 X_WP = Isometry3::Identity();  ///< Patient frame in W.
  std::vector<Trajectory> trajectories;
  Weights weights;
  Bounds bounds;
  PlanOptions options;
  VerificationOptions verification;
  std::vector<EnvironmentObject> environment;
  /// Pairs allowed to touch: "ROBOT/LINK", "ROBOT/tool", or an environment name.
  std::vector<std::pair<std::string, std::string>> allowed_contacts;
  /// Scene key `landmark`; when absent the floor sheet measures from the patient frame's origin
  /// projected on the floor.
  std::optional<Landmark> landmark;
  /// SHA-256 (hex) of every input file (scene, URDFs, tools, meshes), keyed by path.
  std::map<std::string, std::string> input_checksums;

  int FindRobot(const std::string& name) const;       ///< -1 when absent.
  int FindTrajectory(const std::string& name) const;  ///< -1 when absent.
  /// Floor region of robot r's base: its own bounds when given, else the scene's.
  const Bounds& RobotBounds(int r) const { return robots[r].bounds ? *robots[r].bounds : bounds; }
};

/// Reads and validates a scene file; loads its robots and tools. Throws std::runtime_error with
/// "FILE: KEY.PATH: problem, got VALUE" messages (nested causes kept).
Scene LoadScene(const std::string& path);
/// Same from YAML text; `source` names it in messages and anchors relative paths.
Scene LoadSceneFromString(const std::string& yaml, const std::string& source);
/// Gives robot `robot` another tool (`tool_path` absolute or relative to the working directory;
/// empty: none): the robot is read again with it (its IK model and characteristic length
/// change; robots are cached by the content of their files, not by path) and input_checksums
/// follow (the new tool file in, the old one out unless another robot uses it). Throws
/// std::runtime_error when a file cannot be read or loaded, or when the robot's URDF changed
/// since the scene was loaded; *scene is then unchanged.
void SetRobotTool(Scene* scene, int robot, const std::string& tool_path);
/// Checks cross-field consistency (names unique, k not all zero, entry != target, ...); throws.
void ValidateScene(const Scene& scene);
/// Writes the scene back to YAML (for the REPL's save), paths relative to `path`'s folder.
std::string SceneToYaml(const Scene& scene, const std::string& path);

}  // namespace roboplace::planner
