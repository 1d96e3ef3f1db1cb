// `roboplace export`: the plan read against its scene (as `report` reads it), then the cell URDF,
// the joint paths and the floor sheet written (cmd_export.h).
#include "commands/cmd_export.h"

#include <fmt/format.h>

#include <filesystem>
#include <map>
#include <memory>

#include "commands/plan_commands.h"
#include "file_output.h"
#include "json_util.h"
#include "roboplace/planner/export.h"
#include "roboplace/report/floor_sheet.h"

namespace roboplace::app {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// A name as a file name: letters, digits, '.', '-' and '_' kept, anything else '_'.
std::string FileStem(const std::string& name) {
  std::string stem = name;
  for (char& c : stem) {
    const bool safe = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                      c == '.' || c == '-' || c == '_';
    if (!safe) c = '_';
  }
  return stem.empty() || stem[0] == '.' ? "_" + stem : stem;
}

struct OutputFile {
  std::string path;
  std::string text;
};

// The joint-path files: per trajectory TRAJ.json, and TRAJ_ROBOT.csv per robot.
std::vector<OutputFile> JointPathFiles(const planner::Scene& scene,
                                       const std::vector<planner::TrajectoryJointPath>& paths,
                                       const std::string& folder) {
  std::vector<OutputFile> files;
  std::map<std::string, std::string> named;  // file name -> what it holds
  auto add = [&](const std::string& name, const std::string& what, std::string text) {
    const auto [it, inserted] = named.emplace(name, what);
    if (!inserted) {
      throw std::runtime_error(
          fmt::format("--joints: {} and {} would both be written to '{}'; rename one in the scene",
                      it->second, what, name));
    }
    files.push_back({(fs::path(folder) / name).string(), std::move(text)});
  };
  for (const planner::TrajectoryJointPath& path : paths) {
    const std::string trajectory = FileStem(path.trajectory);
    add(trajectory + ".json", "trajectory '" + path.trajectory + "'",
        DumpJson(planner::JointPathToJson(path)) + "\n");
    for (int r = 0; r < static_cast<int>(path.robots.size()); ++r) {
      add(trajectory + "_" + FileStem(scene.robots[r].name) + ".csv",
          fmt::format("trajectory '{}', robot '{}'", path.trajectory, scene.robots[r].name),
          planner::JointPathCsv(path, r));
    }
  }
  return files;
}

std::vector<std::string> SceneFiles(const planner::Scene& scene) {
  std::vector<std::string> inputs;
  if (!scene.source.empty()) inputs.push_back(scene.source);
  for (const planner::SceneRobot& robot : scene.robots) {
    inputs.push_back(robot.urdf_path);
    if (!robot.tool_path.empty()) inputs.push_back(robot.tool_path);
  }
  for (const planner::EnvironmentObject& object : scene.environment) {
    if (!object.mesh_file.empty()) inputs.push_back(object.mesh_file);
  }
  return inputs;
}

struct ExportCommandOptions {
  std::string plan;
  std::string scene;
  ExportTargets targets;
  bool allow_changed_inputs = false;
};

void RequireAnOutput(const ExportTargets& targets) {
  if (targets.urdf.empty() && targets.joints.empty() && targets.floor.empty()) {
    throw std::runtime_error(
        "export: nothing to write: give --urdf FILE, --joints DIR or --floor FILE (any of them)");
  }
}

int RunExport(const ExportCommandOptions& o, const Io& io) {
  RequireAnOutput(o.targets);
  const std::string scene_path = PlanScenePath(o.plan, o.scene);
  const planner::Scene scene = planner::LoadScene(scene_path);
  const PlanFile file = ReadPlanFile(scene, o.plan);
  if (!file.changed_inputs.empty()) {
    // The cell would put the robots of the files as they are now at bases planned for others.
    if (!o.allow_changed_inputs) {
      throw std::runtime_error(fmt::format(
          "{}: scene.checksums: {} input file(s) of '{}' differ from those the plan was made "
          "from:\n{}plan again, or give --allow-changed-inputs to export it anyway (with a "
          "warning)",
          o.plan, file.changed_inputs.size(), scene_path,
          planner::DescribeInputChanges(file.changed_inputs, "  ")));
    }
    *io.err << fmt::format(
        "warning: {} input file(s) differ from those the plan was made from; exported against "
        "the scene as it is now:\n{}",
        file.changed_inputs.size(), planner::DescribeInputChanges(file.changed_inputs, "  "));
  }
  std::vector<std::string> inputs = SceneFiles(scene);
  inputs.push_back(o.plan);
  return ExportPlan(scene, file.plan, fs::path(o.plan).filename().string(), o.targets, inputs, io);
}

}  // namespace

void AddExportOptions(CLI::App* command, ExportTargets* targets) {
  command->add_option("--urdf", targets->urdf, "Write the cell URDF to this file")
      ->type_name("FILE");
  command
      ->add_option("--joints", targets->joints,
                   "Write the joint paths of the execution check to this folder (TRAJ.json and "
                   "TRAJ_ROBOT.csv, radians)")
      ->type_name("DIR");
  command->add_option("--floor", targets->floor, "Write the floor set-up sheet (A4 SVG)")
      ->type_name("FILE");
  command->add_flag("--json", targets->json, "Print what was written as JSON");
}

int ExportPlan(const planner::Scene& scene, const planner::PlanResult& plan,
               const std::string& plan_label, const ExportTargets& targets,
               const std::vector<std::string>& inputs, const Io& io) {
  if (targets.urdf.empty() && targets.joints.empty() && targets.floor.empty()) {
    throw std::runtime_error(
        "export: nothing to write: give --urdf FILE, --joints DIR or "
        "--floor FILE (any of them)");
  }
  for (const std::string* output : {&targets.urdf, &targets.floor}) {
    if (!output->empty()) RefuseOverwritingInput(*output, inputs);
  }
  // Every text first: a failure leaves no file behind.
  std::vector<OutputFile> files;
  json written = json::object();
  if (!targets.urdf.empty()) {
    files.push_back({targets.urdf, planner::CellUrdf(scene, plan)});
    written["urdf"] = targets.urdf;
  }
  std::vector<planner::TrajectoryJointPath> paths;
  if (!targets.joints.empty()) {
    if (fs::exists(targets.joints) && !fs::is_directory(targets.joints)) {
      throw std::runtime_error("--joints: " + targets.joints + ": is a file, expected a folder");
    }
    paths = planner::RecordJointPaths(scene, plan);
    std::vector<OutputFile> joint_files = JointPathFiles(scene, paths, targets.joints);
    for (const OutputFile& joint_file : joint_files)
      RefuseOverwritingInput(joint_file.path, inputs);
    json listed = json::array();
    for (OutputFile& joint_file : joint_files) {
      listed.push_back(joint_file.path);
      files.push_back(std::move(joint_file));
    }
    json trajectories = json::array();
    for (const planner::TrajectoryJointPath& path : paths) {
      trajectories.push_back({{"trajectory", path.trajectory},
                              {"ok", path.ok},
                              {"samples", path.robots.empty() ? 0 : path.robots[0].samples.size()},
                              {"fallback", path.fallback},
                              {"failure", path.failure}});
    }
    written["joints"] = {
        {"folder", targets.joints}, {"files", listed}, {"trajectories", trajectories}};
  }
  if (!targets.floor.empty()) {
    files.push_back({targets.floor, report::RenderFloorSheet(scene, plan, plan_label)});
    written["floor"] = targets.floor;
  }

  if (!targets.joints.empty()) {
    std::error_code error;
    fs::create_directories(targets.joints, error);
    if (error) {
      throw std::runtime_error(fmt::format("--joints: {}: cannot create the folder: {}",
                                           targets.joints, error.message()));
    }
  }
  for (const OutputFile& output : files) WriteFileAtomically(output.path, output.text);

  const bool feasible = plan.status == planner::PlanStatus::kFeasible;
  if (!feasible) {
    *io.err << fmt::format("warning: the plan is infeasible ({}); exported as it is\n",
                           plan.reason);
  }
  if (targets.json) {
    written["plan_feasible"] = feasible;
    *io.out << DumpJson(written) << "\n";
    return feasible ? kExitOk : kExitNegative;
  }
  if (!targets.urdf.empty()) {
    *io.out << fmt::format("cell URDF written to {} ({} robots, {} environment objects)\n",
                           targets.urdf, scene.robots.size(), scene.environment.size());
  }
  if (!targets.joints.empty()) {
    int samples = 0, failed = 0;
    for (const planner::TrajectoryJointPath& path : paths) {
      if (!path.robots.empty()) samples += static_cast<int>(path.robots[0].samples.size());
      if (!path.ok) ++failed;
    }
    *io.out << fmt::format(
        "joint paths written to {}: {} trajectories x {} robots, {} samples in all ({} .json, {} "
        ".csv files)\n",
        targets.joints, paths.size(), scene.robots.size(), samples, paths.size(),
        paths.size() * scene.robots.size());
    for (const planner::TrajectoryJointPath& path : paths) {
      if (!path.fallback.empty()) {
        *io.out << fmt::format("  {}: the check's fallback, {}\n", path.trajectory, path.fallback);
      }
      if (!path.ok) {
        *io.out << fmt::format("  {}: the check fails ({}); the path stops there\n",
                               path.trajectory, path.failure);
      }
    }
    if (failed > 0) {
      *io.err << fmt::format("warning: {} trajectories fail the execution check\n", failed);
    }
  }
  if (!targets.floor.empty()) {
    *io.out << fmt::format("floor sheet written to {} (A4, measured from: {})\n", targets.floor,
                           report::FloorLandmark(scene).name);
  }
  return feasible ? kExitOk : kExitNegative;
}

void SetupExportCommand(CLI::App& app, CommandRunner* runner) {
  auto o = std::make_shared<ExportCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "export", "Write a plan's cell URDF, the joint paths of its check and the floor sheet");
  cmd->add_option("plan", o->plan, "Plan JSON file")->required();
  cmd->add_option("--scene", o->scene, "Scene YAML (default: the plan's scene file beside it)");
  AddExportOptions(cmd, &o->targets);
  cmd->add_flag("--allow-changed-inputs", o->allow_changed_inputs,
                "Export even when the scene's files differ from the plan's (warned)");
  cmd->footer(
      "  At least one of --urdf, --joints, --floor. Exit 0 written, 1 written but the plan is\n"
      "  infeasible, 2 bad input. See docs/export.md.");
  cmd->callback([runner, o] { *runner = [o](const Io& io) { return RunExport(*o, io); }; });
}

}  // namespace roboplace::app
