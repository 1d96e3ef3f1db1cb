// `roboplace study montecarlo|fig4|fig2`: the paper's experiments.
#include "commands/cmd_sweep.h"
#include "commands/sweep_cli.h"

namespace roboplace::app {
namespace {

using namespace sweep_cli;  // NOLINT(google-build-using-namespace): the commands' shared parts.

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
    const std::vector<planner::MonteCarloRow> sorted = SortedById(rows);
    return kind == FileKind::kJson
               ? DumpJson(planner::MonteCarloToJson(scene, options, sorted)) + "\n"
               : planner::MonteCarloToCsv(robots, sorted);
  };
  PeriodicWriter writer(o.output, render);
  std::atomic<bool> cancel{false};
  ProgressBar bar(io, "poses");
  const auto start = std::chrono::steady_clock::now();
  {
    const ScopedCancelOnSignals sigint(&cancel, kCancelSignals);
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
  std::ranges::sort(rows, {}, &planner::MonteCarloRow::id);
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
    const ScopedCancelOnSignals sigint(&cancel, kCancelSignals);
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
    const ScopedCancelOnSignals sigint(&cancel, kCancelSignals);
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

void SetupStudyCommands(CLI::App& app, CommandRunner* runner) {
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
