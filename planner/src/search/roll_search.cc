#include "search/roll_search.h"

#include <cmath>
#include <functional>

#include "search/nelder_mead_nlopt.h"

namespace roboplace::planner {
namespace {

/// The first simplex of the local scope (rad).
constexpr double kLocalStep = 0.15;

// Searches the entries `indices` of *x on f (which reads the whole vector); returns the calls.
int SearchRollSet(const std::function<double(const double*, double)>& f,
                  const std::vector<int>& indices, RollSearchScope scope, int grid,
                  int evaluations_per_roll, const std::atomic<bool>* cancel,
                  std::vector<double>* x) {
  auto cancelled = [&] { return cancel != nullptr && cancel->load(std::memory_order_relaxed); };
  const int m = static_cast<int>(indices.size());
  int calls = 0;
  std::vector<double> best = *x, trial = *x;
  double best_f = f(best.data(), HUGE_VAL);
  ++calls;
  const double step = scope == RollSearchScope::kGlobal ? kPi / grid : kLocalStep;
  if (!cancelled()) {
    NelderMeadSettings settings;
    settings.lower.assign(m, -HUGE_VAL);
    settings.upper.assign(m, HUGE_VAL);
    settings.steps.assign(m, step);
    settings.max_evaluations = evaluations_per_roll * m;
    settings.ftol_rel = 1e-6;
    std::vector<double> rolls(m);
    for (int a = 0; a < m; ++a) rolls[a] = best[indices[a]];
    trial = best;
    // The search's first call is at its start, whose value is known: not evaluated again.
    bool at_start = true;
    const int searched = MinimizeNelderMead(
        [&](const double* r, double bound, bool* stop) {
          if (at_start) {
            at_start = false;
            return best_f;
          }
          for (int a = 0; a < m; ++a) trial[indices[a]] = r[a];
          // At or above the bound: above the best so far, so not kept.
          const double value = f(trial.data(), bound);
          if (value < best_f) best_f = value, best = trial;
          *stop = cancelled();
          return value;
        },
        settings, &rolls);
    calls += at_start ? searched : searched - 1;
  }
  *x = best;
  return calls;
}

}  // namespace

void SearchRolls(const CostModel& model, CostModel::Workspace* workspace, RollSearchScope scope,
                 std::vector<double>* x, RollSearchCount* count, const std::atomic<bool>* cancel,
                 int evaluations_per_roll) {
  const Scene& scene = model.scene();
  const int n = model.num_robots();
  const int T = static_cast<int>(scene.trajectories.size());
  const int grid = RollGrid(scene);
  if (scope == RollSearchScope::kGlobal) {
    model.SelectGridRolls(x->data(), grid, workspace);
    count->evaluations += grid;
  }
  std::vector<int> indices(n);
  if (scene.options.roll == RollMode::kPerRobot) {
    for (int r = 0; r < n; ++r) indices[r] = 2 * n + r;
    count->evaluations += SearchRollSet(
        [&](const double* v, double bound) { return model.Evaluate(v, workspace, bound); }, indices,
        scope, grid, evaluations_per_roll, cancel, x);
    return;
  }
  for (int i = 0; i < T; ++i) {
    for (int r = 0; r < n; ++r) indices[r] = 2 * n + r * T + i;
    count->trajectory_evaluations += SearchRollSet(
        [&](const double* v, double bound) {
          return model.EvaluateTrajectory(i, v, workspace, bound);
        },
        indices, scope, grid, evaluations_per_roll, cancel, x);
  }
}

}  // namespace roboplace::planner
