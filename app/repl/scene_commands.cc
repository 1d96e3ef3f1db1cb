// The REPL's commands that read and write the scene and show the state: load, save, show
// scene|plan|robot|trajectory.
#include <fmt/format.h>

#include <ostream>
#include <string>
#include <vector>

#include "commands/plan_commands.h"
#include "file_output.h"
#include "repl/session.h"

namespace roboplace::app {

int ReplSession::Impl::RunLoad() { return LoadScene(args_.path); }

int ReplSession::Impl::RunSave() {
  const Scene& scene = RequireScene("save").scene;
  const std::string file = ExpandHome(args_.path);
  std::vector<std::string> inputs;
  for (const SceneRobot& robot : scene.robots) {
    inputs.push_back(robot.urdf_path);
    if (!robot.tool_path.empty()) inputs.push_back(robot.tool_path);
  }
  RefuseOverwritingInput(file, inputs);
  WriteFileAtomically(file, planner::SceneToYaml(scene, file));
  out() << "saved the scene to " << file << "\n";
  return kExitOk;
}

int ReplSession::Impl::RunShowScene() {
  const SceneState& state = RequireScene("show scene");
  const Scene& s = state.scene;
  std::ostream& o = out();
  o << fmt::format("scene '{}'{}\n", s.name, s.source.empty() ? "" : " from " + s.source);
  o << "patient X_WP: " << PoseText(s.X_WP) << "\n";
  o << fmt::format("weights: k1 {}, k2 {}, k3 {} (k_clearance {}, clearance margin {} m)\n",
                   s.weights.k1, s.weights.k2, s.weights.k3, s.weights.k_clearance,
                   s.weights.clearance_margin);
  o << fmt::format("options: solver {}, starts {}, seed {}, roll {}, threads {}, replans {}",
                   planner::ToString(s.options.solver), s.options.starts, s.options.seed,
                   planner::ToString(s.options.roll),
                   s.options.threads == 0 ? "auto" : std::to_string(s.options.threads),
                   s.options.replans);
  if (s.options.planning_joint_margin) {
    o << fmt::format(", planning joint margin {:.1f} deg (the check asks {:.1f})",
                     RadToDeg(*s.options.planning_joint_margin),
                     RadToDeg(s.verification.joint_margin));
  }
  o << "\n";
  o << "floor bounds: " << BoundsText(s.bounds) << "\n";
  o << fmt::format("robots ({}):\n", s.robots.size());
  for (const SceneRobot& r : s.robots) {
    o << fmt::format(
        "  {:<12} {:<6} base z {:.4f} m yaw {:.2f} deg, start {}, posture {}, L {:.4f} m\n", r.name,
        planner::ToString(r.role), r.base_z, RadToDeg(r.base_yaw),
        r.start ? fmt::format("({:.4f}, {:.4f})", r.start->x(), r.start->y()) : std::string("none"),
        PostureText(r.posture), r.characteristic_length);
  }
  o << fmt::format("trajectories ({}, patient frame, m):\n", s.trajectories.size());
  for (const Trajectory& t : s.trajectories) {
    o << fmt::format("  {:<12} entry {} target {} length {:.4f}\n", t.name, Vec3(t.p_PE),
                     Vec3(t.p_PG), (t.p_PG - t.p_PE).norm());
  }
  if (!plan_) {
    o << "plan: none (plan computes one)\n";
  } else if (PlanFresh()) {
    o << fmt::format("plan: up to date, {}\n", planner::ToString(plan_->result.status));
  } else {
    o << "plan: STALE (the scene changed since; plan again)\n";
  }
  o << fmt::format("undo: {} step(s), redo: {} step(s)\n", undo_.size(), redo_.size());
  return kExitOk;
}

int ReplSession::Impl::RunShowPlan() {
  if (!plan_) throw BadInput("show plan: no plan yet; run plan");
  std::ostream& o = out();
  if (PlanFresh()) {
    o << fmt::format("plan: up to date (from: {})\n", plan_->command);
  } else {
    o << fmt::format(
        "plan: STALE, the scene changed since it was computed (last change: {}); "
        "plan again, or undo\n",
        current_ ? current_->edit : std::string("none"));
  }
  PlanResult shown = plan_->result;
  if (options_.hide_times) shown.solver.seconds = 0.0;
  PrintPlanSummary(plan_->scene, shown, o);
  return kExitOk;
}

int ReplSession::Impl::RunShowRobot() {
  const Scene& s = RequireScene("show robot").scene;
  const int index = RequireRobot(s, args_.name, "show robot");
  const SceneRobot& r = s.robots[index];
  std::ostream& o = out();
  o << fmt::format("robot '{}' ({})\n", r.name, planner::ToString(r.role));
  o << "  urdf: " << r.urdf_path << "\n";
  o << "  tool: " << (r.tool_path.empty() ? std::string("none") : r.tool_path) << "\n";
  if (r.robot) o << "  model: " << r.robot->name() << ", tool " << r.robot->tool().name << "\n";
  o << fmt::format("  base: z {:.4f} m, yaw {:.2f} deg\n", r.base_z, RadToDeg(r.base_yaw));
  o << "  start: "
    << (r.start ? fmt::format("({:.4f}, {:.4f}) m", r.start->x(), r.start->y())
                : std::string("none (chosen by the planner)"))
    << "\n";
  o << "  posture: " << PostureText(r.posture) << "\n";
  o << "  bounds: " << BoundsText(s.RobotBounds(index)) << (r.bounds ? "" : " (the scene's)")
    << "\n";
  o << fmt::format("  characteristic length L: {:.4f} m\n", r.characteristic_length);
  if (r.robot) {
    o << "  joint limits (deg):";
    for (const ChainJoint& joint : r.robot->joints()) {
      o << fmt::format(" [{:.1f}, {:.1f}]", RadToDeg(joint.limits.lower),
                       RadToDeg(joint.limits.upper));
    }
    o << "\n";
  }
  if (plan_) {
    const int planned = plan_->scene.FindRobot(r.name);
    const planner::Placement& p = plan_->result.placement;
    if (planned >= 0 && planned < static_cast<int>(p.base_xy.size())) {
      std::vector<std::string> rolls;
      for (double roll : p.roll[planned]) rolls.push_back(fmt::format("{:.2f}", RadToDeg(roll)));
      o << fmt::format("  plan{}: base ({:.4f}, {:.4f}) m, roll {} deg\n",
                       PlanFresh() ? "" : " (stale)", p.base_xy[planned].x(),
                       p.base_xy[planned].y(), Join(rolls, ", "));
    }
  }
  return kExitOk;
}

int ReplSession::Impl::RunShowTrajectory() {
  const Scene& s = RequireScene("show trajectory").scene;
  const int index = RequireTrajectory(s, args_.name, "show trajectory");
  const Trajectory& t = s.trajectories[index];
  std::ostream& o = out();
  const Vector3 p_WE = s.X_WP * t.p_PE, p_WG = s.X_WP * t.p_PG;
  const Vector3 d_W = (p_WG - p_WE).normalized();
  o << fmt::format("trajectory '{}'\n", t.name);
  o << fmt::format("  patient frame: entry {} target {} m\n", Vec3(t.p_PE), Vec3(t.p_PG));
  o << fmt::format("  world frame:   entry {} target {} m\n", Vec3(p_WE), Vec3(p_WG));
  o << fmt::format("  length {:.4f} m, direction (world) {}\n", (t.p_PG - t.p_PE).norm(),
                   Vec3(d_W));
  if (!plan_) return kExitOk;
  const std::string note = PlanFresh() ? "" : " (stale plan)";
  for (const planner::TrajectoryRecord& record : plan_->result.trajectories) {
    if (record.name != t.name) continue;
    o << fmt::format("  plan{}: {}, J5 distance {:.4f} m{}\n", note,
                     record.reachable ? "reachable" : "NOT reachable", record.j5_distance,
                     record.failure.empty() ? "" : ", " + record.failure);
  }
  if (plan_->result.verification) {
    for (const planner::TrajectoryCheck& check : plan_->result.verification->trajectories) {
      if (check.name != t.name) continue;
      o << fmt::format(
          "  check{}: {}{}, min clearance {:.4f} m ({} - {}), worst condition {:.2f}\n", note,
          check.ok ? "ok" : "FAILED: " + check.failure,
          check.detail.empty() ? "" : " (" + check.detail + ")", check.min_clearance.distance,
          check.min_clearance.body_a, check.min_clearance.body_b, check.worst_condition_number);
    }
  }
  return kExitOk;
}

}  // namespace roboplace::app
