// The steps of the search (internal): its parameters, the search state of one start, Nelder-Mead
// and projected runs, screening and racing the starts, the hops between basins and the polish.
#pragma once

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
#include "roboplace/planner/optimizer.h"
#include "roboplace/planner/workspace_hull.h"
#include "search/ceres_cost.h"
#include "search/nelder_mead_nlopt.h"
#include "search/roll_search.h"

namespace roboplace::planner::search {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
/// auto, per-trajectory rolls: draws per start, each scored with its best grid rolls. The best
/// draw of each start is its result: the hops search the floor from the best start on, and a
/// local search of each start would cost a third of a plan's work for plans no better on average
/// (docs/method.md, "The parameters and why").
constexpr int kProjectedDrawsPerStart = 3;
/// auto, per-trajectory rolls, before the polish (HopRobotsProjected): each robot's base over
/// the cell centres of a kProjectedHopGrid x kProjectedHopGrid grid of its floor box; the
/// kProjectedHopCandidates best points searched further (a projected search of kHopProjectedCalls
/// evaluations over that robot's base alone); at most kProjectedHopRounds per robot.
constexpr int kProjectedHopGrid = 7;
constexpr int kProjectedHopCandidates = 3;
constexpr int kHopProjectedCalls = 12;
constexpr int kProjectedHopRounds = 2;
/// Evaluations per roll of the roll refinement that ends each candidate's search. Three robots'
/// tools crowd round each entry, so their rolls interact and need the whole default budget; one
/// or two robots' rolls settle in a third of it for plans as good (docs/method.md).
inline int HopRollEvaluationsPerRoll(int robots) {
  return robots >= 3 ? kRollEvaluationsPerRoll : 4;
}

/// auto, one roll per robot: evaluations screening each start (its draws included), and of each
/// continuation of the successive halving that follows (RaceStarts).
constexpr int kScreenEvaluations = 120;
constexpr int kRaceEvaluations = 60;
/// auto, one roll per robot, after the polish (HopRobots): each robot's base over a grid of
/// kHopGrid x kHopGrid points of its floor box, its roll at the plan's +- k * kHopRollStep
/// (k <= kHopRollOffsets); a point better than the plan starts a Nelder-Mead of kHopEvaluations.
constexpr int kHopGrid = 7;
constexpr int kHopRollOffsets = 2;
constexpr double kHopRollStep = 12.0 * kPi / 180.0;
/// ... and then at its own base with its roll at each of kHopRollTurns around the circle.
constexpr int kHopRollTurns = 24;
/// The hops run again while the last round moved the plan, at most this many rounds.
constexpr int kHopRounds = 3;
constexpr int kHopEvaluations = 250;

/// auto, per-trajectory rolls: the polish's Nelder-Mead over the bases (RunBaseSearch), its
/// budget, first simplex (m) and the evaluations per roll of the roll refinement at each point.
constexpr int kPolishBaseEvaluations = 40;
constexpr double kPolishBaseStep = 0.025;
constexpr int kPolishRollEvaluationsPerRoll = 6;
/// auto, one roll per robot: budgets of the polishing Nelder-Mead and of the Ceres iterations
/// after it.
constexpr int kPolishEvaluationsPerRobot = 250;
constexpr int kPolishCeresIterations = 5;
/// auto: relative tolerances of the screening and polishing searches.
constexpr double kScreenTolerance = 1e-4;
constexpr double kPolishTolerance = 1e-8;

// Q at x measured on a fresh workspace, for a search's result before it is compared with
// another's. A workspace gives the same Q whatever it evaluated before (its caches only skip work
// whose inputs did not change); this guard keeps a fault in those caches from choosing the plan.
inline double ExactQ(const CostModel& model, const std::vector<double>& x) {
  CostModel::WorkspacePtr fresh = model.MakeWorkspace();
  return model.Evaluate(x.data(), fresh.get());
}

// Box of the variables: each robot's floor region, rolls unbounded.
inline void VariableBounds(const Scene& scene, std::vector<double>* lower,
                           std::vector<double>* upper) {
  const int n = NumVariables(scene);
  lower->assign(n, -HUGE_VAL);
  upper->assign(n, HUGE_VAL);
  for (size_t r = 0; r < scene.robots.size(); ++r) {
    const Bounds& b = scene.RobotBounds(static_cast<int>(r));
    (*lower)[2 * r] = b.x_min, (*upper)[2 * r] = b.x_max;
    (*lower)[2 * r + 1] = b.y_min, (*upper)[2 * r + 1] = b.y_max;
  }
}

// Nelder-Mead settings over the `count` variables from `first` (a base's x, y: inside its floor
// box), every first step `step`.
inline NelderMeadSettings SettingsOver(const Scene& scene, int first, int count, double step,
                                       int max_evaluations, double ftol_rel) {
  std::vector<double> lower, upper;
  VariableBounds(scene, &lower, &upper);
  NelderMeadSettings settings;
  settings.lower.assign(lower.begin() + first, lower.begin() + first + count);
  settings.upper.assign(upper.begin() + first, upper.begin() + first + count);
  settings.steps.assign(count, step);
  settings.max_evaluations = max_evaluations;
  settings.ftol_rel = ftol_rel;
  return settings;
}

// The search record of one local run: every evaluation counted, the best point kept.
struct SearchState {
  const CostModel* model = nullptr;
  CostModel::Workspace* workspace = nullptr;
  const std::atomic<bool>* cancel = nullptr;
  int evaluations = 0;
  double best_Q = kInfinity;
  std::vector<double> best_x;
  std::vector<std::pair<int, double>> history;  ///< (evaluation in this search, best Q)
  bool cancelled = false;

  /// A search that continues from a point already evaluated (x, Q): none of its evaluations
  /// counted here.
  static SearchState From(const CostModel& model, CostModel::Workspace* workspace,
                          const std::atomic<bool>* cancel, const std::vector<double>& x, double Q) {
    SearchState state;
    state.model = &model;
    state.workspace = workspace;
    state.cancel = cancel;
    state.best_x = x;
    state.best_Q = Q;
    return state;
  }

  /// Q at x, exact below `bound` (CostModel::Evaluate); the best point and history unchanged by
  /// a value at or above the bound, which is never below the best so far.
  double Evaluate(const double* x, double bound = kInfinity) {
    const double Q = model->Evaluate(x, workspace, bound);
    ++evaluations;
    if (Q < best_Q) {
      best_Q = Q;
      best_x.assign(x, x + model->num_variables());
      history.emplace_back(evaluations, Q);
    }
    return Q;
  }
  bool ShouldStop() {
    if (cancel != nullptr && cancel->load(std::memory_order_relaxed)) cancelled = true;
    return cancelled;
  }
  /// The rolls of *x searched (roll_search.h); a Q_i evaluation counts as 1/T of one of Q.
  /// Returns Q at the rolls found.
  double SearchRollsAt(RollSearchScope scope, std::vector<double>* x,
                       int evaluations_per_roll = kRollEvaluationsPerRoll) {
    RollSearchCount count;
    SearchRolls(*model, workspace, scope, x, &count, cancel, evaluations_per_roll);
    const int T = static_cast<int>(model->scene().trajectories.size());
    evaluations += count.evaluations + (count.trajectory_evaluations + T - 1) / std::max(T, 1);
    return Evaluate(x->data());
  }
};

// Nelder-Mead over every variable from x0 inside the bounds; the best point is in *state.
inline void RunNelderMead(const Scene& scene, SearchState* state, const std::vector<double>& x0,
                          int max_evaluations, double step_scale, double ftol_rel) {
  if (max_evaluations < 1) return;
  const int n = static_cast<int>(x0.size());
  NelderMeadSettings settings;
  VariableBounds(scene, &settings.lower, &settings.upper);
  settings.max_evaluations = max_evaluations;
  settings.ftol_rel = ftol_rel;
  for (int i = 0; i < n; ++i) {
    // 5 cm on the floor, 0.3 rad of roll: the scale of a useful first simplex (NLopt shrinks a
    // step that would leave the bounds).
    settings.steps.push_back((i < 2 * static_cast<int>(scene.robots.size()) ? 0.05 : 0.3) *
                             step_scale);
  }
  std::vector<double> x = x0;
  MinimizeNelderMead(
      [&](const double* v, double bound, bool* stop) {
        const double Q = state->Evaluate(v, bound);
        *stop = state->ShouldStop();
        return Q;
      },
      settings, &x);
}

// One start: its result and its search record.
struct StartResult {
  std::vector<double> x;
  double Q = kInfinity;
  int evaluations = 0;
  std::vector<std::pair<int, double>> history;
  bool cancelled = false;
};

inline std::vector<double> WrapRolls(const Scene& scene, std::vector<double> x) {
  for (size_t i = 2 * scene.robots.size(); i < x.size(); ++i) x[i] = WrapToPi(x[i]);
  return x;
}

// Nelder-Mead over the base position of `robot` alone, the others kept where x has them, on
// F(b) = Q(b, the best grid rolls at b) (CostModel::SelectGridRolls): the rolls are eliminated,
// each evaluation picks them afresh, and the other robots' table rows are computed once, not at
// every call. A short search: 5 cm first simplex, f tolerance kScreenTolerance.
inline void RunProjectedSearch(SearchState* state, std::vector<double> x, int max_calls,
                               int robot) {
  const Scene& scene = state->model->scene();
  // Each call costs a table (RollGrid evaluations) and Q: within the local search's budget.
  const int left = scene.options.max_evaluations - state->evaluations;
  max_calls = std::min(max_calls, left / (RollGrid(scene) + 1));
  if (max_calls < 1) return;
  const int first = 2 * robot;
  const int m = 2;
  const NelderMeadSettings settings =
      SettingsOver(scene, first, m, 0.05, max_calls, kScreenTolerance);
  std::vector<double> bases(x.begin() + first, x.begin() + first + m);
  // The first call is at x; when the search continues from x (SearchState::From), its value is
  // known (the same grid rolls, the same Q) and not evaluated again.
  bool at_start = state->best_x == x && state->best_Q < kInfinity;
  MinimizeNelderMead(
      [&](const double* v, double bound, bool* stop) {
        if (at_start) {
          at_start = false;
          return state->best_Q;
        }
        std::copy(v, v + m, x.begin() + first);
        state->evaluations += RollGrid(scene);
        state->model->SelectGridRolls(x.data(), RollGrid(scene), state->workspace);
        const double Q = state->Evaluate(x.data(), bound);
        *stop = state->ShouldStop();
        return Q;
      },
      settings, &bases);
}

// auto: one start's search, with the screening budget (its Q is compared with the other starts'
// and the best one polished). One roll per robot: the paper's few variables, all coupled,
// Nelder-Mead over all of them. Per-trajectory rolls: none; the start's best draw at its grid
// rolls is its result (kProjectedDrawsPerStart).
inline void ScreenStart(SearchState* state, const std::vector<double>& x0) {
  const Scene& scene = state->model->scene();
  if (scene.options.roll != RollMode::kPerRobot) return;
  RunNelderMead(scene, state, x0,
                std::min(scene.options.max_evaluations, kScreenEvaluations) - state->evaluations,
                1.0, kScreenTolerance);
}

// Per-trajectory rolls, the polish: Nelder-Mead over every base (the rolls are not its
// variables), each point scored at rolls refined locally (SearchRolls) from those of the best
// point so far, so that the rolls follow the bases. Moving the bases at fixed rolls, or all the
// variables at once, leaves plans worse for more evaluations (docs/method.md, "The parameters
// and why").
// The objective depends on the search's history through that start, which is the same for the
// same inputs: the search stays deterministic.
inline void RunBaseSearch(SearchState* state, int max_calls) {
  const Scene& scene = state->model->scene();
  const int m = 2 * static_cast<int>(scene.robots.size());
  const NelderMeadSettings settings =
      SettingsOver(scene, 0, m, kPolishBaseStep, max_calls, kPolishTolerance);
  std::vector<double> bases(state->best_x.begin(), state->best_x.begin() + m);
  std::vector<double> x;
  MinimizeNelderMead(
      [&](const double* v, double /*bound*/, bool* stop) {
        x = state->best_x;
        std::copy(v, v + m, x.begin());
        const double Q =
            state->SearchRollsAt(RollSearchScope::kLocal, &x, kPolishRollEvaluationsPerRoll);
        *stop = state->ShouldStop();
        return Q;
      },
      settings, &bases);
}

// The best start polished: with per-trajectory rolls, the rolls refined, then the bases searched
// with their rolls (RunBaseSearch) and the rolls refined at the result; with one roll per robot,
// Nelder-Mead over every variable on a smaller simplex, then a few Ceres steps when `ceres`.
// Returns the best point seen, and its Q.
struct PolishResult {
  std::vector<double> x;
  double Q = kInfinity;
  int evaluations = 0;
  bool cancelled = false;
};

inline PolishResult Polish(const CostModel& model, const std::vector<double>& x, double Q,
                           bool ceres, const std::atomic<bool>* cancel) {
  const Scene& scene = model.scene();
  const PlanOptions& options = scene.options;
  CostModel::WorkspacePtr workspace = model.MakeWorkspace();
  SearchState state = SearchState::From(model, workspace.get(), cancel, x, Q);
  const bool per_trajectory = options.roll == RollMode::kPerTrajectory;
  if (per_trajectory) {
    std::vector<double> rolled = state.best_x;
    state.SearchRollsAt(RollSearchScope::kLocal, &rolled);
    // A call: at most kPolishRollEvaluationsPerRoll * n + 1 calls of each Q_i (about as many of
    // Q) and one of Q.
    const int per_call = kPolishRollEvaluationsPerRoll * model.num_robots() + 2;
    const int calls = std::min(kPolishBaseEvaluations, options.max_evaluations / per_call);
    if (calls > 0 && !state.ShouldStop()) RunBaseSearch(&state, calls);
    if (!state.ShouldStop()) {
      rolled = state.best_x;
      state.SearchRollsAt(RollSearchScope::kLocal, &rolled);
    }
  } else {
    RunNelderMead(scene, &state, state.best_x,
                  std::min(options.max_evaluations, kPolishEvaluationsPerRobot), 0.5,
                  kPolishTolerance);
  }
  PolishResult result;
  result.x = state.best_x;
  result.Q = state.best_Q;
  int ceres_evaluations = 0;
  if (ceres && !state.cancelled && !per_trajectory) {
    RunCeres(
        model, workspace.get(), state.best_x,
        std::min(options.max_evaluations, kPolishCeresIterations * (2 * model.num_variables() + 2)),
        &result.x, &result.Q, &ceres_evaluations);
  }
  result.evaluations = state.evaluations + ceres_evaluations;
  result.cancelled = state.cancelled;
  return result;
}

// auto, one roll per robot: successive halving of the screened starts. The screening's short
// searches rank their starts poorly (a start 20th after screening may polish best), so instead of
// polishing the first only, the better half is searched further (a fresh simplex, kRaceEvaluations
// each, within max_evaluations per start), ranked again, and so on until one is left.
inline void RaceStarts(const CostModel& model, std::vector<StartResult>* results,
                       const std::atomic<bool>* cancel) {
  const Scene& scene = model.scene();
  CostModel::WorkspacePtr workspace = model.MakeWorkspace();
  std::vector<int> order(results->size());
  for (size_t k = 0; k < order.size(); ++k) order[k] = static_cast<int>(k);
  // Ties to the lower start index: the order does not depend on threads.
  auto better = [&](int a, int b) {
    const double Q_a = (*results)[a].Q, Q_b = (*results)[b].Q;
    return Q_a < Q_b || (Q_a == Q_b && a < b);
  };
  size_t left = order.size();
  while (left > 1) {
    std::sort(order.begin(), order.begin() + static_cast<long>(left), better);
    left = (left + 1) / 2;
    for (size_t t = 0; t < left; ++t) {
      StartResult& result = (*results)[order[t]];
      if (!(result.Q < model.infeasible_offset())) continue;
      SearchState state = SearchState::From(model, workspace.get(), cancel, result.x, result.Q);
      RunNelderMead(scene, &state, result.x,
                    std::min(kRaceEvaluations, scene.options.max_evaluations - result.evaluations),
                    1.0, kScreenTolerance);
      // Its own history continues where the screening's ended.
      for (const auto& [evaluation, Q] : state.history) {
        result.history.emplace_back(result.evaluations + evaluation, Q);
      }
      result.x = state.best_x;
      result.Q = state.best_Q;
      result.evaluations += state.evaluations;
      if (state.cancelled) {
        result.cancelled = true;
        return;
      }
    }
  }
}

// auto, one roll per robot, after the polish: moves Nelder-Mead cannot make. Its basins are
// narrow (one roll must suit every trajectory) and separated in the floor plane by ridges, so
// each robot in turn is moved over a grid of its floor box, its roll turned a little with it (the
// roll that suits a trajectory depends on where the base is); the best point, if better than the
// plan, starts a Nelder-Mead, whose result replaces the plan when better.
inline void HopRobots(const CostModel& model, std::vector<double>* x, double* Q, int* evaluations,
                      bool* cancelled, const std::atomic<bool>* cancel) {
  const Scene& scene = model.scene();
  const int n = model.num_robots();
  const int rolls_per_robot = (model.num_variables() - 2 * n) / n;
  CostModel::WorkspacePtr workspace = model.MakeWorkspace();
  std::vector<double> trial(x->size()), best(x->size());
  for (int r = 0; r < n && !*cancelled; ++r) {
    const Bounds& bounds = scene.RobotBounds(r);
    double best_Q = *Q;
    for (int i = 0; i < kHopGrid; ++i) {
      for (int j = 0; j < kHopGrid; ++j) {
        for (int k = -kHopRollOffsets; k <= kHopRollOffsets; ++k) {
          trial = *x;
          trial[2 * r] = bounds.x_min + (bounds.x_max - bounds.x_min) * i / (kHopGrid - 1);
          trial[2 * r + 1] = bounds.y_min + (bounds.y_max - bounds.y_min) * j / (kHopGrid - 1);
          for (int t = 0; t < rolls_per_robot; ++t) {
            trial[2 * n + r * rolls_per_robot + t] += k * kHopRollStep;
          }
          const double trial_Q = model.Evaluate(trial.data(), workspace.get());
          ++*evaluations;
          if (trial_Q < best_Q) best_Q = trial_Q, best = trial;
        }
      }
    }
    // The robot where it is, its roll turned all the way round: another roll may suit every
    // trajectory where this one leaves a link against the patient or the table.
    for (int k = 0; k < kHopRollTurns; ++k) {
      trial = *x;
      for (int t = 0; t < rolls_per_robot; ++t) {
        trial[2 * n + r * rolls_per_robot + t] = -kPi + 2.0 * kPi * k / kHopRollTurns;
      }
      const double trial_Q = model.Evaluate(trial.data(), workspace.get());
      ++*evaluations;
      if (trial_Q < best_Q) best_Q = trial_Q, best = trial;
    }
    if (cancel != nullptr && cancel->load(std::memory_order_relaxed)) *cancelled = true;
    if (!(best_Q < *Q) || *cancelled) continue;
    SearchState state = SearchState::From(model, workspace.get(), cancel, best, best_Q);
    RunNelderMead(scene, &state, best, std::min(kHopEvaluations, scene.options.max_evaluations),
                  0.5, kPolishTolerance);
    *evaluations += state.evaluations;
    *cancelled = state.cancelled;
    *x = state.best_x;
    *Q = state.best_Q;
  }
}

// auto, per-trajectory rolls, before the polish: moves the projected search cannot make. F(b)
// changes basin wherever a trajectory's best grid rolls change, so Nelder-Mead from 8 starts
// stops in whichever basin its start lay in, and the basins differ by several per cent. Each robot
// in turn is moved over the centres of a kProjectedHopGrid x kProjectedHopGrid grid of its floor
// box, the others kept where the plan has them, every point scored with its best grid rolls; F
// there ranks the basins poorly (a point ranked second has ended best), so the
// kProjectedHopCandidates best points each get a projected search over the hopping robot's base
// alone (the other robots' table rows are computed once; a search over every base takes about
// twice the time for plans no better on average) and the rolls refined, and the best
// result replaces the plan when better. A robot hops again once another's
// hop has moved the plan, at most kProjectedHopRounds times. The candidates' searches run on up
// to `threads` threads; each starts from its own cell and they are taken in rank order, so the
// result does not depend on the threads.
inline void HopRobotsProjected(const CostModel& model, int threads, std::vector<double>* x,
                               double* Q, int* evaluations, bool* cancelled,
                               const std::atomic<bool>* cancel) {
  const Scene& scene = model.scene();
  const int n = model.num_robots();
  const int grid = RollGrid(scene);
  constexpr int kCells = kProjectedHopGrid * kProjectedHopGrid;
  // One workspace per worker, for the cells and for the candidates' searches.
  std::vector<CostModel::WorkspacePtr> workspaces(WorkerCount(kCells, threads));
  for (CostModel::WorkspacePtr& workspace : workspaces) workspace = model.MakeWorkspace();
  struct Candidate {
    double F = 0.0;
    std::vector<double> x;
  };
  std::vector<Candidate> candidates(kCells);
  struct Searched {
    std::vector<double> x;
    double Q = kInfinity;
    int evaluations = 0;
    bool cancelled = false;
  };
  std::vector<Searched> searched(kProjectedHopCandidates);
  // The plan's version each robot last hopped from; a hop that improves the plan makes a new one.
  int version = 0;
  std::vector<int> hopped_at(n, -1);
  for (int round = 0; round < kProjectedHopRounds; ++round) {
    for (int r = 0; r < n && !*cancelled; ++r) {
      if (hopped_at[r] == version) continue;
      hopped_at[r] = version;
      const Bounds& bounds = scene.RobotBounds(r);
      // Each cell scored on its own (a workspace's results do not depend on what it evaluated
      // before), on up to `threads` threads. A cell from which the robot cannot reach every
      // trajectory (CostModel::CannotReach) is infeasible, so it is scored only when fewer than
      // kProjectedHopCandidates cells are feasible: only then can its rank choose a candidate.
      std::vector<int> scored, unreachable;
      for (int cell = 0; cell < kCells; ++cell) {
        const int i = cell / kProjectedHopGrid, j = cell % kProjectedHopGrid;
        Candidate& candidate = candidates[cell];
        candidate.x = *x;
        candidate.x[2 * r] =
            bounds.x_min + (bounds.x_max - bounds.x_min) * (i + 0.5) / kProjectedHopGrid;
        candidate.x[2 * r + 1] =
            bounds.y_min + (bounds.y_max - bounds.y_min) * (j + 0.5) / kProjectedHopGrid;
        candidate.F = kInfinity;
        (model.CannotReach(candidate.x.data(), r) ? unreachable : scored).push_back(cell);
      }
      auto score = [&](const std::vector<int>& cells) {
        RunInParallel(static_cast<int>(cells.size()), threads, [&](int item, int worker) {
          Candidate& candidate = candidates[cells[item]];
          model.SelectGridRolls(candidate.x.data(), grid, workspaces[worker].get());
          candidate.F = model.Evaluate(candidate.x.data(), workspaces[worker].get());
        });
        *evaluations += static_cast<int>(cells.size()) * (grid + 1);
      };
      score(scored);
      int feasible = 0;
      for (const Candidate& candidate : candidates) {
        feasible += candidate.F < model.infeasible_offset() ? 1 : 0;
      }
      if (feasible < kProjectedHopCandidates) score(unreachable);
      // Ties keep the grid order.
      std::stable_sort(candidates.begin(), candidates.end(),
                       [](const Candidate& a, const Candidate& b) { return a.F < b.F; });
      const int tried = std::min(kProjectedHopCandidates, static_cast<int>(candidates.size()));
      RunInParallel(tried, threads, [&](int c, int worker) {
        SearchState state = SearchState::From(model, workspaces[worker].get(), cancel,
                                              candidates[c].x, candidates[c].F);
        RunProjectedSearch(&state, candidates[c].x, kHopProjectedCalls, r);
        if (!state.ShouldStop()) {
          std::vector<double> rolled = state.best_x;
          state.SearchRollsAt(RollSearchScope::kLocal, &rolled, HopRollEvaluationsPerRoll(n));
        }
        const double exact = ExactQ(model, state.best_x);
        searched[c] = {std::move(state.best_x), exact, state.evaluations, state.cancelled};
      });
      for (int c = 0; c < tried && !*cancelled; ++c) {
        *evaluations += searched[c].evaluations;
        *cancelled = searched[c].cancelled;
        if (searched[c].Q < *Q && !*cancelled) {
          *x = searched[c].x;
          *Q = searched[c].Q;
          hopped_at[r] = ++version;
        }
      }
    }
  }
}

}  // namespace roboplace::planner::search
