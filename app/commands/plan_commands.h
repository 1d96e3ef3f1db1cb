// The steps behind `plan`, `evaluate`, `check` and `report`, shared by the CLI subcommands and
// the REPL so that both print and compute exactly the same things.
#pragma once

#include <atomic>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "cli.h"
#include "roboplace/planner/plan.h"
#include "roboplace/planner/scene.h"

namespace roboplace::app {

/// Plans the scene (optimizer, then verification) with progress on io.err when it is a
/// terminal. Setting *cancel (e.g. from a SIGINT handler) stops the search early; the result then
/// has status infeasible with reason "cancelled". `cancel` may be null.
planner::PlanResult PlanAndVerify(const planner::Scene& scene, const Io& io,
                                  std::atomic<bool>* cancel);

/// Compact, readable summary: bases, rolls, Q and its terms, execution rate, minimum clearance,
/// time, and for an infeasible plan which trajectory and robot fail and why.
void PrintPlanSummary(const planner::Scene& scene, const planner::PlanResult& plan,
                      std::ostream& out);

/// Parses "X1,Y1,X2,Y2,A1,A2" (metres, degrees; x, y per robot then one roll per robot, or one
/// roll per robot and trajectory) into a placement; throws naming `what` and the value.
planner::Placement ParsePlacement(const planner::Scene& scene, const std::vector<double>& values,
                                  const std::string& what);

/// Q, its terms and the per-pose details of a placement (what-if), as text or JSON; with
/// `verify`, the placement is then checked as `plan` checks its plan (planner::VerifyIntoPlan).
planner::PlanResult EvaluatePlacement(const planner::Scene& scene,
                                      const planner::Placement& placement, bool verify);
void PrintEvaluation(const planner::Scene& scene, const planner::PlanResult& evaluation,
                     std::ostream& out);

/// Verification summary (per trajectory ok or first failure, clearance, rates).
void PrintVerification(const planner::Scene& scene, const planner::VerificationResult& result,
                       std::ostream& out);

/// A plan file read back against its scene, and which of the scene's input files differ from
/// those it was made from (planner::ChangedInputs).
struct PlanFile {
  planner::PlanResult plan;
  std::vector<planner::InputChange> changed_inputs;
};
/// Reads a plan JSON against `scene`; throws naming the file on bad JSON or a plan of another
/// scene (planner::PlanFromJson).
PlanFile ReadPlanFile(const planner::Scene& scene, const std::string& path);
/// The scene of a plan file: `scene` when given, else the plan's scene.file beside the plan or
/// in the current folder; throws naming the plan when there is none.
std::string PlanScenePath(const std::string& plan, const std::string& scene);

/// The self-contained HTML report of a plan (computes the dexterity maps and workspace regions).
std::string RenderPlanHtml(const planner::Scene& scene, const planner::PlanResult& plan,
                           const std::string& command_line,
                           const std::vector<planner::InputChange>& changed_inputs = {});

}  // namespace roboplace::app
