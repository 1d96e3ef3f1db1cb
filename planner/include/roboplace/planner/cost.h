// The objective Q of a scene as a function of the placement variables (paper eqs. 1-9).
//
// A CostModel is built once per scene: it precomputes the trajectories in the world frame, the
// pose slots of every robot (guide: each entry; insert: entry, options.insertion_samples points
// between, target), the joint mid-ranges, and each robot's reach shell for the infeasibility
// measure. Evaluate() then does only IK, FK, Jacobian and condition number per pose, in a
// caller-owned Workspace (one per thread; no heap allocation after the first evaluation).
//
// Per robot r and trajectory i the IK branch is chosen by the scene's posture: "auto" takes,
// among the branches that are inside the joint limits at all of r's poses on i and continuous
// along the insertion, the one with the smallest k1 * mean(c) + k2 * mean(phi_pose) (ties: lower
// branch index); a fixed posture uses its branch only. Among the q +- 2 pi copies of a joint the
// copy nearest mid-range is taken at the entry and the copy nearest the previous pose after it.
//
// Q = k1 sum_r c_r + k2 sum_r phi_r + k3 e (+ k_clearance * clearance penalty), with c_r the mean
// condition number over r's poses, phi_r = mean + population std of k over all of r's poses, and
// e = sum over robot pairs of the mean over trajectories of 1 / |p_J5,a - p_J5,b| (entry poses).
// When any robot cannot execute any trajectory, Q = infeasible_offset() + 10 * (failing robot-
// trajectory pairs) + 100 * (violation), where the violation sums, per failing pair, the least
// over branches of how far its poses are outside the workspace (wrist-centre distance to the
// reach shell, m) or the joint limits (rad). It is finite, never NaN, and decreases towards
// feasibility; every feasible Q is below infeasible_offset(). The cost is a pure function of x.
#pragma once

#include <array>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "roboplace/planner/clearance_term.h"
#include "roboplace/planner/placement.h"
#include "roboplace/planner/plan.h"
#include "roboplace/planner/scene.h"

namespace roboplace::planner {

class CostModel {
 public:
  /// Per-thread scratch of Evaluate(); opaque.
  class Workspace;
  struct WorkspaceDeleter {
    void operator()(Workspace* workspace) const;
  };
  using WorkspacePtr = std::unique_ptr<Workspace, WorkspaceDeleter>;

  /// Builds the model; `scene` must outlive it. `clearance` may be null (term off).
  explicit CostModel(const Scene& scene, std::shared_ptr<const ClearanceTerm> clearance = nullptr);
  ~CostModel();
  CostModel(const CostModel&) = delete;
  CostModel& operator=(const CostModel&) = delete;

  const Scene& scene() const { return *scene_; }
  int num_variables() const { return num_variables_; }
  int num_robots() const { return static_cast<int>(scene_->robots.size()); }
  /// Every pose slot evaluated per call (all robots, all trajectories).
  int num_poses() const;
  /// Lower bound of every infeasible Q and upper bound of every feasible Q.
  double infeasible_offset() const { return infeasible_offset_; }

  WorkspacePtr MakeWorkspace() const;

  /// Q at the variables x (size num_variables(); layout of placement.h's Pack()).
  double Evaluate(const double* x, Workspace* workspace) const;
  /// Q when Q < bound; otherwise some value v with bound <= v <= Q, for a search that only needs
  /// to know that x is no better than `bound` (the clearance pairs left once the rest of Q and
  /// the pairs measured so far reach it are skipped). LastBreakdown() then has v as Q and the
  /// clearance measured so far.
  double Evaluate(const double* x, Workspace* workspace, double bound) const;
  /// Q_i, the objective of trajectory i alone at x: Q's formula on i's poses only (c and phi per
  /// robot over its poses on i, e over robot pairs at i's entry, the clearance penalty of i), so
  /// that Q = mean over i of Q_i exactly except for phi's std, which Q takes over all poses of a
  /// robot. Depends on the bases and i's rolls only; an evaluation costs about 1/T of Evaluate().
  /// Leaves LastBreakdown() as it was. Infeasible: the same measure as Q's, on i's pairs.
  double EvaluateTrajectory(int trajectory, const double* x, Workspace* workspace) const;
  /// Same, with Evaluate()'s bound: exact below it, some value in [bound, Q_i] above.
  double EvaluateTrajectory(int trajectory, const double* x, Workspace* workspace,
                            double bound) const;
  /// Replaces the rolls in x by the best combination of `grid` rolls per robot (-180 deg, then
  /// steps of 360 / grid), for the bases in x: every robot-trajectory pair is evaluated once at
  /// each grid roll (its terms depend on its own roll only) and the combinations are then scored
  /// from that table, each trajectory on Q_i (per-trajectory rolls) or all at once on Q (per-robot
  /// rolls, where the score is Q itself). The clearance term is evaluated for the combinations in
  /// increasing order of the rest of the score, until that alone exceeds the best so far. More
  /// than kMaxRollCombinations combinations: coordinate sweeps instead. Returns the score of the
  /// rolls chosen (mean of the Q_i, or Q). Allocates only on the first call with a given grid.
  double SelectGridRolls(double* x, int grid, Workspace* workspace) const;
  static constexpr int kMaxRollCombinations = 20000;
  /// True when `robot`, at its base in x, cannot reach some point of some trajectory at any tool
  /// roll: its wrist centre would lie outside its reach shell by more than a margin. Then Q is
  /// infeasible at x whatever the rolls and the other bases are. False when unsure (always for
  /// robots whose wrist centre moves in the TCP frame). Cheap: no IK.
  bool CannotReach(const double* x, int robot) const;
  /// When `robot` cannot reach some point of `trajectory` from any base in its floor region at
  /// any tool roll (CannotReach's test over the whole region: the base's yaw fixed, joint 1
  /// vertical), how far its wrist centre stays beyond its reach at the least (m, > 0); else 0
  /// (also when unsure).
  double ShortfallEverywhere(int robot, int trajectory) const;
  /// Q and its terms after an Evaluate() with this workspace.
  const CostBreakdown& LastBreakdown(const Workspace& workspace) const;
  /// Everything for reporting: the terms, every pose and every trajectory record, with the
  /// failure reasons naming trajectory and robot. Allocates; not for the inner loop.
  CostBreakdown Evaluate(const Placement& placement,
                         std::vector<TrajectoryRecord>* trajectories) const;

  /// Wrist-centre (joint-5 origin) position in the TCP frame of robot r (constant for wrists
  /// whose joint-5 origin lies on joint 6's axis).
  const Vector3& p_TJ5(int r) const;

 private:
  struct RobotModel;
  struct SlotModel;

  void EvaluateInto(const double* x, Workspace* ws, bool record,
                    double bound = std::numeric_limits<double>::infinity()) const;
  /// Q0 + k_clearance * (the clearance penalty of the `count` solutions in the workspace, scaled
  /// by `scale`, capped), exact below `bound`, else some value in [bound, that] (Evaluate()).
  double AddClearance(double Q0, int count, double scale, double bound, Workspace* ws,
                      double* penalty) const;
  void PlaceBases(const double* x, Workspace* ws) const;
  /// Pairs of bases placed in *ws whose footprints overlap, added to *failures, and their
  /// summed relative overlap (need - apart) / need.
  double FootprintViolation(const Workspace* ws, int* failures) const;
  /// IK, branch choice and criteria of one robot-trajectory pair into the workspace.
  void EvaluateSlot(int slot_index, double roll, Workspace* ws, bool record) const;
  /// Clearance penalty of the combination `digits` (grid indices per robot) over the slots of
  /// trajectory `trajectory`, or of every trajectory when it is -1, from the roll table; exact
  /// when at most `limit` (ClearanceQuery::limit). With `contact`, the lower bound of
  /// ClearanceQuery::contact instead.
  double TablePenalty(int trajectory, double limit, const ClearancePairs& pairs, Workspace* ws,
                      bool* contact = nullptr) const;
  void FillSolutions(const SlotModel& slot, Workspace* ws, int* count) const;
  /// The table's poses of pair slot_index at grid roll k, appended to ws->solutions.
  void FillTableSolutions(int slot_index, int k, Workspace* ws, int* count) const;
  /// The clearance term's penalty of ws->solutions[0, count) (>= 0; exact up to `limit`; with
  /// `contact`, ClearanceQuery::contact's lower bound).
  double SolutionsPenalty(int count, double limit, const ClearancePairs& pairs, Workspace* ws,
                          bool* contact = nullptr) const;
  std::string DescribeFailure(const SlotModel& slot, const Workspace& ws,
                              const std::array<bool, 8>& valid,
                              const std::array<double, 8>& violation) const;

  const Scene* scene_;
  std::shared_ptr<const ClearanceTerm> clearance_;
  int num_variables_ = 0;
  double infeasible_offset_ = 1e3;
  /// Insertion poses per trajectory (entry, samples, target) when a robot inserts, else 1.
  int insertion_points_ = 1;
  std::vector<RobotModel> robots_;
  std::vector<SlotModel> slots_;            ///< Robot-trajectory pairs, robot-major.
  std::vector<Vector3> p_WE_, p_WG_, d_W_;  ///< [trajectory] entry, target, unit axis in W.
};

/// Convenience: a model built and evaluated once (reporting, `roboplace evaluate`), with the FCL
/// clearance term (MakeClearanceTerm) when scene.weights.k_clearance > 0, as Plan() uses.
PlanResult EvaluateScenePlacement(const Scene& scene, const Placement& placement);

}  // namespace roboplace::planner
