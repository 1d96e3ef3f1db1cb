// `roboplace export PLAN.json` and the REPL's `export`: the cell URDF, the joint paths of the
// execution check and the floor set-up sheet of a plan (docs/export.md).
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "cli.h"
#include "roboplace/planner/plan.h"
#include "roboplace/planner/scene.h"

namespace roboplace::app {

/// What to write; "" leaves that output out.
struct ExportTargets {
  std::string urdf;    ///< The cell URDF file.
  std::string joints;  ///< Folder of the joint paths (created when missing).
  std::string floor;   ///< The floor sheet SVG file.
  bool json = false;   ///< Print what was written as JSON.
};

/// Adds --urdf, --joints, --floor and --json to `command`.
void AddExportOptions(CLI::App* command, ExportTargets* targets);

/// Writes the chosen outputs of `plan` (every text computed first, then each file through a
/// temporary file and a rename) and prints what was written. `plan_label` names the plan on the
/// floor sheet; no output may name one of `inputs`. Throws on bad input (no output chosen, an
/// unwritable path); returns kExitOk, or kExitNegative for an infeasible plan (written, warned).
int ExportPlan(const planner::Scene& scene, const planner::PlanResult& plan,
               const std::string& plan_label, const ExportTargets& targets,
               const std::vector<std::string>& inputs, const Io& io);

/// Registers `export`.
void SetupExportCommand(CLI::App& app, CommandRunner* runner);

}  // namespace roboplace::app
