#include "roboplace/planner/sweep.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <thread>

#include "roboplace/planner/collision_world.h"
#include "roboplace/planner/optimizer.h"
#include "roboplace/planner/parallel.h"
#include "roboplace/planner/verify.h"

namespace roboplace::planner {
namespace {

using nlohmann::json;

constexpr int kMaxDecimals = 6;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---- Exact decimals ------------------------------------------------------------------------

// A non-negative decimal "12.345" as digits 12345 and 3 decimals.
struct Decimal {
  std::int64_t digits = 0;
  int decimals = 0;
};

std::optional<Decimal> ParseDecimal(const std::string& text) {
  Decimal d;
  bool any_digit = false;
  bool point = false;
  for (char ch : text) {
    if (ch == '.') {
      if (point) return std::nullopt;
      point = true;
    } else if (ch >= '0' && ch <= '9') {
      if (point) ++d.decimals;
      // Leading zeros and values far above 1 are rejected later; keep the number bounded here.
      if (d.digits > 1000000000000LL) return std::nullopt;
      d.digits = d.digits * 10 + (ch - '0');
      any_digit = true;
    } else {
      return std::nullopt;
    }
  }
  if (!any_digit) return std::nullopt;
  return d;
}

std::int64_t Pow10(int n) {
  std::int64_t p = 1;
  for (int i = 0; i < n; ++i) p *= 10;
  return p;
}

std::int64_t Scale(const Decimal& d, int decimals) {
  return d.digits * Pow10(decimals - d.decimals);
}

// n / denominator (a power of ten) as the shortest exact decimal: 3/10 -> "0.3", 10/10 -> "1".
std::string FormatExact(std::int64_t n, std::int64_t denominator) {
  std::string text = std::to_string(n / denominator);
  std::int64_t rest = n % denominator;
  if (rest == 0) return text;
  std::string fraction;
  for (std::int64_t unit = denominator / 10; unit >= 1; unit /= 10) {
    fraction += static_cast<char>('0' + rest / unit);
    rest %= unit;
  }
  while (!fraction.empty() && fraction.back() == '0') fraction.pop_back();
  return text + "." + fraction;
}

// One range in units of 1/denominator.
struct IntRange {
  std::int64_t lo = 0, hi = 0, step = 1;
  bool Contains(std::int64_t n) const { return n >= lo && n <= hi && (n - lo) % step == 0; }
  std::int64_t Count() const { return (hi - lo) / step + 1; }
};

struct ParsedRange {
  std::string option;  // "--k1"
  std::string text;    // as given
  Decimal lo, hi, step;
};

Decimal CheckedDecimal(const std::string& part, const std::string& option, const std::string& text,
                       const char* role) {
  const std::optional<Decimal> d = ParseDecimal(part);
  if (!d) {
    throw std::invalid_argument(
        fmt::format("{}: {} '{}' of '{}' is not a plain decimal number such as 0.25", option, role,
                    part, text));
  }
  if (d->decimals > kMaxDecimals) {
    throw std::invalid_argument(fmt::format("{}: {} '{}' of '{}' has more than {} decimals", option,
                                            role, part, text, kMaxDecimals));
  }
  return *d;
}

ParsedRange ParseRange(const std::string& option, const std::string& text) {
  std::vector<std::string> parts;
  std::size_t begin = 0;
  for (;;) {
    const std::size_t colon = text.find(':', begin);
    parts.push_back(text.substr(begin, colon == std::string::npos ? colon : colon - begin));
    if (colon == std::string::npos) break;
    begin = colon + 1;
  }
  if (parts.size() != 3) {
    throw std::invalid_argument(
        fmt::format("{}: expected A:B:STEP (e.g. 0:1:0.1), got '{}'", option, text));
  }
  ParsedRange range{option, text, CheckedDecimal(parts[0], option, text, "start"),
                    CheckedDecimal(parts[1], option, text, "end"),
                    CheckedDecimal(parts[2], option, text, "step")};
  return range;
}

IntRange ToIntRange(const ParsedRange& r, int decimals) {
  const std::int64_t one = Pow10(decimals);
  IntRange range{Scale(r.lo, decimals), Scale(r.hi, decimals), Scale(r.step, decimals)};
  const auto exact = [&](std::int64_t n) { return FormatExact(n, one); };
  if (range.step <= 0) {
    throw std::invalid_argument(
        fmt::format("{}: '{}': step must be greater than 0", r.option, r.text));
  }
  if (range.lo > one || range.hi > one) {
    throw std::invalid_argument(fmt::format("{}: '{}': weights must lie in [0, 1], got {}",
                                            r.option, r.text, exact(std::max(range.lo, range.hi))));
  }
  if (range.lo > range.hi) {
    throw std::invalid_argument(fmt::format("{}: '{}': start {} is above end {}", r.option, r.text,
                                            exact(range.lo), exact(range.hi)));
  }
  if (range.Count() > kMaxRangeValues) {
    throw std::invalid_argument(fmt::format("{}: '{}': {} values, at most {} (use a larger step)",
                                            r.option, r.text, range.Count(), kMaxRangeValues));
  }
  return range;
}

std::string Canonical(const IntRange& r, std::int64_t denominator) {
  return FormatExact(r.lo, denominator) + ":" + FormatExact(r.hi, denominator) + ":" +
         FormatExact(r.step, denominator);
}

// ---- Numbers and CSV -------------------------------------------------------------------------

bool SameDouble(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

bool SameVector(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!SameDouble(a[i], b[i])) return false;
  }
  return true;
}

std::string Quote(const std::string& field) {
  if (field.find_first_of(",\"\n\r") == std::string::npos) return field;
  std::string quoted = "\"";
  for (char ch : field) {
    if (ch == '"') quoted += '"';
    quoted += ch;
  }
  return quoted + "\"";
}

std::string RobotColumn(const char* what, int r) { return fmt::format("{}_r{}", what, r + 1); }
std::string RollColumn(const SweepLayout& layout, int r, int t) {
  return layout.rolls == 1 ? fmt::format("roll_r{}_deg", r + 1)
                           : fmt::format("roll_r{}_t{}_deg", r + 1, t + 1);
}

// Column lookup for the readers, with messages naming the line and the column.
class CsvReader {
 public:
  CsvReader(const CsvTable& table, std::string source) : table_(table), source_(std::move(source)) {
    for (std::size_t i = 0; i < table.header.size(); ++i) index_[table.header[i]] = i;
  }
  bool Has(const std::string& column) const { return index_.count(column) > 0; }
  std::size_t Column(const std::string& column) const {
    const auto it = index_.find(column);
    if (it == index_.end()) {
      throw std::runtime_error(fmt::format("{}: missing column '{}'", source_, column));
    }
    return it->second;
  }
  const std::string& Text(std::size_t row, const std::string& column) const {
    return table_.rows[row][Column(column)];
  }
  std::string Where(std::size_t row, const std::string& column) const {
    return fmt::format("{}: line {}: column {}", source_, row + 2, column);
  }
  double Number(std::size_t row, const std::string& column) const {
    return ParseNumber(Text(row, column), Where(row, column));
  }
  int Integer(std::size_t row, const std::string& column) const {
    const std::string& text = Text(row, column);
    int value = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (ec != std::errc() || end != text.data() + text.size() || value < 0) {
      throw std::runtime_error(
          fmt::format("{}: expected a non-negative integer, got '{}'", Where(row, column), text));
    }
    return value;
  }
  bool Bool(std::size_t row, const std::string& column) const {
    const std::string& text = Text(row, column);
    if (text == "true") return true;
    if (text == "false") return false;
    throw std::runtime_error(
        fmt::format("{}: expected true or false, got '{}'", Where(row, column), text));
  }
  std::size_t size() const { return table_.rows.size(); }

 private:
  const CsvTable& table_;
  std::string source_;
  std::map<std::string, std::size_t> index_;
};

int CountColumns(const CsvReader& reader, const std::function<std::string(int)>& name) {
  int n = 0;
  while (reader.Has(name(n))) ++n;
  return n;
}

// ---- JSON ------------------------------------------------------------------------------------

json NumberJson(double value) { return std::isnan(value) ? json(nullptr) : json(value); }

json VectorJson(const std::vector<double>& values) {
  json array = json::array();
  for (double v : values) array.push_back(NumberJson(v));
  return array;
}

double JsonNumber(const json& j, const std::string& where) {
  if (j.is_null()) return kNaN;
  if (!j.is_number()) {
    throw std::runtime_error(fmt::format("{}: expected a number, got {}", where, j.dump()));
  }
  return j.get<double>();
}

const json& JsonKey(const json& object, const char* key, const std::string& where) {
  if (!object.is_object() || !object.contains(key)) {
    throw std::runtime_error(fmt::format("{}: missing key '{}'", where, key));
  }
  return object[key];
}

std::vector<double> JsonVector(const json& j, const std::string& where) {
  if (!j.is_array()) throw std::runtime_error(fmt::format("{}: expected an array", where));
  std::vector<double> values;
  for (std::size_t i = 0; i < j.size(); ++i) {
    values.push_back(JsonNumber(j[i], fmt::format("{}[{}]", where, i)));
  }
  return values;
}

bool EndsWith(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() &&
         text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// An object without its timing keys, for comparisons.
json WithoutTiming(const json& object) {
  json copy = object;
  if (!copy.is_object()) return copy;
  for (auto it = copy.begin(); it != copy.end();) {
    if (IsTimingColumn(it.key())) {
      it = copy.erase(it);
    } else {
      ++it;
    }
  }
  return copy;
}

int JsonRowId(const json& row, const std::string& where) {
  const json& id = JsonKey(row, "id", where);
  if (!id.is_number_integer() || id.get<long long>() < 0 ||
      id.get<long long>() > std::numeric_limits<int>::max()) {
    throw std::runtime_error(
        fmt::format("{}: id must be a non-negative integer, got {}", where, id.dump()));
  }
  return id.get<int>();
}

int CsvRowId(const CsvTable& table, std::size_t row, const std::string& source) {
  const std::string& text = table.rows[row][0];
  int value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || value < 0) {
    throw std::runtime_error(fmt::format("{}: line {}: id must be a non-negative integer, got '{}'",
                                         source, row + 2, text));
  }
  return value;
}

void FillMissing(int expected, const std::set<int>& ids, MergeSummary* summary) {
  const int end = expected > 0 ? expected : (ids.empty() ? 0 : *ids.rbegin() + 1);
  for (int id = 0; id < end; ++id) {
    if (!ids.count(id)) summary->missing.push_back(id);
  }
}

// One worker's scratch: its own scene copy and collision world (queries update a cache, so a
// world serves one thread).
class SweepWorker {
 public:
  explicit SweepWorker(const Scene& scene) : scene_(scene), world_(scene_) {}
  SweepRow Run(const SweepPoint& point, const std::atomic<bool>* cancel) {
    return RunSweepPoint(scene_, point, &world_, cancel);
  }

 private:
  Scene scene_;
  CollisionWorld world_;
};

}  // namespace

// ---- Grid ------------------------------------------------------------------------------------

SweepGrid MakeSweepGrid(const SweepGridSpec& spec) {
  const ParsedRange step_range = [&] {
    // --k-step is a single decimal; reuse the range checks on "0:1:STEP".
    const Decimal step = CheckedDecimal(spec.k_step, "--k-step", spec.k_step, "step");
    return ParsedRange{"--k-step", spec.k_step, Decimal{0, 0}, Decimal{1, 0}, step};
  }();
  std::vector<ParsedRange> given(3);
  const std::string* texts[3] = {&spec.k1, &spec.k2, &spec.k3};
  int decimals = step_range.step.decimals;
  bool uses_step = false;
  for (int k = 0; k < 3; ++k) {
    const std::string option = fmt::format("--k{}", k + 1);
    if (texts[k]->empty()) {
      given[k] = step_range;
      given[k].option = "--k-step";
      uses_step = true;
    } else {
      given[k] = ParseRange(option, *texts[k]);
      decimals =
          std::max({decimals, given[k].lo.decimals, given[k].hi.decimals, given[k].step.decimals});
    }
  }
  SweepGrid grid;
  grid.spec = spec;
  grid.denominator = Pow10(decimals);
  if (uses_step) {
    const IntRange r = ToIntRange(step_range, decimals);
    if (grid.denominator % r.step != 0) {
      throw std::invalid_argument(fmt::format(
          "--k-step: {} does not divide 1 (use e.g. 0.1, 0.05, 0.2, 0.25)", spec.k_step));
    }
  }
  IntRange ranges[3];
  for (int k = 0; k < 3; ++k) ranges[k] = ToIntRange(given[k], decimals);
  grid.k1 = Canonical(ranges[0], grid.denominator);
  grid.k2 = Canonical(ranges[1], grid.denominator);
  grid.k3 = Canonical(ranges[2], grid.denominator);

  for (std::int64_t n1 = ranges[0].lo; n1 <= ranges[0].hi; n1 += ranges[0].step) {
    for (std::int64_t n2 = ranges[1].lo; n2 <= ranges[1].hi; n2 += ranges[1].step) {
      const std::int64_t n3 = grid.denominator - n1 - n2;
      if (n3 < 0) break;
      if (!ranges[2].Contains(n3)) continue;
      if (static_cast<int>(grid.points.size()) >= kMaxSweepPoints) {
        throw std::invalid_argument(
            fmt::format("the weight grid ({} {} {}) has more than {} points; use larger steps",
                        grid.k1, grid.k2, grid.k3, kMaxSweepPoints));
      }
      SweepPoint point;
      point.id = static_cast<int>(grid.points.size());
      point.n1 = n1;
      point.n2 = n2;
      point.n3 = n3;
      point.denominator = grid.denominator;
      grid.points.push_back(point);
    }
  }
  if (grid.points.empty()) {
    throw std::invalid_argument(fmt::format(
        "no weight triple of the ranges k1 {}, k2 {}, k3 {} sums to 1", grid.k1, grid.k2, grid.k3));
  }
  return grid;
}

Shard ParseShard(const std::string& text) {
  const auto fail = [&] {
    return std::invalid_argument(fmt::format(
        "--shard: expected I/N with integers 1 <= I <= N <= 100000 (e.g. 2/8), got '{}'", text));
  };
  const std::size_t slash = text.find('/');
  if (slash == std::string::npos) throw fail();
  const auto parse = [&](const std::string& part) {
    int value = 0;
    const auto [end, ec] = std::from_chars(part.data(), part.data() + part.size(), value);
    if (part.empty() || ec != std::errc() || end != part.data() + part.size()) throw fail();
    return value;
  };
  Shard shard{parse(text.substr(0, slash)), parse(text.substr(slash + 1))};
  if (shard.count < 1 || shard.count > 100000 || shard.index < 1 || shard.index > shard.count) {
    throw fail();
  }
  return shard;
}

std::vector<SweepPoint> ShardPoints(const SweepGrid& grid, const Shard& shard) {
  std::vector<SweepPoint> points;
  for (const SweepPoint& p : grid.points) {
    if (InShard(p.id, shard)) points.push_back(p);
  }
  return points;
}

SweepLayout SweepLayoutOf(const Scene& scene) {
  SweepLayout layout;
  layout.robots = static_cast<int>(scene.robots.size());
  layout.rolls = scene.options.roll == RollMode::kPerTrajectory
                     ? static_cast<int>(scene.trajectories.size())
                     : 1;
  return layout;
}

bool SameResult(const SweepRow& a, const SweepRow& b) {
  if (a.id != b.id || !SameDouble(a.k1, b.k1) || !SameDouble(a.k2, b.k2) ||
      !SameDouble(a.k3, b.k3) || !SameDouble(a.Q, b.Q) || !SameVector(a.c, b.c) ||
      !SameVector(a.phi, b.phi) || !SameDouble(a.e, b.e) ||
      !SameDouble(a.min_j5_distance, b.min_j5_distance) ||
      !SameDouble(a.min_clearance, b.min_clearance) ||
      !SameDouble(a.execution_rate, b.execution_rate) || a.feasible != b.feasible ||
      !SameVector(a.x, b.x) || !SameVector(a.y, b.y) || a.reason != b.reason ||
      a.roll_deg.size() != b.roll_deg.size()) {
    return false;
  }
  for (std::size_t r = 0; r < a.roll_deg.size(); ++r) {
    if (!SameVector(a.roll_deg[r], b.roll_deg[r])) return false;
  }
  return true;
}

Scene SceneForWeights(const Scene& scene, double k1, double k2, double k3) {
  Scene copy = scene;
  copy.weights.k1 = k1;
  copy.weights.k2 = k2;
  copy.weights.k3 = k3;
  copy.options.threads = 1;
  copy.verification.robustness_samples = 0;
  return copy;
}

PlanResult PlanAndVerifyQuietly(const Scene& scene, CollisionWorld* world,
                                const std::atomic<bool>* cancel) {
  PlannerSettings settings;
  settings.cancel = cancel;
  PlanResult plan = Plan(scene, settings);
  if (plan.status == PlanStatus::kFeasible && !(cancel != nullptr && cancel->load())) {
    if (world != nullptr) {
      plan.verification = VerifyPlan(scene, plan, world);
    } else {
      plan.verification = VerifyPlan(scene, plan);
    }
  }
  return plan;
}

SweepRow SweepRowFromPlan(const Scene& scene, const PlanResult& plan) {
  SweepRow row;
  row.Q = plan.cost.Q;
  row.c = plan.cost.c;
  row.phi = plan.cost.phi;
  row.e = plan.cost.e;
  row.feasible = plan.status == PlanStatus::kFeasible;
  row.reason = row.feasible ? "" : plan.reason;
  const std::size_t robots = scene.robots.size();
  row.c.resize(robots, kNaN);
  row.phi.resize(robots, kNaN);
  const int rolls = SweepLayoutOf(scene).rolls;
  for (std::size_t r = 0; r < robots; ++r) {
    const bool placed = r < plan.placement.base_xy.size();
    row.x.push_back(placed ? plan.placement.base_xy[r].x() : kNaN);
    row.y.push_back(placed ? plan.placement.base_xy[r].y() : kNaN);
    std::vector<double> roll(rolls, kNaN);
    for (int t = 0; t < rolls && r < plan.placement.roll.size(); ++t) {
      roll[t] = RadToDeg(plan.placement.RollAt(static_cast<int>(r), t));
    }
    row.roll_deg.push_back(std::move(roll));
  }
  row.min_j5_distance = kNaN;
  row.min_clearance = kNaN;
  row.execution_rate = 0.0;
  if (plan.verification) {
    const VerificationResult& v = *plan.verification;
    row.execution_rate = v.execution_rate;
    row.min_clearance = v.min_clearance.distance;
    for (const TrajectoryCheck& check : v.trajectories) {
      if (std::isnan(row.min_j5_distance) || check.j5_distance < row.min_j5_distance) {
        row.min_j5_distance = check.j5_distance;
      }
      if (row.reason.empty() && !check.ok) row.reason = check.name + ": " + check.failure;
    }
  } else {
    for (const TrajectoryRecord& record : plan.trajectories) {
      if (!record.reachable) continue;
      if (std::isnan(row.min_j5_distance) || record.j5_distance < row.min_j5_distance) {
        row.min_j5_distance = record.j5_distance;
      }
    }
  }
  return row;
}

SweepRow RunSweepPoint(const Scene& scene, const SweepPoint& point, CollisionWorld* world,
                       const std::atomic<bool>* cancel) {
  const auto start = std::chrono::steady_clock::now();
  const Scene weighted = SceneForWeights(scene, point.k1(), point.k2(), point.k3());
  const PlanResult plan = PlanAndVerifyQuietly(weighted, world, cancel);
  SweepRow row = SweepRowFromPlan(weighted, plan);
  if (cancel != nullptr && cancel->load()) row.reason = "cancelled";
  row.id = point.id;
  row.k1 = point.k1();
  row.k2 = point.k2();
  row.k3 = point.k3();
  row.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return row;
}

// ---- Parallel runs ---------------------------------------------------------------------------

std::vector<SweepRow> RunSweep(const Scene& scene, const std::vector<SweepPoint>& points,
                               const SweepOptions& options, const SweepRowCallback& on_row) {
  if (options.jobs < 1) {
    throw std::invalid_argument(fmt::format("--jobs must be >= 1, got {}", options.jobs));
  }
  const int count = static_cast<int>(points.size());
  const int workers = std::max(1, std::min(options.jobs, count));
  // Collision worlds are built lazily by the thread that uses them (queries update a cache).
  std::vector<std::unique_ptr<SweepWorker>> scratch(workers);
  std::vector<std::optional<SweepRow>> rows(count);
  std::mutex progress_mutex;
  int done = 0;
  const auto start = std::chrono::steady_clock::now();
  RunInParallel(
      count, workers,
      [&](int item, int worker) {
        if (!scratch[worker]) scratch[worker] = std::make_unique<SweepWorker>(scene);
        SweepRow row = scratch[worker]->Run(points[item], options.cancel);
        // A point cut short by a cancel is not a result: it is left for a resumed run.
        if (options.cancel != nullptr && options.cancel->load()) return;
        const std::lock_guard<std::mutex> lock(progress_mutex);
        rows[item] = std::move(row);
        ++done;
        if (on_row) {
          const double elapsed =
              std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
          on_row(*rows[item], SweepProgress{done, count, elapsed});
        }
      },
      options.cancel);
  std::vector<SweepRow> finished;
  for (std::optional<SweepRow>& row : rows) {
    if (row) finished.push_back(std::move(*row));
  }
  std::sort(finished.begin(), finished.end(),
            [](const SweepRow& a, const SweepRow& b) { return a.id < b.id; });
  return finished;
}

// ---- Files -----------------------------------------------------------------------------------

CsvTable ParseCsv(const std::string& text, const std::string& source) {
  std::vector<std::vector<std::string>> records;
  std::vector<std::string> record;
  std::string field;
  bool quoted = false;
  bool field_started = false;
  int line = 1;
  int record_line = 1;
  const auto end_field = [&] {
    record.push_back(std::move(field));
    field.clear();
    field_started = false;
  };
  const auto end_record = [&] {
    end_field();
    records.push_back(std::move(record));
    record.clear();
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char ch = text[i];
    if (quoted) {
      if (ch == '"') {
        if (i + 1 < text.size() && text[i + 1] == '"') {
          field += '"';
          ++i;
        } else {
          quoted = false;
        }
      } else {
        if (ch == '\n') ++line;
        field += ch;
      }
      continue;
    }
    if (ch == '"' && !field_started && field.empty()) {
      quoted = true;
      field_started = true;
    } else if (ch == ',') {
      end_field();
    } else if (ch == '\n' || ch == '\r') {
      if (ch == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
      end_record();
      ++line;
      record_line = line;
    } else {
      field += ch;
      field_started = true;
    }
  }
  if (quoted) {
    throw std::runtime_error(
        fmt::format("{}: line {}: unterminated quoted field", source, record_line));
  }
  if (field_started || !field.empty() || !record.empty()) end_record();
  if (records.empty() || (records[0].size() == 1 && records[0][0].empty())) {
    throw std::runtime_error(fmt::format("{}: empty file, expected a CSV header", source));
  }
  CsvTable table;
  table.header = std::move(records[0]);
  for (std::size_t r = 1; r < records.size(); ++r) {
    if (records[r].size() == 1 && records[r][0].empty()) continue;  // blank line
    if (records[r].size() != table.header.size()) {
      throw std::runtime_error(fmt::format("{}: row {}: {} fields, the header has {}", source,
                                           r + 1, records[r].size(), table.header.size()));
    }
    table.rows.push_back(std::move(records[r]));
  }
  return table;
}

std::string WriteCsv(const CsvTable& table) {
  std::string out;
  const auto write = [&](const std::vector<std::string>& fields) {
    for (std::size_t i = 0; i < fields.size(); ++i) {
      if (i > 0) out += ',';
      out += Quote(fields[i]);
    }
    out += '\n';
  };
  write(table.header);
  for (const auto& row : table.rows) write(row);
  return out;
}

std::string FormatNumber(double value) {
  if (std::isnan(value)) return "";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  if (value == 0.0) return "0";  // also folds -0
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

double ParseNumber(const std::string& text, const std::string& what) {
  if (text.empty()) return kNaN;
  if (text == "inf") return std::numeric_limits<double>::infinity();
  if (text == "-inf") return -std::numeric_limits<double>::infinity();
  double value = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || std::isnan(value)) {
    throw std::runtime_error(fmt::format("{}: not a number: '{}'", what, text));
  }
  return value;
}

std::vector<std::string> SweepCsvHeader(const SweepLayout& layout) {
  std::vector<std::string> header = {"id", "k1", "k2", "k3", "Q"};
  for (int r = 0; r < layout.robots; ++r) header.push_back(RobotColumn("c", r));
  for (int r = 0; r < layout.robots; ++r) header.push_back(RobotColumn("phi", r));
  for (const char* name : {"e", "min_j5_distance", "min_clearance", "execution_rate", "feasible"}) {
    header.push_back(name);
  }
  for (int r = 0; r < layout.robots; ++r) {
    header.push_back(RobotColumn("x", r));
    header.push_back(RobotColumn("y", r));
  }
  for (int r = 0; r < layout.robots; ++r) {
    for (int t = 0; t < layout.rolls; ++t) header.push_back(RollColumn(layout, r, t));
  }
  header.push_back("reason");
  header.push_back("seconds");
  return header;
}

std::string SweepToCsv(const SweepLayout& layout, const std::vector<SweepRow>& rows) {
  CsvTable table;
  table.header = SweepCsvHeader(layout);
  const std::size_t robots = static_cast<std::size_t>(layout.robots);
  for (const SweepRow& row : rows) {
    bool fits = row.c.size() == robots && row.phi.size() == robots && row.x.size() == robots &&
                row.y.size() == robots && row.roll_deg.size() == robots;
    for (const auto& rolls : row.roll_deg) fits = fits && rolls.size() == std::size_t(layout.rolls);
    if (!fits) {
      throw std::invalid_argument(
          fmt::format("sweep row {}: per-robot values do not match {} robots with {} roll(s) each",
                      row.id, layout.robots, layout.rolls));
    }
    std::vector<std::string> fields = {std::to_string(row.id), FormatNumber(row.k1),
                                       FormatNumber(row.k2), FormatNumber(row.k3),
                                       FormatNumber(row.Q)};
    for (double v : row.c) fields.push_back(FormatNumber(v));
    for (double v : row.phi) fields.push_back(FormatNumber(v));
    fields.push_back(FormatNumber(row.e));
    fields.push_back(FormatNumber(row.min_j5_distance));
    fields.push_back(FormatNumber(row.min_clearance));
    fields.push_back(FormatNumber(row.execution_rate));
    fields.push_back(row.feasible ? "true" : "false");
    for (std::size_t r = 0; r < robots; ++r) {
      fields.push_back(FormatNumber(row.x[r]));
      fields.push_back(FormatNumber(row.y[r]));
    }
    for (const auto& rolls : row.roll_deg) {
      for (double v : rolls) fields.push_back(FormatNumber(v));
    }
    fields.push_back(row.reason);
    fields.push_back(FormatNumber(row.seconds));
    table.rows.push_back(std::move(fields));
  }
  return WriteCsv(table);
}

std::vector<SweepRow> SweepFromCsv(const std::string& text, const std::string& source,
                                   SweepLayout* layout_out) {
  const CsvTable table = ParseCsv(text, source);
  const CsvReader reader(table, source);
  for (const char* column : {"id", "k1", "k2", "k3", "Q"}) reader.Column(column);
  SweepLayout layout;
  layout.robots = CountColumns(reader, [](int r) { return RobotColumn("c", r); });
  if (layout.robots == 0) {
    throw std::runtime_error(fmt::format("{}: missing column 'c_r1' (not a sweep file?)", source));
  }
  if (reader.Has("roll_r1_deg")) {
    layout.rolls = 1;
  } else {
    layout.rolls =
        CountColumns(reader, [](int t) { return fmt::format("roll_r1_t{}_deg", t + 1); });
    if (layout.rolls == 0) reader.Column("roll_r1_deg");  // throws naming it
  }
  std::vector<SweepRow> rows;
  for (std::size_t i = 0; i < reader.size(); ++i) {
    SweepRow row;
    row.id = reader.Integer(i, "id");
    row.k1 = reader.Number(i, "k1");
    row.k2 = reader.Number(i, "k2");
    row.k3 = reader.Number(i, "k3");
    row.Q = reader.Number(i, "Q");
    for (int r = 0; r < layout.robots; ++r) {
      row.c.push_back(reader.Number(i, RobotColumn("c", r)));
      row.phi.push_back(reader.Number(i, RobotColumn("phi", r)));
      row.x.push_back(reader.Number(i, RobotColumn("x", r)));
      row.y.push_back(reader.Number(i, RobotColumn("y", r)));
      std::vector<double> rolls;
      for (int t = 0; t < layout.rolls; ++t) {
        rolls.push_back(reader.Number(i, RollColumn(layout, r, t)));
      }
      row.roll_deg.push_back(std::move(rolls));
    }
    row.e = reader.Number(i, "e");
    row.min_j5_distance = reader.Number(i, "min_j5_distance");
    row.min_clearance = reader.Number(i, "min_clearance");
    row.execution_rate = reader.Number(i, "execution_rate");
    row.feasible = reader.Bool(i, "feasible");
    row.reason = reader.Text(i, "reason");
    row.seconds = reader.Number(i, "seconds");
    rows.push_back(std::move(row));
  }
  if (layout_out != nullptr) *layout_out = layout;
  return rows;
}

SweepMeta SweepMetaOf(const Scene& scene, const SweepGrid& grid) {
  SweepMeta meta;
  meta.scene = scene.name;
  for (const SceneRobot& robot : scene.robots) meta.robots.push_back(robot.name);
  meta.k1 = grid.k1;
  meta.k2 = grid.k2;
  meta.k3 = grid.k3;
  meta.grid_points = static_cast<int>(grid.points.size());
  return meta;
}

json SweepToJson(const SweepMeta& meta, const std::vector<SweepRow>& rows) {
  json j;
  j["format"] = "roboplace-sweep";
  j["version"] = 1;
  j["scene"] = meta.scene;
  j["robots"] = meta.robots;
  j["grid"] = {{"k1", meta.k1}, {"k2", meta.k2}, {"k3", meta.k3}, {"points", meta.grid_points}};
  json out_rows = json::array();
  for (const SweepRow& row : rows) {
    json roll = json::array();
    for (const auto& rolls : row.roll_deg) roll.push_back(VectorJson(rolls));
    out_rows.push_back({{"id", row.id},
                        {"k1", NumberJson(row.k1)},
                        {"k2", NumberJson(row.k2)},
                        {"k3", NumberJson(row.k3)},
                        {"Q", NumberJson(row.Q)},
                        {"c", VectorJson(row.c)},
                        {"phi", VectorJson(row.phi)},
                        {"e", NumberJson(row.e)},
                        {"min_j5_distance", NumberJson(row.min_j5_distance)},
                        {"min_clearance", NumberJson(row.min_clearance)},
                        {"execution_rate", NumberJson(row.execution_rate)},
                        {"feasible", row.feasible},
                        {"x", VectorJson(row.x)},
                        {"y", VectorJson(row.y)},
                        {"roll_deg", roll},
                        {"reason", row.reason},
                        {"seconds", NumberJson(row.seconds)}});
  }
  j["rows"] = std::move(out_rows);
  return j;
}

std::vector<SweepRow> SweepFromJson(const json& j, const std::string& source, SweepMeta* meta) {
  if (!j.is_object() || j.value("format", "") != "roboplace-sweep") {
    throw std::runtime_error(
        fmt::format("{}: not a sweep file (expected \"format\": \"roboplace-sweep\")", source));
  }
  if (meta != nullptr) {
    meta->scene = j.value("scene", "");
    meta->robots = j.value("robots", std::vector<std::string>{});
    const json grid = j.value("grid", json::object());
    meta->k1 = grid.value("k1", "");
    meta->k2 = grid.value("k2", "");
    meta->k3 = grid.value("k3", "");
    meta->grid_points = grid.value("points", 0);
  }
  const json& rows_json = JsonKey(j, "rows", source);
  if (!rows_json.is_array())
    throw std::runtime_error(fmt::format("{}: rows: expected an array", source));
  std::vector<SweepRow> rows;
  for (std::size_t i = 0; i < rows_json.size(); ++i) {
    const json& r = rows_json[i];
    const std::string where = fmt::format("{}: rows[{}]", source, i);
    const auto number = [&](const char* key) {
      return JsonNumber(JsonKey(r, key, where), where + "." + key);
    };
    const auto vector = [&](const char* key) {
      return JsonVector(JsonKey(r, key, where), where + "." + key);
    };
    SweepRow row;
    row.id = JsonRowId(r, where);
    row.k1 = number("k1");
    row.k2 = number("k2");
    row.k3 = number("k3");
    row.Q = number("Q");
    row.c = vector("c");
    row.phi = vector("phi");
    row.e = number("e");
    row.min_j5_distance = number("min_j5_distance");
    row.min_clearance = number("min_clearance");
    row.execution_rate = number("execution_rate");
    const json& feasible = JsonKey(r, "feasible", where);
    if (!feasible.is_boolean()) {
      throw std::runtime_error(fmt::format("{}.feasible: expected true or false", where));
    }
    row.feasible = feasible.get<bool>();
    row.x = vector("x");
    row.y = vector("y");
    const json& roll = JsonKey(r, "roll_deg", where);
    if (!roll.is_array())
      throw std::runtime_error(fmt::format("{}.roll_deg: expected an array", where));
    for (std::size_t k = 0; k < roll.size(); ++k) {
      row.roll_deg.push_back(JsonVector(roll[k], fmt::format("{}.roll_deg[{}]", where, k)));
    }
    const json& reason = JsonKey(r, "reason", where);
    if (!reason.is_string())
      throw std::runtime_error(fmt::format("{}.reason: expected a string", where));
    row.reason = reason.get<std::string>();
    row.seconds = number("seconds");
    rows.push_back(std::move(row));
  }
  return rows;
}

std::vector<SweepRow> ReadSweepFile(const std::string& text, const std::string& path,
                                    SweepLayout* layout) {
  if (EndsWith(path, ".json")) {
    json j;
    try {
      j = json::parse(text);
    } catch (const json::parse_error& e) {
      throw std::runtime_error(fmt::format("{}: invalid JSON: {}", path, e.what()));
    }
    std::vector<SweepRow> rows = SweepFromJson(j, path);
    if (layout != nullptr) {
      const std::vector<std::string> robots = j.value("robots", std::vector<std::string>{});
      layout->robots = static_cast<int>(robots.size());
      layout->rolls = rows.empty() || rows[0].roll_deg.empty()
                          ? 1
                          : static_cast<int>(rows[0].roll_deg[0].size());
    }
    return rows;
  }
  if (EndsWith(path, ".csv")) return SweepFromCsv(text, path, layout);
  throw std::runtime_error(fmt::format("{}: unknown file type (expected .csv or .json)", path));
}

// ---- Resume and merge ------------------------------------------------------------------------

std::vector<SweepRow> RowsToResume(const SweepGrid& grid, const std::vector<SweepRow>& existing,
                                   const std::string& source) {
  std::map<int, SweepRow> kept;
  for (const SweepRow& row : existing) {
    const auto k_text = [](double a, double b, double c) {
      return fmt::format("({}, {}, {})", FormatNumber(a), FormatNumber(b), FormatNumber(c));
    };
    if (row.id < 0 || row.id >= static_cast<int>(grid.points.size())) {
      throw std::runtime_error(fmt::format(
          "{}: row id {} is not a point of this grid ({} points): written by a different sweep; "
          "choose another output file or remove it",
          source, row.id, grid.points.size()));
    }
    const SweepPoint& p = grid.points[row.id];
    if (row.k1 != p.k1() || row.k2 != p.k2() || row.k3 != p.k3()) {
      throw std::runtime_error(fmt::format(
          "{}: row id {} has k = {}, the grid has {}: written by a different sweep; choose "
          "another output file or remove it",
          source, row.id, k_text(row.k1, row.k2, row.k3), k_text(p.k1(), p.k2(), p.k3())));
    }
    kept.emplace(row.id, row);
  }
  std::vector<SweepRow> rows;
  for (auto& [id, row] : kept) rows.push_back(std::move(row));
  return rows;
}

std::vector<SweepPoint> PendingPoints(const std::vector<SweepPoint>& points,
                                      const std::vector<SweepRow>& done) {
  std::set<int> ids;
  for (const SweepRow& row : done) ids.insert(row.id);
  std::vector<SweepPoint> pending;
  for (const SweepPoint& p : points) {
    if (!ids.count(p.id)) pending.push_back(p);
  }
  return pending;
}

bool IsTimingColumn(const std::string& name) { return EndsWith(name, "seconds"); }

CsvTable MergeCsvTables(const std::vector<std::pair<std::string, CsvTable>>& inputs, int expected,
                        MergeSummary* summary) {
  if (inputs.empty()) throw std::invalid_argument("merge: no input files");
  const auto& [first_source, first] = inputs.front();
  if (first.header.empty() || first.header[0] != "id") {
    throw std::runtime_error(fmt::format("{}: the first column must be 'id'", first_source));
  }
  MergeSummary local;
  local.files = static_cast<int>(inputs.size());
  std::map<int, std::pair<const std::vector<std::string>*, std::string>> by_id;
  for (const auto& [source, table] : inputs) {
    if (table.header != first.header) {
      throw std::runtime_error(fmt::format(
          "{}: columns differ from {} (different scenes or programs?)", source, first_source));
    }
    for (std::size_t i = 0; i < table.rows.size(); ++i) {
      const int id = CsvRowId(table, i, source);
      const auto [it, inserted] = by_id.emplace(id, std::make_pair(&table.rows[i], source));
      if (inserted) continue;
      const std::vector<std::string>& seen = *it->second.first;
      for (std::size_t c = 0; c < first.header.size(); ++c) {
        if (IsTimingColumn(first.header[c]) || seen[c] == table.rows[i][c]) continue;
        throw std::runtime_error(
            fmt::format("row id {} differs between {} and {} in column {}: '{}' vs '{}'", id,
                        it->second.second, source, first.header[c], seen[c], table.rows[i][c]));
      }
      ++local.duplicates;
    }
  }
  CsvTable merged;
  merged.header = first.header;
  std::set<int> ids;
  for (const auto& [id, entry] : by_id) {
    merged.rows.push_back(*entry.first);
    ids.insert(id);
  }
  local.rows = static_cast<int>(merged.rows.size());
  FillMissing(expected, ids, &local);
  if (summary != nullptr) *summary = local;
  return merged;
}

json MergeJsonTables(const std::vector<std::pair<std::string, json>>& inputs, int expected,
                     MergeSummary* summary) {
  if (inputs.empty()) throw std::invalid_argument("merge: no input files");
  const auto& [first_source, first] = inputs.front();
  const auto meta_of = [](const std::string& source, const json& j) {
    if (!j.is_object() || !j.contains("rows") || !j["rows"].is_array()) {
      throw std::runtime_error(fmt::format("{}: expected an object with a \"rows\" array", source));
    }
    json meta = j;
    meta.erase("rows");
    return meta;
  };
  const json first_meta = meta_of(first_source, first);
  MergeSummary local;
  local.files = static_cast<int>(inputs.size());
  std::map<int, std::pair<const json*, std::string>> by_id;
  for (const auto& [source, j] : inputs) {
    if (meta_of(source, j) != first_meta) {
      throw std::runtime_error(
          fmt::format("{}: header keys differ from {} (different scene, grid or study options)",
                      source, first_source));
    }
    const json& rows = j["rows"];
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const int id = JsonRowId(rows[i], fmt::format("{}: rows[{}]", source, i));
      const auto [it, inserted] = by_id.emplace(id, std::make_pair(&rows[i], source));
      if (inserted) continue;
      if (WithoutTiming(*it->second.first) != WithoutTiming(rows[i])) {
        throw std::runtime_error(
            fmt::format("row id {} differs between {} and {}", id, it->second.second, source));
      }
      ++local.duplicates;
    }
  }
  json merged = first_meta;
  json rows = json::array();
  std::set<int> ids;
  for (const auto& [id, entry] : by_id) {
    rows.push_back(*entry.first);
    ids.insert(id);
  }
  merged["rows"] = std::move(rows);
  local.rows = static_cast<int>(ids.size());
  if (expected <= 0) {
    if (first_meta.contains("grid") && first_meta["grid"].is_object()) {
      expected = first_meta["grid"].value("points", 0);
    } else if (first_meta.contains("samples") && first_meta["samples"].is_number_integer()) {
      expected = first_meta["samples"].get<int>();
    }
  }
  FillMissing(expected, ids, &local);
  if (summary != nullptr) *summary = local;
  return merged;
}

std::string CompareCsvTables(const CsvTable& a, const CsvTable& b) {
  if (a.header != b.header) return "the columns differ";
  if (a.rows.size() != b.rows.size()) {
    return fmt::format("{} rows vs {} rows", a.rows.size(), b.rows.size());
  }
  for (std::size_t i = 0; i < a.rows.size(); ++i) {
    for (std::size_t c = 0; c < a.header.size(); ++c) {
      if (IsTimingColumn(a.header[c]) || a.rows[i][c] == b.rows[i][c]) continue;
      return fmt::format("row {} (id {}), column {}: '{}' vs '{}'", i + 1, a.rows[i][0],
                         a.header[c], a.rows[i][c], b.rows[i][c]);
    }
  }
  return "";
}

std::string CompareJsonTables(const json& a, const json& b) {
  json meta_a = a, meta_b = b;
  meta_a.erase("rows");
  meta_b.erase("rows");
  if (meta_a != meta_b) return "the header keys differ";
  const json& rows_a = a.at("rows");
  const json& rows_b = b.at("rows");
  if (rows_a.size() != rows_b.size()) {
    return fmt::format("{} rows vs {} rows", rows_a.size(), rows_b.size());
  }
  for (std::size_t i = 0; i < rows_a.size(); ++i) {
    const json ra = WithoutTiming(rows_a[i]);
    const json rb = WithoutTiming(rows_b[i]);
    if (ra == rb) continue;
    for (auto it = ra.begin(); it != ra.end(); ++it) {
      if (!rb.contains(it.key()) || rb[it.key()] != it.value()) {
        return fmt::format("row {} (id {}), key {}: {} vs {}", i + 1, ra.value("id", -1), it.key(),
                           it.value().dump(),
                           rb.contains(it.key()) ? rb[it.key()].dump() : "absent");
      }
    }
    return fmt::format("row {}: keys differ", i + 1);
  }
  return "";
}

}  // namespace roboplace::planner
