// The Monte Carlo study (paper 3.2): random patient poses, each planned and verified; its rows,
// summary and files.
#include "roboplace/planner/study.h"
#include "sweeps/study_common.h"

namespace roboplace::planner {

using namespace studies;  // NOLINT(google-build-using-namespace): the studies' shared parts.

// ---- Monte Carlo -----------------------------------------------------------------------------

void MonteCarloOptions::Validate(const Scene* scene) const {
  if (samples < 1) {
    throw std::invalid_argument(fmt::format("--samples must be >= 1, got {}", samples));
  }
  const auto range = [](const char* name, double lo, double hi, double limit, bool degrees) {
    // Degrees back from radians carry rounding (30 -> 29.999999999999996): 6 significant digits.
    const std::string show_lo = fmt::format("{:.6g}", degrees ? RadToDeg(lo) : lo);
    const std::string show_hi = fmt::format("{:.6g}", degrees ? RadToDeg(hi) : hi);
    if (!std::isfinite(lo) || !std::isfinite(hi) || lo > hi) {
      throw std::invalid_argument(
          fmt::format("{}: expected MIN:MAX with MIN <= MAX, got {}:{}", name, show_lo, show_hi));
    }
    if (lo < -limit || hi > limit) {
      throw std::invalid_argument(fmt::format("{}: must lie within +-{:.6g}, got {}:{}", name,
                                              degrees ? RadToDeg(limit) : limit, show_lo, show_hi));
    }
  };
  range("--height-range", height_min, height_max, 2.0, false);
  range("--roll-range", roll_min, roll_max, kPi, true);
  range("--pitch-range", pitch_min, pitch_max, kPi, true);
  range("--yaw-range", yaw_min, yaw_max, kPi, true);
  if (scene != nullptr) {
    for (const std::string& name : carried) {
      const bool known = std::any_of(scene->environment.begin(), scene->environment.end(),
                                     [&](const EnvironmentObject& o) { return o.name == name; });
      if (!known) {
        std::string names;
        for (const EnvironmentObject& o : scene->environment) {
          names += (names.empty() ? "" : ", ") + o.name;
        }
        throw std::invalid_argument(
            fmt::format("--carry: the scene has no environment object '{}' (it has: {})", name,
                        names.empty() ? "none" : names));
      }
    }
  }
}

PatientOffset SamplePatientOffset(const MonteCarloOptions& options, int id) {
  std::uint64_t state = (static_cast<std::uint64_t>(options.seed) << 32) ^
                        static_cast<std::uint64_t>(static_cast<std::uint32_t>(id));
  SplitMix(&state);
  PatientOffset offset;
  offset.height = Uniform(&state, options.height_min, options.height_max);
  offset.roll = Uniform(&state, options.roll_min, options.roll_max);
  offset.pitch = Uniform(&state, options.pitch_min, options.pitch_max);
  offset.yaw = Uniform(&state, options.yaw_min, options.yaw_max);
  return offset;
}

std::vector<std::string> ObjectsAtPatientOrigin(const Scene& scene) {
  std::vector<std::string> names;
  for (const EnvironmentObject& object : scene.environment) {
    // The patient origin in the shape's frame S.
    const Vector3 p = object.shape.X_LS.inverse() * scene.X_WP.translation();
    const Shape& shape = object.shape.shape;
    bool inside = false;
    switch (shape.kind) {
      case ShapeKind::kSphere:
        inside = p.norm() <= shape.radius;
        break;
      case ShapeKind::kBox:
        inside = (p.cwiseAbs() - 0.5 * shape.size).maxCoeff() <= 0.0;
        break;
      case ShapeKind::kCylinder:
        inside = std::abs(p.z()) <= 0.5 * shape.length && p.head<2>().norm() <= shape.radius;
        break;
      case ShapeKind::kCapsule: {
        const double z = std::clamp(p.z(), -0.5 * shape.length, 0.5 * shape.length);
        inside = (p - Vector3(0.0, 0.0, z)).norm() <= shape.radius;
        break;
      }
      case ShapeKind::kMesh: {
        // The axis-aligned box of the vertices: a mesh is a surface, its inside is not known.
        if (shape.mesh && !shape.mesh->vertices.empty()) {
          Vector3 lo = shape.mesh->vertices.front(), hi = lo;
          for (const Vector3& v : shape.mesh->vertices) {
            lo = lo.cwiseMin(v);
            hi = hi.cwiseMax(v);
          }
          inside = (p - lo).minCoeff() >= 0.0 && (hi - p).minCoeff() >= 0.0;
        }
        break;
      }
    }
    if (inside) names.push_back(object.name);
  }
  return names;
}

Scene MovePatient(const Scene& scene, const PatientOffset& offset,
                  const std::vector<std::string>& carried) {
  Scene moved = scene;
  Isometry3 X_PPnew = Isometry3::Identity();
  X_PPnew.linear() = RotationFromRpy(offset.roll, offset.pitch, offset.yaw);
  Isometry3 lift = Isometry3::Identity();
  lift.translation() = Vector3(0.0, 0.0, offset.height);
  moved.X_WP = lift * scene.X_WP * X_PPnew;
  // A carried object keeps its pose in P: X_WS' = X_WP' * X_WP^-1 * X_WS.
  const Isometry3 X_WWnew = moved.X_WP * scene.X_WP.inverse();
  for (EnvironmentObject& object : moved.environment) {
    if (std::find(carried.begin(), carried.end(), object.name) != carried.end()) {
      object.shape.X_LS = X_WWnew * object.shape.X_LS;
    }
  }
  return moved;
}

bool SameResult(const MonteCarloRow& a, const MonteCarloRow& b) {
  return a.id == b.id && SameDouble(a.height, b.height) && SameDouble(a.roll_deg, b.roll_deg) &&
         SameDouble(a.pitch_deg, b.pitch_deg) && SameDouble(a.yaw_deg, b.yaw_deg) &&
         a.feasible == b.feasible && SameDouble(a.Q, b.Q) && a.trajectories == b.trajectories &&
         a.executed == b.executed && a.collisions == b.collisions &&
         SameDouble(a.min_clearance, b.min_clearance) &&
         SameDouble(a.min_j5_distance, b.min_j5_distance) &&
         SameDouble(a.worst_condition_number, b.worst_condition_number) &&
         a.failures == b.failures && a.reason == b.reason && SameVector(a.x, b.x) &&
         SameVector(a.y, b.y);
}

MonteCarloRow RunMonteCarloSample(const Scene& scene, const MonteCarloOptions& options, int id,
                                  CollisionWorld* world, const std::atomic<bool>* cancel) {
  const PatientOffset offset = SamplePatientOffset(options, id);
  Scene moved =
      MovePatient(SceneForWeights(scene, scene.weights.k1, scene.weights.k2, scene.weights.k3),
                  offset, options.carried);
  MonteCarloRow row;
  row.id = id;
  row.height = offset.height;
  row.roll_deg = RadToDeg(offset.roll);
  row.pitch_deg = RadToDeg(offset.pitch);
  row.yaw_deg = RadToDeg(offset.yaw);
  row.trajectories = static_cast<int>(scene.trajectories.size());

  const auto plan_start = std::chrono::steady_clock::now();
  PlannerSettings settings;
  settings.cancel = cancel;
  const PlanResult plan = Plan(moved, settings);
  row.plan_seconds = Seconds(plan_start);
  row.feasible = plan.status == PlanStatus::kFeasible;
  row.Q = plan.cost.Q;
  row.reason = row.feasible ? "" : plan.reason;
  for (std::size_t r = 0; r < scene.robots.size(); ++r) {
    const bool placed = r < plan.placement.base_xy.size();
    row.x.push_back(placed ? plan.placement.base_xy[r].x() : kNaN);
    row.y.push_back(placed ? plan.placement.base_xy[r].y() : kNaN);
  }
  row.min_clearance = kNaN;
  row.min_j5_distance = kNaN;
  row.worst_condition_number = kNaN;
  if (!row.feasible) {
    row.failures = "plan infeasible:1";
    return row;
  }
  const auto verify_start = std::chrono::steady_clock::now();
  std::optional<CollisionWorld> own_world;
  if (world == nullptr || !options.carried.empty()) {
    own_world.emplace(moved);
    world = &*own_world;
  }
  const VerificationResult v = VerifyPlan(moved, plan, world);
  row.verify_seconds = Seconds(verify_start);
  std::map<std::string, int> failures;
  row.min_clearance = v.min_clearance.distance;
  for (const TrajectoryCheck& check : v.trajectories) {
    if (check.ok) {
      ++row.executed;
    } else {
      ++failures[check.failure];
      if (check.failure == kFailureCollision) ++row.collisions;
    }
    if (std::isnan(row.min_j5_distance) || check.j5_distance < row.min_j5_distance) {
      row.min_j5_distance = check.j5_distance;
    }
    if (std::isnan(row.worst_condition_number) ||
        check.worst_condition_number > row.worst_condition_number) {
      row.worst_condition_number = check.worst_condition_number;
    }
  }
  for (const auto& [reason, count] : failures) {
    row.failures += (row.failures.empty() ? "" : ";") + fmt::format("{}:{}", reason, count);
  }
  return row;
}

std::vector<MonteCarloRow> RunMonteCarlo(const Scene& scene, const MonteCarloOptions& options,
                                         const std::vector<int>& ids, int jobs,
                                         const std::atomic<bool>* cancel,
                                         const MonteCarloCallback& on_row) {
  options.Validate(&scene);
  if (jobs < 1) throw std::invalid_argument(fmt::format("--jobs must be >= 1, got {}", jobs));
  const int count = static_cast<int>(ids.size());
  const int workers = std::max(1, std::min(jobs, count));
  std::vector<StudyWorker> scratch(workers);
  std::vector<std::optional<MonteCarloRow>> rows(count);
  std::mutex mutex;
  int done = 0;
  const auto start = std::chrono::steady_clock::now();
  RunInParallel(
      count, workers,
      [&](int item, int worker) {
        StudyWorker& w = scratch[worker];
        if (!w.world && options.carried.empty()) w.world = std::make_unique<CollisionWorld>(scene);
        MonteCarloRow row = RunMonteCarloSample(scene, options, ids[item], w.world.get(), cancel);
        if (cancel != nullptr && cancel->load()) return;
        const std::lock_guard<std::mutex> lock(mutex);
        rows[item] = std::move(row);
        ++done;
        if (on_row) on_row(*rows[item], SweepProgress{done, count, Seconds(start)});
      },
      cancel);
  std::vector<MonteCarloRow> finished;
  for (auto& row : rows) {
    if (row) finished.push_back(std::move(*row));
  }
  std::sort(finished.begin(), finished.end(),
            [](const MonteCarloRow& a, const MonteCarloRow& b) { return a.id < b.id; });
  return finished;
}

std::vector<int> PendingSamples(const MonteCarloOptions& options, const Shard& shard,
                                const std::vector<MonteCarloRow>& done) {
  std::set<int> have;
  for (const MonteCarloRow& row : done) have.insert(row.id);
  std::vector<int> ids;
  for (int id = 0; id < options.samples; ++id) {
    if (InShard(id, shard) && !have.count(id)) ids.push_back(id);
  }
  return ids;
}

std::vector<MonteCarloRow> MonteCarloRowsToResume(const MonteCarloOptions& options,
                                                  const std::vector<MonteCarloRow>& existing,
                                                  const std::string& source) {
  std::map<int, MonteCarloRow> kept;
  for (const MonteCarloRow& row : existing) {
    if (row.id < 0 || row.id >= options.samples) {
      throw std::runtime_error(fmt::format(
          "{}: sample id {} is outside 0..{}: written by a different study; choose another "
          "output file or remove it",
          source, row.id, options.samples - 1));
    }
    const PatientOffset offset = SamplePatientOffset(options, row.id);
    if (row.height != offset.height || row.roll_deg != RadToDeg(offset.roll) ||
        row.pitch_deg != RadToDeg(offset.pitch) || row.yaw_deg != RadToDeg(offset.yaw)) {
      throw std::runtime_error(fmt::format(
          "{}: sample id {} has another patient pose than --seed and the ranges draw: written by "
          "a different study; choose another output file or remove it",
          source, row.id));
    }
    kept.emplace(row.id, row);
  }
  std::vector<MonteCarloRow> rows;
  rows.reserve(kept.size());
  for (auto& [id, row] : kept) rows.push_back(std::move(row));
  return rows;
}

TimeStatistics ComputeTimeStatistics(std::vector<double> seconds) {
  TimeStatistics s;
  if (seconds.empty()) return s;
  std::sort(seconds.begin(), seconds.end());
  for (double t : seconds) s.total += t;
  const std::size_t n = seconds.size();
  s.mean = s.total / static_cast<double>(n);
  s.median = n % 2 == 1 ? seconds[n / 2] : 0.5 * (seconds[n / 2 - 1] + seconds[n / 2]);
  s.p95 = seconds[std::min(n - 1, static_cast<std::size_t>(std::ceil(0.95 * n)) - 1)];
  s.max = seconds.back();
  return s;
}

MonteCarloSummary SummarizeMonteCarlo(const std::vector<MonteCarloRow>& rows) {
  MonteCarloSummary s;
  s.min_clearance = kNaN;
  std::vector<double> plan, verify, total;
  for (const MonteCarloRow& row : rows) {
    ++s.samples;
    s.feasible += row.feasible ? 1 : 0;
    s.fully_executed += row.trajectories > 0 && row.executed == row.trajectories ? 1 : 0;
    s.trajectories += row.trajectories;
    s.executed += row.executed;
    s.collisions += row.collisions;
    if (!std::isnan(row.min_clearance) &&
        (std::isnan(s.min_clearance) || row.min_clearance < s.min_clearance)) {
      s.min_clearance = row.min_clearance;
    }
    // "reason:count;reason:count"
    std::size_t begin = 0;
    while (begin < row.failures.size()) {
      std::size_t end = row.failures.find(';', begin);
      if (end == std::string::npos) end = row.failures.size();
      const std::string item = row.failures.substr(begin, end - begin);
      const std::size_t colon = item.rfind(':');
      if (colon != std::string::npos) {
        const std::string reason = item.substr(0, colon);
        const int count = std::atoi(item.c_str() + colon + 1);
        s.failures[reason] += reason == "plan infeasible" ? 1 : count;
      }
      begin = end + 1;
    }
    plan.push_back(row.plan_seconds);
    verify.push_back(row.verify_seconds);
    total.push_back(row.plan_seconds + row.verify_seconds);
  }
  s.execution_rate = s.trajectories > 0 ? static_cast<double>(s.executed) / s.trajectories : 0.0;
  s.plan_time = ComputeTimeStatistics(plan);
  s.verify_time = ComputeTimeStatistics(verify);
  s.sample_time = ComputeTimeStatistics(total);
  return s;
}

std::vector<std::string> MonteCarloCsvHeader(int robots) {
  std::vector<std::string> header = {"id",
                                     "height_m",
                                     "roll_deg",
                                     "pitch_deg",
                                     "yaw_deg",
                                     "feasible",
                                     "Q",
                                     "trajectories",
                                     "executed",
                                     "collisions",
                                     "min_clearance",
                                     "min_j5_distance",
                                     "worst_condition_number",
                                     "failures",
                                     "reason"};
  for (int r = 0; r < robots; ++r) {
    header.push_back(RobotColumn("x", r));
    header.push_back(RobotColumn("y", r));
  }
  header.push_back("plan_seconds");
  header.push_back("verify_seconds");
  return header;
}

std::string MonteCarloToCsv(int robots, const std::vector<MonteCarloRow>& rows) {
  CsvTable table;
  table.header = MonteCarloCsvHeader(robots);
  for (const MonteCarloRow& row : rows) {
    if (row.x.size() != static_cast<std::size_t>(robots) ||
        row.y.size() != static_cast<std::size_t>(robots)) {
      throw std::invalid_argument(
          fmt::format("Monte Carlo row {}: base positions do not match {} robots", row.id, robots));
    }
    std::vector<std::string> f = {std::to_string(row.id),
                                  FormatNumber(row.height),
                                  FormatNumber(row.roll_deg),
                                  FormatNumber(row.pitch_deg),
                                  FormatNumber(row.yaw_deg),
                                  row.feasible ? "true" : "false",
                                  FormatNumber(row.Q),
                                  std::to_string(row.trajectories),
                                  std::to_string(row.executed),
                                  std::to_string(row.collisions),
                                  FormatNumber(row.min_clearance),
                                  FormatNumber(row.min_j5_distance),
                                  FormatNumber(row.worst_condition_number),
                                  row.failures,
                                  row.reason};
    for (int r = 0; r < robots; ++r) {
      f.push_back(FormatNumber(row.x[r]));
      f.push_back(FormatNumber(row.y[r]));
    }
    f.push_back(FormatNumber(row.plan_seconds));
    f.push_back(FormatNumber(row.verify_seconds));
    table.rows.push_back(std::move(f));
  }
  return WriteCsv(table);
}

std::vector<MonteCarloRow> MonteCarloFromCsv(const std::string& text, const std::string& source,
                                             int* robots_out) {
  const CsvTable table = ParseCsv(text, source);
  std::map<std::string, std::size_t> index;
  for (std::size_t i = 0; i < table.header.size(); ++i) index[table.header[i]] = i;
  int robots = 0;
  while (index.count(RobotColumn("x", robots))) ++robots;
  for (const std::string& column : MonteCarloCsvHeader(robots)) {
    if (!index.count(column)) {
      throw std::runtime_error(fmt::format("{}: missing column '{}'", source, column));
    }
  }
  std::vector<MonteCarloRow> rows;
  for (std::size_t i = 0; i < table.rows.size(); ++i) {
    const auto text_of = [&](const std::string& column) -> const std::string& {
      return table.rows[i][index.at(column)];
    };
    const auto where = [&](const std::string& column) {
      return fmt::format("{}: line {}: column {}", source, i + 2, column);
    };
    const auto number = [&](const std::string& column) {
      return ParseNumber(text_of(column), where(column));
    };
    const auto integer = [&](const std::string& column) {
      const double v = number(column);
      if (!(v >= 0.0) || v != std::floor(v) || v > 1e9) {
        throw std::runtime_error(fmt::format("{}: expected a non-negative integer, got '{}'",
                                             where(column), text_of(column)));
      }
      return static_cast<int>(v);
    };
    MonteCarloRow row;
    row.id = integer("id");
    row.height = number("height_m");
    row.roll_deg = number("roll_deg");
    row.pitch_deg = number("pitch_deg");
    row.yaw_deg = number("yaw_deg");
    const std::string& feasible = text_of("feasible");
    if (feasible != "true" && feasible != "false") {
      throw std::runtime_error(
          fmt::format("{}: expected true or false, got '{}'", where("feasible"), feasible));
    }
    row.feasible = feasible == "true";
    row.Q = number("Q");
    row.trajectories = integer("trajectories");
    row.executed = integer("executed");
    row.collisions = integer("collisions");
    row.min_clearance = number("min_clearance");
    row.min_j5_distance = number("min_j5_distance");
    row.worst_condition_number = number("worst_condition_number");
    row.failures = text_of("failures");
    row.reason = text_of("reason");
    for (int r = 0; r < robots; ++r) {
      row.x.push_back(number(RobotColumn("x", r)));
      row.y.push_back(number(RobotColumn("y", r)));
    }
    row.plan_seconds = number("plan_seconds");
    row.verify_seconds = number("verify_seconds");
    rows.push_back(std::move(row));
  }
  if (robots_out != nullptr) *robots_out = robots;
  return rows;
}

json MonteCarloToJson(const Scene& scene, const MonteCarloOptions& options,
                      const std::vector<MonteCarloRow>& rows) {
  json j;
  j["format"] = "roboplace-montecarlo";
  j["version"] = 1;
  j["scene"] = scene.name;
  json robots = json::array();
  for (const SceneRobot& robot : scene.robots) robots.push_back(robot.name);
  j["robots"] = robots;
  j["samples"] = options.samples;
  j["seed"] = options.seed;
  j["ranges"] = {{"height_m", {options.height_min, options.height_max}},
                 {"roll_deg", {RadToDeg(options.roll_min), RadToDeg(options.roll_max)}},
                 {"pitch_deg", {RadToDeg(options.pitch_min), RadToDeg(options.pitch_max)}},
                 {"yaw_deg", {RadToDeg(options.yaw_min), RadToDeg(options.yaw_max)}}};
  j["carried"] = options.carried;
  json out = json::array();
  for (const MonteCarloRow& row : rows) {
    out.push_back({{"id", row.id},
                   {"height_m", NumberJson(row.height)},
                   {"roll_deg", NumberJson(row.roll_deg)},
                   {"pitch_deg", NumberJson(row.pitch_deg)},
                   {"yaw_deg", NumberJson(row.yaw_deg)},
                   {"feasible", row.feasible},
                   {"Q", NumberJson(row.Q)},
                   {"trajectories", row.trajectories},
                   {"executed", row.executed},
                   {"collisions", row.collisions},
                   {"min_clearance", NumberJson(row.min_clearance)},
                   {"min_j5_distance", NumberJson(row.min_j5_distance)},
                   {"worst_condition_number", NumberJson(row.worst_condition_number)},
                   {"failures", row.failures},
                   {"reason", row.reason},
                   {"x", VectorJson(row.x)},
                   {"y", VectorJson(row.y)},
                   {"plan_seconds", NumberJson(row.plan_seconds)},
                   {"verify_seconds", NumberJson(row.verify_seconds)}});
  }
  j["rows"] = std::move(out);
  return j;
}

std::vector<MonteCarloRow> MonteCarloFromJson(const json& j, const std::string& source) {
  if (!j.is_object() || j.value("format", "") != "roboplace-montecarlo") {
    throw std::runtime_error(fmt::format(
        "{}: not a Monte Carlo file (expected \"format\": \"roboplace-montecarlo\")", source));
  }
  if (!j.contains("rows") || !j["rows"].is_array()) {
    throw std::runtime_error(fmt::format("{}: rows: expected an array", source));
  }
  std::vector<MonteCarloRow> rows;
  for (std::size_t i = 0; i < j["rows"].size(); ++i) {
    const json& r = j["rows"][i];
    const std::string where = fmt::format("{}: rows[{}]", source, i);
    MonteCarloRow row;
    row.id = JsonInt(r, "id", where);
    row.height = JsonNumber(r, "height_m", where);
    row.roll_deg = JsonNumber(r, "roll_deg", where);
    row.pitch_deg = JsonNumber(r, "pitch_deg", where);
    row.yaw_deg = JsonNumber(r, "yaw_deg", where);
    if (!r.contains("feasible") || !r["feasible"].is_boolean()) {
      throw std::runtime_error(fmt::format("{}: feasible: expected true or false", where));
    }
    row.feasible = r["feasible"].get<bool>();
    row.Q = JsonNumber(r, "Q", where);
    row.trajectories = JsonInt(r, "trajectories", where);
    row.executed = JsonInt(r, "executed", where);
    row.collisions = JsonInt(r, "collisions", where);
    row.min_clearance = JsonNumber(r, "min_clearance", where);
    row.min_j5_distance = JsonNumber(r, "min_j5_distance", where);
    row.worst_condition_number = JsonNumber(r, "worst_condition_number", where);
    row.failures = r.value("failures", "");
    row.reason = r.value("reason", "");
    row.x = JsonVector(r, "x", where);
    row.y = JsonVector(r, "y", where);
    row.plan_seconds = JsonNumber(r, "plan_seconds", where);
    row.verify_seconds = JsonNumber(r, "verify_seconds", where);
    rows.push_back(std::move(row));
  }
  return rows;
}

json MonteCarloSummaryToJson(const MonteCarloSummary& s) {
  const auto times = [](const TimeStatistics& t) {
    return json{
        {"total", t.total}, {"mean", t.mean}, {"median", t.median}, {"p95", t.p95}, {"max", t.max}};
  };
  json failures = json::object();
  for (const auto& [reason, count] : s.failures) failures[reason] = count;
  return {{"samples", s.samples},
          {"feasible", s.feasible},
          {"fully_executed", s.fully_executed},
          {"trajectories", s.trajectories},
          {"executed", s.executed},
          {"execution_rate", s.execution_rate},
          {"collisions", s.collisions},
          {"failures", failures},
          {"min_clearance", NumberJson(s.min_clearance)},
          {"timing",
           {{"plan_seconds", times(s.plan_time)},
            {"verify_seconds", times(s.verify_time)},
            {"sample_seconds", times(s.sample_time)}}}};
}

}  // namespace roboplace::planner
