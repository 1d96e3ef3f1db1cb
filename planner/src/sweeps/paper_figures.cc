// The paper's Fig. 4 (with and without the separation criterion) and Fig. 2 (the criteria one
// at a time), and the summary of a study plan's execution check.
#include "roboplace/planner/study.h"
#include "sweeps/study_common.h"

namespace roboplace::planner {

using namespace studies;  // NOLINT(google-build-using-namespace): the studies' shared parts.

// ---- The execution check of a study's plan ----------------------------------------------------

namespace {

// "guide" of "guide/link_3"; "" for an environment object ("table").
std::string RobotOfBody(const std::string& body) {
  const std::size_t slash = body.find('/');
  return slash == std::string::npos ? std::string() : body.substr(0, slash);
}

}  // namespace

StudyPlanCheck SummarizePlanCheck(const PlanResult& plan, int trajectories) {
  StudyPlanCheck check;
  check.trajectories = trajectories;
  check.feasible = plan.status == PlanStatus::kFeasible;
  check.min_clearance.distance = kNaN;
  if (!check.feasible || !plan.verification) return check;
  const VerificationResult& v = *plan.verification;
  check.min_clearance = v.min_clearance;
  for (const TrajectoryCheck& t : v.trajectories) {
    if (t.ok) {
      ++check.executed;
    } else if (check.first_failure.empty()) {
      check.first_failure =
          fmt::format("{}: {} at s = {:.3f}: {}", t.name, t.failure, t.failure_s, t.detail);
    }
    if (t.min_clearance.distance <= 0.0) {
      ++check.collisions;
      if (RobotOfBody(t.min_clearance.body_a) != RobotOfBody(t.min_clearance.body_b) &&
          !RobotOfBody(t.min_clearance.body_a).empty() &&
          !RobotOfBody(t.min_clearance.body_b).empty()) {
        ++check.robot_collisions;
      }
    }
  }
  check.verified = v.all_pass();
  return check;
}

json StudyPlanCheckToJson(const StudyPlanCheck& c) {
  return {{"feasible", c.feasible},
          {"verified", c.verified},
          {"trajectories", c.trajectories},
          {"executed", c.executed},
          {"collisions", c.collisions},
          {"robot_collisions", c.robot_collisions},
          {"min_clearance",
           {{"distance", NumberJson(c.min_clearance.distance)},
            {"body_a", c.min_clearance.body_a},
            {"body_b", c.min_clearance.body_b},
            {"s", c.min_clearance.s}}},
          {"first_failure", c.first_failure}};
}

// ---- Fig. 4 ----------------------------------------------------------------------------------

double ScaledConditionNumber(double c) { return c >= 1.0 ? 1.0 - 1.0 / c : kNaN; }

Fig4Result RunFig4Study(const Scene& scene, const Fig4Options& options,
                        const std::atomic<bool>* cancel,
                        const std::function<void(const SweepProgress&)>& progress) {
  if (options.jobs < 1) {
    throw std::invalid_argument(fmt::format("--jobs must be >= 1, got {}", options.jobs));
  }
  if (options.samples < 0) {
    throw std::invalid_argument(fmt::format("--samples must be >= 0, got {}", options.samples));
  }
  MonteCarloOptions poses = options.poses;
  poses.samples = 1;
  poses.Validate(&scene);
  const int per_sample = std::max<int>(1, static_cast<int>(scene.trajectories.size()));
  const int samples = options.samples > 0
                          ? options.samples
                          : std::max(1, (options.min_trajectories + per_sample - 1) / per_sample);

  Fig4Result result;
  result.samples = samples;
  result.with = scene.weights;
  result.without = scene.weights;
  result.without.k3 = 0.0;
  for (const SceneRobot& robot : scene.robots) result.robots.push_back(robot.name);
  const int robots = static_cast<int>(scene.robots.size());

  // Plans of pose s: item 2 s without separation, 2 s + 1 with it. With an automatic pose count
  // the study adds poses in rounds until enough trajectories have both plans feasible (at most
  // kMaxRounds rounds of the first round's size).
  constexpr int kMaxRounds = 10;
  std::vector<std::optional<PlanResult>> plans;
  std::mutex mutex;
  int done = 0;
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::vector<double>> scaled_without(robots), scaled_with(robots), raw_without(robots),
      raw_with(robots);
  std::vector<double> j5_without, j5_with;
  int planned = 0;  // poses planned so far
  for (int round = 0; round < (options.samples > 0 ? 1 : kMaxRounds); ++round) {
    const int first = planned;
    const int count = samples;
    planned += count;
    plans.resize(2 * planned);
    RunInParallel(
        2 * count, options.jobs,
        [&](int item, int) {
          const int sample = first + item / 2;
          const Weights& w = item % 2 == 0 ? result.without : result.with;
          const PatientOffset offset =
              sample == 0 ? PatientOffset{} : SamplePatientOffset(options.poses, sample);
          const Scene moved =
              MovePatient(SceneForWeights(scene, w.k1, w.k2, w.k3), offset, options.poses.carried);
          PlanResult plan = PlanAndVerifyQuietly(moved, nullptr, cancel);
          const std::lock_guard<std::mutex> lock(mutex);
          plans[2 * first + item] = std::move(plan);
          ++done;
          if (progress) progress(SweepProgress{done, 2 * planned, Seconds(start)});
        },
        cancel);
    if (cancel != nullptr && cancel->load()) {
      throw std::runtime_error("the Fig. 4 study was cancelled");
    }
    for (int sample = first; sample < planned; ++sample) {
      const PlanResult& without = *plans[2 * sample];
      const PlanResult& with = *plans[2 * sample + 1];
      for (const PlanResult* plan : {&without, &with}) {
        Fig4Plan record;
        record.sample = sample;
        record.separation = plan == &with;
        record.Q = plan->cost.Q;
        record.check = SummarizePlanCheck(*plan, static_cast<int>(scene.trajectories.size()));
        result.plans.push_back(std::move(record));
      }
      result.infeasible_plans += without.status == PlanStatus::kFeasible ? 0 : 1;
      result.infeasible_plans += with.status == PlanStatus::kFeasible ? 0 : 1;
      if (without.status != PlanStatus::kFeasible || with.status != PlanStatus::kFeasible) {
        continue;
      }
      for (std::size_t i = 0; i < scene.trajectories.size(); ++i) {
        if (i >= without.trajectories.size() || i >= with.trajectories.size()) break;
        Fig4Trajectory t;
        t.sample = sample;
        t.trajectory = scene.trajectories[i].name;
        bool valid = true;
        for (int r = 0; r < robots; ++r) {
          t.c_without.push_back(TrajectoryConditionNumber(without.trajectories[i], r));
          t.c_with.push_back(TrajectoryConditionNumber(with.trajectories[i], r));
          valid = valid && std::isfinite(t.c_without.back()) && std::isfinite(t.c_with.back());
        }
        if (!valid) continue;
        for (int r = 0; r < robots; ++r) {
          scaled_without[r].push_back(ScaledConditionNumber(t.c_without[r]));
          scaled_with[r].push_back(ScaledConditionNumber(t.c_with[r]));
          raw_without[r].push_back(t.c_without[r]);
          raw_with[r].push_back(t.c_with[r]);
        }
        j5_without.push_back(without.trajectories[i].j5_distance);
        j5_with.push_back(with.trajectories[i].j5_distance);
        result.trajectories.push_back(std::move(t));
      }
    }
    if (static_cast<int>(result.trajectories.size()) >= options.min_trajectories) break;
  }
  result.samples = planned;
  double sum = 0.0, raw_sum = 0.0;
  for (int r = 0; r < robots; ++r) {
    result.scaled_without.push_back(Mean(scaled_without[r]));
    result.scaled_with.push_back(Mean(scaled_with[r]));
    result.raw_without.push_back(Mean(raw_without[r]));
    result.raw_with.push_back(Mean(raw_with[r]));
    result.deterioration.push_back(
        PercentChange(result.scaled_without.back(), result.scaled_with.back()));
    result.raw_deterioration.push_back(
        PercentChange(result.raw_without.back(), result.raw_with.back()));
    sum += result.deterioration.back();
    raw_sum += result.raw_deterioration.back();
  }
  result.mean_deterioration = robots > 0 ? sum / robots : kNaN;
  result.mean_raw_deterioration = robots > 0 ? raw_sum / robots : kNaN;
  // The other reading of "scaled to 0..1": min-max over the study's values of each robot (both
  // weightings pooled), s = (c - min) / (max - min).
  double minmax_sum = 0.0;
  for (int r = 0; r < robots; ++r) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (double c : raw_without[r]) lo = std::min(lo, c), hi = std::max(hi, c);
    for (double c : raw_with[r]) lo = std::min(lo, c), hi = std::max(hi, c);
    const double span = hi - lo;
    const auto scaled_mean = [&](const std::vector<double>& values) {
      std::vector<double> scaled;
      scaled.reserve(values.size());
      for (double c : values) scaled.push_back(span > 0.0 ? (c - lo) / span : 0.0);
      return Mean(scaled);
    };
    result.minmax_without.push_back(scaled_mean(raw_without[r]));
    result.minmax_with.push_back(scaled_mean(raw_with[r]));
    result.minmax_deterioration.push_back(
        PercentChange(result.minmax_without.back(), result.minmax_with.back()));
    minmax_sum += result.minmax_deterioration.back();
  }
  result.mean_minmax_deterioration = robots > 0 ? minmax_sum / robots : kNaN;
  result.mean_j5_without = {Mean(j5_without)};
  result.mean_j5_with = {Mean(j5_with)};
  const auto reading = [&](bool separation, const std::vector<double>& j5) {
    Fig3Reading f;
    f.min_clearance.distance = kNaN;
    for (const Fig4Plan& plan : result.plans) {
      if (plan.separation != separation) continue;
      ++f.plans;
      const StudyPlanCheck& c = plan.check;
      if (!c.feasible) continue;
      ++f.feasible;
      f.verified += c.verified ? 1 : 0;
      f.trajectories += c.trajectories;
      f.executed += c.executed;
      f.collisions += c.collisions;
      f.robot_collisions += c.robot_collisions;
      f.colliding_plans += c.collisions > 0 ? 1 : 0;
      if (std::isnan(f.min_clearance.distance) ||
          c.min_clearance.distance < f.min_clearance.distance) {
        f.min_clearance = c.min_clearance;
      }
    }
    f.mean_j5_distance = Mean(j5);
    f.min_j5_distance = j5.empty() ? kNaN : *std::min_element(j5.begin(), j5.end());
    return f;
  };
  result.fig3_without = reading(false, j5_without);
  result.fig3_with = reading(true, j5_with);
  return result;
}

json Fig4ToJson(const Fig4Result& r) {
  const auto weights = [](const Weights& w) {
    return json{{"k1", w.k1}, {"k2", w.k2}, {"k3", w.k3}};
  };
  json plans = json::array();
  for (const Fig4Plan& p : r.plans) {
    json plan = StudyPlanCheckToJson(p.check);
    plan["sample"] = p.sample;
    plan["separation"] = p.separation;
    plan["Q"] = NumberJson(p.Q);
    plans.push_back(std::move(plan));
  }
  const auto fig3 = [](const Fig3Reading& f) {
    return json{{"plans", f.plans},
                {"feasible", f.feasible},
                {"verified", f.verified},
                {"trajectories", f.trajectories},
                {"executed", f.executed},
                {"collisions", f.collisions},
                {"robot_collisions", f.robot_collisions},
                {"colliding_plans", f.colliding_plans},
                {"mean_j5_distance", NumberJson(f.mean_j5_distance)},
                {"min_j5_distance", NumberJson(f.min_j5_distance)},
                {"min_clearance",
                 {{"distance", NumberJson(f.min_clearance.distance)},
                  {"body_a", f.min_clearance.body_a},
                  {"body_b", f.min_clearance.body_b}}}};
  };
  json trajectories = json::array();
  for (const Fig4Trajectory& t : r.trajectories) {
    json scaled_without = json::array(), scaled_with = json::array();
    for (double c : t.c_without) scaled_without.push_back(NumberJson(ScaledConditionNumber(c)));
    for (double c : t.c_with) scaled_with.push_back(NumberJson(ScaledConditionNumber(c)));
    trajectories.push_back({{"sample", t.sample},
                            {"trajectory", t.trajectory},
                            {"c_without", VectorJson(t.c_without)},
                            {"c_with", VectorJson(t.c_with)},
                            {"scaled_without", scaled_without},
                            {"scaled_with", scaled_with}});
  }
  return {{"format", "roboplace-fig4"},
          {"version", 1},
          {"scaling", "1 - 1/c (0 = isotropic, 1 = singular; lower is better)"},
          {"robots", r.robots},
          {"samples", r.samples},
          {"infeasible_plans", r.infeasible_plans},
          {"weights_without", weights(r.without)},
          {"weights_with", weights(r.with)},
          {"trajectories", trajectories},
          {"scaled_without", VectorJson(r.scaled_without)},
          {"scaled_with", VectorJson(r.scaled_with)},
          {"c_without", VectorJson(r.raw_without)},
          {"c_with", VectorJson(r.raw_with)},
          {"deterioration_percent", VectorJson(r.deterioration)},
          {"raw_deterioration_percent", VectorJson(r.raw_deterioration)},
          {"mean_deterioration_percent", NumberJson(r.mean_deterioration)},
          {"mean_raw_deterioration_percent", NumberJson(r.mean_raw_deterioration)},
          {"minmax_without", VectorJson(r.minmax_without)},
          {"minmax_with", VectorJson(r.minmax_with)},
          {"minmax_deterioration_percent", VectorJson(r.minmax_deterioration)},
          {"mean_minmax_deterioration_percent", NumberJson(r.mean_minmax_deterioration)},
          {"mean_j5_distance_without", VectorJson(r.mean_j5_without)},
          {"mean_j5_distance_with", VectorJson(r.mean_j5_with)},
          {"plans", plans},
          {"fig3", {{"without", fig3(r.fig3_without)}, {"with", fig3(r.fig3_with)}}},
          {"paper_mean_deterioration_percent", 35}};
}

std::string Fig4ToCsv(const Fig4Result& r) {
  CsvTable table;
  table.header = {"sample", "trajectory"};
  const int robots = static_cast<int>(r.robots.size());
  for (const char* what : {"c_without", "c_with", "scaled_without", "scaled_with"}) {
    for (int k = 0; k < robots; ++k) table.header.push_back(RobotColumn(what, k));
  }
  for (const Fig4Trajectory& t : r.trajectories) {
    std::vector<std::string> f = {std::to_string(t.sample), t.trajectory};
    for (double c : t.c_without) f.push_back(FormatNumber(c));
    for (double c : t.c_with) f.push_back(FormatNumber(c));
    for (double c : t.c_without) f.push_back(FormatNumber(ScaledConditionNumber(c)));
    for (double c : t.c_with) f.push_back(FormatNumber(ScaledConditionNumber(c)));
    table.rows.push_back(std::move(f));
  }
  return WriteCsv(table);
}

// ---- Fig. 2 ----------------------------------------------------------------------------------

double MeanBaseToTargetDistance(const Scene& scene, const PlanResult& plan, int r,
                                bool horizontal) {
  if (r < 0 || r >= static_cast<int>(plan.placement.base_xy.size())) return kNaN;
  const Vector3 p_WB = BasePose(scene, plan.placement, r).translation();
  double sum = 0.0;
  int count = 0;
  for (std::size_t i = 0; i < plan.trajectories.size() && i < scene.trajectories.size(); ++i) {
    const Trajectory& t = scene.trajectories[i];
    const Vector3 p_WE = scene.X_WP * t.p_PE;
    const Vector3 p_WG = scene.X_WP * t.p_PG;
    for (const PoseRecord& pose : plan.trajectories[i].poses) {
      if (pose.robot != r || !pose.reachable) continue;
      Vector3 d = p_WE + pose.s * (p_WG - p_WE) - p_WB;
      if (horizontal) d.z() = 0.0;
      sum += d.norm();
      ++count;
    }
  }
  return count > 0 ? sum / count : kNaN;
}

Fig2Result RunFig2Study(const Scene& scene, int jobs, const std::atomic<bool>* cancel) {
  if (jobs < 1) throw std::invalid_argument(fmt::format("--jobs must be >= 1, got {}", jobs));
  Fig2Result result;
  for (const SceneRobot& robot : scene.robots) result.robots.push_back(robot.name);
  const auto make = [&](const char* label, double k1, double k2) {
    Fig2Case c;
    c.label = label;
    c.weights = scene.weights;
    c.weights.k1 = k1;
    c.weights.k2 = k2;
    c.weights.k3 = 0.0;
    return c;
  };
  result.cases = {make("a) condition number only (k2 = k3 = 0)", 1.0, 0.0),
                  make("b) joint-limit avoidance only (k1 = k3 = 0)", 0.0, 1.0),
                  make("c) both, no separation (k3 = 0)", scene.weights.k1, scene.weights.k2)};
  RunInParallel(
      static_cast<int>(result.cases.size()), jobs,
      [&](int item, int) {
        Fig2Case& c = result.cases[item];
        const Scene weighted = SceneForWeights(scene, c.weights.k1, c.weights.k2, c.weights.k3);
        c.plan = PlanAndVerifyQuietly(weighted, nullptr, cancel);
        c.check = SummarizePlanCheck(c.plan, static_cast<int>(scene.trajectories.size()));
        for (int r = 0; r < static_cast<int>(scene.robots.size()); ++r) {
          c.mean_distance.push_back(MeanBaseToTargetDistance(weighted, c.plan, r, false));
          c.mean_horizontal_distance.push_back(MeanBaseToTargetDistance(weighted, c.plan, r, true));
        }
      },
      cancel);
  if (cancel != nullptr && cancel->load()) {
    throw std::runtime_error("the Fig. 2 study was cancelled");
  }
  return result;
}

json Fig2ToJson(const Scene& scene, const Fig2Result& result) {
  json cases = json::array();
  for (const Fig2Case& c : result.cases) {
    json x = json::array(), y = json::array(), roll = json::array();
    for (std::size_t r = 0; r < c.plan.placement.base_xy.size(); ++r) {
      x.push_back(c.plan.placement.base_xy[r].x());
      y.push_back(c.plan.placement.base_xy[r].y());
      json rolls = json::array();
      for (double a : c.plan.placement.roll[r]) rolls.push_back(RadToDeg(a));
      roll.push_back(rolls);
    }
    cases.push_back(
        {{"label", c.label},
         {"weights", {{"k1", c.weights.k1}, {"k2", c.weights.k2}, {"k3", c.weights.k3}}},
         {"feasible", c.plan.status == PlanStatus::kFeasible},
         {"reason", c.plan.reason},
         {"Q", NumberJson(c.plan.cost.Q)},
         {"c", VectorJson(c.plan.cost.c)},
         {"phi", VectorJson(c.plan.cost.phi)},
         {"e", NumberJson(c.plan.cost.e)},
         {"x", x},
         {"y", y},
         {"roll_deg", roll},
         {"mean_distance", VectorJson(c.mean_distance)},
         {"mean_horizontal_distance", VectorJson(c.mean_horizontal_distance)},
         {"verification", StudyPlanCheckToJson(c.check)}});
  }
  return {{"format", "roboplace-fig2"},
          {"version", 1},
          {"scene", scene.name},
          {"robots", result.robots},
          {"cases", cases}};
}

}  // namespace roboplace::planner
