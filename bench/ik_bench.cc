// Closed-form inverse kinematics of the shipped robots: all branches for one TCP pose, with and
// without the 2 pi copies of wide joint ranges.
#include <benchmark/benchmark.h>

#include <map>
#include <random>
#include <string>
#include <vector>

#include "roboplace/core/ik.h"
#include "roboplace/core/kinematics.h"
#include "roboplace/core/random.h"
#include "roboplace/core/urdf_loader.h"

namespace roboplace {
namespace {

const Robot& ShippedRobot(const std::string& file) {
  static std::map<std::string, Robot> robots;
  auto it = robots.find(file);
  if (it == robots.end()) {
    RobotLoadOptions options;
    options.kinematics_only = true;
    it = robots
             .emplace(file, LoadRobotFromUrdf(std::string(ROBOPLACE_SOURCE_DIR) + "/data/robots/" +
                                                  file + ".urdf",
                                              options))
             .first;
  }
  return it->second;
}

// TCP poses of random configurations within the limits (fixed seed), so every call is reachable.
std::vector<Isometry3> RandomPoses(const Robot& robot, int count) {
  std::mt19937 rng(42);
  std::vector<Isometry3> poses(count);
  for (Isometry3& X_BT : poses) {
    JointVector q;
    for (int k = 0; k < kNumJoints; ++k) {
      q[k] = UniformReal(rng, robot.joint(k).limits.lower, robot.joint(k).limits.upper);
    }
    X_BT = TcpPose(robot, q);
  }
  return poses;
}

void BM_InverseKinematics(benchmark::State& bench, const std::string& file, bool all_turns) {
  const Robot& robot = ShippedRobot(file);
  const std::vector<Isometry3> poses = RandomPoses(robot, 1024);
  IkOptions options;
  options.all_turns = all_turns;
  IkResult result;
  size_t i = 0, solutions = 0;
  for (auto _ : bench) {
    InverseKinematics(robot, poses[i++ & 1023], options, &result);
    solutions += result.solutions.size();
    benchmark::DoNotOptimize(result.solutions.data());
  }
  bench.counters["solutions"] =
      benchmark::Counter(static_cast<double>(solutions), benchmark::Counter::kAvgIterations);
}

// BM_InverseKinematics/<robot> and BM_InverseKinematics/<robot>/all_turns.
const bool kRegistered = [] {
  for (const std::string file : {"kuka_kr6r900sixx", "ur5"}) {
    const std::string name = "BM_InverseKinematics/" + file;
    benchmark::RegisterBenchmark(name.c_str(), BM_InverseKinematics, file, false);
    benchmark::RegisterBenchmark((name + "/all_turns").c_str(), BM_InverseKinematics, file, true);
  }
  return true;
}();

}  // namespace
}  // namespace roboplace
