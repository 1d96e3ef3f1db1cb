#include "roboplace/planner/optimizer.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <mutex>
#include <random>
#include <stdexcept>
#include <string>

#include "parallel.h"
#include "roboplace/core/random.h"
#include "roboplace/planner/collision_world.h"
#include "roboplace/planner/workspace_hull.h"
#include "search/ceres_cost.h"
#include "search/local_search.h"
#include "search/nelder_mead_nlopt.h"
#include "search/roll_search.h"
#include "search/search_steps.h"

namespace roboplace::planner {

using namespace search;  // NOLINT(google-build-using-namespace): the search's own steps.

std::vector<double> LocalSearch(const CostModel& model, SolverKind solver,
                                const std::vector<double>& x0, int max_evaluations, double* Q,
                                int* evaluations) {
  CostModel::WorkspacePtr workspace = model.MakeWorkspace();
  SearchState state;
  state.model = &model;
  state.workspace = workspace.get();
  state.Evaluate(x0.data());
  if (solver == SolverKind::kCeres) {
    RunCeres(model, workspace.get(), x0, max_evaluations, &state.best_x, &state.best_Q,
             &state.evaluations);
  } else {
    RunNelderMead(model.scene(), &state, x0, max_evaluations - 1, 1.0, kPolishTolerance);
  }
  if (Q != nullptr) *Q = state.best_Q;
  if (evaluations != nullptr) *evaluations = state.evaluations;
  return state.best_x;
}

PlanResult Plan(const Scene& scene, const ProgressCallback& progress) {
  return Plan(scene, PlannerSettings{}, progress);
}

PlanResult Plan(const Scene& scene, const PlannerSettings& settings,
                const ProgressCallback& progress) {
  try {
    ValidateScene(scene);
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(e.what());
  }
  const auto started = std::chrono::steady_clock::now();
  const PlanOptions& options = scene.options;
  const int threads = WorkerThreads(options);
  // The clearance term: the caller's, else FCL's when the scene weights it.
  std::shared_ptr<const ClearanceTerm> clearance = settings.clearance;
  if (clearance == nullptr && scene.weights.k_clearance > 0.0) {
    clearance = MakeClearanceTerm(scene);
  }
  const CostModel model(scene, clearance);
  const int n_robots = static_cast<int>(scene.robots.size());
  const int n_vars = model.num_variables();
  const int rolls_per_robot = (n_vars - 2 * n_robots) / n_robots;

  std::mutex progress_mutex;
  PlanProgress status;
  status.starts = options.starts;
  status.best_Q = kInfinity;
  auto report = [&](const std::string& stage) {
    if (!progress) return;
    status.stage = stage;
    progress(status);
  };

  // Floor regions for the starts.
  std::vector<FloorRegion> regions;
  if (settings.start_strategy == StartStrategy::kWorkspaceRegions) {
    report("regions");
    regions = ComputeFloorRegions(scene);
  }

  // Start k: candidate points drawn from its own generator; the best of them (one evaluation
  // each) begins the local search. Start 0 uses the scene's `start` keys when every robot has one.
  bool scene_start = true;
  for (const SceneRobot& robot : scene.robots) scene_start = scene_start && robot.start.has_value();
  auto draw = [&](std::mt19937_64& rng) {
    std::vector<double> x(n_vars);
    for (int r = 0; r < n_robots; ++r) {
      Vector2 xy;
      if (!regions.empty() && !regions[r].empty()) {
        xy = regions[r].Sample(rng);
      } else {
        const Bounds& b = scene.RobotBounds(r);
        xy.x() = UniformReal(rng, b.x_min, b.x_max);
        xy.y() = UniformReal(rng, b.y_min, b.y_max);
      }
      x[2 * r] = xy.x(), x[2 * r + 1] = xy.y();
      const double roll = UniformReal(rng, -kPi, kPi);
      for (int k = 0; k < rolls_per_robot; ++k) x[2 * n_robots + r * rolls_per_robot + k] = roll;
    }
    return x;
  };

  // auto with per-trajectory rolls: the projected search (rolls eliminated).
  const bool projected =
      options.solver == SolverKind::kAuto && options.roll == RollMode::kPerTrajectory;
  const int draws = settings.draws_per_start > 0 ? settings.draws_per_start
                    : settings.start_strategy != StartStrategy::kWorkspaceRegions ? 1
                    : projected ? kProjectedDrawsPerStart
                                : 8;
  std::vector<StartResult> results(options.starts);
  auto run_start = [&](int k, CostModel::Workspace* workspace) {
    // A seed per start from (seed, k), independent of threads and order.
    std::mt19937_64 rng(CombineSeeds(options.seed, static_cast<std::uint32_t>(k)));
    SearchState state;
    state.model = &model;
    state.workspace = workspace;
    state.cancel = settings.cancel;
    std::vector<double> x0;
    if (k == 0 && scene_start) {
      x0.assign(n_vars, 0.0);
      for (int r = 0; r < n_robots; ++r) {
        x0[2 * r] = scene.robots[r].start->x(), x0[2 * r + 1] = scene.robots[r].start->y();
      }
      if (projected) {
        // Scored at its best grid rolls, as the draws are.
        model.SelectGridRolls(x0.data(), RollGrid(scene), workspace);
        state.evaluations += RollGrid(scene);
      }
      state.Evaluate(x0.data());
    } else {
      for (int d = 0; d < draws && (d == 0 || !state.ShouldStop()); ++d) {
        std::vector<double> candidate = draw(rng);
        if (projected) {
          // Each draw scored with its best grid rolls, not with the random ones.
          model.SelectGridRolls(candidate.data(), RollGrid(scene), workspace);
          state.evaluations += RollGrid(scene);
        }
        state.Evaluate(candidate.data());
      }
      x0 = state.best_x;
    }
    // auto screens each start with a short, loose search and polishes the best one only; the
    // named solvers run each start to convergence.
    const bool screening = options.solver == SolverKind::kAuto;
    const int budget = options.max_evaluations - state.evaluations;
    if (options.solver == SolverKind::kCeres) {
      RunCeres(model, workspace, x0, budget, &state.best_x, &state.best_Q, &state.evaluations,
               &state.history, settings.cancel);
    } else if (screening && !state.ShouldStop()) {
      ScreenStart(&state, x0);
    } else if (!state.ShouldStop()) {
      RunNelderMead(scene, &state, x0, budget, 1.0, kPolishTolerance);
    }
    StartResult& result = results[k];
    result.x = state.best_x;
    result.Q = state.best_Q;
    result.evaluations = state.evaluations;
    result.history = std::move(state.history);
    result.cancelled = state.cancelled;
    std::lock_guard<std::mutex> lock(progress_mutex);
    ++status.starts_done;
    status.evaluations += result.evaluations;
    if (result.Q < status.best_Q) {
      status.best_Q = result.Q;
      status.feasible = result.Q < model.infeasible_offset();
    }
    report("starts");
  };

  report("starts");
  {
    std::vector<CostModel::WorkspacePtr> workspaces(WorkerCount(options.starts, threads));
    for (CostModel::WorkspacePtr& workspace : workspaces) workspace = model.MakeWorkspace();
    RunInParallel(options.starts, threads,
                  [&](int k, int worker) { run_start(k, workspaces[worker].get()); });
  }

  // One roll per robot: the screened starts raced (successive halving), on this thread.
  const bool per_robot_auto =
      options.solver == SolverKind::kAuto && options.roll == RollMode::kPerRobot;
  bool any_cancelled = false;
  for (const StartResult& result : results) any_cancelled = any_cancelled || result.cancelled;
  if (per_robot_auto && !any_cancelled) {
    report("race");
    RaceStarts(model, &results, settings.cancel);
  }

  // Reduce in start order: the best Q, ties to the lower index; the history as if sequential.
  PlanResult plan;
  int best = 0;
  int evaluations = 0;
  double best_Q = kInfinity;
  bool cancelled = false;
  for (int k = 0; k < options.starts; ++k) {
    const StartResult& result = results[k];
    for (const auto& [evaluation, Q] : result.history) {
      if (Q < best_Q) {
        best_Q = Q;
        plan.solver.history.emplace_back(evaluations + evaluation, Q);
      }
    }
    evaluations += result.evaluations;
    cancelled = cancelled || result.cancelled;
    if (result.Q < results[best].Q) best = k;
  }
  std::vector<double> x = results[best].x;
  double Q = results[best].Q;

  // Polish (auto): Nelder-Mead restarted on a smaller simplex (one roll per robot: then Ceres),
  // kept when better. Per-trajectory rolls: the hops first (HopRobotsProjected); one roll per
  // robot: the hops after the polish (HopRobots).
  if (projected && settings.hops && !cancelled && Q < model.infeasible_offset()) {
    report("hop");
    const double before = Q;
    HopRobotsProjected(model, threads, &x, &Q, &evaluations, &cancelled, settings.cancel);
    if (Q < before) plan.solver.history.emplace_back(evaluations, Q);
  }
  if (options.solver == SolverKind::kAuto && !cancelled && Q < model.infeasible_offset()) {
    report("polish");
    PolishResult polished = Polish(model, x, Q, settings.polish, settings.cancel);
    polished.Q = ExactQ(model, polished.x);
    evaluations += polished.evaluations;
    cancelled = cancelled || polished.cancelled;
    if (polished.Q < Q) {
      x = polished.x;
      Q = polished.Q;
      plan.solver.history.emplace_back(evaluations, Q);
    }
    // The hops again from where they led, while they lead somewhere (a robot's hop opens room
    // for another's).
    for (int round = 0; per_robot_auto && !cancelled && round < kHopRounds; ++round) {
      report("hop");
      const double before = Q;
      HopRobots(model, &x, &Q, &evaluations, &cancelled, settings.cancel);
      if (Q < before && !cancelled) {
        // A new basin: polished as the first one was (its Nelder-Mead stalls at a bound, where
        // the best plans often are; Ceres's bounded steps do not).
        PolishResult hopped = Polish(model, x, Q, settings.polish, settings.cancel);
        evaluations += hopped.evaluations;
        if (hopped.Q < Q) x = hopped.x, Q = hopped.Q;
        cancelled = cancelled || hopped.cancelled;
      }
      if (!(Q < before)) break;
      plan.solver.history.emplace_back(evaluations, Q);
    }
  }

  x = WrapRolls(scene, x);
  plan.placement = Unpack(scene, x.data());
  plan.cost = model.Evaluate(plan.placement, &plan.trajectories);
  plan.status = plan.cost.feasible ? PlanStatus::kFeasible : PlanStatus::kInfeasible;
  plan.reason = plan.cost.feasible ? "" : plan.cost.infeasible_reason;
  if (!plan.cost.feasible) {
    // Named first: trajectories no base in the floor regions reaches, whatever the search did.
    std::string everywhere;
    for (int i = 0; i < static_cast<int>(scene.trajectories.size()); ++i) {
      for (int r = 0; r < n_robots; ++r) {
        const double shortfall = model.ShortfallEverywhere(r, i);
        if (!(shortfall > 0.0)) continue;
        everywhere += fmt::format(
            "trajectory {}: out of reach of robot '{}' from anywhere in its floor region (its "
            "wrist centre would stay at least {:.3f} m beyond its reach); ",
            scene.trajectories[i].name, scene.robots[r].name, shortfall);
      }
    }
    plan.reason = everywhere + plan.reason;
  }
  if (cancelled) {
    plan.status = PlanStatus::kInfeasible;
    plan.reason = "cancelled";
  }
  plan.solver.name = ToString(options.solver);
  plan.solver.starts = options.starts;
  plan.solver.seed = options.seed;
  plan.solver.evaluations = evaluations;
  plan.solver.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  status.evaluations = evaluations;
  status.best_Q = plan.cost.Q;
  status.feasible = plan.cost.feasible;
  report("done");
  return plan;
}

}  // namespace roboplace::planner
