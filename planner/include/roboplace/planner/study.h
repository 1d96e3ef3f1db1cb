// The paper's experiments (section 3) as studies: the Monte Carlo evaluation over random
// patient poses (3.2), the effect of the separation criterion on dexterity (Fig. 4) and the
// plans of the individual criteria (Fig. 2).
//
// Monte Carlo: sample i moves the scene's patient frame by a random height offset (along W's z)
// and a random orientation (roll, pitch, yaw about the axes of P, fixed-axis order as URDF):
//   X_WP' = Translation(0, 0, dz) * X_WP * R(roll, pitch, yaw),
// each drawn uniformly within MonteCarloOptions' ranges from a generator seeded by (seed, i)
// alone, so a sample is the same whatever the jobs, shards or the other samples. Environment
// objects listed in `carried` move with the patient (a head holder, say); the others stay. Each
// sample is planned (threads = 1, the scene's weights, solver, starts and seed) and a feasible
// plan is verified (robustness off). Rows are id-keyed like sweep rows and written, sharded,
// resumed and merged the same way (sweep.h).
//
// Fig. 4: for each of `samples` patient poses (drawn as above; sample 0 is the scene's own
// pose) the scene is planned twice, with k3 = 0 (k1, k2 kept) and with the scene's weights, and
// each feasible plan is verified (robustness off). For each trajectory where both plans are
// feasible and each robot, the trajectory's condition number is the mean normalized condition
// number c over that robot's poses on it. The paper
// scales it to [0, 1] with lower values better; we use the scaling s = 1 - 1/c (0 = isotropic,
// 1 = singular; 1/c is InverseConditionNumber), and report the mean deterioration (mean s with
// separation - mean s without) / mean s without, per robot and over both robots, beside the same
// ratio on raw c. The paper: about 35 %. The same plans give the paper's Fig. 3 reading
// (Fig3Reading): per weighting, the J5 distances, the smallest full-link clearance and the
// trajectories where two bodies touch (the paper: without separation the robots collide).
//
// Fig. 2: three plans of the scene's pose, a) k1 only (1, 0, 0), b) k2 only (0, 1, 0), c) the
// scene's k1 and k2 with k3 = 0; for each the mean distance from each robot's base origin to
// the tool points it works at (the paper: a) puts the targets close to the base, b) far, c) in
// between), and the plan's verification (robustness off).
//
// Studies do not fail on a plan that does not verify: its check is part of the reading
// (StudyPlanCheck), as the Monte Carlo rows count the trajectories executed.
//
// The library never prints; progress goes to the SweepRowCallback-like callbacks below.
#pragma once

#include <atomic>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "roboplace/planner/plan.h"
#include "roboplace/planner/scene.h"
#include "roboplace/planner/sweep.h"

namespace roboplace::planner {

// ---- Monte Carlo -----------------------------------------------------------------------------

/// Ranges of the random patient poses; angles in radians, lengths in metres. Defaults: height
/// +-0.1 m, yaw +-30 deg, roll and pitch +-10 deg.
struct MonteCarloOptions {
  int samples = 200;  ///< Number of random patient poses (ids 0 .. samples - 1), >= 1.
  unsigned seed = 1;  ///< Seed of the poses (the planner's own seed is the scene's).
  double height_min = -0.10, height_max = 0.10;
  double roll_min = DegToRad(-10.0), roll_max = DegToRad(10.0);
  double pitch_min = DegToRad(-10.0), pitch_max = DegToRad(10.0);
  double yaw_min = DegToRad(-30.0), yaw_max = DegToRad(30.0);
  std::vector<std::string> carried;  ///< Environment objects moved with the patient.
  /// Throws std::invalid_argument naming the field and value (samples >= 1, min <= max, finite,
  /// angles within +-180 deg) or an unknown carried object (when `scene` is given).
  void Validate(const Scene* scene = nullptr) const;
};

/// One random patient pose.
struct PatientOffset {
  double height = 0.0;                        ///< m along W's z.
  double roll = 0.0, pitch = 0.0, yaw = 0.0;  ///< rad about P's axes.
};

/// Sample `id`'s pose offset: a function of (options.seed, id) and the ranges only.
PatientOffset SamplePatientOffset(const MonteCarloOptions& options, int id);
/// Environment objects that contain the patient frame's origin (the head, a head holder around
/// it): the default of MonteCarloOptions::carried in the CLI, so that the patient's own body
/// moves with the patient while the table and the room stay.
std::vector<std::string> ObjectsAtPatientOrigin(const Scene& scene);
/// The scene with its patient frame (and carried objects) moved by `offset`.
Scene MovePatient(const Scene& scene, const PatientOffset& offset,
                  const std::vector<std::string>& carried);

struct MonteCarloRow {
  int id = 0;
  double height = 0.0;  ///< m (the CSV column is height_m).
  double roll_deg = 0.0, pitch_deg = 0.0, yaw_deg = 0.0;
  bool feasible = false;  ///< The optimizer found a feasible placement.
  double Q = 0.0;
  int trajectories = 0;          ///< Trajectories of the scene.
  int executed = 0;              ///< Trajectories that passed verification.
  int collisions = 0;            ///< Trajectories whose first failure is "collision".
  double min_clearance = 0.0;    ///< m over the verified trajectories; NaN when not verified.
  double min_j5_distance = 0.0;  ///< m; NaN when not verified.
  double worst_condition_number = 0.0;  ///< Over verified samples; NaN when not verified.
  /// Per-trajectory failures, "reason:count" joined by ';' in reason order ("" = none); an
  /// infeasible plan counts as "plan infeasible:1".
  std::string failures;
  std::string reason;         ///< The optimizer's reason when infeasible.
  std::vector<double> x, y;   ///< [robot] planned base, m.
  double plan_seconds = 0.0;  ///< Wall times: the only varying columns.
  double verify_seconds = 0.0;
};

bool SameResult(const MonteCarloRow& a, const MonteCarloRow& b);

/// Plans and verifies sample `id` (threads = 1). `world`: a collision world of the scene, used
/// when no object is carried (null: one is built per sample).
MonteCarloRow RunMonteCarloSample(const Scene& scene, const MonteCarloOptions& options, int id,
                                  CollisionWorld* world, const std::atomic<bool>* cancel = nullptr);

using MonteCarloCallback =
    std::function<void(const MonteCarloRow& row, const SweepProgress& progress)>;

/// Runs the given sample ids on `jobs` threads; rows sorted by id. A sample cut short by
/// *cancel is dropped.
std::vector<MonteCarloRow> RunMonteCarlo(const Scene& scene, const MonteCarloOptions& options,
                                         const std::vector<int>& ids, int jobs,
                                         const std::atomic<bool>* cancel = nullptr,
                                         const MonteCarloCallback& on_row = {});

/// Ids 0 .. options.samples - 1 that belong to the shard and have no row in `done`.
std::vector<int> PendingSamples(const MonteCarloOptions& options, const Shard& shard,
                                const std::vector<MonteCarloRow>& done);
/// Rows of an existing output kept for these options: each row's id and pose must be what the
/// options draw, else std::runtime_error naming the source and the id (a different study).
std::vector<MonteCarloRow> MonteCarloRowsToResume(const MonteCarloOptions& options,
                                                  const std::vector<MonteCarloRow>& existing,
                                                  const std::string& source);

struct TimeStatistics {
  double total = 0.0, mean = 0.0, median = 0.0, p95 = 0.0, max = 0.0;  ///< s
};
TimeStatistics ComputeTimeStatistics(std::vector<double> seconds);

struct MonteCarloSummary {
  int samples = 0;
  int feasible = 0;        ///< Samples with a feasible plan.
  int fully_executed = 0;  ///< Samples whose every trajectory passed.
  int trajectories = 0;    ///< Over all samples.
  int executed = 0;
  double execution_rate = 0.0;          ///< executed / trajectories (the paper's "execution rate").
  int collisions = 0;                   ///< Trajectories failing by collision.
  std::map<std::string, int> failures;  ///< By reason, over trajectories ("plan infeasible").
  double min_clearance = 0.0;           ///< m, over verified samples (NaN when none).
  TimeStatistics plan_time, verify_time, sample_time;
};
MonteCarloSummary SummarizeMonteCarlo(const std::vector<MonteCarloRow>& rows);

std::vector<std::string> MonteCarloCsvHeader(int robots);
std::string MonteCarloToCsv(int robots, const std::vector<MonteCarloRow>& rows);
std::vector<MonteCarloRow> MonteCarloFromCsv(const std::string& text, const std::string& source,
                                             int* robots = nullptr);
/// {"format": "roboplace-montecarlo", "version": 1, "scene", "robots", "samples", "seed",
///  "ranges": {...}, "rows": [...]}
nlohmann::json MonteCarloToJson(const Scene& scene, const MonteCarloOptions& options,
                                const std::vector<MonteCarloRow>& rows);
std::vector<MonteCarloRow> MonteCarloFromJson(const nlohmann::json& json,
                                              const std::string& source);
nlohmann::json MonteCarloSummaryToJson(const MonteCarloSummary& summary);

// ---- The execution check of a study's plan ----------------------------------------------------

/// How one plan of a study fared in the execution check (verify.h).
struct StudyPlanCheck {
  bool feasible = false;  ///< The optimizer found a feasible placement (then it was verified).
  bool verified = false;  ///< Feasible and every trajectory executed.
  int trajectories = 0;   ///< Trajectories of the scene.
  int executed = 0;       ///< Trajectories that passed the check (0 when infeasible).
  /// Trajectories where two checked bodies touch or overlap at some sample (clearance <= 0),
  /// whatever failed first there.
  int collisions = 0;
  /// Of those, trajectories whose deepest contact is between bodies of two robots.
  int robot_collisions = 0;
  /// Smallest clearance over every trajectory, with its pair; distance NaN when not verified.
  ClearanceRecord min_clearance;
  /// The first trajectory that failed: "T3: collision at s = 0.000: a - b ..." ("" when none).
  std::string first_failure;
};

/// The check of `plan` (of a scene with `trajectories` trajectories) from plan.verification.
StudyPlanCheck SummarizePlanCheck(const PlanResult& plan, int trajectories);
/// {"feasible", "verified", "trajectories", "executed", "collisions", "robot_collisions",
///  "min_clearance": {"distance" (m, null when not verified), "body_a", "body_b", "s"},
///  "first_failure"}
nlohmann::json StudyPlanCheckToJson(const StudyPlanCheck& check);

// ---- Fig. 4 ----------------------------------------------------------------------------------

/// The scaled condition number of the Fig. 4 study: 1 - 1/c, in [0, 1), lower is better.
double ScaledConditionNumber(double c);

struct Fig4Options {
  /// Patient poses; 0 = as many as needed: rounds of ceil(min_trajectories / trajectories)
  /// poses are planned until min_trajectories trajectories have both plans feasible (at most
  /// 10 rounds).
  int samples = 0;
  int min_trajectories = 30;
  MonteCarloOptions poses;  ///< Ranges and seed of the poses (samples field unused).
  int jobs = 1;
};

struct Fig4Trajectory {
  int sample = 0;
  std::string trajectory;
  std::vector<double> c_without;  ///< [robot] mean c on this trajectory, k3 = 0.
  std::vector<double> c_with;     ///< [robot] with the scene's weights.
};

/// One plan of the Fig. 4 study, verified.
struct Fig4Plan {
  int sample = 0;
  bool separation = false;  ///< false: k3 = 0; true: the scene's weights.
  double Q = 0.0;
  StudyPlanCheck check;
};

/// The paper's Fig. 3 read off the plans of one weighting (all poses of the study).
struct Fig3Reading {
  int plans = 0;
  int feasible = 0;
  int verified = 0;               ///< Plans whose every trajectory executed.
  int trajectories = 0;           ///< Of the feasible plans.
  int executed = 0;               ///< Of those, executed.
  int collisions = 0;             ///< Of those, with two bodies touching (StudyPlanCheck).
  int robot_collisions = 0;       ///< Of those, deepest contact between two robots.
  int colliding_plans = 0;        ///< Feasible plans with at least one colliding trajectory.
  double mean_j5_distance = 0.0;  ///< m, at the entries of the compared trajectories (eq. 5).
  double min_j5_distance = 0.0;   ///< m, same trajectories; NaN when none.
  ClearanceRecord min_clearance;  ///< Over the feasible plans; distance NaN when none.
};

struct Fig4Result {
  Weights without, with;  ///< The two weightings compared.
  int samples = 0;
  int infeasible_plans = 0;     ///< Plans (of 2 x samples) that were infeasible.
  std::vector<Fig4Plan> plans;  ///< Every plan: pose by pose, without then with.
  Fig3Reading fig3_without, fig3_with;
  std::vector<std::string> robots;
  std::vector<Fig4Trajectory> trajectories;  ///< Both plans feasible; sample, then scene order.
  std::vector<double> scaled_without, scaled_with;  ///< [robot] mean of 1 - 1/c.
  std::vector<double> raw_without, raw_with;        ///< [robot] mean c.
  std::vector<double> deterioration;                ///< [robot] % change of the mean scaled value.
  std::vector<double> raw_deterioration;            ///< [robot] % change of the mean c.
  double mean_deterioration = 0.0;      ///< % over robots (scaled) — the paper's ~35 %.
  double mean_raw_deterioration = 0.0;  ///< % over robots (raw c).
  /// The same with min-max scaling over the study's values of each robot (both weightings
  /// pooled): s = (c - min) / (max - min), the other reading of the paper's "scaled to 0..1".
  std::vector<double> minmax_without, minmax_with, minmax_deterioration;  ///< [robot]
  double mean_minmax_deterioration = 0.0;             ///< % over robots (min-max scaled).
  std::vector<double> mean_j5_without, mean_j5_with;  ///< m, mean over trajectories.
};

/// Throws std::invalid_argument on bad options; plans infeasible are counted, not thrown.
Fig4Result RunFig4Study(const Scene& scene, const Fig4Options& options,
                        const std::atomic<bool>* cancel = nullptr,
                        const std::function<void(const SweepProgress&)>& progress = {});
nlohmann::json Fig4ToJson(const Fig4Result& result);
/// One row per (sample, trajectory): sample, trajectory, c_without_r1.., c_with_r1.., scaled.
std::string Fig4ToCsv(const Fig4Result& result);

// ---- Fig. 2 ----------------------------------------------------------------------------------

struct Fig2Case {
  std::string label;  ///< "a) condition number only", ...
  Weights weights;
  PlanResult plan;                               ///< Verified when feasible (robustness off).
  StudyPlanCheck check;                          ///< The plan's verification, summarized.
  std::vector<double> mean_distance;             ///< [robot] m, base origin to tool points.
  std::vector<double> mean_horizontal_distance;  ///< [robot] m, in the floor plane.
};
struct Fig2Result {
  std::vector<std::string> robots;
  std::vector<Fig2Case> cases;  ///< a, b, c.
};

/// Mean distance from robot r's base origin to the points its tool works at in `plan` (every
/// reachable pose of r), m; `horizontal` measures in W's x-y plane. NaN without poses.
double MeanBaseToTargetDistance(const Scene& scene, const PlanResult& plan, int r, bool horizontal);

Fig2Result RunFig2Study(const Scene& scene, int jobs, const std::atomic<bool>* cancel = nullptr);
nlohmann::json Fig2ToJson(const Scene& scene, const Fig2Result& result);

}  // namespace roboplace::planner
