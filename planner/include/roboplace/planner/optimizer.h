// Planning a scene: the search for the base positions and tool rolls that minimise Q.
//
// Solvers (scene.options.solver):
//   - nelder-mead: NLopt's bounded LN_NELDERMEAD (search/nelder_mead_nlopt.h), the paper's
//     fminsearch, from each start;
//   - ceres: a Ceres least-squares problem whose residuals r satisfy 0.5 |r|^2 = Q (numeric
//     central differences for the IK-dependent terms, auto-diff for a tiny roll regularisation),
//     from each start;
//   - auto (default): with one roll per trajectory, the rolls eliminated: for given bases the best
//     rolls on a 30 degree grid are found exactly from a table of every robot-trajectory pair at
//     every grid roll (CostModel::SelectGridRolls), so that Nelder-Mead searches the 2N base
//     coordinates only (the "projected search"). Each start: a short projected search, then the
//     rolls refined locally (roll_search.h); the best start: a longer projected search and the
//     rolls refined again. With one roll per robot (the paper's 3N variables, coupled through
//     every trajectory), Nelder-Mead over all variables from each start. Then, in both modes,
//     Nelder-Mead restarted and Ceres polish the best result; the best point found is kept.
// Starts (scene.options.starts): the first one from the scene's `start` keys when every robot has
// one; the others sampled inside the floor regions of workspace_hull.h (the base positions from
// which every wrist centre a robot needs lies in its sampled reachable hull), each the best of a
// few draws (auto scores each draw with its best grid rolls). Start k draws from its own generator
// seeded by (options.seed, k) and the results are reduced in start order, so the plan depends on
// the seed only, not on options.threads. Bounds (the scene's or each robot's floor region) are
// respected; rolls are unbounded and reported wrapped to (-180, 180] degrees.
//
// The library never prints: progress goes to the optional callback, serialized (never called
// concurrently), from whichever thread finished the work.
//
// Plan() is the search only; PlanAndVerify (verify.h) plans and then runs the execution check,
// and is the call for a plan to use.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <string>

#include "roboplace/planner/cost.h"
#include "roboplace/planner/plan.h"
#include "roboplace/planner/scene.h"

namespace roboplace::planner {

struct PlanProgress {
  std::string stage;      ///< "regions", "starts", "race", "polish", "hop" or "done".
  int starts_done = 0;    ///< Starts finished so far.
  int starts = 0;         ///< Starts in total.
  int evaluations = 0;    ///< Cost evaluations so far (all threads).
  double best_Q = 0.0;    ///< Best Q so far (+inf before the first start finished).
  bool feasible = false;  ///< Whether that best is feasible.
  int round = 0;          ///< The search's round (PlanAndVerify's replans), from 0.
};
using ProgressCallback = std::function<void(const PlanProgress&)>;

/// Where the starts come from.
enum class StartStrategy {
  kWorkspaceRegions,  ///< Inside the CGAL floor regions (default).
  kUniform,           ///< Uniform in the bounds ("naive", for comparison).
};

/// What a caller can set beyond the scene's options.
struct PlannerSettings {
  StartStrategy start_strategy = StartStrategy::kWorkspaceRegions;
  /// Clearance term of Q, used when scene.weights.k_clearance > 0; null = FCL full-link clearance
  /// (MakeClearanceTerm).
  std::shared_ptr<const ClearanceTerm> clearance;
  /// When set and true, every search stops at its next evaluation; the plan then holds the best
  /// point found so far with status infeasible and reason "cancelled".
  const std::atomic<bool>* cancel = nullptr;
  /// Draws per start; the best of them starts the search. 0: inside the regions, 3 for auto with
  /// per-trajectory rolls (each draw costs a roll table), else 8; uniform starts, 1.
  int draws_per_start = 0;
  /// auto with per-trajectory rolls: the hops before the polish (docs/method.md); off only to
  /// measure what they buy.
  bool hops = true;
  /// auto with one roll per robot: the Ceres steps that end each polish (docs/method.md); off only
  /// to measure what they buy. Per-trajectory rolls have none.
  bool polish = true;
};

/// The search alone, unverified: the placement that minimises Q under the scene's options. Its
/// status kFeasible says only that every pose of the cost model is reachable, not that the
/// trajectories execute (continuous IK branch, joint steps, full-link clearance): the plan a
/// caller acts on comes from PlanAndVerify (verify.h), which never returns a plan feasible that
/// failed its execution check. Plan() leaves `verification` empty. Throws std::invalid_argument
/// when the scene is not valid (ValidateScene's messages); an unreachable scene is a value
/// (status infeasible, reason naming the trajectory and robot that fail and why).
PlanResult Plan(const Scene& scene, const ProgressCallback& progress = {});
PlanResult Plan(const Scene& scene, const PlannerSettings& settings,
                const ProgressCallback& progress = {});

}  // namespace roboplace::planner
