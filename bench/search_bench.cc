// What the search's parts contribute, measured on the shipped scenes (docs/method.md, "What
// Ceres, CGAL and Nelder-Mead contribute"; docs/benchmarks.md):
//   - BM_CeresPolish/SCENE: the Ceres steps that end the polish on and off
//     (PlannerSettings::polish), seeds 1-20, the two plans of a seed in turn;
//   - BM_StartStrategy/SCENE/uniform:{0,1,2}: starts inside the CGAL floor regions (0) or uniform
//     in the bounds, one draw each (1) or as many as the regions' (2), seeds 1-20, each plan
//     verified (PlanAndVerify);
//   - BM_NelderMeadSearch/SCENE and BM_NelderMeadPlan/SCENE: the planner's Nelder-Mead
//     (MinimizeNelderMeadNlopt, NLopt's LN_NELDERMEAD) against the hand-written loop of
//     bench/reference/ that also uses the objective's bound, on the same objective, starts, budget
//     and stopping rules; the two run in turn inside each iteration, so their ratio is measured
//     under the same load.
// Plans run on one thread; times are that thread's CPU time. Figures go to the docs, never into
// assertions:
//   ./build/bench/roboplace_search_bench
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <ctime>
#include <exception>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "reference/hand_nelder_mead.h"
#include "roboplace/core/random.h"
#include "roboplace/planner/collision_world.h"
#include "roboplace/planner/cost.h"
#include "roboplace/planner/optimizer.h"
#include "roboplace/planner/placement.h"
#include "roboplace/planner/scene.h"
#include "roboplace/planner/verify.h"
#include "roboplace/planner/workspace_hull.h"
#include "search/nelder_mead_nlopt.h"
#include "search/roll_search.h"

namespace roboplace::planner {
namespace {

constexpr int kSeeds = 20;

const std::vector<std::string>& ShippedScenes() {
  static const std::vector<std::string> names = {"paper_ronna",
                                                 "phantom_dual_kr6",
                                                 "clearance_demo",
                                                 "paper_ronna_clearance",
                                                 "paper_ronna_clearance_per_trajectory",
                                                 "paper_ronna_coaxial",
                                                 "paper_ronna_side_boxes",
                                                 "phantom_kr6_ur5",
                                                 "single_kr6",
                                                 "three_robots"};
  return names;
}

// A shipped scene on one thread.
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

// CPU seconds of this thread: the plans run on it alone (threads 1), and on a machine shared with
// other work its CPU time varies far less than the wall clock.
double ThreadSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double Median(std::vector<double> values) {
  if (values.empty()) return NAN;
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

// Runs `body` with MinimizeNelderMead set to the hand-written loop (true) or NLopt's, the
// planner's own (false).
template <typename Body>
void WithNelderMead(bool hand_written, Body&& body) {
  SetNelderMeadImplementation(hand_written ? &reference::MinimizeNelderMeadHandWritten : nullptr);
  body();
  SetNelderMeadImplementation(nullptr);
}

// ---------------------------------------------------------------------------------------------
// a) Ceres polish on and off (PlannerSettings::polish), seeds 1-20, the two plans of a seed run in
// turn. gain: Q without Ceres / Q with it - 1 (> 0: Ceres helps).
void BM_CeresPolish(benchmark::State& state, const std::string& name) {
  double seconds[2] = {0.0, 0.0}, Q[2] = {0.0, 0.0}, evaluations[2] = {0.0, 0.0};
  double feasible[2] = {0.0, 0.0}, best_gain = 0.0, worst_gain = 0.0;
  int helped = 0, hurt = 0, runs = 0;
  for (auto _ : state) {
    for (int seed = 1; seed <= kSeeds; ++seed) {
      Scene scene = ShippedScene(name);
      scene.options.seed = static_cast<unsigned>(seed);
      PlanResult plans[2];
      for (int turn = 0; turn < 2; ++turn) {
        const int which = (seed + turn) % 2;  // 0 with Ceres, 1 without
        PlannerSettings settings;
        settings.polish = which == 0;
        const double started = ThreadSeconds();
        plans[which] = Plan(scene, settings);
        seconds[which] += ThreadSeconds() - started;
        Q[which] += plans[which].cost.Q;
        evaluations[which] += plans[which].solver.evaluations;
        feasible[which] += plans[which].status == PlanStatus::kFeasible ? 1 : 0;
      }
      const double gain = plans[1].cost.Q / plans[0].cost.Q - 1.0;
      helped += gain > 0.0 ? 1 : 0;
      hurt += gain < 0.0 ? 1 : 0;
      best_gain = std::max(best_gain, gain);
      worst_gain = std::min(worst_gain, gain);
      ++runs;
    }
  }
  state.counters["feasible_on"] = feasible[0] / state.iterations();
  state.counters["feasible_off"] = feasible[1] / state.iterations();
  state.counters["mean_Q_on"] = Q[0] / runs;
  state.counters["mean_Q_off"] = Q[1] / runs;
  state.counters["seeds_helped"] = helped / static_cast<double>(state.iterations());
  state.counters["seeds_hurt"] = hurt / static_cast<double>(state.iterations());
  state.counters["best_gain_pct"] = 100.0 * best_gain;
  state.counters["worst_gain_pct"] = 100.0 * worst_gain;
  state.counters["evals_on"] = evaluations[0] / runs;
  state.counters["evals_off"] = evaluations[1] / runs;
  state.counters["s_on"] = seconds[0] / runs;
  state.counters["s_off"] = seconds[1] / runs;
  state.counters["on_over_off"] = seconds[0] / seconds[1];
}

// ---------------------------------------------------------------------------------------------
// b) Starts in the CGAL floor regions (range 0) or uniform in the bounds, one draw per start (1)
// or as many draws as inside the regions (2), seeds 1-20, each
// plan verified: success = feasible after the execution check; the Q figures over the plans
// feasible by Q.
void BM_StartStrategy(benchmark::State& state, const std::string& name) {
  PlannerSettings settings;
  settings.start_strategy =
      state.range(0) == 0 ? StartStrategy::kWorkspaceRegions : StartStrategy::kUniform;
  if (state.range(0) == 2) {
    // As many uniform draws per start as the regions' starts take (PlannerSettings).
    const PlanOptions& options = ShippedScene(name).options;
    settings.draws_per_start =
        options.solver == SolverKind::kAuto && options.roll == RollMode::kPerTrajectory ? 3 : 8;
  }
  std::vector<double> Q;
  double evaluations = 0.0, success = 0.0, feasible = 0.0;
  for (auto _ : state) {
    Q.clear();
    evaluations = success = feasible = 0.0;
    for (int seed = 1; seed <= kSeeds; ++seed) {
      Scene scene = ShippedScene(name);
      scene.options.seed = static_cast<unsigned>(seed);
      const PlanResult plan = PlanAndVerify(scene, settings);
      evaluations += plan.solver.evaluations;
      const bool verified = plan.status == PlanStatus::kFeasible && plan.verification &&
                            plan.verification->all_pass();
      success += verified ? 1 : 0;
      // Feasible by Q (the check may still fail it: the paper's criteria see no link).
      if (plan.cost.feasible) {
        feasible += 1;
        Q.push_back(plan.cost.Q);
      }
    }
  }
  state.counters["success"] = success;
  state.counters["feasible"] = feasible;
  state.counters["mean_evaluations"] = evaluations / kSeeds;
  state.counters["median_Q"] = Median(Q);
  state.counters["worst_Q"] = Q.empty() ? NAN : *std::max_element(Q.begin(), Q.end());
  state.counters["s_per_plan"] = benchmark::Counter(
      kSeeds, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

// ---------------------------------------------------------------------------------------------
// c) Nelder-Mead: the planner's (NLopt's) against the hand-written loop of bench/reference/.

// The local search the planner runs over every variable (RunNelderMead's settings: the bases in
// their floor boxes, first simplex 5 cm and 0.3 rad, f tolerance 1e-8), on Q with its bound.
struct LocalSearchCase {
  std::vector<std::vector<double>> starts;
  NelderMeadSettings settings;
};

LocalSearchCase MakeLocalSearchCase(const Scene& scene, const CostModel& model) {
  LocalSearchCase c;
  const int n = model.num_variables(), robots = model.num_robots();
  c.settings.lower.assign(n, -HUGE_VAL);
  c.settings.upper.assign(n, HUGE_VAL);
  for (int r = 0; r < robots; ++r) {
    const Bounds& b = scene.RobotBounds(r);
    c.settings.lower[2 * r] = b.x_min, c.settings.upper[2 * r] = b.x_max;
    c.settings.lower[2 * r + 1] = b.y_min, c.settings.upper[2 * r + 1] = b.y_max;
  }
  for (int i = 0; i < n; ++i) c.settings.steps.push_back(i < 2 * robots ? 0.05 : 0.3);
  c.settings.max_evaluations = 300;
  c.settings.ftol_rel = 1e-8;
  // 8 starts as the planner draws them: bases in the floor regions, then the best grid rolls.
  const std::vector<FloorRegion> regions = ComputeFloorRegions(scene);
  auto workspace = model.MakeWorkspace();
  for (int k = 0; k < 8; ++k) {
    std::mt19937_64 rng(CombineSeeds(1, static_cast<std::uint32_t>(k)));
    std::vector<double> x(n, 0.0);
    for (int r = 0; r < robots; ++r) {
      const Vector2 xy =
          regions[r].empty()
              ? Vector2(0.5 * (c.settings.lower[2 * r] + c.settings.upper[2 * r]),
                        0.5 * (c.settings.lower[2 * r + 1] + c.settings.upper[2 * r + 1]))
              : regions[r].Sample(rng);
      x[2 * r] = xy.x(), x[2 * r + 1] = xy.y();
    }
    model.SelectGridRolls(x.data(), RollGrid(scene), workspace.get());
    c.starts.push_back(x);
  }
  return c;
}

// One local search from x0: Q reached, calls, and a hash of the points evaluated.
struct LocalSearchResult {
  double Q = HUGE_VAL;
  int calls = 0;
  std::uint64_t points = 1469598103934665603ull;
};

LocalSearchResult RunLocalSearch(const CostModel& model, CostModel::Workspace* workspace,
                                 const LocalSearchCase& c, const std::vector<double>& x0,
                                 bool hand_written) {
  LocalSearchResult result;
  const int n = model.num_variables();
  std::vector<double> x = x0;
  auto f = [&](const double* v, double bound, bool* /*stop*/) {
    for (int i = 0; i < n; ++i) {
      std::uint64_t bits = 0;
      std::memcpy(&bits, &v[i], sizeof bits);
      result.points = (result.points ^ bits) * 1099511628211ull;
    }
    const double Q = model.Evaluate(v, workspace, bound);
    result.Q = std::min(result.Q, Q);
    return Q;
  };
  result.calls = hand_written ? reference::MinimizeNelderMeadHandWritten(f, c.settings, &x)
                              : MinimizeNelderMeadNlopt(f, c.settings, &x);
  return result;
}

void BM_NelderMeadSearch(benchmark::State& state, const std::string& name) {
  const Scene& scene = ShippedScene(name);
  const CostModel model(scene,
                        scene.weights.k_clearance > 0.0 ? MakeClearanceTerm(scene) : nullptr);
  const LocalSearchCase c = MakeLocalSearchCase(scene, model);
  auto workspace = model.MakeWorkspace();
  double seconds[2] = {0.0, 0.0}, Q[2] = {0.0, 0.0}, calls = 0.0;
  bool same = true;
  int searches = 0;
  for (auto _ : state) {
    for (size_t k = 0; k < c.starts.size(); ++k) {
      LocalSearchResult results[2];
      // Alternate which goes first, so that neither always finds the caches warm.
      for (int turn = 0; turn < 2; ++turn) {
        const int which = (static_cast<int>(k) + turn) % 2;  // 0 hand-written, 1 NLopt
        const double started = ThreadSeconds();
        results[which] = RunLocalSearch(model, workspace.get(), c, c.starts[k], which == 0);
        seconds[which] += ThreadSeconds() - started;
      }
      same = same && results[0].points == results[1].points && results[0].calls == results[1].calls;
      Q[0] += results[0].Q, Q[1] += results[1].Q;
      calls += results[0].calls;
      ++searches;
    }
  }
  state.counters["hand_ms"] = 1e3 * seconds[0] / searches;
  state.counters["nlopt_ms"] = 1e3 * seconds[1] / searches;
  state.counters["hand_over_nlopt"] = seconds[0] / seconds[1];
  state.counters["mean_Q_hand"] = Q[0] / searches;
  state.counters["mean_Q_nlopt"] = Q[1] / searches;
  state.counters["calls"] = calls / searches;
  state.counters["same_points"] = same ? 1 : 0;
}

// The whole plan (seed of the scene) with each implementation, in turn.
void BM_NelderMeadPlan(benchmark::State& state, const std::string& name) {
  const Scene& scene = ShippedScene(name);
  double seconds[2] = {0.0, 0.0};
  PlanResult plans[2];
  int runs = 0;
  for (auto _ : state) {
    for (int turn = 0; turn < 2; ++turn) {
      const int which = (runs + turn) % 2;  // 0 hand-written, 1 NLopt
      const double started = ThreadSeconds();
      WithNelderMead(which == 0, [&] { plans[which] = Plan(scene); });
      seconds[which] += ThreadSeconds() - started;
    }
    ++runs;
  }
  state.counters["hand_s"] = seconds[0] / runs;
  state.counters["nlopt_s"] = seconds[1] / runs;
  state.counters["hand_over_nlopt"] = seconds[0] / seconds[1];
  state.counters["Q_hand"] = plans[0].cost.Q;
  state.counters["Q_nlopt"] = plans[1].cost.Q;
  state.counters["evaluations"] = plans[0].solver.evaluations;
  state.counters["same_plan"] = plans[0].cost.Q == plans[1].cost.Q &&
                                        Pack(plans[0].placement) == Pack(plans[1].placement) &&
                                        plans[0].solver.evaluations == plans[1].solver.evaluations
                                    ? 1
                                    : 0;
}

const bool kRegistered = [] {
  for (const char* name : {"paper_ronna", "phantom_dual_kr6", "clearance_demo"}) {
    benchmark::RegisterBenchmark((std::string("BM_CeresPolish/") + name).c_str(), BM_CeresPolish,
                                 std::string(name))
        ->Iterations(1)
        ->Unit(benchmark::kSecond);
  }
  for (const char* name :
       {"paper_ronna", "phantom_dual_kr6", "paper_ronna_clearance_per_trajectory"}) {
    benchmark::RegisterBenchmark((std::string("BM_StartStrategy/") + name).c_str(),
                                 BM_StartStrategy, std::string(name))
        ->ArgName("uniform")
        ->Arg(0)
        ->Arg(1)
        ->Arg(2)
        ->Iterations(1)
        ->Unit(benchmark::kSecond);
  }
  for (const std::string& name : ShippedScenes()) {
    benchmark::RegisterBenchmark(("BM_NelderMeadSearch/" + name).c_str(), BM_NelderMeadSearch, name)
        ->Iterations(2)
        ->Unit(benchmark::kMillisecond);
  }
  for (const std::string& name : ShippedScenes()) {
    benchmark::RegisterBenchmark(("BM_NelderMeadPlan/" + name).c_str(), BM_NelderMeadPlan, name)
        ->Iterations(2)
        ->Unit(benchmark::kSecond);
  }
  return true;
}();

}  // namespace
}  // namespace roboplace::planner
