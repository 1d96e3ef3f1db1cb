// What the sweep, merge and study commands share (internal): file kinds, the progress bar, the
// signals that cancel a run, the periodic writer, pose and plan options.
#pragma once

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <initializer_list>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "commands/cmd_sweep.h"
#include "commands/plan_options.h"
#include "file_output.h"
#include "json_util.h"
#include "roboplace/planner/study.h"
#include "roboplace/planner/sweep.h"
#include "roboplace/report/sweep_report.h"
#include "signals.h"
#include "terminal_progress.h"

namespace roboplace::app::sweep_cli {

namespace fs = std::filesystem;
using nlohmann::json;
using planner::Scene;

inline int DefaultJobs() { return std::max(1u, std::thread::hardware_concurrency()); }

// The output kind from the file name; throws naming the option.
enum class FileKind { kCsv, kJson };
inline FileKind KindOf(const std::string& path, const std::string& option) {
  if (path.ends_with(".csv")) return FileKind::kCsv;
  if (path.ends_with(".json")) return FileKind::kJson;
  throw std::runtime_error(
      fmt::format("{}: '{}': expected a file name ending in .csv or .json", option, path));
}

inline std::vector<std::string> SceneInputs(const Scene& scene) {
  std::vector<std::string> inputs;
  for (const auto& [path, sha] : scene.input_checksums) inputs.push_back(path);
  inputs.push_back(scene.source);
  return inputs;
}

inline std::string Mm(double metres) {
  if (std::isnan(metres)) return "-";
  if (std::isinf(metres)) return "inf";
  return fmt::format("{:.1f} mm", metres * 1000.0);
}

// A progress bar with the ETA, redrawn in place on a terminal; silent otherwise.
class ProgressBar {
 public:
  ProgressBar(const Io& io, std::string what) : line_(io), what_(std::move(what)) {}
  void Update(int done, int total, double elapsed) {
    if (!line_.enabled() || total <= 0) return;
    constexpr int kWidth = 28;
    const int filled = static_cast<int>(static_cast<double>(done) / total * kWidth);
    const double eta = done > 0 ? elapsed / done * (total - done) : NAN;
    line_.Draw(fmt::format("{} [{}{}] {}/{} {:3.0f} %  elapsed {}  ETA {}", what_,
                           std::string(filled, '#'), std::string(kWidth - filled, '-'), done, total,
                           100.0 * done / total, ClockText(elapsed), ClockText(eta)));
  }
  void Clear() { line_.Clear(); }

 private:
  ProgressLine line_;
  std::string what_;
};

// Ctrl-C during a long run, or SIGTERM (Slurm's scancel, time limit or pre-emption, `kill`):
// stop handing out work, keep what is finished (the output is written), exit 1.
inline constexpr std::initializer_list<int> kCancelSignals = {SIGINT, SIGTERM};

// The rows in id order.
template <typename Row>
std::vector<Row> SortedById(std::vector<Row> rows) {
  std::ranges::sort(rows, {}, &Row::id);
  return rows;
}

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

inline std::string ReadJsonOrThrow(const std::string& path, json* out) {
  std::string text = ReadTextFile(path);
  try {
    *out = json::parse(text);
  } catch (const json::parse_error& e) {
    throw std::runtime_error(fmt::format("{}: not valid JSON: {}", path, e.what()));
  }
  return text;
}

// "A:B" of two numbers (negative allowed, e.g. --yaw-range=-30:30); throws naming the option.
inline std::pair<double, double> ParsePair(const std::string& text, const std::string& option) {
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

inline void AddPoseOptions(CLI::App* cmd, PoseCliOptions* o) {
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

inline planner::MonteCarloOptions ToMonteCarloOptions(const PoseCliOptions& o, int samples,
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
inline std::string CheckLine(const planner::StudyPlanCheck& c) {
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
inline void AddStudyPlanOptions(CLI::App* cmd, PlanCliOptions* plan,
                                std::optional<unsigned>* plan_seed) {
  AddPlanOptions(cmd, plan);
  cmd->remove_option(cmd->get_option("--seed"));
  cmd->add_option("--plan-seed", *plan_seed, "Seed of the planner (default: the scene's)");
}

inline Scene LoadForRun(const std::string& path, const PlanCliOptions& plan, const char* command,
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

inline void CheckJobs(int jobs) {
  if (jobs < 1) throw std::runtime_error(fmt::format("--jobs: must be >= 1, got {}", jobs));
}

}  // namespace roboplace::app::sweep_cli
