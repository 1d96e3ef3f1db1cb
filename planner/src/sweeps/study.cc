#include "roboplace/planner/study.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>

#include "roboplace/planner/collision_world.h"
#include "roboplace/planner/optimizer.h"
#include "roboplace/planner/parallel.h"
#include "roboplace/planner/verify.h"

namespace roboplace::planner {
namespace {

using nlohmann::json;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

bool SameDouble(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

bool SameVector(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!SameDouble(a[i], b[i])) return false;
  }
  return true;
}

// splitmix64 step: decorrelates (seed, id) into a generator state.
std::uint64_t SplitMix(std::uint64_t* state) {
  std::uint64_t z = (*state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// Uniform in [lo, hi] from 53 random bits: the same numbers on every platform (the standard
// distributions are implementation-defined).
double Uniform(std::uint64_t* state, double lo, double hi) {
  const double u = static_cast<double>(SplitMix(state) >> 11) * 0x1.0p-53;
  return lo + u * (hi - lo);
}

std::string RobotColumn(const char* what, int r) { return fmt::format("{}_r{}", what, r + 1); }

json NumberJson(double value) { return std::isnan(value) ? json(nullptr) : json(value); }

double JsonNumber(const json& row, const char* key, const std::string& where) {
  if (!row.contains(key)) throw std::runtime_error(fmt::format("{}: missing key '{}'", where, key));
  const json& j = row[key];
  if (j.is_null()) return kNaN;
  if (!j.is_number()) {
    throw std::runtime_error(fmt::format("{}.{}: expected a number, got {}", where, key, j.dump()));
  }
  return j.get<double>();
}

int JsonInt(const json& row, const char* key, const std::string& where) {
  if (!row.contains(key) || !row[key].is_number_integer()) {
    throw std::runtime_error(fmt::format("{}: {}: expected an integer", where, key));
  }
  return row[key].get<int>();
}

std::vector<double> JsonVector(const json& row, const char* key, const std::string& where) {
  if (!row.contains(key) || !row[key].is_array()) {
    throw std::runtime_error(fmt::format("{}: {}: expected an array", where, key));
  }
  std::vector<double> values;
  for (const json& v : row[key]) values.push_back(v.is_null() ? kNaN : v.get<double>());
  return values;
}

json VectorJson(const std::vector<double>& values) {
  json array = json::array();
  for (double v : values) array.push_back(NumberJson(v));
  return array;
}

double Mean(const std::vector<double>& values) {
  if (values.empty()) return kNaN;
  double sum = 0.0;
  for (double v : values) sum += v;
  return sum / static_cast<double>(values.size());
}

double PercentChange(double from, double to) { return (to - from) / from * 100.0; }

// Mean condition number of robot r over its poses on one trajectory record.
double TrajectoryConditionNumber(const TrajectoryRecord& record, int r) {
  double sum = 0.0;
  int count = 0;
  for (const PoseRecord& pose : record.poses) {
    if (pose.robot != r || !pose.reachable) continue;
    sum += pose.condition_number;
    ++count;
  }
  return count > 0 ? sum / count : kNaN;
}

// One worker's scratch for studies: a collision world of the scene when nothing moves with the
// patient (else each sample builds its own).
struct StudyWorker {
  std::unique_ptr<CollisionWorld> world;
};

}  // namespace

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
