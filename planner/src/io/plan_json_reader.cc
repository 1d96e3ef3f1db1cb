// Reading a plan and its verification back from JSON, with messages naming the key path, and
// the inputs that changed since it was written.
#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <stdexcept>

#include "input_checks.h"
#include "roboplace/planner/plan.h"

namespace roboplace::planner {

using nlohmann::json;

namespace {

// Reading: every access names the source and the key path.
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void Fail(const std::string& path, const std::string& what) const {
    throw std::runtime_error(source_ + ": " + (path.empty() ? "" : path + ": ") + what);
  }

  const json& Get(const json& object, const char* key, const std::string& path) const {
    if (!object.is_object()) Fail(path, "expected an object");
    const auto it = object.find(key);
    if (it == object.end()) Fail(path, std::string("missing key '") + key + "'");
    return *it;
  }

  bool Has(const json& object, const char* key) const {
    return object.is_object() && object.contains(key) && !object.at(key).is_null();
  }

  // null reads as NaN only where the writer may have put a non-finite number; callers decide.
  double Number(const json& value, const std::string& path) const {
    if (value.is_null()) return std::nan("");
    if (!value.is_number()) Fail(path, "expected a number, got " + value.dump());
    return value.get<double>();
  }

  double Number(const json& object, const char* key, const std::string& path) const {
    return Number(Get(object, key, path), path + "." + key);
  }

  int Integer(const json& object, const char* key, const std::string& path) const {
    const json& value = Get(object, key, path);
    if (!value.is_number_integer())
      Fail(path + "." + key, "expected an integer, got " + value.dump());
    // Through int64: a uint64 above INT64_MAX reads negative and is refused below too.
    const auto wide = value.get<std::int64_t>();
    if (wide < std::numeric_limits<int>::min() || wide > std::numeric_limits<int>::max()) {
      Fail(path + "." + key, "integer out of range, got " + value.dump());
    }
    return static_cast<int>(wide);
  }

  std::string String(const json& object, const char* key, const std::string& path) const {
    const json& value = Get(object, key, path);
    if (!value.is_string()) Fail(path + "." + key, "expected a string, got " + value.dump());
    return value.get<std::string>();
  }

  bool Bool(const json& object, const char* key, const std::string& path) const {
    const json& value = Get(object, key, path);
    if (!value.is_boolean()) Fail(path + "." + key, "expected true or false, got " + value.dump());
    return value.get<bool>();
  }

  const json& Array(const json& object, const char* key, const std::string& path) const {
    const json& value = Get(object, key, path);
    if (!value.is_array()) Fail(path + "." + key, "expected a list, got " + value.dump());
    return value;
  }

  template <int N>
  Eigen::Matrix<double, N, 1> Vector(const json& object, const char* key,
                                     const std::string& path) const {
    const json& value = Array(object, key, path);
    if (value.size() != N) {
      Fail(path + "." + key, fmt::format("expected {} numbers, got {}", N, value.size()));
    }
    Eigen::Matrix<double, N, 1> v;
    for (int i = 0; i < N; ++i) v[i] = Number(value[i], fmt::format("{}.{}[{}]", path, key, i));
    return v;
  }

  ClearanceRecord Clearance(const json& value, const std::string& path) const {
    ClearanceRecord c;
    c.distance = Number(value, "distance", path);
    c.body_a = String(value, "body_a", path);
    c.body_b = String(value, "body_b", path);
    c.s = Number(value, "s", path);
    return c;
  }

 private:
  std::string source_;
};

VerificationResult VerificationFromJsonImpl(const json& v, const Reader& in,
                                            const std::string& root) {
  VerificationResult out;
  out.execution_rate = in.Number(v, "execution_rate", root);
  out.min_clearance = in.Clearance(in.Get(v, "min_clearance", root), root + ".min_clearance");
  const json& trajectories = in.Array(v, "trajectories", root);
  for (size_t i = 0; i < trajectories.size(); ++i) {
    const json& item = trajectories[i];
    const std::string path = fmt::format("{}.trajectories[{}]", root, i);
    TrajectoryCheck t;
    t.name = in.String(item, "name", path);
    t.ok = in.Bool(item, "ok", path);
    t.failure = in.String(item, "failure", path);
    t.detail = in.String(item, "detail", path);
    t.failure_s = in.Number(item, "failure_s", path);
    if (in.Has(item, "failure_robot")) t.failure_robot = in.String(item, "failure_robot", path);
    if (in.Has(item, "failure_joint")) t.failure_joint = in.Integer(item, "failure_joint", path);
    if (in.Has(item, "failure_value")) t.failure_value = in.Number(item, "failure_value", path);
    if (in.Has(item, "failure_bodies")) {
      for (const json& body : in.Array(item, "failure_bodies", path)) {
        if (!body.is_string()) in.Fail(path + ".failure_bodies", "expected names");
        t.failure_bodies.push_back(body.get<std::string>());
      }
    }
    if (in.Has(item, "samples")) t.samples = in.Integer(item, "samples", path);
    if (in.Has(item, "fallback")) t.fallback = in.String(item, "fallback", path);
    if (in.Has(item, "planned_failure"))
      t.planned_failure = in.String(item, "planned_failure", path);
    t.min_clearance = in.Clearance(in.Get(item, "min_clearance", path), path + ".min_clearance");
    const json& configurations = in.Array(item, "min_clearance_q", path);
    for (size_t k = 0; k < configurations.size(); ++k) {
      const std::string p = fmt::format("{}.min_clearance_q[{}]", path, k);
      if (!configurations[k].is_array() || configurations[k].size() != 6) {
        in.Fail(p, "expected 6 numbers");
      }
      JointVector q;
      for (int j = 0; j < 6; ++j) q[j] = in.Number(configurations[k][j], p);
      t.min_clearance_q.push_back(q);
    }
    t.j5_distance = in.Number(item, "j5_distance", path);
    t.worst_condition_number = in.Number(item, "worst_condition_number", path);
    t.min_joint_margin = DegToRad(in.Number(item, "min_joint_margin_deg", path));
    const json& profile = in.Array(item, "clearance_profile", path);
    for (size_t k = 0; k < profile.size(); ++k) {
      const std::string p = fmt::format("{}.clearance_profile[{}]", path, k);
      if (!profile[k].is_array() || profile[k].size() != 2) in.Fail(p, "expected [s, distance]");
      t.clearance_profile.emplace_back(in.Number(profile[k][0], p), in.Number(profile[k][1], p));
    }
    out.trajectories.push_back(std::move(t));
  }
  if (in.Has(v, "robustness")) {
    const json& r = v.at("robustness");
    const std::string path = root + ".robustness";
    RobustnessResult robustness;
    robustness.samples = in.Integer(r, "samples", path);
    robustness.executable_fraction = in.Number(r, "executable_fraction", path);
    robustness.worst_min_clearance = in.Number(r, "worst_min_clearance", path);
    robustness.translation = in.Number(r, "translation", path);
    robustness.rotation = DegToRad(in.Number(r, "rotation_deg", path));
    robustness.worst_failure = in.String(r, "worst_failure", path);
    out.robustness = robustness;
  }
  return out;
}

}  // namespace

VerificationResult VerificationFromJson(const json& json_value, const std::string& source) {
  return VerificationFromJsonImpl(json_value, Reader(source), "verification");
}

std::vector<InputChange> ChangedInputs(const Scene& scene, const json& plan) {
  std::map<std::string, std::string> planned;
  if (plan.is_object() && plan.contains("scene") && plan["scene"].is_object() &&
      plan["scene"].contains("checksums") && plan["scene"]["checksums"].is_object()) {
    for (const auto& [path, sha] : plan["scene"]["checksums"].items()) {
      planned[path] = sha.is_string() ? sha.get<std::string>() : std::string();
    }
  }
  std::vector<InputChange> changes;
  auto p = planned.begin();
  auto n = scene.input_checksums.begin();
  // Both maps are sorted by path: one merge.
  while (p != planned.end() || n != scene.input_checksums.end()) {
    if (n == scene.input_checksums.end() || (p != planned.end() && p->first < n->first)) {
      changes.push_back({p->first, p->second, ""});
      ++p;
    } else if (p == planned.end() || n->first < p->first) {
      changes.push_back({n->first, "", n->second});
      ++n;
    } else {
      if (p->second != n->second) changes.push_back({p->first, p->second, n->second});
      ++p, ++n;
    }
  }
  return changes;
}

std::string DescribeInputChanges(const std::vector<InputChange>& changes,
                                 const std::string& indent) {
  auto shortened = [](const std::string& sha) { return sha.substr(0, 8) + "..."; };
  std::string text;
  for (const InputChange& change : changes) {
    text += indent;
    if (change.planned.empty()) {
      text += change.path + ": not recorded in the plan\n";
    } else if (change.now.empty()) {
      text += change.path + ": read by the plan's scene, no longer by this one\n";
    } else {
      text += fmt::format("{}: {} when planned, {} now\n", change.path, shortened(change.planned),
                          shortened(change.now));
    }
  }
  return text;
}

PlanResult PlanFromJson(const Scene& scene, const json& j, const std::string& source) {
  const Reader in(source);
  if (!j.is_object()) in.Fail("", "expected a JSON object (a roboplace plan)");
  PlanResult plan;
  const std::string status = in.String(j, "status", "");
  if (status == "feasible") {
    plan.status = PlanStatus::kFeasible;
  } else if (status == "infeasible") {
    plan.status = PlanStatus::kInfeasible;
  } else {
    in.Fail("status", "expected 'feasible' or 'infeasible', got '" + status + "'");
  }
  if (in.Has(j, "reason")) plan.reason = in.String(j, "reason", "");

  const json& robots = in.Array(j, "robots", "");
  if (robots.size() != scene.robots.size()) {
    in.Fail("robots", fmt::format("the plan has {} robots, the scene '{}' has {}", robots.size(),
                                  scene.name, scene.robots.size()));
  }
  const int T = static_cast<int>(scene.trajectories.size());
  for (size_t r = 0; r < robots.size(); ++r) {
    const std::string path = fmt::format("robots[{}]", r);
    const std::string name = in.String(robots[r], "name", path);
    if (name != scene.robots[r].name) {
      in.Fail(path + ".name", fmt::format("'{}' does not match the scene's robot '{}'", name,
                                          scene.robots[r].name));
    }
    const json& X_WB = in.Get(robots[r], "X_WB", path);
    const Vector3 xyz = in.Vector<3>(X_WB, "xyz", path + ".X_WB");
    if (!xyz.allFinite()) in.Fail(path + ".X_WB.xyz", "not finite");
    if (xyz.cwiseAbs().maxCoeff() > kMaxInputMagnitude) {
      in.Fail(path + ".X_WB.xyz",
              fmt::format("out of range: magnitude above {:g}, got [{}, {}, {}]",
                          kMaxInputMagnitude, xyz.x(), xyz.y(), xyz.z()));
    }
    plan.placement.base_xy.emplace_back(xyz.x(), xyz.y());
    const json& roll = in.Get(robots[r], "roll_deg", path);
    std::vector<double> rolls;
    if (roll.is_array()) {
      for (size_t i = 0; i < roll.size(); ++i) {
        rolls.push_back(DegToRad(in.Number(roll[i], fmt::format("{}.roll_deg[{}]", path, i))));
      }
    } else {
      rolls.push_back(DegToRad(in.Number(roll, path + ".roll_deg")));
    }
    const size_t expected = scene.options.roll == RollMode::kPerRobot ? 1 : static_cast<size_t>(T);
    if (rolls.size() != expected) {
      in.Fail(path + ".roll_deg",
              fmt::format("expected {} roll angle{} (roll mode {}), got {}", expected,
                          expected == 1 ? "" : "s", ToString(scene.options.roll), rolls.size()));
    }
    for (double a : rolls) {
      if (!std::isfinite(a)) in.Fail(path + ".roll_deg", "not finite");
    }
    plan.placement.roll.push_back(rolls);
  }

  const json& cost = in.Get(j, "cost", "");
  plan.cost.Q = in.Number(cost, "Q", "cost");
  for (const json& v : in.Array(cost, "c", "cost")) plan.cost.c.push_back(in.Number(v, "cost.c"));
  for (const json& v : in.Array(cost, "phi", "cost")) {
    plan.cost.phi.push_back(in.Number(v, "cost.phi"));
  }
  plan.cost.e = in.Number(cost, "e", "cost");
  if (in.Has(cost, "clearance")) plan.cost.clearance = in.Number(cost, "clearance", "cost");
  if (in.Has(cost, "feasible")) plan.cost.feasible = in.Bool(cost, "feasible", "cost");
  if (in.Has(cost, "clearance_limits")) {
    const json& limits = in.Array(cost, "clearance_limits", "cost");
    for (size_t i = 0; i < limits.size(); ++i) {
      const std::string path = fmt::format("cost.clearance_limits[{}]", i);
      plan.cost.clearance_limits.push_back(PairLimit{in.String(limits[i], "body_a", path),
                                                     in.String(limits[i], "body_b", path),
                                                     in.Number(limits[i], "distance", path)});
    }
  }
  plan.cost.infeasible_reason = plan.reason;

  const json& trajectories = in.Array(j, "trajectories", "");
  for (size_t i = 0; i < trajectories.size(); ++i) {
    const json& item = trajectories[i];
    const std::string path = fmt::format("trajectories[{}]", i);
    TrajectoryRecord t;
    t.name = in.String(item, "name", path);
    if (scene.FindTrajectory(t.name) < 0) {
      in.Fail(path + ".name", "no trajectory '" + t.name + "' in scene '" + scene.name + "'");
    }
    t.reachable = in.Has(item, "reachable") ? in.Bool(item, "reachable", path) : true;
    if (in.Has(item, "failure")) t.failure = in.String(item, "failure", path);
    t.j5_distance = in.Has(item, "j5_distance") ? in.Number(item, "j5_distance", path) : 0.0;
    const json& poses = in.Array(item, "poses", path);
    for (size_t k = 0; k < poses.size(); ++k) {
      const json& pose = poses[k];
      const std::string pose_path = fmt::format("{}.poses[{}]", path, k);
      PoseRecord p;
      const json& robot = in.Get(pose, "robot", pose_path);
      if (robot.is_string()) {
        p.robot = scene.FindRobot(robot.get<std::string>());
        if (p.robot < 0) in.Fail(pose_path + ".robot", "unknown robot " + robot.dump());
      } else if (robot.is_number_integer()) {
        const auto index = robot.get<std::int64_t>();
        if (index < 0 || index >= static_cast<std::int64_t>(scene.robots.size())) {
          in.Fail(
              pose_path + ".robot",
              fmt::format("robot index {} out of range (the scene has {} robot{})", robot.dump(),
                          scene.robots.size(), scene.robots.size() == 1 ? "" : "s"));
        }
        p.robot = static_cast<int>(index);
      } else {
        in.Fail(pose_path + ".robot", "expected a robot name, got " + robot.dump());
      }
      const std::string point = in.String(pose, "point", pose_path);
      if (point != "entry" && point != "target" && point != "sample") {
        in.Fail(pose_path + ".point", "expected entry, target or sample, got '" + point + "'");
      }
      p.at_entry = point == "entry";
      p.s = in.Has(pose, "s") ? in.Number(pose, "s", pose_path) : (p.at_entry ? 0.0 : 1.0);
      if (!(p.s >= 0.0 && p.s <= 1.0)) {
        in.Fail(pose_path + ".s", fmt::format("must be in [0, 1], got {}", p.s));
      }
      p.reachable = in.Has(pose, "reachable") ? in.Bool(pose, "reachable", pose_path) : true;
      if (p.reachable) {
        p.q = in.Vector<6>(pose, "q", pose_path);
        for (int joint = 0; joint < 6; ++joint) {
          if (!std::isfinite(p.q[joint]) || std::abs(p.q[joint]) > kMaxInputMagnitude) {
            in.Fail(
                fmt::format("{}.q[{}]", pose_path, joint),
                fmt::format("must be a finite joint angle (rad), got {}", pose["q"][joint].dump()));
          }
        }
        try {
          p.branch = ParseIkBranch(in.String(pose, "branch", pose_path));
        } catch (const std::invalid_argument& e) {
          in.Fail(pose_path + ".branch", e.what());
        }
        p.condition_number = in.Number(pose, "condition_number", pose_path);
        if (in.Has(pose, "phi")) p.phi = in.Number(pose, "phi", pose_path);
        p.p_WJ5 = in.Vector<3>(pose, "p_WJ5", pose_path);
      }
      t.poses.push_back(p);
    }
    plan.trajectories.push_back(std::move(t));
  }

  if (in.Has(j, "solver")) {
    const json& solver = j.at("solver");
    plan.solver.name = in.String(solver, "name", "solver");
    plan.solver.starts = in.Integer(solver, "starts", "solver");
    if (in.Has(solver, "seed")) {
      const json& seed = solver.at("seed");
      if (!seed.is_number_unsigned() || seed.get<std::uint64_t>() > 4294967295ULL) {
        in.Fail("solver.seed", "expected an integer 0 .. 4294967295, got " + seed.dump());
      }
      plan.solver.seed = static_cast<unsigned>(seed.get<std::uint64_t>());
    }
    if (in.Has(solver, "rounds")) {
      plan.solver.rounds = in.Integer(solver, "rounds", "solver");
      if (plan.solver.rounds < 1) {
        in.Fail("solver.rounds", fmt::format("expected at least 1, got {}", plan.solver.rounds));
      }
    }
    plan.solver.evaluations = in.Integer(solver, "evaluations", "solver");
    if (in.Has(solver, "history")) {
      for (const json& entry : in.Array(solver, "history", "solver")) {
        if (!entry.is_array() || entry.size() != 2 || !entry[0].is_number_integer()) {
          in.Fail("solver.history", "expected [evaluation, Q] pairs, got " + entry.dump());
        }
        if (entry[0].get<std::int64_t>() < 0 ||
            entry[0].get<std::int64_t>() > std::numeric_limits<int>::max()) {
          in.Fail("solver.history", "evaluation count out of range, got " + entry.dump());
        }
        plan.solver.history.emplace_back(entry[0].get<int>(),
                                         in.Number(entry[1], "solver.history"));
      }
    }
  }
  if (in.Has(j, "timing") && in.Has(j.at("timing"), "solver_seconds")) {
    plan.solver.seconds = in.Number(j.at("timing"), "solver_seconds", "timing");
  }
  if (in.Has(j, "verification")) {
    plan.verification = VerificationFromJsonImpl(j.at("verification"), in, "verification");
  }
  return plan;
}

}  // namespace roboplace::planner
