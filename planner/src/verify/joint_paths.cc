// The joint paths of the execution check (export.h): the samples the check evaluated, recorded
// by the checker itself, named as in the cell URDF.
#include <fmt/format.h>

#include "roboplace/planner/export.h"
#include "verify/trajectory_checker.h"

namespace roboplace::planner {

std::vector<TrajectoryJointPath> RecordJointPaths(const Scene& scene, const PlanResult& plan) {
  verification::CheckPlanMatchesScene(scene, plan);
  CollisionWorld world(scene);
  std::vector<std::vector<verification::SampleRecord>> samples;
  const VerificationResult result =
      verification::VerifyRecordingSamples(scene, plan, &world, &samples);
  std::vector<TrajectoryJointPath> paths;
  for (std::size_t i = 0; i < result.trajectories.size(); ++i) {
    const TrajectoryCheck& check = result.trajectories[i];
    TrajectoryJointPath& path = paths.emplace_back();
    path.trajectory = check.name;
    path.ok = check.ok;
    path.failure = check.ok ? "" : check.failure + ": " + check.detail;
    path.fallback = check.fallback;
    for (int r = 0; r < static_cast<int>(scene.robots.size()); ++r) {
      RobotJointPath& robot = path.robots.emplace_back();
      robot.robot = scene.robots[r].name;
      for (const ChainJoint& joint : scene.robots[r].robot->joints()) {
        robot.joint_names.push_back(CellName(scene, r, joint.name));
      }
      for (const verification::SampleRecord& sample : samples[i]) {
        robot.samples.push_back({sample.s, sample.q[r]});
      }
    }
  }
  return paths;
}

std::string JointPathCsv(const TrajectoryJointPath& path, int r) {
  const RobotJointPath& robot = path.robots.at(r);
  std::string csv = "s";
  for (const std::string& name : robot.joint_names) csv += "," + name;
  csv += "\n";
  for (const JointSample& sample : robot.samples) {
    csv += fmt::format("{}", sample.s);
    for (int k = 0; k < kNumJoints; ++k) csv += fmt::format(",{}", sample.q[k]);
    csv += "\n";
  }
  return csv;
}

nlohmann::json JointPathToJson(const TrajectoryJointPath& path) {
  nlohmann::json robots = nlohmann::json::array();
  for (const RobotJointPath& robot : path.robots) {
    nlohmann::json samples = nlohmann::json::array();
    for (const JointSample& sample : robot.samples) {
      samples.push_back(
          {{"s", sample.s},
           {"q", std::vector<double>(sample.q.data(), sample.q.data() + kNumJoints)}});
    }
    robots.push_back(
        {{"robot", robot.robot}, {"joint_names", robot.joint_names}, {"samples", samples}});
  }
  return {{"trajectory", path.trajectory}, {"ok", path.ok}, {"failure", path.failure},
          {"fallback", path.fallback},     {"unit", "rad"}, {"robots", robots}};
}

}  // namespace roboplace::planner
