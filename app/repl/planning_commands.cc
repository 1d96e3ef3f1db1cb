// The REPL's planning commands: plan (Ctrl-C cancels), evaluate, check and report, through the
// same steps as the CLI's (commands/plan_commands.h).
#include <fmt/format.h>

#include <atomic>
#include <csignal>
#include <string>
#include <vector>

#include "commands/plan_commands.h"
#include "file_output.h"
#include "repl/session.h"
#include "roboplace/planner/verification.h"
#include "roboplace/planner/verify.h"
#include "signals.h"

namespace roboplace::app {

int ReplSession::Impl::RunPlan() {
  const SceneState& state = RequireScene("plan");
  Scene planned = state.scene;
  try {
    ApplyPlanOptions(args_.plan, &planned);
    planner::ValidateScene(planned);
  } catch (const std::exception& e) {
    throw BadInput(std::string("plan: ") + e.what());
  }
  cancel_.store(false);
  if (interactive_) *io_.err << "planning... (Ctrl-C cancels)\n";
  PlanResult result;
  {
    const ScopedCancelOnSignals sigint(&cancel_, {SIGINT});
    result = PlanAndVerify(planned, io_, &cancel_);
  }
  if (cancel_.load()) {
    cancel_.store(false);
    out() << "plan cancelled; " << (plan_ ? "the previous plan is kept" : "there is no plan")
          << "\n";
    return kExitNegative;
  }
  plan_ = PlanState{std::move(planned), std::move(result), state.revision, EditText(),
                    EditsSinceLoad()};
  PlanResult shown = plan_->result;
  if (options_.hide_times) shown.solver.seconds = 0.0;
  PrintPlanSummary(plan_->scene, shown, out());
  const bool verified = !shown.verification || shown.verification->all_pass();
  return shown.status == planner::PlanStatus::kFeasible && verified ? kExitOk : kExitNegative;
}

int ReplSession::Impl::RunEvaluate() {
  const Scene& scene = RequireScene("evaluate").scene;
  const std::vector<std::string> parts = SplitNumberWords(args_.values);
  std::vector<double> values;
  for (size_t k = 0; k < parts.size(); ++k) {
    values.push_back(ParseFiniteNumber(parts[k], fmt::format("evaluate: value {}", k + 1)));
  }
  planner::Placement placement;
  try {
    placement = ParsePlacement(scene, values, "evaluate");
  } catch (const std::exception& e) {
    throw BadInput(e.what());
  }
  PlanResult evaluation = EvaluatePlacement(scene, placement, !args_.no_verify);
  if (options_.hide_times) evaluation.solver.seconds = 0.0;
  PrintEvaluation(scene, evaluation, out());
  return evaluation.status == planner::PlanStatus::kFeasible ? kExitOk : kExitNegative;
}

int ReplSession::Impl::RunCheck() {
  const Scene& scene = RequireScene("check").scene;
  if (!plan_) throw BadInput("check: no plan to check; run plan first");
  planner::VerificationResult verification;
  if (PlanFresh()) {
    verification = plan_->result.verification ? *plan_->result.verification
                                              : planner::VerifyPlan(plan_->scene, plan_->result);
  } else {
    // The what-if the engineer wants after an edit: does the planned placement still work?
    const planner::Placement& placement = plan_->result.placement;
    bool fits = placement.base_xy.size() == scene.robots.size() &&
                placement.roll.size() == scene.robots.size();
    for (const std::vector<double>& roll : placement.roll) {
      fits = fits && (roll.size() == 1 || roll.size() == scene.trajectories.size());
    }
    if (!fits) {
      throw BadInput(
          "check: the plan no longer fits the scene (robots or per-trajectory rolls "
          "changed); plan again");
    }
    out() << "the scene changed since the plan: checking the planned placement on the current "
             "scene\n";
    const PlanResult evaluation = EvaluatePlacement(scene, placement, false);
    verification = planner::VerifyPlan(scene, evaluation);
  }
  PrintVerification(PlanFresh() ? plan_->scene : scene, verification, out());
  return verification.all_pass() ? kExitOk : kExitNegative;
}

int ReplSession::Impl::RunReport() {
  RequireScene("report");
  if (!plan_) throw BadInput("report: no plan to report; run plan first");
  if (!PlanFresh()) {
    throw BadInput("report: the plan is stale (the scene changed since); plan again, or undo");
  }
  const std::string file = ExpandHome(args_.path);
  std::vector<std::string> inputs;
  if (!plan_->scene.source.empty()) inputs.push_back(plan_->scene.source);
  for (const SceneRobot& robot : plan_->scene.robots) {
    inputs.push_back(robot.urdf_path);
    if (!robot.tool_path.empty()) inputs.push_back(robot.tool_path);
  }
  RefuseOverwritingInput(file, inputs);
  // The scene file's checksum is of the file as loaded: the report says what was changed since.
  std::string command = "repl: " + plan_->command;
  if (!plan_->edits.empty()) {
    command += "; the scene edited since it was loaded: " + Join(plan_->edits, "; ");
  }
  const std::string html = RenderPlanHtml(plan_->scene, plan_->result, command);
  WriteFileAtomically(file, html);
  out() << "wrote the report to " << file << "\n";
  return kExitOk;
}

int ReplSession::Impl::RunExport() {
  RequireScene("export");
  if (!plan_) throw BadInput("export: no plan to export; run plan first");
  if (!PlanFresh()) {
    throw BadInput("export: the plan is stale (the scene changed since); plan again, or undo");
  }
  ExportTargets targets = args_.export_targets;
  for (std::string* path : {&targets.urdf, &targets.joints, &targets.floor}) {
    *path = ExpandHome(*path);
  }
  std::vector<std::string> inputs;
  if (!plan_->scene.source.empty()) inputs.push_back(plan_->scene.source);
  for (const SceneRobot& robot : plan_->scene.robots) inputs.push_back(robot.urdf_path);
  return ExportPlan(plan_->scene, plan_->result, "repl: " + plan_->command, targets, inputs, io_);
}

}  // namespace roboplace::app
