// The plan and its verification as JSON (docs/plan-format.md): non-finite numbers written as
// null, their key paths recorded.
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

const char* ToString(PlanStatus status) {
  switch (status) {
    case PlanStatus::kFeasible:
      return "feasible";
    case PlanStatus::kInfeasible:
      return "infeasible";
  }
  return "unknown";
}

namespace {

// Numbers go through here: a non-finite value is written as null and its key path recorded, so
// the document never holds NaN or infinity (which JSON cannot carry) and the reader is told.
class Writer {
 public:
  json Number(double value, const std::string& path) {
    if (std::isfinite(value)) return value;
    non_finite_.push_back(path);
    return nullptr;
  }
  json Vector(const double* v, int size, const std::string& path) {
    json out = json::array();
    for (int i = 0; i < size; ++i) out.push_back(Number(v[i], fmt::format("{}[{}]", path, i)));
    return out;
  }
  json Vector(const Vector3& v, const std::string& path) { return Vector(v.data(), 3, path); }
  json Vector(const JointVector& q, const std::string& path) { return Vector(q.data(), 6, path); }
  const std::vector<std::string>& non_finite() const { return non_finite_; }

 private:
  std::vector<std::string> non_finite_;
};

json ClearanceToJson(const ClearanceRecord& c, const std::string& path, Writer* w) {
  return {{"distance", w->Number(c.distance, path + ".distance")},
          {"body_a", c.body_a},
          {"body_b", c.body_b},
          {"s", w->Number(c.s, path + ".s")}};
}

json VerificationToJsonImpl(const VerificationResult& v, Writer* w) {
  json out;
  out["all_pass"] = v.all_pass();
  out["execution_rate"] = w->Number(v.execution_rate, "verification.execution_rate");
  out["min_clearance"] = ClearanceToJson(v.min_clearance, "verification.min_clearance", w);
  json trajectories = json::array();
  for (size_t i = 0; i < v.trajectories.size(); ++i) {
    const TrajectoryCheck& t = v.trajectories[i];
    const std::string path = fmt::format("verification.trajectories[{}]", i);
    json item;
    item["name"] = t.name;
    item["ok"] = t.ok;
    item["failure"] = t.failure;
    item["detail"] = t.detail;
    item["failure_s"] = w->Number(t.failure_s, path + ".failure_s");
    item["failure_robot"] = t.failure_robot;
    item["failure_joint"] = t.failure_joint;
    item["failure_value"] = w->Number(t.failure_value, path + ".failure_value");
    item["failure_bodies"] = t.failure_bodies;
    item["samples"] = t.samples;
    if (!t.fallback.empty()) {
      item["fallback"] = t.fallback;
      item["planned_failure"] = t.planned_failure;
    }
    item["min_clearance"] = ClearanceToJson(t.min_clearance, path + ".min_clearance", w);
    json configurations = json::array();
    for (size_t k = 0; k < t.min_clearance_q.size(); ++k) {
      configurations.push_back(
          w->Vector(t.min_clearance_q[k], fmt::format("{}.min_clearance_q[{}]", path, k)));
    }
    item["min_clearance_q"] = configurations;
    item["j5_distance"] = w->Number(t.j5_distance, path + ".j5_distance");
    item["worst_condition_number"] =
        w->Number(t.worst_condition_number, path + ".worst_condition_number");
    item["min_joint_margin_deg"] =
        w->Number(RadToDeg(t.min_joint_margin), path + ".min_joint_margin_deg");
    json profile = json::array();
    for (size_t k = 0; k < t.clearance_profile.size(); ++k) {
      const std::string p = fmt::format("{}.clearance_profile[{}]", path, k);
      profile.push_back(json::array({w->Number(t.clearance_profile[k].first, p + "[0]"),
                                     w->Number(t.clearance_profile[k].second, p + "[1]")}));
    }
    item["clearance_profile"] = profile;
    trajectories.push_back(item);
  }
  out["trajectories"] = trajectories;
  if (v.robustness) {
    const RobustnessResult& r = *v.robustness;
    out["robustness"] = {
        {"samples", r.samples},
        {"executable_fraction",
         w->Number(r.executable_fraction, "verification.robustness.executable_fraction")},
        {"worst_min_clearance",
         w->Number(r.worst_min_clearance, "verification.robustness.worst_min_clearance")},
        {"translation", w->Number(r.translation, "verification.robustness.translation")},
        {"rotation_deg", w->Number(RadToDeg(r.rotation), "verification.robustness.rotation_deg")},
        {"worst_failure", r.worst_failure}};
  }
  return out;
}

// Reading: every access names the source and the key path.
const char* PointName(const PoseRecord& pose) {
  if (pose.at_entry) return "entry";
  return pose.s >= 1.0 ? "target" : "sample";
}

}  // namespace

json VerificationToJson(const VerificationResult& verification) {
  Writer writer;
  json out = VerificationToJsonImpl(verification, &writer);
  if (!writer.non_finite().empty()) out["non_finite"] = writer.non_finite();
  return out;
}

json PlanToJson(const Scene& scene, const PlanResult& plan) {
  Writer w;
  json out;
  out["format"] = "roboplace-plan";
  out["version"] = 1;
  out["status"] = ToString(plan.status);
  out["reason"] = plan.reason;

  json checksums = json::object();
  for (const auto& [path, sha] : scene.input_checksums) checksums[path] = sha;
  out["scene"] = {{"name", scene.name},
                  {"file", std::filesystem::path(scene.source).filename().string()},
                  {"checksums", checksums}};

  const Weights& k = scene.weights;
  out["weights"] = {{"k1", w.Number(k.k1, "weights.k1")},
                    {"k2", w.Number(k.k2, "weights.k2")},
                    {"k3", w.Number(k.k3, "weights.k3")},
                    {"k_clearance", w.Number(k.k_clearance, "weights.k_clearance")},
                    {"clearance_margin", w.Number(k.clearance_margin, "weights.clearance_margin")}};
  out["options"] = {{"solver", ToString(scene.options.solver)},
                    {"starts", scene.options.starts},
                    {"seed", scene.options.seed},
                    {"roll", ToString(scene.options.roll)},
                    {"insertion_samples", scene.options.insertion_samples},
                    {"replans", scene.options.replans}};

  json robots = json::array();
  for (size_t r = 0; r < scene.robots.size(); ++r) {
    const SceneRobot& robot = scene.robots[r];
    const std::string path = fmt::format("robots[{}]", r);
    json item;
    item["name"] = robot.name;
    item["role"] = ToString(robot.role);
    if (r < plan.placement.base_xy.size()) {
      const Isometry3 X_WB = BasePose(scene, plan.placement, static_cast<int>(r));
      const Vector3 rpy_deg = RpyFromRotation(X_WB.linear()) * (180.0 / kPi);
      item["X_WB"] = {{"xyz", w.Vector(Vector3(X_WB.translation()), path + ".X_WB.xyz")},
                      {"rpy_deg", w.Vector(rpy_deg, path + ".X_WB.rpy_deg")}};
      const std::vector<double>& rolls = plan.placement.roll[r];
      if (scene.options.roll == RollMode::kPerRobot && rolls.size() == 1) {
        item["roll_deg"] = w.Number(RadToDeg(rolls[0]), path + ".roll_deg");
      } else {
        json list = json::array();
        for (size_t i = 0; i < rolls.size(); ++i) {
          list.push_back(w.Number(RadToDeg(rolls[i]), fmt::format("{}.roll_deg[{}]", path, i)));
        }
        item["roll_deg"] = list;
      }
    }
    item["characteristic_length"] =
        w.Number(robot.characteristic_length, path + ".characteristic_length");
    robots.push_back(item);
  }
  out["robots"] = robots;

  const CostBreakdown& cost = plan.cost;
  out["cost"] = {{"Q", w.Number(cost.Q, "cost.Q")},
                 {"c", w.Vector(cost.c.data(), static_cast<int>(cost.c.size()), "cost.c")},
                 {"phi", w.Vector(cost.phi.data(), static_cast<int>(cost.phi.size()), "cost.phi")},
                 {"e", w.Number(cost.e, "cost.e")},
                 {"clearance", w.Number(cost.clearance, "cost.clearance")},
                 {"feasible", cost.feasible}};
  if (!cost.clearance_limits.empty()) {
    json limits = json::array();
    for (size_t i = 0; i < cost.clearance_limits.size(); ++i) {
      const PairLimit& limit = cost.clearance_limits[i];
      limits.push_back(
          {{"body_a", limit.body_a},
           {"body_b", limit.body_b},
           {"distance",
            w.Number(limit.distance, fmt::format("cost.clearance_limits[{}].distance", i))}});
    }
    out["cost"]["clearance_limits"] = limits;
  }

  json trajectories = json::array();
  for (size_t i = 0; i < plan.trajectories.size(); ++i) {
    const TrajectoryRecord& t = plan.trajectories[i];
    const std::string path = fmt::format("trajectories[{}]", i);
    json item;
    item["name"] = t.name;
    item["reachable"] = t.reachable;
    item["failure"] = t.failure;
    item["j5_distance"] = scene.robots.size() >= 2 && t.reachable
                              ? w.Number(t.j5_distance, path + ".j5_distance")
                              : json(nullptr);
    json poses = json::array();
    for (size_t j = 0; j < t.poses.size(); ++j) {
      const PoseRecord& p = t.poses[j];
      const std::string pose_path = fmt::format("{}.poses[{}]", path, j);
      json pose;
      pose["robot"] = p.robot >= 0 && p.robot < static_cast<int>(scene.robots.size())
                          ? json(scene.robots[p.robot].name)
                          : json(p.robot);
      pose["point"] = PointName(p);
      pose["s"] = w.Number(p.s, pose_path + ".s");
      pose["reachable"] = p.reachable;
      if (p.reachable) {
        pose["q"] = w.Vector(p.q, pose_path + ".q");
        pose["branch"] = ToString(p.branch);
        pose["condition_number"] = w.Number(p.condition_number, pose_path + ".condition_number");
        pose["inverse_condition_number"] =
            w.Number(p.condition_number > 0.0 ? 1.0 / p.condition_number : 0.0,
                     pose_path + ".inverse_condition_number");
        pose["phi"] = w.Number(p.phi, pose_path + ".phi");
        pose["p_WJ5"] = w.Vector(p.p_WJ5, pose_path + ".p_WJ5");
      }
      poses.push_back(pose);
    }
    item["poses"] = poses;
    trajectories.push_back(item);
  }
  out["trajectories"] = trajectories;

  json history = json::array();
  for (size_t h = 0; h < plan.solver.history.size(); ++h) {
    history.push_back(json::array(
        {plan.solver.history[h].first,
         w.Number(plan.solver.history[h].second, fmt::format("solver.history[{}][1]", h))}));
  }
  out["solver"] = {{"name", plan.solver.name},
                   {"starts", plan.solver.starts},
                   {"seed", plan.solver.seed},
                   {"rounds", plan.solver.rounds},
                   {"evaluations", plan.solver.evaluations},
                   {"history", history}};
  // Wall time is the one field that differs between runs: kept apart so that the rest of the
  // document is byte-identical for the same inputs and seed.
  out["timing"] = {{"solver_seconds", w.Number(plan.solver.seconds, "timing.solver_seconds")}};

  if (plan.verification) out["verification"] = VerificationToJsonImpl(*plan.verification, &w);
  if (!w.non_finite().empty()) out["non_finite"] = w.non_finite();
  return out;
}

}  // namespace roboplace::planner
