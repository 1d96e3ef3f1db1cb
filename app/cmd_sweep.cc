// `roboplace sweep|merge|study`: weight sweeps, shard merges and the paper's studies.
#include "cmd_sweep.h"

#include <fmt/format.h>
#include <signal.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "file_output.h"
#include "json_util.h"
#include "plan_options.h"
#include "roboplace/planner/study.h"
#include "roboplace/planner/sweep.h"
#include "roboplace/report/sweep_report.h"

namespace roboplace::app {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using planner::Scene;

// ---- Shared pieces ---------------------------------------------------------------------------

int DefaultJobs() { return std::max(1u, std::thread::hardware_concurrency()); }

bool EndsWith(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() &&
         text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// The output kind from the file name; throws naming the option.
enum class FileKind { kCsv, kJson };
FileKind KindOf(const std::string& path, const std::string& option) {
  if (EndsWith(path, ".csv")) return FileKind::kCsv;
  if (EndsWith(path, ".json")) return FileKind::kJson;
  throw std::runtime_error(
      fmt::format("{}: '{}': expected a file name ending in .csv or .json", option, path));
}

std::vector<std::string> SceneInputs(const Scene& scene) {
  std::vector<std::string> inputs;
  for (const auto& [path, sha] : scene.input_checksums) inputs.push_back(path);
  inputs.push_back(scene.source);
  return inputs;
}

std::string Mm(double metres) {
  if (std::isnan(metres)) return "-";
  if (std::isinf(metres)) return "inf";
  return fmt::format("{:.1f} mm", metres * 1000.0);
}

std::string Clock(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--:--";
  const long s = std::lround(seconds);
  return s >= 3600 ? fmt::format("{}:{:02}:{:02}", s / 3600, (s / 60) % 60, s % 60)
                   : fmt::format("{}:{:02}", s / 60, s % 60);
}

// A progress bar with the ETA, redrawn in place on a terminal; silent otherwise.
class ProgressBar {
 public:
  ProgressBar(const Io& io, std::string what) : io_(io), what_(std::move(what)) {}
  ~ProgressBar() { Clear(); }
  void Update(int done, int total, double elapsed) {
    if (!io_.err_is_terminal || total <= 0) return;
    constexpr int kWidth = 28;
    const int filled = static_cast<int>(static_cast<double>(done) / total * kWidth);
    const double eta = done > 0 ? elapsed / done * (total - done) : NAN;
    *io_.err << fmt::format("\r\033[K{} [{}{}] {}/{} {:3.0f} %  elapsed {}  ETA {}", what_,
                            std::string(filled, '#'), std::string(kWidth - filled, '-'), done,
                            total, 100.0 * done / total, Clock(elapsed), Clock(eta))
             << std::flush;
    drawn_ = true;
  }
  void Clear() {
    if (drawn_) *io_.err << "\r\033[K" << std::flush;
    drawn_ = false;
  }

 private:
  const Io& io_;
  std::string what_;
  bool drawn_ = false;
};

// Ctrl-C during a long run, or SIGTERM (Slurm's scancel, time limit or pre-emption, `kill`):
// stop handing out work, keep what is finished (the output is written), exit 1.
std::atomic<bool>* g_sweep_cancel = nullptr;
extern "C" void OnSweepSigint(int) {
  if (std::atomic<bool>* flag = g_sweep_cancel) flag->store(true);
}
class ScopedSweepSigint {
 public:
  explicit ScopedSweepSigint(std::atomic<bool>* cancel) {
    g_sweep_cancel = cancel;
    struct sigaction action {};
    action.sa_handler = OnSweepSigint;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, &previous_);
    sigaction(SIGTERM, &action, &previous_term_);
  }
  ~ScopedSweepSigint() {
    sigaction(SIGTERM, &previous_term_, nullptr);
    sigaction(SIGINT, &previous_, nullptr);
    g_sweep_cancel = nullptr;
  }
  ScopedSweepSigint(const ScopedSweepSigint&) = delete;
  ScopedSweepSigint& operator=(const ScopedSweepSigint&) = delete;

 private:
  struct sigaction previous_ {};
  struct sigaction previous_term_ {};
};

// Writes the output at most every `period` seconds while a run goes on (so that an interrupted
// run can be resumed), and always at the end.
class PeriodicWriter {
 public:
  PeriodicWriter(std::string path, std::function<std::string()> render, double period = 2.0)
      : path_(std::move(path)), render_(std::move(render)), period_(period) {}
  void MaybeWrite() {
    if (path_.empty()) return;
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - last_).count() < period_) return;
    WriteFileAtomically(path_, render_());
    last_ = now;
  }
  void Write() {
    if (!path_.empty()) WriteFileAtomically(path_, render_());
  }

 private:
  std::string path_;
  std::function<std::string()> render_;
  double period_;
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

std::string ReadJsonOrThrow(const std::string& path, json* out) {
  const std::string text = ReadTextFile(path);
  try {
    *out = json::parse(text);
  } catch (const json::parse_error& e) {
    throw std::runtime_error(fmt::format("{}: not valid JSON: {}", path, e.what()));
  }
  return text;
}

// "A:B" of two numbers (negative allowed, e.g. --yaw-range=-30:30); throws naming the option.
std::pair<double, double> ParsePair(const std::string& text, const std::string& option) {
  const std::size_t colon = text.find(':');
  const auto number = [&](const std::string& part) {
    try {
      std::size_t used = 0;
      const double v = std::stod(part, &used);
      if (used == part.size() && std::isfinite(v)) return v;
    } catch (const std::exception&) {
    }
    throw std::runtime_error(
        fmt::format("{}: expected MIN:MAX (e.g. {}=-30:30), got '{}'", option, option, text));
  };
  if (colon == std::string::npos || text.find(':', colon + 1) != std::string::npos) {
    throw std::runtime_error(
        fmt::format("{}: expected MIN:MAX (e.g. {}=-30:30), got '{}'", option, option, text));
  }
  return {number(text.substr(0, colon)), number(text.substr(colon + 1))};
}

// The pose options shared by `study montecarlo` and `study fig4`.
struct PoseCliOptions {
  unsigned seed = 1;
  std::string height, roll, pitch, yaw;
  std::vector<std::string> carried;
  CLI::Option* carry_option = nullptr;  ///< To tell "--carry not given" from an empty list.
};

void AddPoseOptions(CLI::App* cmd, PoseCliOptions* o) {
  cmd->add_option("--seed", o->seed, "Seed of the random patient poses (default 1)");
  cmd->add_option("--height-range", o->height,
                  "MIN:MAX height offset of the patient frame along world z, metres "
                  "(default -0.1:0.1; write --height-range=-0.1:0.1)");
  cmd->add_option("--roll-range", o->roll,
                  "MIN:MAX roll about the patient x axis, degrees "
                  "(default -10:10)");
  cmd->add_option("--pitch-range", o->pitch,
                  "MIN:MAX pitch about the patient y axis, degrees (default -10:10)");
  cmd->add_option("--yaw-range", o->yaw,
                  "MIN:MAX yaw about the patient z axis, degrees (default -30:30)");
  o->carry_option =
      cmd->add_option("--carry", o->carried,
                      "Environment objects that move with the patient, comma separated, or "
                      "'none' (default: the objects that contain the patient origin)")
          ->delimiter(',');
}

planner::MonteCarloOptions ToMonteCarloOptions(const PoseCliOptions& o, int samples,
                                               const Scene& scene) {
  planner::MonteCarloOptions m;
  m.samples = samples;
  m.seed = o.seed;
  if (!o.height.empty())
    std::tie(m.height_min, m.height_max) = ParsePair(o.height, "--height-range");
  const auto angles = [](const std::string& text, const char* option, double* lo, double* hi) {
    if (text.empty()) return;
    const auto [a, b] = ParsePair(text, option);
    *lo = DegToRad(a);
    *hi = DegToRad(b);
  };
  angles(o.roll, "--roll-range", &m.roll_min, &m.roll_max);
  angles(o.pitch, "--pitch-range", &m.pitch_min, &m.pitch_max);
  angles(o.yaw, "--yaw-range", &m.yaw_min, &m.yaw_max);
  if (o.carry_option == nullptr || o.carry_option->count() == 0) {
    m.carried = planner::ObjectsAtPatientOrigin(scene);
  } else if (!(o.carried.size() == 1 && o.carried[0] == "none")) {
    m.carried = o.carried;
  }
  return m;
}

// A study plan's execution check in one line: "verified yes, 32/32 trajectories executed, min
// clearance 19.9 mm (A - B)", with the colliding trajectories when there are any.
std::string CheckLine(const planner::StudyPlanCheck& c) {
  if (!c.feasible) return "not verified (plan infeasible)";
  std::string line =
      fmt::format("verified {}, {}/{} trajectories executed, min clearance {} ({} - {})",
                  c.verified ? "yes" : "no", c.executed, c.trajectories,
                  Mm(c.min_clearance.distance), c.min_clearance.body_a, c.min_clearance.body_b);
  if (c.collisions > 0) {
    line += fmt::format(", {} colliding ({} between the robots)", c.collisions, c.robot_collisions);
  }
  return line;
}

// Plan options without --seed (a study's --seed draws the poses) and without --threads (the
// parallelism is --jobs); --plan-seed sets the planner's seed.
void AddStudyPlanOptions(CLI::App* cmd, PlanCliOptions* plan, std::optional<unsigned>* plan_seed) {
  AddPlanOptions(cmd, plan);
  cmd->remove_option(cmd->get_option("--seed"));
  cmd->add_option("--plan-seed", *plan_seed, "Seed of the planner (default: the scene's)");
}

Scene LoadForRun(const std::string& path, PlanCliOptions plan, const char* command,
                 bool allow_weights) {
  if (plan.threads) {
    throw std::runtime_error(fmt::format(
        "--threads: {} plans each point with one thread; use --jobs N to run N at once", command));
  }
  if (!allow_weights && !plan.weights.empty()) {
    throw std::runtime_error(fmt::format(
        "--weights: {} sets k1, k2, k3 itself; use --k-step or --k1/--k2/--k3", command));
  }
  Scene scene = planner::LoadScene(path);
  ApplyPlanOptions(plan, &scene);
  planner::ValidateScene(scene);
  return scene;
}

void CheckJobs(int jobs) {
  if (jobs < 1) throw std::runtime_error(fmt::format("--jobs: must be >= 1, got {}", jobs));
}

// ---- sweep -----------------------------------------------------------------------------------

struct SweepCliOptions {
  std::string scene;
  std::string k_step = "0.1";
  std::string k1, k2, k3;
  int jobs = DefaultJobs();
  std::string shard;
  std::string output;
  std::string report;
  std::string metric = "c";
  bool json = false;
  bool fresh = false;
  PlanCliOptions plan;
};

void PrintSweepTable(const std::vector<planner::SweepRow>& rows, std::ostream& out) {
  if (rows.empty()) return;
  const std::size_t robots = rows[0].c.size();
  std::string header = fmt::format("{:>4} {:>5} {:>5} {:>5} {:>9}", "id", "k1", "k2", "k3", "Q");
  for (std::size_t r = 0; r < robots; ++r)
    header += fmt::format(" {:>7}", fmt::format("c{}", r + 1));
  for (std::size_t r = 0; r < robots; ++r) {
    header += fmt::format(" {:>6}", fmt::format("phi{}", r + 1));
  }
  header += fmt::format(" {:>7} {:>9} {:>10} {:>5}  {}", "e", "J5", "clearance", "exec", "result");
  out << header << "\n";
  for (const planner::SweepRow& row : rows) {
    std::string line =
        fmt::format("{:>4} {:>5} {:>5} {:>5} {:>9.4f}", row.id, planner::FormatNumber(row.k1),
                    planner::FormatNumber(row.k2), planner::FormatNumber(row.k3), row.Q);
    for (double c : row.c) line += fmt::format(" {:>7.3f}", c);
    for (double p : row.phi) line += fmt::format(" {:>6.3f}", p);
    line += fmt::format(" {:>7.3f} {:>9} {:>10} {:>4.0f}%  {}", row.e, Mm(row.min_j5_distance),
                        Mm(row.min_clearance), 100.0 * row.execution_rate,
                        row.feasible ? (row.execution_rate >= 1.0 ? "ok" : row.reason)
                                     : "infeasible: " + row.reason);
    out << line << "\n";
  }
}

int RunSweepCommand(const SweepCliOptions& o, const Io& io) {
  CheckJobs(o.jobs);
  const planner::SweepGrid grid = planner::MakeSweepGrid({o.k_step, o.k1, o.k2, o.k3});
  const planner::Shard shard = o.shard.empty() ? planner::Shard{} : planner::ParseShard(o.shard);
  if (!o.report.empty()) report::SweepMetricValue(planner::SweepRow{}, o.metric);
  const FileKind kind = o.output.empty() ? FileKind::kCsv : KindOf(o.output, "-o");
  if (!o.report.empty() && !EndsWith(o.report, ".html")) {
    throw std::runtime_error(
        fmt::format("--report: '{}': expected a file name ending in .html", o.report));
  }
  Scene scene = LoadForRun(o.scene, o.plan, "sweep", false);
  if (!o.output.empty()) RefuseOverwritingInput(o.output, SceneInputs(scene));
  if (!o.report.empty()) RefuseOverwritingInput(o.report, SceneInputs(scene));
  const planner::SweepLayout layout = planner::SweepLayoutOf(scene);
  const planner::SweepMeta meta = planner::SweepMetaOf(scene, grid);

  // Resume: rows already in the output are kept and not run again.
  std::vector<planner::SweepRow> rows;
  if (!o.output.empty() && !o.fresh && fs::exists(o.output)) {
    const std::string text = ReadTextFile(o.output);
    planner::SweepLayout existing_layout;
    std::vector<planner::SweepRow> existing;
    if (kind == FileKind::kJson) {
      json j;
      ReadJsonOrThrow(o.output, &j);
      planner::SweepMeta existing_meta;
      existing = planner::SweepFromJson(j, o.output, &existing_meta);
      if (existing_meta.scene != meta.scene || existing_meta.robots != meta.robots ||
          existing_meta.k1 != meta.k1 || existing_meta.k2 != meta.k2 ||
          existing_meta.k3 != meta.k3) {
        throw std::runtime_error(fmt::format(
            "{}: written by a sweep of scene '{}' over k1 {}, k2 {}, k3 {}; this one is scene "
            "'{}' over k1 {}, k2 {}, k3 {}: choose another output file or pass --fresh",
            o.output, existing_meta.scene, existing_meta.k1, existing_meta.k2, existing_meta.k3,
            meta.scene, meta.k1, meta.k2, meta.k3));
      }
      existing_layout = layout;
      if (!existing.empty() && !existing[0].roll_deg.empty()) {
        existing_layout.rolls = static_cast<int>(existing[0].roll_deg[0].size());
      }
    } else {
      existing = planner::SweepFromCsv(text, o.output, &existing_layout);
    }
    if (!(existing_layout == layout)) {
      throw std::runtime_error(fmt::format(
          "{}: has columns for {} robots with {} roll(s) each, the scene has {} with {}: choose "
          "another output file or pass --fresh",
          o.output, existing_layout.robots, existing_layout.rolls, layout.robots, layout.rolls));
    }
    rows = planner::RowsToResume(grid, existing, o.output);
  }
  const std::vector<planner::SweepPoint> share = planner::ShardPoints(grid, shard);
  const std::vector<planner::SweepPoint> pending = planner::PendingPoints(share, rows);
  if (!rows.empty()) {
    *io.err << fmt::format("resuming {}: {} row(s) already there, {} of this share to run\n",
                           o.output, rows.size(), pending.size());
  }

  const auto render = [&] {
    std::vector<planner::SweepRow> sorted = rows;
    std::sort(sorted.begin(), sorted.end(),
              [](const auto& a, const auto& b) { return a.id < b.id; });
    return kind == FileKind::kJson ? DumpJson(planner::SweepToJson(meta, sorted)) + "\n"
                                   : planner::SweepToCsv(layout, sorted);
  };
  PeriodicWriter writer(o.output, render);
  std::atomic<bool> cancel{false};
  ProgressBar bar(io, "sweep");
  {
    const ScopedSweepSigint sigint(&cancel);
    planner::RunSweep(scene, pending, {o.jobs, &cancel},
                      [&](const planner::SweepRow& row, const planner::SweepProgress& p) {
                        rows.push_back(row);
                        writer.MaybeWrite();
                        bar.Update(p.done, p.total, p.elapsed_seconds);
                      });
  }
  bar.Clear();
  std::sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  writer.Write();
  if (!o.report.empty()) {
    report::SweepReportInput input;
    input.scene_name = scene.name;
    input.robots = meta.robots;
    input.rows = rows;
    input.metric = o.metric;
    input.version = ROBOPLACE_VERSION;
    input.generated_by = fmt::format("roboplace sweep {} --metric {}",
                                     fs::path(o.scene).filename().string(), o.metric);
    WriteFileAtomically(o.report, report::RenderSweepReport(input));
  }
  int feasible = 0, executed = 0;
  for (const planner::SweepRow& row : rows) {
    feasible += row.feasible ? 1 : 0;
    executed += row.feasible && row.execution_rate >= 1.0 ? 1 : 0;
  }
  if (o.json) {
    *io.out << DumpJson(planner::SweepToJson(meta, rows)) << "\n";
  } else {
    if (o.output.empty()) PrintSweepTable(rows, *io.out);
    *io.out << fmt::format(
        "sweep {}: {} of {} grid points in this file ({} this share{}), {} feasible, {} with "
        "every trajectory executed\n",
        scene.name, rows.size(), grid.points.size(), share.size(),
        o.shard.empty() ? "" : " " + o.shard, feasible, executed);
    const std::vector<int> front = report::SweepParetoFront(rows);
    if (!front.empty()) {
      std::string ids;
      for (int id : front) ids += (ids.empty() ? "" : " ") + std::to_string(id);
      *io.out << "Pareto front (mean c vs smallest J5 distance), ids: " << ids << "\n";
    }
    if (!o.output.empty()) *io.out << fmt::format("rows written to {}\n", o.output);
    if (!o.report.empty()) *io.out << fmt::format("report written to {}\n", o.report);
  }
  if (cancel.load()) {
    *io.err << fmt::format("interrupted: {} of {} points of this share done{}\n",
                           share.size() - planner::PendingPoints(share, rows).size(), share.size(),
                           o.output.empty() ? "" : "; run the same command again to resume");
    return kExitNegative;
  }
  return feasible > 0 || rows.empty() ? kExitOk : kExitNegative;
}

// ---- merge -----------------------------------------------------------------------------------

struct MergeCliOptions {
  std::vector<std::string> inputs;
  std::string output;
  int expect = 0;
  std::string report;
  std::string metric = "c";
  std::string compare;
};

int RunMergeCommand(const MergeCliOptions& o, const Io& io) {
  const FileKind kind = KindOf(o.inputs.front(), "merge");
  for (const std::string& path : o.inputs) {
    if (KindOf(path, "merge") != kind) {
      throw std::runtime_error(fmt::format(
          "merge: '{}' and '{}' are of different types; merge CSV with CSV, JSON with JSON",
          o.inputs.front(), path));
    }
  }
  if (!o.output.empty()) {
    if (KindOf(o.output, "-o") != kind) {
      throw std::runtime_error(fmt::format("-o: '{}': the inputs are {} files", o.output,
                                           kind == FileKind::kCsv ? "CSV" : "JSON"));
    }
    RefuseOverwritingInput(o.output, o.inputs);
  }
  if (!o.report.empty()) {
    report::SweepMetricValue(planner::SweepRow{}, o.metric);
    RefuseOverwritingInput(o.report, o.inputs);
  }
  if (o.expect < 0)
    throw std::runtime_error(fmt::format("--expect: must be >= 0, got {}", o.expect));

  planner::MergeSummary summary;
  std::string text;
  std::string format;  // "sweep" or "montecarlo"
  if (kind == FileKind::kCsv) {
    std::vector<std::pair<std::string, planner::CsvTable>> tables;
    for (const std::string& path : o.inputs) {
      tables.emplace_back(path, planner::ParseCsv(ReadTextFile(path), path));
    }
    const planner::CsvTable merged = planner::MergeCsvTables(tables, o.expect, &summary);
    text = planner::WriteCsv(merged);
    const auto& header = merged.header;
    format = std::find(header.begin(), header.end(), "k1") != header.end()         ? "sweep"
             : std::find(header.begin(), header.end(), "height_m") != header.end() ? "montecarlo"
                                                                                   : "";
    if (!o.compare.empty()) {
      const std::string difference =
          planner::CompareCsvTables(merged, planner::ParseCsv(ReadTextFile(o.compare), o.compare));
      if (!difference.empty()) {
        *io.err << fmt::format("merged rows differ from {}: {}\n", o.compare, difference);
        return kExitNegative;
      }
    }
  } else {
    std::vector<std::pair<std::string, json>> documents;
    for (const std::string& path : o.inputs) {
      json j;
      ReadJsonOrThrow(path, &j);
      documents.emplace_back(path, std::move(j));
    }
    const json merged = planner::MergeJsonTables(documents, o.expect, &summary);
    text = DumpJson(merged) + "\n";
    const std::string f = merged.value("format", "");
    format = f == "roboplace-sweep" ? "sweep" : f == "roboplace-montecarlo" ? "montecarlo" : "";
    if (!o.compare.empty()) {
      json other;
      ReadJsonOrThrow(o.compare, &other);
      const std::string difference = planner::CompareJsonTables(merged, other);
      if (!difference.empty()) {
        *io.err << fmt::format("merged rows differ from {}: {}\n", o.compare, difference);
        return kExitNegative;
      }
    }
  }
  if (!o.output.empty()) {
    WriteFileAtomically(o.output, text);
  } else if (o.compare.empty()) {
    *io.out << text;
  }
  if (!o.report.empty()) {
    const std::string generated_by =
        "roboplace merge (" + std::to_string(o.inputs.size()) + " files)";
    if (format == "sweep") {
      report::SweepReportInput input;
      if (kind == FileKind::kCsv) {
        input.rows = planner::SweepFromCsv(text, "merged");
      } else {
        planner::SweepMeta meta;
        input.rows = planner::SweepFromJson(json::parse(text), "merged", &meta);
        input.scene_name = meta.scene;
        input.robots = meta.robots;
      }
      input.metric = o.metric;
      input.version = ROBOPLACE_VERSION;
      input.generated_by = generated_by;
      WriteFileAtomically(o.report, report::RenderSweepReport(input));
    } else if (format == "montecarlo") {
      report::MonteCarloReportInput input;
      if (kind == FileKind::kCsv) {
        input.rows = planner::MonteCarloFromCsv(text, "merged");
      } else {
        const json j = json::parse(text);
        input.rows = planner::MonteCarloFromJson(j, "merged");
        input.scene_name = j.value("scene", "");
        input.robots = j.value("robots", std::vector<std::string>{});
      }
      input.version = ROBOPLACE_VERSION;
      input.generated_by = generated_by;
      WriteFileAtomically(o.report, report::RenderMonteCarloReport(input));
    } else {
      throw std::runtime_error(
          "--report: the merged files are neither sweep nor Monte Carlo files");
    }
  }
  std::string missing;
  for (std::size_t i = 0; i < summary.missing.size() && i < 20; ++i) {
    missing += (missing.empty() ? "" : " ") + std::to_string(summary.missing[i]);
  }
  if (summary.missing.size() > 20) missing += " ...";
  *io.err << fmt::format(
      "merged {} row(s) from {} file(s){}{}{}\n", summary.rows, summary.files,
      summary.duplicates > 0 ? fmt::format(", {} duplicate(s) dropped", summary.duplicates) : "",
      summary.missing.empty()
          ? ""
          : fmt::format("; {} id(s) missing: {}", summary.missing.size(), missing),
      o.compare.empty() ? "" : "; equal to " + o.compare + " but for timing");
  return summary.missing.empty() ? kExitOk : kExitNegative;
}

// ---- study montecarlo ------------------------------------------------------------------------

struct MonteCarloCliOptions {
  std::string scene;
  int samples = 200;
  PoseCliOptions poses;
  int jobs = DefaultJobs();
  std::string shard;
  std::string output;
  std::string report;
  bool json = false;
  bool fresh = false;
  PlanCliOptions plan;
  std::optional<unsigned> plan_seed;
};

void PrintMonteCarloSummary(const Scene& scene, const planner::MonteCarloOptions& m,
                            const planner::MonteCarloSummary& s, double wall, int jobs,
                            std::ostream& out) {
  out << fmt::format("scene        {}\n", scene.name);
  out << fmt::format(
      "poses        {} (seed {}; height {:+.3f}..{:+.3f} m, roll {:+.0f}..{:+.0f} deg, pitch "
      "{:+.0f}..{:+.0f} deg, yaw {:+.0f}..{:+.0f} deg)\n",
      s.samples, m.seed, m.height_min, m.height_max, RadToDeg(m.roll_min), RadToDeg(m.roll_max),
      RadToDeg(m.pitch_min), RadToDeg(m.pitch_max), RadToDeg(m.yaw_min), RadToDeg(m.yaw_max));
  // A plan counts as feasible only when its verification passes (every trajectory executed);
  // "placed" is the optimizer's view before verification.
  out << fmt::format(
      "feasible     {} of {} plans verified (every trajectory executed); {} placed "
      "with every pose reachable\n",
      s.fully_executed, s.samples, s.feasible);
  out << fmt::format("execution    {:.1f} % of {} trajectories ({})\n", 100.0 * s.execution_rate,
                     s.trajectories, s.executed);
  out << fmt::format("collisions   {} trajectories\n", s.collisions);
  std::string failures;
  for (const auto& [reason, count] : s.failures) {
    failures += (failures.empty() ? "" : ", ") + fmt::format("{} {}", reason, count);
  }
  out << fmt::format("failures     {}\n", failures.empty() ? "none" : failures);
  out << fmt::format("clearance    smallest {}\n", Mm(s.min_clearance));
  out << fmt::format(
      "time         plan median {:.2f} s, mean {:.2f} s, p95 {:.2f} s, max {:.2f} s; verify mean "
      "{:.2f} s; {:.1f} s of work in {:.1f} s wall on {} job(s)\n",
      s.plan_time.median, s.plan_time.mean, s.plan_time.p95, s.plan_time.max, s.verify_time.mean,
      s.sample_time.total, wall, jobs);
}

int RunMonteCarloCommand(const MonteCarloCliOptions& o, const Io& io) {
  CheckJobs(o.jobs);
  const planner::Shard shard = o.shard.empty() ? planner::Shard{} : planner::ParseShard(o.shard);
  const FileKind kind = o.output.empty() ? FileKind::kCsv : KindOf(o.output, "-o");
  PlanCliOptions plan = o.plan;
  plan.seed = o.plan_seed;
  Scene scene = LoadForRun(o.scene, plan, "study montecarlo", true);
  const planner::MonteCarloOptions options = ToMonteCarloOptions(o.poses, o.samples, scene);
  options.Validate(&scene);
  if (!o.output.empty()) RefuseOverwritingInput(o.output, SceneInputs(scene));
  if (!o.report.empty()) RefuseOverwritingInput(o.report, SceneInputs(scene));
  const int robots = static_cast<int>(scene.robots.size());

  std::vector<planner::MonteCarloRow> rows;
  if (!o.output.empty() && !o.fresh && fs::exists(o.output)) {
    std::vector<planner::MonteCarloRow> existing;
    if (kind == FileKind::kJson) {
      json full;
      ReadJsonOrThrow(o.output, &full);
      json header = full;
      json expected = planner::MonteCarloToJson(scene, options, {});
      header.erase("rows");
      expected.erase("rows");
      if (header != expected) {
        throw std::runtime_error(fmt::format(
            "{}: written by a study with another scene or options: choose another output file "
            "or pass --fresh",
            o.output));
      }
      existing = planner::MonteCarloFromJson(full, o.output);
    } else {
      int existing_robots = 0;
      existing = planner::MonteCarloFromCsv(ReadTextFile(o.output), o.output, &existing_robots);
      if (existing_robots != robots) {
        throw std::runtime_error(fmt::format(
            "{}: has columns for {} robots, the scene has {}: choose another output file or "
            "pass --fresh",
            o.output, existing_robots, robots));
      }
    }
    rows = planner::MonteCarloRowsToResume(options, existing, o.output);
  }
  const std::vector<int> pending = planner::PendingSamples(options, shard, rows);
  if (!rows.empty()) {
    *io.err << fmt::format("resuming {}: {} pose(s) already there, {} of this share to run\n",
                           o.output, rows.size(), pending.size());
  }
  const auto render = [&] {
    std::vector<planner::MonteCarloRow> sorted = rows;
    std::sort(sorted.begin(), sorted.end(),
              [](const auto& a, const auto& b) { return a.id < b.id; });
    return kind == FileKind::kJson
               ? DumpJson(planner::MonteCarloToJson(scene, options, sorted)) + "\n"
               : planner::MonteCarloToCsv(robots, sorted);
  };
  PeriodicWriter writer(o.output, render);
  std::atomic<bool> cancel{false};
  ProgressBar bar(io, "poses");
  const auto start = std::chrono::steady_clock::now();
  {
    const ScopedSweepSigint sigint(&cancel);
    planner::RunMonteCarlo(scene, options, pending, o.jobs, &cancel,
                           [&](const planner::MonteCarloRow& row, const planner::SweepProgress& p) {
                             rows.push_back(row);
                             writer.MaybeWrite();
                             bar.Update(p.done, p.total, p.elapsed_seconds);
                           });
  }
  bar.Clear();
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  writer.Write();
  const planner::MonteCarloSummary summary = planner::SummarizeMonteCarlo(rows);
  if (!o.report.empty()) {
    report::MonteCarloReportInput input;
    input.scene_name = scene.name;
    for (const auto& robot : scene.robots) input.robots.push_back(robot.name);
    input.rows = rows;
    input.options = &options;
    input.version = ROBOPLACE_VERSION;
    input.generated_by =
        fmt::format("roboplace study montecarlo {} --samples {} --seed {}",
                    fs::path(o.scene).filename().string(), o.samples, options.seed);
    WriteFileAtomically(o.report, report::RenderMonteCarloReport(input));
  }
  if (o.json) {
    json j = planner::MonteCarloToJson(scene, options, rows);
    j["summary"] = planner::MonteCarloSummaryToJson(summary);
    j["summary"]["timing"]["wall_seconds"] = wall;
    *io.out << DumpJson(j) << "\n";
  } else {
    PrintMonteCarloSummary(scene, options, summary, wall, o.jobs, *io.out);
    if (!o.output.empty()) *io.out << fmt::format("rows written to {}\n", o.output);
    if (!o.report.empty()) *io.out << fmt::format("report written to {}\n", o.report);
  }
  if (cancel.load()) {
    *io.err << "interrupted" << (o.output.empty() ? "" : "; run the same command again to resume")
            << "\n";
    return kExitNegative;
  }
  return summary.feasible > 0 || rows.empty() ? kExitOk : kExitNegative;
}

// ---- study fig4 ------------------------------------------------------------------------------

struct Fig4CliOptions {
  std::string scene;
  int samples = 0;
  int min_trajectories = 30;
  PoseCliOptions poses;
  int jobs = DefaultJobs();
  std::string output;
  std::string report;
  bool json = false;
  PlanCliOptions plan;
  std::optional<unsigned> plan_seed;
};

int RunFig4Command(const Fig4CliOptions& o, const Io& io) {
  CheckJobs(o.jobs);
  if (o.min_trajectories < 1) {
    throw std::runtime_error(
        fmt::format("--min-trajectories: must be >= 1, got {}", o.min_trajectories));
  }
  const FileKind kind = o.output.empty() ? FileKind::kJson : KindOf(o.output, "-o");
  PlanCliOptions plan = o.plan;
  plan.seed = o.plan_seed;
  Scene scene = LoadForRun(o.scene, plan, "study fig4", true);
  if (scene.weights.k3 <= 0.0) {
    throw std::runtime_error(fmt::format(
        "{}: weights.k3 is 0: the study compares k3 = 0 with the scene's k3; give --weights "
        "K1,K2,K3 with K3 > 0",
        o.scene));
  }
  if (!o.output.empty()) RefuseOverwritingInput(o.output, SceneInputs(scene));
  if (!o.report.empty()) RefuseOverwritingInput(o.report, SceneInputs(scene));
  planner::Fig4Options options;
  options.samples = o.samples;
  options.min_trajectories = o.min_trajectories;
  options.poses = ToMonteCarloOptions(o.poses, 1, scene);
  options.jobs = o.jobs;
  std::atomic<bool> cancel{false};
  ProgressBar bar(io, "plans");
  planner::Fig4Result result;
  {
    const ScopedSweepSigint sigint(&cancel);
    result = planner::RunFig4Study(scene, options, &cancel, [&](const planner::SweepProgress& p) {
      bar.Update(p.done, p.total, p.elapsed_seconds);
    });
  }
  bar.Clear();
  const json j = planner::Fig4ToJson(result);
  if (!o.output.empty()) {
    WriteFileAtomically(o.output,
                        kind == FileKind::kJson ? DumpJson(j) + "\n" : planner::Fig4ToCsv(result));
  }
  if (!o.report.empty()) {
    report::Fig4ReportInput input;
    input.scene_name = scene.name;
    input.result = &result;
    input.version = ROBOPLACE_VERSION;
    input.generated_by =
        fmt::format("roboplace study fig4 {}", fs::path(o.scene).filename().string());
    WriteFileAtomically(o.report, report::RenderFig4Report(input));
  }
  if (o.json) {
    *io.out << DumpJson(j) << "\n";
  } else {
    *io.out << fmt::format(
        "scene        {}\ncompared     {} trajectories from {} patient poses ({} infeasible plans "
        "left out)\nweights      without k = ({}, {}, {}), with k = ({}, {}, {})\n",
        scene.name, result.trajectories.size(), result.samples, result.infeasible_plans,
        result.without.k1, result.without.k2, result.without.k3, result.with.k1, result.with.k2,
        result.with.k3);
    *io.out << fmt::format("{:<14}{:>11}{:>9}{:>10}{:>11}{:>9}{:>10}\n", "robot", "1-1/c w/o",
                           "with", "change", "c w/o", "with", "change");
    for (std::size_t r = 0; r < result.robots.size(); ++r) {
      *io.out << fmt::format("{:<14}{:>11.4f}{:>9.4f}{:>9.1f}%{:>11.3f}{:>9.3f}{:>9.1f}%\n",
                             result.robots[r], result.scaled_without[r], result.scaled_with[r],
                             result.deterioration[r], result.raw_without[r], result.raw_with[r],
                             result.raw_deterioration[r]);
    }
    *io.out << fmt::format(
        "mean deterioration {:.1f} % (scaled 1 - 1/c), {:.1f} % (raw c), {:.1f} % (min-max "
        "scaled); the paper: about 35 %\n",
        result.mean_deterioration, result.mean_raw_deterioration, result.mean_minmax_deterioration);
    *io.out << "plans (each verified: every trajectory simulated, full-link clearance)\n";
    for (const planner::Fig4Plan& p : result.plans) {
      *io.out << fmt::format("  pose {:<3} {:<15} Q {:>10.6f}  {}\n", p.sample,
                             p.separation ? "with k3" : "without k3", p.Q, CheckLine(p.check));
    }
    *io.out << fmt::format("Fig. 3 reading {:>12}{:>10}  {:<44}  {}\n", "mean J5", "min J5",
                           "min clearance (pair)", "colliding trajectories (between robots)");
    for (const auto* f : {&result.fig3_without, &result.fig3_with}) {
      *io.out << fmt::format("  {:<12} {:>12}{:>10}  {:<44}  {} of {} ({})\n",
                             f == &result.fig3_without ? "without k3" : "with k3",
                             Mm(f->mean_j5_distance), Mm(f->min_j5_distance),
                             fmt::format("{} ({} - {})", Mm(f->min_clearance.distance),
                                         f->min_clearance.body_a, f->min_clearance.body_b),
                             f->collisions, f->trajectories, f->robot_collisions);
    }
    const auto collides = [](const planner::Fig3Reading& f) {
      return f.collisions == 0 ? std::string("no collision")
                               : fmt::format("{} colliding trajectories, {} between the robots",
                                             f.collisions, f.robot_collisions);
    };
    *io.out << fmt::format(
        "without separation {}; with it {} (the paper's Fig. 3: without separation the robots "
        "collide, with it they do not)\n",
        collides(result.fig3_without), collides(result.fig3_with));
    if (!o.output.empty()) *io.out << fmt::format("written to {}\n", o.output);
    if (!o.report.empty()) *io.out << fmt::format("report written to {}\n", o.report);
  }
  if (static_cast<int>(result.trajectories.size()) < o.min_trajectories) {
    *io.err << fmt::format("only {} trajectories with both plans feasible (wanted {})\n",
                           result.trajectories.size(), o.min_trajectories);
    return kExitNegative;
  }
  return kExitOk;
}

// ---- study fig2 ------------------------------------------------------------------------------

struct Fig2CliOptions {
  std::string scene;
  int jobs = DefaultJobs();
  std::string output;
  std::string report;
  bool json = false;
  PlanCliOptions plan;
  std::optional<unsigned> plan_seed;
};

int RunFig2Command(const Fig2CliOptions& o, const Io& io) {
  CheckJobs(o.jobs);
  if (!o.output.empty() && KindOf(o.output, "-o") != FileKind::kJson) {
    throw std::runtime_error(
        fmt::format("-o: '{}': the Fig. 2 study writes JSON (.json)", o.output));
  }
  PlanCliOptions plan = o.plan;
  plan.seed = o.plan_seed;
  Scene scene = LoadForRun(o.scene, plan, "study fig2", true);
  if (!o.output.empty()) RefuseOverwritingInput(o.output, SceneInputs(scene));
  if (!o.report.empty()) RefuseOverwritingInput(o.report, SceneInputs(scene));
  std::atomic<bool> cancel{false};
  planner::Fig2Result result;
  {
    const ScopedSweepSigint sigint(&cancel);
    result = planner::RunFig2Study(scene, o.jobs, &cancel);
  }
  const json j = planner::Fig2ToJson(scene, result);
  if (!o.output.empty()) WriteFileAtomically(o.output, DumpJson(j) + "\n");
  if (!o.report.empty()) {
    report::Fig2ReportInput input;
    input.scene = &scene;
    input.result = &result;
    input.version = ROBOPLACE_VERSION;
    input.generated_by =
        fmt::format("roboplace study fig2 {}", fs::path(o.scene).filename().string());
    WriteFileAtomically(o.report, report::RenderFig2Report(input));
  }
  if (o.json) {
    *io.out << DumpJson(j) << "\n";
  } else {
    *io.out << fmt::format("scene {}: mean distance from each base origin to its tool points\n",
                           scene.name);
    for (const planner::Fig2Case& c : result.cases) {
      std::string line = fmt::format("{:<46}", c.label);
      if (c.plan.status != planner::PlanStatus::kFeasible) line += " infeasible:";
      for (std::size_t r = 0; r < result.robots.size(); ++r) {
        line += fmt::format("  {} {:.0f} mm (c {:.2f}, phi {:.3f})", result.robots[r],
                            1000.0 * c.mean_distance[r],
                            r < c.plan.cost.c.size() ? c.plan.cost.c[r] : NAN,
                            r < c.plan.cost.phi.size() ? c.plan.cost.phi[r] : NAN);
      }
      *io.out << line << "\n" << fmt::format("{:<46}  {}\n", "", CheckLine(c.check));
    }
    if (!o.output.empty()) *io.out << fmt::format("written to {}\n", o.output);
    if (!o.report.empty()) *io.out << fmt::format("report written to {}\n", o.report);
  }
  for (const planner::Fig2Case& c : result.cases) {
    if (c.plan.status != planner::PlanStatus::kFeasible) return kExitNegative;
  }
  return kExitOk;
}

}  // namespace

void SetupSweepCommands(CLI::App& app, CommandRunner* runner) {
  {
    auto o = std::make_shared<SweepCliOptions>();
    CLI::App* cmd = app.add_subcommand(
        "sweep", "Plan and verify every weight triple (k1, k2, k3) on the simplex grid");
    cmd->add_option("scene", o->scene, "Scene YAML file")->required();
    cmd->add_option("--k-step", o->k_step,
                    "Grid step of the weights not given as ranges (default 0.1: 66 points)");
    cmd->add_option("--k1", o->k1, "Range A:B:STEP of k1 (default 0:1:K_STEP)");
    cmd->add_option("--k2", o->k2, "Range A:B:STEP of k2 (default 0:1:K_STEP)");
    cmd->add_option("--k3", o->k3, "Range A:B:STEP of k3 (default 0:1:K_STEP)");
    cmd->add_option("--jobs", o->jobs, "Points planned at once (default: the number of cores)");
    cmd->add_option("--shard", o->shard,
                    "Run shard I of N (1-based): the points with id % N = I-1");
    cmd->add_option("-o,--output", o->output,
                    "Rows to FILE.csv or FILE.json; rows already there are kept (resume)");
    cmd->add_option("--report", o->report, "Write the HTML sweep report to FILE.html");
    cmd->add_option("--metric", o->metric,
                    "Colour of the report's simplex: Q, c, phi, e, min_j5_distance, "
                    "min_clearance, execution_rate (default c)");
    cmd->add_flag("--json", o->json, "Print the rows as JSON");
    cmd->add_flag("--fresh", o->fresh, "Ignore rows already in the output file (start over)");
    AddPlanOptions(cmd, &o->plan);
    cmd->callback([runner, o] { *runner = [o](const Io& io) { return RunSweepCommand(*o, io); }; });
  }
  {
    auto o = std::make_shared<MergeCliOptions>();
    CLI::App* cmd = app.add_subcommand(
        "merge", "Join shard outputs of a sweep or Monte Carlo study (sorted by id)");
    cmd->add_option("files", o->inputs, "Shard files (all .csv or all .json)")->required();
    cmd->add_option("-o,--output", o->output, "Merged file (default: standard output)");
    cmd->add_option("--expect", o->expect,
                    "Number of ids expected (default: the grid or sample count of JSON files, "
                    "else 0 .. the largest id)");
    cmd->add_option("--report", o->report, "Write the HTML report of the merged rows");
    cmd->add_option("--metric", o->metric, "Colour of a sweep report's simplex (default c)");
    cmd->add_option("--compare", o->compare,
                    "Compare the merged rows with FILE (timing columns excluded); exit 1 if they "
                    "differ");
    cmd->callback([runner, o] { *runner = [o](const Io& io) { return RunMergeCommand(*o, io); }; });
  }
  CLI::App* study = app.add_subcommand("study", "The paper's experiments: montecarlo, fig4, fig2");
  study->require_subcommand(1);
  {
    auto o = std::make_shared<MonteCarloCliOptions>();
    CLI::App* cmd = study->add_subcommand(
        "montecarlo", "Plan and verify random patient heights and orientations (paper 3.2)");
    cmd->add_option("scene", o->scene, "Scene YAML file")->required();
    AddStudyPlanOptions(cmd, &o->plan, &o->plan_seed);
    cmd->add_option("--samples", o->samples, "Number of random patient poses (default 200)");
    AddPoseOptions(cmd, &o->poses);
    cmd->add_option("--jobs", o->jobs, "Poses planned at once (default: the number of cores)");
    cmd->add_option("--shard", o->shard, "Run shard I of N: the poses with id % N = I-1");
    cmd->add_option("-o,--output", o->output,
                    "Rows to FILE.csv or FILE.json; rows already there are kept (resume)");
    cmd->add_option("--report", o->report, "Write the HTML study report to FILE.html");
    cmd->add_flag("--json", o->json, "Print the rows and the summary as JSON");
    cmd->add_flag("--fresh", o->fresh, "Ignore rows already in the output file (start over)");
    cmd->callback(
        [runner, o] { *runner = [o](const Io& io) { return RunMonteCarloCommand(*o, io); }; });
  }
  {
    auto o = std::make_shared<Fig4CliOptions>();
    CLI::App* cmd = study->add_subcommand(
        "fig4", "Condition number with and without the separation criterion (paper Fig. 4)");
    cmd->add_option("scene", o->scene, "Scene YAML file")->required();
    AddStudyPlanOptions(cmd, &o->plan, &o->plan_seed);
    cmd->add_option("--samples", o->samples,
                    "Patient poses (default: enough for --min-trajectories; pose 0 is the "
                    "scene's own)");
    cmd->add_option("--min-trajectories", o->min_trajectories,
                    "Trajectories to compare at least (default 30)");
    AddPoseOptions(cmd, &o->poses);
    cmd->add_option("--jobs", o->jobs, "Plans run at once (default: the number of cores)");
    cmd->add_option("-o,--output", o->output, "Write the result to FILE.json or FILE.csv");
    cmd->add_option("--report", o->report, "Write the HTML Fig. 4 report to FILE.html");
    cmd->add_flag("--json", o->json, "Print the result as JSON");
    cmd->callback([runner, o] { *runner = [o](const Io& io) { return RunFig4Command(*o, io); }; });
  }
  {
    auto o = std::make_shared<Fig2CliOptions>();
    CLI::App* cmd = study->add_subcommand(
        "fig2", "Placements of the individual criteria and their base distances (paper Fig. 2)");
    cmd->add_option("scene", o->scene, "Scene YAML file")->required();
    cmd->add_option("--jobs", o->jobs, "Plans run at once (default: the number of cores)");
    cmd->add_option("-o,--output", o->output, "Write the result to FILE.json");
    cmd->add_option("--report", o->report, "Write the HTML Fig. 2 report to FILE.html");
    cmd->add_flag("--json", o->json, "Print the result as JSON");
    AddStudyPlanOptions(cmd, &o->plan, &o->plan_seed);
    cmd->callback([runner, o] { *runner = [o](const Io& io) { return RunFig2Command(*o, io); }; });
  }
}

}  // namespace roboplace::app
