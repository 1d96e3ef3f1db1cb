// Forward kinematics + Jacobian and the normalized condition number of the shipped robots.
#include <benchmark/benchmark.h>

#include <map>
#include <random>
#include <vector>

#include "roboplace/core/conditioning.h"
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

std::vector<JointVector> RandomConfigurations(const Robot& robot, int count) {
  std::mt19937 rng(42);
  std::vector<JointVector> qs(count);
  for (JointVector& q : qs) {
    for (int k = 0; k < 6; ++k) {
      q[k] = UniformReal(rng, robot.joint(k).limits.lower, robot.joint(k).limits.upper);
    }
  }
  return qs;
}

void BM_ForwardKinematicsJacobian(benchmark::State& bench, const std::string& file) {
  const Robot& robot = ShippedRobot(file);
  const std::vector<JointVector> qs = RandomConfigurations(robot, 1024);
  KinematicState state;
  size_t i = 0;
  for (auto _ : bench) {
    ForwardKinematics(robot, qs[i++ & 1023], &state);
    Jacobian J = TcpJacobian(state);
    benchmark::DoNotOptimize(J);
  }
}

void BM_ConditionNumber(benchmark::State& bench, const std::string& file) {
  const Robot& robot = ShippedRobot(file);
  const std::vector<JointVector> qs = RandomConfigurations(robot, 1024);
  std::vector<Jacobian> Js(qs.size());
  KinematicState state;
  for (size_t i = 0; i < qs.size(); ++i) {
    ForwardKinematics(robot, qs[i], &state);
    Js[i] = NormalizedJacobian(TcpJacobian(state), 0.4);
  }
  size_t i = 0;
  for (auto _ : bench) {
    double c = ConditionNumber(Js[i++ & 1023]);
    benchmark::DoNotOptimize(c);
  }
}

BENCHMARK_CAPTURE(BM_ForwardKinematicsJacobian, kuka_kr6r900sixx, "kuka_kr6r900sixx");
BENCHMARK_CAPTURE(BM_ForwardKinematicsJacobian, ur5, "ur5");
BENCHMARK_CAPTURE(BM_ConditionNumber, kuka_kr6r900sixx, "kuka_kr6r900sixx");
BENCHMARK_CAPTURE(BM_ConditionNumber, ur5, "ur5");

}  // namespace
}  // namespace roboplace
