// `roboplace sweep` and `roboplace merge`: weight sweeps over the simplex and joining shard
// outputs.
#include "commands/cmd_sweep.h"

#include "commands/sweep_cli.h"

namespace roboplace::app {
namespace {

using namespace sweep_cli;  // NOLINT(google-build-using-namespace): the commands' shared parts.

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
  if (!o.report.empty() && !o.report.ends_with(".html")) {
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
    const std::vector<planner::SweepRow> sorted = SortedById(rows);
    return kind == FileKind::kJson ? DumpJson(planner::SweepToJson(meta, sorted)) + "\n"
                                   : planner::SweepToCsv(layout, sorted);
  };
  PeriodicWriter writer(o.output, render);
  std::atomic<bool> cancel{false};
  ProgressBar bar(io, "sweep");
  {
    const ScopedCancelOnSignals sigint(&cancel, kCancelSignals);
    planner::RunSweep(scene, pending, {o.jobs, &cancel},
                      [&](const planner::SweepRow& row, const planner::SweepProgress& p) {
                        rows.push_back(row);
                        writer.MaybeWrite();
                        bar.Update(p.done, p.total, p.elapsed_seconds);
                      });
  }
  bar.Clear();
  std::ranges::sort(rows, {}, &planner::SweepRow::id);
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
  SetupStudyCommands(app, runner);
}

}  // namespace roboplace::app
