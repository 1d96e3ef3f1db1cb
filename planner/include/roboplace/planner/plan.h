// The result of planning a scene: the placement, the objective and its terms, every pose, the
// solver's record and the verification, and its JSON form (docs/plan-format.md).
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "roboplace/core/ik.h"
#include "roboplace/planner/placement.h"
#include "roboplace/planner/scene.h"
#include "roboplace/planner/verification.h"

namespace roboplace::planner {

enum class PlanStatus { kFeasible, kInfeasible };
const char* ToString(PlanStatus status);

/// One robot at one point of one trajectory.
struct PoseRecord {
  int robot = 0;
  bool at_entry = true;  ///< false: at the target (or an insertion sample).
  double s = 0.0;        ///< 0 = entry, 1 = target.
  bool reachable = false;
  JointVector q = JointVector::Zero();  ///< rad
  IkBranch branch;
  double condition_number = 0.0;    ///< Normalized, >= 1.
  double phi = 0.0;                 ///< Joint-limit term of this pose alone (mean + std of k).
  Vector3 p_WJ5 = Vector3::Zero();  ///< Origin of joint 5 in W.
};

struct TrajectoryRecord {
  std::string name;
  std::vector<PoseRecord> poses;
  double j5_distance = 0.0;  ///< m, smallest over robot pairs (at the entry).
  bool reachable = false;    ///< Every robot has a valid branch on this trajectory.
  std::string failure;       ///< Why not, naming the robot.
};

/// Q and its terms, as in paper eqs. 6-9.
/// A pair of one robot's own bodies that the clearance term counts only below `distance` (less
/// than the margin): the arm's build keeps the two that close at every joint position
/// (CollisionWorld::LimitStructuralPairs).
struct PairLimit {
  std::string body_a;
  std::string body_b;
  double distance = 0.0;  ///< m
};

struct CostBreakdown {
  double Q = 0.0;
  std::vector<double> c;    ///< Mean normalized condition number per robot.
  std::vector<double> phi;  ///< Joint-limit avoidance per robot.
  double e = 0.0;           ///< Mean inverse J5 distance over shared trajectories and robot pairs.
  double clearance = 0.0;   ///< Optional clearance penalty (0 when off).
  std::vector<PairLimit> clearance_limits;  ///< The clearance term's limited pairs (reporting).
  bool feasible = false;
  std::string infeasible_reason;
};

struct SolverRecord {
  std::string name;
  int starts = 0;
  unsigned seed = 0;  ///< The seed of the search that gave this plan.
  /// Searches run (PlanAndVerify plans again while the execution check fails, options.replans).
  int rounds = 1;
  int evaluations = 0;
  double seconds = 0.0;  ///< Wall time: the only non-deterministic field (under "timing").
  std::vector<std::pair<int, double>> history;  ///< (evaluation, best Q so far).
};

struct PlanResult {
  /// kFeasible from Plan(): every pose of the cost model reachable (unverified); from
  /// PlanAndVerify or VerifyIntoPlan (verify.h): that and the execution check passed.
  PlanStatus status = PlanStatus::kInfeasible;
  std::string reason;  ///< Why infeasible ("" when feasible).
  Placement placement;
  CostBreakdown cost;
  std::vector<TrajectoryRecord> trajectories;
  SolverRecord solver;
  std::optional<VerificationResult> verification;
};

/// The plan as JSON (docs/plan-format.md). Deterministic: same plan, same bytes from dump(2);
/// wall times only under the top-level "timing" key.
nlohmann::json PlanToJson(const Scene& scene, const PlanResult& plan);
/// Reads a plan JSON back (for `roboplace check` and `roboplace report`). Throws
/// std::runtime_error naming `source`, the key and the value on bad input.
PlanResult PlanFromJson(const Scene& scene, const nlohmann::json& json, const std::string& source);

/// An input file of the scene whose checksum differs from the one its plan recorded.
struct InputChange {
  std::string path;     ///< As the plan records it: relative to the scene file.
  std::string planned;  ///< SHA-256 (hex) in the plan; "" when the plan does not record it.
  std::string now;      ///< SHA-256 of the file now; "" when the scene no longer reads it.
};

/// The inputs that differ between the plan JSON's "scene.checksums" and the scene as loaded now
/// (Scene::input_checksums), in path order; empty when the plan was made from these very files.
/// A plan without readable checksums records none: every input counts as changed.
std::vector<InputChange> ChangedInputs(const Scene& scene, const nlohmann::json& plan);
/// One line per change, each after `indent`, e.g.
/// "../robots/kr6.urdf: d601ffc5... when planned, 1a2b3c4d... now".
std::string DescribeInputChanges(const std::vector<InputChange>& changes,
                                 const std::string& indent = "");

/// The "verification" object of the plan JSON (docs/plan-format.md); angles in *_deg keys.
nlohmann::json VerificationToJson(const VerificationResult& verification);
/// Inverse of VerificationToJson; throws std::runtime_error naming `source` and the key.
VerificationResult VerificationFromJson(const nlohmann::json& json, const std::string& source);

}  // namespace roboplace::planner
