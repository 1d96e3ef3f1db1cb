// `roboplace plan|evaluate|check|report`: the planning job from a scene file, and the steps the
// REPL shares with it (plan_commands.h).
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <mutex>

#include "commands/plan_commands.h"
#include "commands/plan_options.h"
#include "file_output.h"
#include "json_util.h"
#include "roboplace/planner/dexterity_map.h"
#include "roboplace/planner/optimizer.h"
#include "roboplace/planner/verify.h"
#include "roboplace/planner/workspace_hull.h"
#include "roboplace/report/report.h"
#include "terminal_progress.h"

namespace roboplace::app {
namespace fs = std::filesystem;
using nlohmann::json;
using planner::PlanResult;
using planner::Scene;

namespace {

std::string Millimetres(double metres) {
  if (!std::isfinite(metres)) return "n/a";
  return fmt::format("{:.1f} mm", metres * 1000.0);
}

// Progress on a terminal: one line redrawn in place.
class TerminalProgress {
 public:
  explicit TerminalProgress(const Io& io) : line_(io) {}
  void operator()(const planner::PlanProgress& p) {
    if (!line_.enabled()) return;
    const std::string best = std::isfinite(p.best_Q) ? fmt::format("{:.5f}", p.best_Q) : "-";
    const std::string round = p.round > 0 ? fmt::format("replan {}  ", p.round) : "";
    line_.Draw(fmt::format("{}{:<8} start {}/{}  evaluations {}  best Q {}{}", round, p.stage,
                           p.starts_done, p.starts, p.evaluations, best,
                           p.feasible || !std::isfinite(p.best_Q) ? "" : " (infeasible)"));
  }

 private:
  ProgressLine line_;
};

// Q over a grid of base positions of each robot, the other robots held at their planned bases
// (planner::ComputeDexterityMap, the same Q as the plan's, clearance term included).
std::vector<report::Heatmap> DexterityHeatmaps(const Scene& scene, const PlanResult& plan) {
  std::vector<report::Heatmap> maps;
  if (plan.placement.base_xy.size() != scene.robots.size()) return maps;
  constexpr int kCells = 31;
  for (int r = 0; r < static_cast<int>(scene.robots.size()); ++r) {
    planner::DexterityMapOptions options;
    options.robot = r;
    options.nx = options.ny = kCells;
    const planner::DexterityMap dexterity =
        planner::ComputeDexterityMap(scene, plan.placement, options);
    report::Heatmap map;
    map.title =
        fmt::format("Q over the base position of {}, the others held", scene.robots[r].name);
    map.robot = r;
    map.nx = dexterity.nx;
    map.ny = dexterity.ny;
    map.x0 = dexterity.x_min;
    map.y0 = dexterity.y_min;
    map.dx = (dexterity.x_max - dexterity.x_min) / (dexterity.nx - 1);
    map.dy = (dexterity.y_max - dexterity.y_min) / (dexterity.ny - 1);
    map.chosen = plan.placement.base_xy[r];
    map.values.reserve(dexterity.values.size());
    for (size_t k = 0; k < dexterity.values.size(); ++k) {
      map.values.push_back(dexterity.feasible[k] ? dexterity.values[k] : NAN);
    }
    maps.push_back(std::move(map));
  }
  return maps;
}

}  // namespace

PlanResult PlanAndVerify(const Scene& scene, const Io& io, std::atomic<bool>* cancel) {
  planner::PlannerSettings settings;
  settings.cancel = cancel;
  auto progress = std::make_shared<TerminalProgress>(io);
  return planner::PlanAndVerify(scene, settings,
                                [progress](const planner::PlanProgress& p) { (*progress)(p); });
}

void PrintPlanSummary(const Scene& scene, const PlanResult& plan, std::ostream& out) {
  out << fmt::format("scene      {}\n", scene.name);
  out << fmt::format("status     {}{}\n", ToString(plan.status),
                     plan.reason.empty() ? "" : " (" + plan.reason + ")");
  if (plan.placement.base_xy.size() == scene.robots.size()) {
    out << fmt::format("{:<14}{:<8}{:>9}{:>9}{:>8}{:>10}{:>9}{:>9}\n", "robot", "role", "x m",
                       "y m", "z m", "roll deg", "c", "phi");
    for (size_t r = 0; r < scene.robots.size(); ++r) {
      const auto& robot = scene.robots[r];
      // One roll per robot fits the column; per-trajectory rolls are listed below the table.
      const auto& rolls = plan.placement.roll[r];
      const std::string roll =
          rolls.size() == 1 ? fmt::format("{:.1f}", RadToDeg(rolls[0])) : std::string("per traj");
      // The criteria mean nothing where some pose is unreachable: shown as "-".
      const bool known = plan.cost.feasible;
      const double c = known && r < plan.cost.c.size() ? plan.cost.c[r] : NAN;
      const double phi = known && r < plan.cost.phi.size() ? plan.cost.phi[r] : NAN;
      out << fmt::format("{:<14}{:<8}{:>9.3f}{:>9.3f}{:>8.3f}{:>10}{:>9}{:>9}\n", robot.name,
                         ToString(robot.role), plan.placement.base_xy[r].x(),
                         plan.placement.base_xy[r].y(), robot.base_z, roll,
                         std::isfinite(c) ? fmt::format("{:.3f}", c) : "-",
                         std::isfinite(phi) ? fmt::format("{:.3f}", phi) : "-");
    }
    for (size_t r = 0; r < scene.robots.size(); ++r) {
      const auto& rolls = plan.placement.roll[r];
      if (rolls.size() <= 1) continue;
      std::string line = fmt::format("roll deg   {:<11}", scene.robots[r].name);
      for (size_t i = 0; i < rolls.size(); ++i) {
        const std::string name =
            i < scene.trajectories.size() ? scene.trajectories[i].name : fmt::format("#{}", i + 1);
        line += fmt::format(" {} {:.1f}", name, RadToDeg(rolls[i]));
      }
      out << line << "\n";
    }
  }
  const planner::Weights& k = scene.weights;
  out << fmt::format(
      "Q          {:.6f} = {} x {:.4f} (c) + {} x {:.4f} (phi) + {} x {:.4f} (e, 1/m){}\n",
      plan.cost.Q, k.k1,
      [&] {
        double s = 0;
        for (double c : plan.cost.c) s += c;
        return s;
      }(),
      k.k2,
      [&] {
        double s = 0;
        for (double p : plan.cost.phi) s += p;
        return s;
      }(),
      k.k3, plan.cost.e,
      k.k_clearance > 0
          ? fmt::format(" + {} x {:.4f} (clearance)", k.k_clearance, plan.cost.clearance)
          : "");
  for (const planner::PairLimit& limit : plan.cost.clearance_limits) {
    out << fmt::format(
        "clearance  {} - {} counted below {} only (the arm's build keeps them within the "
        "margin)\n",
        limit.body_a, limit.body_b, Millimetres(limit.distance));
  }
  if (plan.verification) {
    const planner::VerificationResult& v = *plan.verification;
    int passed = 0;
    for (const auto& t : v.trajectories) passed += t.ok ? 1 : 0;
    out << fmt::format("execution  {}/{} trajectories ({:.0f} %), min clearance {} ({} - {})\n",
                       passed, v.trajectories.size(), 100.0 * v.execution_rate,
                       Millimetres(v.min_clearance.distance), v.min_clearance.body_a,
                       v.min_clearance.body_b);
    if (v.robustness) {
      out << fmt::format(
          "robustness {:.0f} % of {} patient poses within +-{:.1f} mm, +-{:.1f} deg stay "
          "executable\n",
          100.0 * v.robustness->executable_fraction, v.robustness->samples,
          v.robustness->translation * 1000.0, RadToDeg(v.robustness->rotation));
    }
  } else {
    out << "execution  not verified\n";
  }
  double min_j5 = INFINITY;
  for (const auto& t : plan.trajectories) {
    if (t.reachable) min_j5 = std::min(min_j5, t.j5_distance);
  }
  if (scene.robots.size() > 1 && std::isfinite(min_j5)) {
    out << fmt::format("J5         min distance {:.3f} m\n", min_j5);
  }
  for (const auto& t : plan.trajectories) {
    if (!t.failure.empty()) out << fmt::format("  {}: {}\n", t.name, t.failure);
  }
  // Plans again after a failed check: how many searches, and the seed of the one shown.
  const std::string rounds =
      plan.solver.rounds > 1
          ? fmt::format(", {} searches (this one seed {})", plan.solver.rounds, plan.solver.seed)
          : "";
  out << fmt::format("solver     {}, {} starts{}, {} evaluations, {:.3f} s\n", plan.solver.name,
                     plan.solver.starts, rounds, plan.solver.evaluations, plan.solver.seconds);
}

planner::Placement ParsePlacement(const Scene& scene, const std::vector<double>& values,
                                  const std::string& what) {
  const int n = static_cast<int>(scene.robots.size());
  const int trajectories = static_cast<int>(scene.trajectories.size());
  const bool per_trajectory = scene.options.roll == planner::RollMode::kPerTrajectory;
  const int rolls = per_trajectory ? n * trajectories : n;
  // With one roll per trajectory, one roll per robot is accepted too: it holds on every trajectory.
  const bool broadcast = per_trajectory && static_cast<int>(values.size()) == 3 * n;
  if (static_cast<int>(values.size()) != 2 * n + rolls && !broadcast) {
    throw std::runtime_error(
        per_trajectory
            ? fmt::format("{}: expected {} values (x, y per robot in m, then {} roll(s) in deg, "
                          "robot by robot and trajectory by trajectory; or {} values with one "
                          "roll per robot), got {}",
                          what, 2 * n + rolls, rolls, 3 * n, values.size())
            : fmt::format("{}: expected {} values (x, y per robot in m, then {} roll(s) in deg), "
                          "got {}",
                          what, 2 * n + rolls, rolls, values.size()));
  }
  for (size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) {
      throw std::runtime_error(fmt::format("{}: value {} is not finite", what, i + 1));
    }
  }
  planner::Placement placement;
  for (int r = 0; r < n; ++r) placement.base_xy.emplace_back(values[2 * r], values[2 * r + 1]);
  placement.roll.resize(n);
  for (int r = 0; r < n; ++r) {
    if (broadcast) {
      placement.roll[r].assign(trajectories, DegToRad(values[2 * n + r]));
    } else if (per_trajectory) {
      for (int i = 0; i < trajectories; ++i) {
        placement.roll[r].push_back(DegToRad(values[2 * n + r * trajectories + i]));
      }
    } else {
      placement.roll[r].push_back(DegToRad(values[2 * n + r]));
    }
  }
  return placement;
}

PlanResult EvaluatePlacement(const Scene& scene, const planner::Placement& placement, bool verify) {
  PlanResult evaluation = planner::EvaluateScenePlacement(scene, placement);
  if (verify) planner::VerifyIntoPlan(scene, &evaluation);
  return evaluation;
}

void PrintEvaluation(const Scene& scene, const PlanResult& evaluation, std::ostream& out) {
  PrintPlanSummary(scene, evaluation, out);
  out << fmt::format("\n{:<10}{:<14}{:<8}{:<20}{:>8}{:>8}  {}\n", "traj", "robot", "point",
                     "branch", "c", "phi", "q (deg)");
  for (const auto& t : evaluation.trajectories) {
    for (const auto& pose : t.poses) {
      std::string q = "-";
      if (pose.reachable) {
        q = fmt::format("{:.1f} {:.1f} {:.1f} {:.1f} {:.1f} {:.1f}", RadToDeg(pose.q[0]),
                        RadToDeg(pose.q[1]), RadToDeg(pose.q[2]), RadToDeg(pose.q[3]),
                        RadToDeg(pose.q[4]), RadToDeg(pose.q[5]));
      }
      const std::string point = pose.s == 0.0   ? "entry"
                                : pose.s == 1.0 ? "target"
                                                : fmt::format("s={:.2f}", pose.s);
      out << fmt::format("{:<10}{:<14}{:<8}{:<20}{:>8}{:>8}  {}\n", t.name,
                         scene.robots[pose.robot].name, point,
                         pose.reachable ? ToString(pose.branch) : "unreachable",
                         pose.reachable ? fmt::format("{:.3f}", pose.condition_number) : "-",
                         pose.reachable ? fmt::format("{:.3f}", pose.phi) : "-", q);
    }
    if (scene.robots.size() > 1 && t.reachable) {
      out << fmt::format("{:<10}J5 distance {:.3f} m\n", "", t.j5_distance);
    }
  }
  if (evaluation.verification) {
    out << "\n";
    PrintVerification(scene, *evaluation.verification, out);
  }
}

void PrintVerification(const Scene& scene, const planner::VerificationResult& v,
                       std::ostream& out) {
  // A trajectory that fails before its first sample has no clearance, condition or margin yet.
  const auto fixed = [](double value, int decimals) {
    return std::isfinite(value) ? fmt::format("{:.{}f}", value, decimals) : std::string("-");
  };
  out << fmt::format("{:<10}{:<7}{:>12}  {:<44}{:>8}{:>9}{:>12}\n", "traj", "result", "clearance",
                     "closest pair", "J5 m", "worst c", "margin deg");
  for (const auto& t : v.trajectories) {
    out << fmt::format("{:<10}{:<7}{:>12}  {:<44}{:>8}{:>9}{:>12}\n", t.name,
                       t.ok ? "pass" : "FAIL", Millimetres(t.min_clearance.distance),
                       t.min_clearance.body_a + " - " + t.min_clearance.body_b,
                       fixed(t.j5_distance, 3), fixed(t.worst_condition_number, 2),
                       fixed(RadToDeg(t.min_joint_margin), 1));
    if (!t.ok) {
      out << fmt::format("{:<10}{} at s = {:.3f}: {}\n", "", t.failure, t.failure_s, t.detail);
    }
    if (!t.fallback.empty()) {
      out << fmt::format("{:<10}executed with {} (the plan's choice fails: {})\n", "", t.fallback,
                         t.planned_failure);
    }
  }
  int passed = 0;
  for (const auto& t : v.trajectories) passed += t.ok ? 1 : 0;
  out << fmt::format("execution rate {:.0f} % ({}/{}), min clearance {} ({} - {})\n",
                     100.0 * v.execution_rate, passed, v.trajectories.size(),
                     Millimetres(v.min_clearance.distance), v.min_clearance.body_a,
                     v.min_clearance.body_b);
  if (v.robustness) {
    out << fmt::format(
        "robustness: {:.0f} % of {} perturbed patient poses (+-{:.1f} mm, +-{:.1f} deg) pass, "
        "worst "
        "clearance {}{}\n",
        100.0 * v.robustness->executable_fraction, v.robustness->samples,
        v.robustness->translation * 1000.0, RadToDeg(v.robustness->rotation),
        Millimetres(v.robustness->worst_min_clearance),
        v.robustness->worst_failure.empty() ? "" : ", worst: " + v.robustness->worst_failure);
  }
  (void)scene;
}

std::string RenderPlanHtml(const Scene& scene, const PlanResult& plan,
                           const std::string& command_line,
                           const std::vector<planner::InputChange>& changed_inputs) {
  report::ReportInput input;
  input.scene = &scene;
  input.plan = &plan;
  input.version = ROBOPLACE_VERSION;
  input.generated_by = command_line;
  input.changed_inputs = changed_inputs;
  for (const planner::FloorRegion& region : planner::ComputeFloorRegions(scene)) {
    if (static_cast<int>(input.workspace_regions.size()) <= region.robot) {
      input.workspace_regions.resize(region.robot + 1);
    }
    if (!region.empty()) input.workspace_regions[region.robot].push_back(region.polygon);
  }
  input.dexterity = DexterityHeatmaps(scene, plan);
  return report::RenderPlanReport(input);
}

namespace {

struct PlanCommandOptions {
  std::string scene;
  PlanCliOptions plan;
  std::string output;
  std::string report;
  bool json = false;
};

std::vector<std::string> SceneInputs(const Scene& scene) {
  // The checksum keys are relative to the scene file (for traceability), so the files are taken
  // from their resolved paths: the scene, each robot's URDF and tool, each environment mesh.
  std::vector<std::string> inputs;
  const fs::path scene_dir = fs::absolute(scene.source).parent_path();
  for (const auto& [path, sha] : scene.input_checksums) {
    inputs.push_back(fs::path(path).is_absolute() ? path : (scene_dir / path).string());
  }
  for (const planner::SceneRobot& robot : scene.robots) {
    inputs.push_back(robot.urdf_path);
    if (!robot.tool_path.empty()) inputs.push_back(robot.tool_path);
  }
  for (const planner::EnvironmentObject& object : scene.environment) {
    if (!object.mesh_file.empty()) inputs.push_back(object.mesh_file);
  }
  inputs.push_back(scene.source);
  return inputs;
}

std::string PlanJsonText(const Scene& scene, const PlanResult& plan) {
  return DumpJson(planner::PlanToJson(scene, plan)) + "\n";
}

int RunPlan(const PlanCommandOptions& o, const Io& io) {
  const std::string command_line =
      fmt::format("roboplace plan {}{}", fs::path(o.scene).filename().string(),
                  o.report.empty() ? "" : " --report " + fs::path(o.report).filename().string());
  Scene scene = planner::LoadScene(o.scene);
  ApplyPlanOptions(o.plan, &scene);
  planner::ValidateScene(scene);
  if (!o.output.empty()) RefuseOverwritingInput(o.output, SceneInputs(scene));
  if (!o.report.empty()) RefuseOverwritingInput(o.report, SceneInputs(scene));
  const PlanResult plan = PlanAndVerify(scene, io, nullptr);
  const std::string plan_json = PlanJsonText(scene, plan);
  if (!o.output.empty()) WriteFileAtomically(o.output, plan_json);
  if (!o.report.empty()) WriteFileAtomically(o.report, RenderPlanHtml(scene, plan, command_line));
  if (o.json) {
    *io.out << plan_json;
  } else {
    PrintPlanSummary(scene, plan, *io.out);
    if (plan.verification) {
      *io.out << "\n";
      PrintVerification(scene, *plan.verification, *io.out);
    }
    if (!o.output.empty()) *io.out << fmt::format("plan written to {}\n", o.output);
    if (!o.report.empty()) *io.out << fmt::format("report written to {}\n", o.report);
  }
  return plan.status == planner::PlanStatus::kFeasible ? kExitOk : kExitNegative;
}

struct EvaluateOptions {
  std::string scene;
  std::vector<double> placement;
  bool json = false;
  bool no_verify = false;
};

int RunEvaluate(const EvaluateOptions& o, const Io& io) {
  const Scene scene = planner::LoadScene(o.scene);
  const planner::Placement placement = ParsePlacement(scene, o.placement, "--placement");
  const PlanResult evaluation = EvaluatePlacement(scene, placement, !o.no_verify);
  if (o.json) {
    *io.out << PlanJsonText(scene, evaluation);
  } else {
    PrintEvaluation(scene, evaluation, *io.out);
  }
  return evaluation.status == planner::PlanStatus::kFeasible ? kExitOk : kExitNegative;
}

}  // namespace

PlanFile ReadPlanFile(const Scene& scene, const std::string& path) {
  const std::string text = ReadTextFile(path);
  json value;
  try {
    value = json::parse(text);
  } catch (const json::parse_error& e) {
    throw std::runtime_error(path + ": not valid JSON: " + e.what());
  }
  PlanFile file;
  file.plan = planner::PlanFromJson(scene, value, path);
  file.changed_inputs = planner::ChangedInputs(scene, value);
  return file;
}

std::string PlanScenePath(const std::string& plan, const std::string& scene) {
  if (!scene.empty()) return scene;
  // The plan names its scene file; look beside the plan, then in the current folder.
  const json value = json::parse(ReadTextFile(plan), nullptr, false);
  std::string file;
  if (value.is_object() && value.contains("scene") && value["scene"].is_object() &&
      value["scene"].contains("file") && value["scene"]["file"].is_string()) {
    file = value["scene"]["file"].get<std::string>();
  }
  for (const fs::path& candidate : {fs::path(plan).parent_path() / file, fs::path(file)}) {
    if (!file.empty() && fs::is_regular_file(candidate)) return candidate.string();
  }
  throw std::runtime_error(plan + ": scene.file: cannot find the scene '" + file +
                           "' beside the plan or here; give it with --scene SCENE");
}

namespace {

struct CheckOptions {
  std::string scene;
  std::string plan;
  bool json = false;
  bool same_inputs = false;
};

int RunCheck(const CheckOptions& o, const Io& io) {
  const Scene scene = planner::LoadScene(o.scene);
  const PlanFile file = ReadPlanFile(scene, o.plan);
  const planner::VerificationResult v = planner::VerifyPlan(scene, file.plan);
  const bool inputs_changed = !file.changed_inputs.empty();
  if (o.json) {
    json out = planner::VerificationToJson(v);
    json changes = json::array();
    for (const planner::InputChange& change : file.changed_inputs) {
      changes.push_back({{"path", change.path},
                         {"planned", change.planned.empty() ? json() : json(change.planned)},
                         {"now", change.now.empty() ? json() : json(change.now)}});
    }
    out["inputs"] = {{"unchanged", !inputs_changed}, {"changes", changes}};
    *io.out << DumpJson(out) << "\n";
  } else {
    if (inputs_changed) {
      *io.out << fmt::format(
          "inputs: {} file(s) differ from those the plan was made from; the plan is checked "
          "against the scene as it is now:\n{}\n",
          file.changed_inputs.size(), planner::DescribeInputChanges(file.changed_inputs, "  "));
    }
    PrintVerification(scene, v, *io.out);
  }
  if (o.same_inputs && inputs_changed) return kExitNegative;
  return v.all_pass() ? kExitOk : kExitNegative;
}

struct ReportOptions {
  std::string plan;
  std::string scene;
  std::string output;
  bool allow_changed_inputs = false;
};

int RunReport(const ReportOptions& o, const Io& io) {
  const std::string scene_path = PlanScenePath(o.plan, o.scene);
  const Scene scene = planner::LoadScene(scene_path);
  RefuseOverwritingInput(o.output, {o.plan, scene_path});
  const PlanFile file = ReadPlanFile(scene, o.plan);
  if (!file.changed_inputs.empty() && !o.allow_changed_inputs) {
    // The report would draw the scene as it is now beside numbers from other inputs.
    throw std::runtime_error(fmt::format(
        "{}: scene.checksums: {} input file(s) of '{}' differ from those the plan was made "
        "from:\n{}plan again, or give --allow-changed-inputs to draw it anyway (with a warning)",
        o.plan, file.changed_inputs.size(), scene_path,
        planner::DescribeInputChanges(file.changed_inputs, "  ")));
  }
  const std::string command_line =
      fmt::format("roboplace report {}", fs::path(o.plan).filename().string());
  WriteFileAtomically(o.output,
                      RenderPlanHtml(scene, file.plan, command_line, file.changed_inputs));
  *io.out << fmt::format("report written to {}\n", o.output);
  return kExitOk;
}

}  // namespace

void SetupPlanCommands(CLI::App& app, CommandRunner* runner) {
  {
    auto o = std::make_shared<PlanCommandOptions>();
    CLI::App* cmd = app.add_subcommand("plan", "Plan a scene: bases and tool rolls, verified");
    cmd->add_option("scene", o->scene, "Scene YAML file")->required();
    AddPlanOptions(cmd, &o->plan);
    cmd->add_option("-o,--output", o->output, "Write the plan JSON to this file");
    cmd->add_option("--report", o->report, "Write the HTML report to this file");
    cmd->add_flag("--json", o->json, "Print the plan JSON instead of the summary");
    cmd->callback([runner, o] { *runner = [o](const Io& io) { return RunPlan(*o, io); }; });
  }
  {
    auto o = std::make_shared<EvaluateOptions>();
    CLI::App* cmd = app.add_subcommand(
        "evaluate", "Q, its terms and every pose for given variables, verified as a plan is");
    cmd->add_option("scene", o->scene, "Scene YAML file")->required();
    cmd->add_option("--placement", o->placement,
                    "X1,Y1,X2,Y2,...,A1,A2,... (m, then roll deg per robot)")
        ->required()
        ->delimiter(',')
        ->allow_extra_args(false);
    cmd->add_flag("--json", o->json, "Print JSON");
    cmd->add_flag("--no-verify", o->no_verify,
                  "Q and the poses only: skip the execution check (every trajectory simulated "
                  "with full-link clearance, and the robustness check)");
    cmd->callback([runner, o] { *runner = [o](const Io& io) { return RunEvaluate(*o, io); }; });
  }
  {
    auto o = std::make_shared<CheckOptions>();
    CLI::App* cmd =
        app.add_subcommand("check", "Verify a plan: every trajectory executed, clearance");
    cmd->add_option("scene", o->scene, "Scene YAML file")->required();
    cmd->add_option("plan", o->plan, "Plan JSON file")->required();
    cmd->add_flag("--json", o->json, "Print JSON");
    cmd->add_flag("--same-inputs", o->same_inputs,
                  "Exit 1 when the scene's files differ from those the plan was made from");
    cmd->callback([runner, o] { *runner = [o](const Io& io) { return RunCheck(*o, io); }; });
  }
  {
    auto o = std::make_shared<ReportOptions>();
    CLI::App* cmd = app.add_subcommand("report", "Write the HTML report of a plan JSON");
    cmd->add_option("plan", o->plan, "Plan JSON file")->required();
    cmd->add_option("--scene", o->scene, "Scene YAML (default: the plan's scene file beside it)");
    cmd->add_option("-o,--output", o->output, "HTML file to write")->required();
    cmd->add_flag("--allow-changed-inputs", o->allow_changed_inputs,
                  "Draw the report even when the scene's files differ from the plan's (warned)");
    cmd->callback([runner, o] { *runner = [o](const Io& io) { return RunReport(*o, io); }; });
  }
}

}  // namespace roboplace::app
