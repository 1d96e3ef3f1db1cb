// The planner's hot path and whole plans on the shipped scenes: one evaluation of Q (what the
// optimizer calls thousands of times per plan), with and without the FCL clearance term, one
// full plan, and the verification of a plan.
//
//   roboplace_bench --benchmark_filter='Cost|Plan|Verify'
// Figures go to docs/benchmarks.md, never into assertions.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "collision/geometry.h"
#include "roboplace/core/random.h"
#include "roboplace/core/urdf_loader.h"
#include "roboplace/planner/collision_world.h"
#include "roboplace/planner/cost.h"
#include "roboplace/planner/optimizer.h"
#include "roboplace/planner/placement.h"
#include "roboplace/planner/scene.h"
#include "roboplace/planner/verify.h"
#include "search/roll_search.h"

namespace roboplace::planner {
namespace {

// A shipped scene, planned and verified on one thread (the targets are single-threaded).
const Scene& ShippedScene(const std::string& name) {
  static std::map<std::string, Scene> scenes;
  auto it = scenes.find(name);
  if (it == scenes.end()) {
    Scene scene = LoadScene(std::string(ROBOPLACE_SOURCE_DIR) + "/data/scenes/" + name + ".yaml");
    scene.options.threads = 1;
    it = scenes.emplace(name, std::move(scene)).first;
  }
  return it->second;
}

// The scene as the paper poses it: one roll per robot, no clearance term, the joint margin the
// check asks (none of our planning margin).
Scene PaperScene(const std::string& name) {
  Scene scene = ShippedScene(name);
  scene.options.roll = RollMode::kPerRobot;
  scene.weights.k_clearance = 0.0;
  scene.options.planning_joint_margin.reset();
  return scene;
}

// The plan of a scene, computed once per process (the point every evaluation starts from).
const PlanResult& PlanOf(const std::string& key, const Scene& scene) {
  static std::map<std::string, PlanResult> plans;
  auto it = plans.find(key);
  if (it == plans.end()) it = plans.emplace(key, Plan(scene)).first;
  return it->second;
}

// Q at the planned placement: IK, FK, Jacobian, condition number, phi and e at every pose (the
// paper's cost). Range(0) = 1 adds the FCL clearance term at every insertion pose.
void BM_CostEvaluation(benchmark::State& state) {
  const bool clearance = state.range(0) != 0;
  Scene scene = PaperScene("phantom_dual_kr6");
  if (clearance) scene.weights.k_clearance = 100.0;
  const PlanResult& plan = PlanOf(clearance ? "paper+clearance" : "paper", scene);
  const CostModel model(scene, clearance ? MakeClearanceTerm(scene) : nullptr);
  auto workspace = model.MakeWorkspace();
  // Two points a micrometre apart, in turn: every evaluation works in full (a workspace does not
  // recompute a robot-trajectory pair whose inputs it has just seen).
  const std::vector<double> x = Pack(plan.placement);
  std::vector<double> nudged = x;
  for (double& v : nudged) v += 1e-6;
  const double* points[2] = {x.data(), nudged.data()};
  int turn = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(model.Evaluate(points[turn], workspace.get()));
    turn ^= 1;
  }
  state.counters["poses"] = model.num_poses();
  state.SetLabel(clearance ? "6 variables, with FCL clearance" : "6 variables, paper's Q");
}
BENCHMARK(BM_CostEvaluation)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// The grid-roll table (CostModel::SelectGridRolls) at the bases of the scene's plan, moved by a
// micrometre in turn so that every call builds it anew: what one evaluation of the projected
// search costs. Range(0): 0 = the default scene (two robots, 12 rolls, 144 combinations per
// trajectory), 1 = three_robots (24 rolls, 13 824 combinations).
void BM_SelectGridRolls(benchmark::State& state) {
  const char* name = state.range(0) == 0 ? "phantom_dual_kr6" : "three_robots";
  const Scene& scene = ShippedScene(name);
  const PlanResult& plan = PlanOf(name, scene);
  const CostModel model(scene, MakeClearanceTerm(scene));
  auto workspace = model.MakeWorkspace();
  const std::vector<double> x = Pack(plan.placement);
  std::vector<double> nudged = x;
  for (std::size_t i = 0; i < 2 * scene.robots.size(); ++i) nudged[i] += 1e-6;
  const std::vector<double>* points[2] = {&x, &nudged};
  std::vector<double> trial;
  int turn = 0;
  for (auto _ : state) {
    trial = *points[turn];
    benchmark::DoNotOptimize(model.SelectGridRolls(trial.data(), RollGrid(scene), workspace.get()));
    turn ^= 1;
  }
  state.counters["grid"] = RollGrid(scene);
  state.SetLabel(name);
}
BENCHMARK(BM_SelectGridRolls)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// A whole plan (regions, multi-start, local searches), single scene, default options.
// Range(0): 0 = the paper's problem (6 variables, no clearance), 1 = the shipped default scene
// (per-trajectory rolls, clearance term).
void BM_Plan(benchmark::State& state) {
  const Scene scene =
      state.range(0) == 0 ? PaperScene("phantom_dual_kr6") : ShippedScene("phantom_dual_kr6");
  int evaluations = 0;
  for (auto _ : state) {
    const PlanResult plan = Plan(scene);
    evaluations = plan.solver.evaluations;
    benchmark::DoNotOptimize(plan.cost.Q);
  }
  state.counters["evaluations"] = evaluations;
  state.SetLabel(state.range(0) == 0 ? "paper's problem" : "shipped default scene");
}
BENCHMARK(BM_Plan)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(5);

// The folder of the vendor URDFs (../shared/vendor-urdf), with ROS_PACKAGE_PATH set to it for
// their package:// meshes; "" with the benchmark skipped when it is absent.
std::string VendorUrdfDir(benchmark::State& state) {
  const std::string vendor = std::string(ROBOPLACE_SOURCE_DIR) + "/../shared/vendor-urdf";
  if (!std::ifstream(vendor + "/kuka_kr6_support/urdf/kr6r900sixx.urdf")) {
    state.SkipWithError("no ../shared/vendor-urdf");
    return "";
  }
  setenv("ROS_PACKAGE_PATH", vendor.c_str(), 1);
  return vendor;
}

// Verification of the default plan: every trajectory, insertion sampled at 1 mm, full-link FCL
// clearance. Range(0): 0 = without the registration-error samples, 1 = with the scene's 32.
// Range(1): 0 = the shipped primitive geometry, 1 = the vendor's KR6 R900 collision meshes
// (ROS-Industrial kuka_kr6_support, from ../shared/vendor-urdf; skipped when absent), their
// hulls, polytopes and BVHs made before the loop (once per process: BM_PrepareMeshes); the
// collision world is built in each iteration.
void BM_Verify(benchmark::State& state) {
  Scene scene = ShippedScene("phantom_dual_kr6");
  const PlanResult& plan = PlanOf("default", ShippedScene("phantom_dual_kr6"));
  if (state.range(0) == 0) scene.verification.robustness_samples = 0;
  if (state.range(1) == 1) {
    const std::string vendor = VendorUrdfDir(state);
    if (vendor.empty()) return;
    const std::string urdf = vendor + "/kuka_kr6_support/urdf/kr6r900sixx.urdf";
    for (SceneRobot& robot : scene.robots) {
      RobotLoadOptions options;
      options.package_paths = {vendor};
      options.tool_file = robot.tool_path;
      robot.robot = std::make_shared<const Robot>(LoadRobotFromUrdf(urdf, options));
    }
  }
  double execution_rate = 0.0;
  if (state.range(1) == 1) {
    const CollisionWorld prepared(scene);
    benchmark::DoNotOptimize(prepared.num_bodies());
  }
  for (auto _ : state) {
    execution_rate = VerifyPlan(scene, plan).execution_rate;
    benchmark::DoNotOptimize(execution_rate);
  }
  state.counters["execution_rate"] = execution_rate;
  state.SetLabel(std::string(state.range(1) == 0 ? "primitives" : "vendor meshes") +
                 (state.range(0) == 0 ? "" : ", 32 robustness samples"));
}
BENCHMARK(BM_Verify)
    ->Args({0, 0})
    ->Args({1, 0})
    ->Args({0, 1})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);

// What a process does once per mesh before its first world: the hull, its coarse hull and
// adjacency, the bounding polytope (MakeMeshGeometry), and the BVH of a mesh that is not its own
// hull, for the KR6 R900's collision meshes (skipped without ../shared/vendor-urdf).
void BM_PrepareMeshes(benchmark::State& state) {
  const std::string vendor = VendorUrdfDir(state);
  if (vendor.empty()) return;
  RobotLoadOptions options;
  options.package_paths = {vendor};
  const Robot robot =
      LoadRobotFromUrdf(vendor + "/kuka_kr6_support/urdf/kr6r900sixx.urdf", options);
  std::vector<std::shared_ptr<const TriangleMesh>> meshes;
  long vertices = 0;
  for (const ChainLink& link : robot.links()) {
    for (const PlacedShape& placed : link.collision) {
      if (placed.shape.kind != ShapeKind::kMesh || !placed.shape.mesh) continue;
      meshes.push_back(placed.shape.mesh);
      vertices += static_cast<long>(placed.shape.mesh->vertices.size());
    }
  }
  for (auto _ : state) {
    for (const auto& mesh : meshes) {
      const collision::MeshGeometryCache made = collision::MakeMeshGeometry(mesh);
      benchmark::DoNotOptimize(made.hull.get());
      if (!made.convex) benchmark::DoNotOptimize(collision::MakeMesh(*mesh).get());
    }
  }
  state.counters["meshes"] = static_cast<double>(meshes.size());
  state.counters["vertices"] = static_cast<double>(vertices);
}
BENCHMARK(BM_PrepareMeshes)->Unit(benchmark::kMillisecond)->Iterations(3);

// The whole `roboplace plan` job, search and verification with the scene's 32 robustness samples,
// on both threads. Range(0): 0 = the shipped default scene (primitive robots), 1 = the same
// phantom with two vendor KR6 R900 and their collision meshes at the default weights
// (tests/planner/data/vendor_dual_kr6.yaml; skipped without ../shared/vendor-urdf). Counters:
// the search's share (search_s) and the execution rate.
void BM_PlanAndVerify(benchmark::State& state) {
  Scene scene;
  if (state.range(0) == 0) {
    scene = LoadScene(std::string(ROBOPLACE_SOURCE_DIR) + "/data/scenes/phantom_dual_kr6.yaml");
  } else {
    if (VendorUrdfDir(state).empty()) return;
    scene =
        LoadScene(std::string(ROBOPLACE_SOURCE_DIR) + "/tests/planner/data/vendor_dual_kr6.yaml");
  }
  double search = 0.0, rate = 0.0;
  for (auto _ : state) {
    const PlanResult plan = Plan(scene);
    search = plan.solver.seconds;
    rate = VerifyPlan(scene, plan).execution_rate;
    benchmark::DoNotOptimize(rate);
  }
  state.counters["search_s"] = search;
  state.counters["execution_rate"] = rate;
  state.SetLabel(state.range(0) == 0 ? "primitives" : "vendor meshes");
}
BENCHMARK(BM_PlanAndVerify)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

// `roboplace plan` (PlanAndVerify: search, replans, verification, robustness) of the vendor-mesh
// scenes written from docs/scene-format.md, both threads (tests/planner/data/vendor_*.yaml;
// skipped without ../shared/vendor-urdf). Counters: feasible (0/1), the searches run, the
// trajectories executed and the search's share of the time.
void BM_VendorScene(benchmark::State& state) {
  static const char* const kScenes[] = {
      "vendor_single_kr6",    "vendor_kr6_ur5",     "vendor_dual_kr6_tilted",
      "vendor_dual_kr6_high", "vendor_two_kr6_ur5", "vendor_two_kr6_ur5_per_trajectory"};
  if (VendorUrdfDir(state).empty()) return;
  const std::string name = kScenes[state.range(0)];
  const Scene scene =
      LoadScene(std::string(ROBOPLACE_SOURCE_DIR) + "/tests/planner/data/" + name + ".yaml");
  PlanResult plan;
  for (auto _ : state) {
    plan = PlanAndVerify(scene);
    benchmark::DoNotOptimize(plan.cost.Q);
  }
  state.counters["feasible"] = plan.status == PlanStatus::kFeasible ? 1 : 0;
  state.counters["searches"] = plan.solver.rounds;
  state.counters["executed"] =
      plan.verification ? plan.verification->execution_rate * scene.trajectories.size() : 0.0;
  state.counters["search_s"] = plan.solver.seconds;
  state.SetLabel(name);
}
BENCHMARK(BM_VendorScene)
    ->DenseRange(0, 5)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

// How a plan of the default scene grows with the trajectories: range(0) of them on the phantom,
// generated (entries on the head's upper half, 25-100 mm deep, towards its centre), one thread.
void BM_PlanScale(benchmark::State& state) {
  Scene scene = ShippedScene("phantom_dual_kr6");
  const int count = static_cast<int>(state.range(0));
  // splitmix64: the same trajectories on every platform.
  uint64_t bits = 0x243f6a8885a308d3ULL;
  auto uniform = [&bits] { return SplitMix64Canonical(&bits); };
  scene.trajectories.clear();
  for (int i = 0; i < count; ++i) {
    const double azimuth = 2.0 * 3.14159265358979 * uniform(), polar = 0.9 * uniform();
    const Vector3 u(std::sin(polar) * std::cos(azimuth), std::sin(polar) * std::sin(azimuth),
                    std::cos(polar));
    Trajectory t;
    t.name = "T" + std::to_string(i + 1);
    t.p_PE = 0.088 * u;
    t.p_PG = t.p_PE - (0.025 + 0.075 * uniform()) * u;
    scene.trajectories.push_back(t);
  }
  int evaluations = 0;
  for (auto _ : state) {
    const PlanResult plan = Plan(scene);
    evaluations = plan.solver.evaluations;
    benchmark::DoNotOptimize(plan.cost.Q);
  }
  state.counters["evaluations"] = evaluations;
}
BENCHMARK(BM_PlanScale)->Arg(10)->Arg(30)->Arg(100)->Unit(benchmark::kMillisecond)->Iterations(1);

// Four robots: three_robots with a second UR5 guide on the -y side, beyond the KR6 guide (its
// own floor region, clear of the others' and of the table).
Scene FourRobotScene() {
  Scene scene = ShippedScene("three_robots");
  SceneRobot fourth = scene.robots[2];
  fourth.name = "second_assistant";
  fourth.base_yaw = 0.5 * std::numbers::pi;
  fourth.bounds = Bounds{0.15, 0.9, -1.2, -0.45};
  scene.robots.push_back(fourth);
  for (const char* other : {"head", "guide/tool", "instrument/tool", "assistant/tool"}) {
    scene.allowed_contacts.emplace_back("second_assistant/tool", other);
  }
  return scene;
}

// A plan of one, two, three and four robots (single_kr6, phantom_dual_kr6, three_robots,
// FourRobotScene), one thread.
void BM_PlanRobots(benchmark::State& state) {
  static const char* const kScenes[] = {"single_kr6", "phantom_dual_kr6", "three_robots",
                                        "four robots"};
  const int robots = static_cast<int>(state.range(0));
  static const Scene four = FourRobotScene();
  const Scene& scene = robots == 4 ? four : ShippedScene(kScenes[robots - 1]);
  int evaluations = 0;
  for (auto _ : state) {
    const PlanResult plan = Plan(scene);
    evaluations = plan.solver.evaluations;
    benchmark::DoNotOptimize(plan.cost.Q);
  }
  state.counters["evaluations"] = evaluations;
  state.SetLabel(kScenes[robots - 1]);
}
BENCHMARK(BM_PlanRobots)
    ->Arg(1)
    ->Arg(2)
    ->Arg(3)
    ->Arg(4)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

}  // namespace
}  // namespace roboplace::planner

namespace roboplace::planner {
namespace {

// What the CGAL floor regions buy over naive starts: plans of the paper's problem on the default
// phantom with 2 starts each, over 10 seeds, starts drawn inside the regions (0) or uniformly in
// the bounds (1). Counters: the share of seeds whose plan is feasible (every pose reachable and
// within limits), the mean evaluations and the mean Q of the feasible ones.
void BM_PlanStartStrategy(benchmark::State& state) {
  Scene scene = PaperScene("phantom_dual_kr6");
  scene.options.starts = 2;
  PlannerSettings settings;
  settings.start_strategy =
      state.range(0) == 0 ? StartStrategy::kWorkspaceRegions : StartStrategy::kUniform;
  constexpr int kSeeds = 10;
  int feasible = 0;
  long evaluations = 0;
  double sum_Q = 0.0;
  for (auto _ : state) {
    feasible = 0;
    evaluations = 0;
    sum_Q = 0.0;
    for (int seed = 1; seed <= kSeeds; ++seed) {
      scene.options.seed = seed;
      const PlanResult plan = Plan(scene, settings);
      evaluations += plan.solver.evaluations;
      if (plan.status == PlanStatus::kFeasible) {
        ++feasible;
        sum_Q += plan.cost.Q;
      }
    }
  }
  state.counters["feasible_rate"] = static_cast<double>(feasible) / kSeeds;
  state.counters["evaluations"] = static_cast<double>(evaluations) / kSeeds;
  state.counters["mean_Q"] = feasible > 0 ? sum_Q / feasible : 0.0;
  state.SetLabel(state.range(0) == 0 ? "CGAL floor regions" : "uniform in the bounds");
}
BENCHMARK(BM_PlanStartStrategy)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace roboplace::planner
