// A placement evaluated for the record: the pose records, the failures in words, and
// EvaluateScenePlacement.
#include "criteria/cost_model.h"
#include "roboplace/planner/cost.h"

namespace roboplace::planner {

void CostModel::FillSolutions(const SlotModel& slot, Workspace* ws, int* count) const {
  for (size_t j = 0; j < slot.s.size(); ++j) {
    PoseSolution& solution = ws->solutions[(*count)++];
    solution.robot = slot.robot;
    solution.trajectory = slot.trajectory;
    solution.s = slot.s[j];
    solution.q = ws->pose_q[slot.first_pose + static_cast<int>(j)];
  }
}

std::string CostModel::DescribeFailure(const SlotModel& slot, const Workspace& ws,
                                       const std::array<bool, 8>& valid,
                                       const std::array<double, 8>& violation) const {
  (void)valid;
  const RobotModel& m = robots_[slot.robot];
  const Robot& robot = *m.robot;
  const std::string who = fmt::format("robot '{}'", scene_->robots[slot.robot].name);
  const int points = static_cast<int>(slot.s.size());
  auto where = [&](int j) {
    return j == 0 ? std::string("the entry")
                  : (j == points - 1 ? std::string("the target")
                                     : fmt::format("s = {:.2f} of the insertion", slot.s[j]));
  };
  // No solution on any branch at some point: out of reach.
  for (int j = 0; j < points; ++j) {
    if (!ws.ik[j].solutions.empty()) continue;
    double d = 0.0;
    const double outside = m.ShellDistance(ws.X_BT[j] * m.p_TJ5, &d);
    if (outside > 0.0 && d > m.shell_max) {
      return fmt::format(
          "{} cannot reach {}: no IK solution, the wrist centre is {:.3f} m beyond "
          "its reach ({:.3f} m from the shoulder, reach {:.3f} m)",
          who, where(j), d - m.shell_max, d, m.shell_max);
    }
    return fmt::format(
        "{} cannot reach {}: no IK solution (wrist centre {:.3f} m from the "
        "shoulder)",
        who, where(j), d);
  }
  int best = -1;
  for (int b = 0; b < kBranches; ++b) {
    if (std::isfinite(violation[b]) && (best < 0 || violation[b] < violation[best])) best = b;
  }
  const std::string posture = m.automatic ? std::string("on every IK branch; closest is ")
                                          : std::string("with the fixed posture ");
  if (best < 0) return fmt::format("{}: no IK branch can be used", who);
  const std::string branch = ToString(IkBranch::FromIndex(best));
  JointVector previous = m.mid;
  for (int j = 0; j < points; ++j) {
    const int k = ws.raw[j][best];
    if (k < 0) {
      return fmt::format("{} has no {} solution at {} ({}{})", who, branch, where(j), posture,
                         branch);
    }
    const JointVector& q = ws.q[j][best];
    for (int i = 0; i < kNumJoints; ++i) {
      if (q[i] < m.usable_lower[i] - 1e-9 || q[i] > m.usable_upper[i] + 1e-9) {
        return fmt::format(
            "{}: joint '{}' would need {:.1f} deg at {}, outside its limits "
            "[{:.1f}, {:.1f}] deg less the {:.1f} deg margin ({}{})",
            who, robot.joint(i).name, RadToDeg(q[i]), where(j), RadToDeg(m.lower[i]),
            RadToDeg(m.upper[i]), RadToDeg(m.usable_lower[i] - m.lower[i]), posture, branch);
      }
    }
    if (j > 0) {
      int worst = 0;
      const JointVector step = (q - previous).cwiseAbs();
      step.maxCoeff(&worst);
      if (step[worst] > kMaxJointStep) {
        return fmt::format(
            "{}: not continuous along the insertion, joint '{}' jumps {:.1f} deg "
            "before {} ({}{})",
            who, robot.joint(worst).name, RadToDeg(step[worst]), where(j), posture, branch);
      }
    }
    previous = q;
  }
  for (int j = 0; j < points; ++j) {
    const double c = ws.c[j][best];
    if (c > scene_->verification.max_condition_number) {
      return fmt::format(
          "{}: condition number {:.1f} at {} exceeds the limit {:.1f}, too close "
          "to a singularity ({}{})",
          who, c, where(j), scene_->verification.max_condition_number, posture, branch);
    }
  }
  return fmt::format("{}: no usable IK branch", who);
}

CostBreakdown CostModel::Evaluate(const Placement& placement,
                                  std::vector<TrajectoryRecord>* trajectories) const {
  const std::vector<double> x = Pack(placement);
  WorkspacePtr ws = MakeWorkspace();
  EvaluateInto(x.data(), ws.get(), true);
  CostBreakdown breakdown = ws->breakdown;
  const Scene& scene = *scene_;
  if (clearance_ && scene.weights.k_clearance > 0.0)
    breakdown.clearance_limits = clearance_->Limits();
  const int n = static_cast<int>(robots_.size());
  const int T = static_cast<int>(scene.trajectories.size());

  std::vector<std::string> reasons;
  if (const std::string overlap = BasesOverlap(scene, placement); !overlap.empty())
    reasons.push_back(overlap);
  std::vector<TrajectoryRecord> records(T);
  for (int i = 0; i < T; ++i) {
    TrajectoryRecord& record = records[i];
    record.name = scene.trajectories[i].name;
    record.reachable = true;
    for (int r = 0; r < n; ++r) {
      const SlotModel& slot = slots_[r * T + i];
      const bool ok = ws->slot_ok[r * T + i];
      if (!ok) {
        record.reachable = false;
        const std::string why = ws->slot_failure[r * T + i];
        record.failure += (record.failure.empty() ? "" : "; ") + why;
        reasons.push_back(fmt::format("trajectory {}: {}", record.name, why));
      }
      for (size_t j = 0; j < slot.s.size(); ++j) {
        const int pose = slot.first_pose + static_cast<int>(j);
        PoseRecord p;
        p.robot = r;
        p.s = slot.s[j];
        p.at_entry = j == 0;
        p.reachable = ok;
        if (ok) {
          p.q = ws->pose_q[pose];
          p.branch = IkBranch::FromIndex(ws->pose_branch[pose]);
          p.condition_number = ws->pose_c[pose];
          p.phi = ws->pose_phi[pose];
          p.p_WJ5 = ws->pose_p_WJ5[pose];
        }
        record.poses.push_back(p);
      }
    }
    record.j5_distance = 0.0;
    if (record.reachable && n >= 2) {
      double smallest = std::numeric_limits<double>::infinity();
      for (int a = 0; a < n; ++a) {
        for (int b = a + 1; b < n; ++b) {
          const Vector3& p_a = ws->pose_p_WJ5[slots_[a * T + i].first_pose];
          const Vector3& p_b = ws->pose_p_WJ5[slots_[b * T + i].first_pose];
          smallest = std::min(smallest, (p_a - p_b).norm());
        }
      }
      record.j5_distance = smallest;
    }
  }
  breakdown.infeasible_reason.clear();
  for (const std::string& reason : reasons) {
    breakdown.infeasible_reason += (breakdown.infeasible_reason.empty() ? "" : "; ") + reason;
  }
  if (trajectories != nullptr) *trajectories = std::move(records);
  return breakdown;
}

PlanResult EvaluateScenePlacement(const Scene& scene, const Placement& placement) {
  // The same Q as Plan(): with the FCL clearance term when the scene weights it.
  const CostModel model(scene,
                        scene.weights.k_clearance > 0.0 ? MakeClearanceTerm(scene) : nullptr);
  PlanResult result;
  result.placement = placement;
  result.cost = model.Evaluate(placement, &result.trajectories);
  result.status = result.cost.feasible ? PlanStatus::kFeasible : PlanStatus::kInfeasible;
  result.reason = result.cost.infeasible_reason;
  result.solver.name = "evaluate";
  result.solver.evaluations = 1;
  return result;
}

}  // namespace roboplace::planner
