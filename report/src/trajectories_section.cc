// The report's trajectory cards: per trajectory its views, checks and joint bars.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "format.h"
#include "plan_html.h"
#include "sections.h"
#include "svg.h"

namespace roboplace::report::internal {

std::string JointBarsSvg(const Robot& robot, const JointVector& q, double margin, int r) {
  constexpr double kWidth = 132, kRow = 6;
  svg::Builder b(kWidth, kRow * kNumJoints + 1);
  std::string tip;
  for (int k = 0; k < kNumJoints; ++k) {
    const JointLimits& lim = robot.joint(k).limits;
    const double span = lim.upper - lim.lower;
    if (!(span > 0.0)) continue;
    const double y = k * kRow + 0.5;
    b.Rect(0, y, kWidth, kRow - 1.5, svg::Style().Class("jt"));
    const double m = std::clamp(margin / span, 0.0, 0.5) * kWidth;
    if (m > 0.0) {
      b.Rect(0, y, m, kRow - 1.5, svg::Style().Class("jm"));
      b.Rect(kWidth - m, y, m, kRow - 1.5, svg::Style().Class("jm"));
    }
    const double x = std::clamp((q[k] - lim.lower) / span, 0.0, 1.0) * kWidth;
    b.Rect(x - 1.5, y - 0.5, 3, kRow - 0.5, svg::Style().Fill(RobotColour(r)));
    if (k > 0) tip += ", ";
    tip += robot.joint(k).name + " " + Deg(q[k]) + " in [" + Deg(lim.lower, 0) + ", " +
           Deg(lim.upper, 0) + "]";
  }
  b.Title(tip);
  return b.Finish("Joint positions within their limits: " + tip, "jb");
}

std::string TrajectoriesSection(const PlanContext& ctx) {
  const planner::Scene& scene = ctx.scene;
  const int n = static_cast<int>(scene.trajectories.size());
  std::string h = "<section id=\"trajectories\" class=\"page\"><h2>Trajectories</h2>";
  if (n == 0) return h + NotComputed("the scene has no trajectories.") + "</section>";

  // Overview.
  h += "<table class=\"overview\"><tr><th>trajectory</th><th>depth</th><th>status</th>"
       "<th>J5 distance</th><th>min clearance</th><th>between</th><th>worst c</th>"
       "<th>min joint margin</th></tr>";
  for (int i = 0; i < n; ++i) {
    const planner::Trajectory& t = scene.trajectories[i];
    const TrajectoryCheck* check = ctx.Check(i);
    const TrajectoryRecord* record = ctx.Record(i);
    h += "<tr><td><a href=\"#traj-" + std::to_string(i) + "\">" + E(t.name) +
         "</a></td><td class=\"n\">" + Mm((t.p_PG - t.p_PE).norm()) + "</td><td>";
    if (check) {
      h += StatusBadge(check->ok) + (check->ok ? "" : " " + E(check->failure));
    } else if (record) {
      h += record->reachable ? "reachable, not verified"
                             : StatusBadge(false, "", "UNREACHABLE") + " " + E(record->failure);
    } else {
      h += "—";
    }
    const double j5 = check ? check->j5_distance : record ? record->j5_distance : std::nan("");
    h += "</td><td class=\"n\">" + (ctx.num_robots() >= 2 ? Mm(j5) : "—") + "</td>";
    if (check) {
      h += "<td class=\"n\">" + Mm(check->min_clearance.distance) + "</td><td>" +
           E(check->min_clearance.body_a) + " – " + E(check->min_clearance.body_b) +
           "</td><td class=\"n\">" + Fixed(check->worst_condition_number, 2) +
           "</td><td class=\"n\">" + Deg(check->min_joint_margin) + "</td>";
    } else {
      h += "<td class=\"n\">—</td><td>—</td><td class=\"n\">—</td><td class=\"n\">—</td>";
    }
    h += "</tr>";
  }
  h += "</table>";
  if (!ctx.plan.verification) {
    h += NotComputed(
        "verification (full-link clearance along each insertion); the tables show "
        "the optimizer's poses only.");
  }
  h += "<p class=\"note\">Each trajectory below is drawn to one common scale in two views of the "
       "world frame: " +
       std::string(ViewName(View::kSide)) + " and " + ViewName(View::kFront) +
       ". Filled outlines are the collision shapes of links and tools at the entry; dashed "
       "outlines are the inserting robot at the target. Thin lines join the joint origins; rings "
       "mark joint 5, dotted lines the J5 distance. When two bodies come closer than the clearance "
       "margin, both are outlined in thick black where they come closest.</p>";

  const Bounds2 side = TrajectoryViewExtent(ctx, View::kSide);
  const Bounds2 front = TrajectoryViewExtent(ctx, View::kFront);
  for (int i = 0; i < n; ++i) {
    const planner::Trajectory& t = scene.trajectories[i];
    const TrajectoryCheck* check = ctx.Check(i);
    const TrajectoryRecord* record = ctx.Record(i);
    const double length = (t.p_PG - t.p_PE).norm();
    h += "<article class=\"trajcard\" id=\"traj-" + std::to_string(i) + "\"><h3>" + E(t.name) + " ";
    if (check) {
      h += StatusBadge(check->ok);
    } else if (record && !record->reachable) {
      h += StatusBadge(false, "", "UNREACHABLE");
    } else {
      h += "<span class=\"badge unk\">NOT VERIFIED</span>";
    }
    h += "</h3>";
    const Vector3 e_mm = t.p_PE * 1000.0, g_mm = t.p_PG * 1000.0;
    h += "<p class=\"meta\">entry (" + Fixed(e_mm.x(), 1) + ", " + Fixed(e_mm.y(), 1) + ", " +
         Fixed(e_mm.z(), 1) + ") mm → target (" + Fixed(g_mm.x(), 1) + ", " + Fixed(g_mm.y(), 1) +
         ", " + Fixed(g_mm.z(), 1) + ") mm in P · depth " + Mm(length);
    for (int r = 0; r < ctx.num_robots(); ++r) {
      h += " · " + Swatch(r) + ctx.RobotLabel(r) + " roll " + RollText(ctx, r, i);
    }
    h += "</p>";
    if (check && !check->ok) {
      h += "<p class=\"alert\"><b>" + E(check->failure) + "</b> at " +
           Mm(check->failure_s * length) +
           " along the insertion (s = " + Fixed(check->failure_s, 3) + ")" +
           (check->detail.empty() ? "" : ": " + E(check->detail)) + "</p>";
    } else if (!check && record && !record->reachable) {
      h += "<p class=\"alert\"><b>unreachable</b>: " + E(record->failure) + "</p>";
    }
    if (check && !check->fallback.empty()) {
      h += "<p class=\"meta\"><b>executed with " + E(check->fallback) +
           "</b> (the views show the plan's choice, which fails: " + E(check->planned_failure) +
           ")</p>";
    }
    h += "<div class=\"views\">" +
         Figure(TrajectoryViewSvg(ctx, i, View::kSide, side, 512, 380, false), 512,
                ViewName(View::kSide)) +
         Figure(TrajectoryViewSvg(ctx, i, View::kFront, front, 512, 380, false), 512,
                ViewName(View::kFront)) +
         "</div><div class=\"views\">" +
         Figure(TrajectoryViewSvg(ctx, i, View::kSide, CloseUpExtent(ctx, i, View::kSide), 250, 250,
                                  true),
                250, "close-up, side") +
         Figure(TrajectoryViewSvg(ctx, i, View::kFront, CloseUpExtent(ctx, i, View::kFront), 250,
                                  250, true),
                250, "close-up, front") +
         "<div class=\"grow\">";
    // Trajectory-level figures.
    h += "<table class=\"kv\">";
    if (check) {
      h += "<tr><th>minimum clearance</th><td>" + Mm(check->min_clearance.distance) + " between " +
           E(check->min_clearance.body_a) + " and " + E(check->min_clearance.body_b) + " at " +
           Mm(check->min_clearance.s * length) + " (margin " +
           Mm(scene.verification.clearance_margin) + ")</td></tr>";
      h += "<tr><th>J5 distance</th><td>" +
           (ctx.num_robots() >= 2 ? Mm(check->j5_distance) + " (smallest along the insertion)"
                                  : std::string("— (one robot)")) +
           "</td></tr>";
      h += "<tr><th>worst condition number</th><td>" + Fixed(check->worst_condition_number, 2) +
           " (1/c = " +
           Fixed(check->worst_condition_number > 0.0 ? 1.0 / check->worst_condition_number : 0.0,
                 3) +
           "; limit " + Fixed(scene.verification.max_condition_number, 0) + ")</td></tr>";
      h += "<tr><th>smallest joint margin</th><td>" + Deg(check->min_joint_margin) + " (required " +
           Deg(scene.verification.joint_margin) + ")</td></tr>";
    } else {
      h += "<tr><th>verification</th><td>not computed</td></tr>";
      if (record && ctx.num_robots() >= 2) {
        h += "<tr><th>J5 distance</th><td>" + Mm(record->j5_distance) + " (at the entry)</td></tr>";
      }
    }
    h += "</table></div></div>";

    // Per-pose criteria.
    if (!record || record->poses.empty()) {
      h += NotComputed("no poses recorded for this trajectory.");
    } else {
      h += "<table class=\"poses\"><tr><th>robot</th><th>point</th><th>IK branch</th>"
           "<th>c</th><th>1/c</th><th>φ</th><th>smallest joint margin</th>"
           "<th>joints within limits</th></tr>";
      for (const PoseRecord& pose : record->poses) {
        const int r = pose.robot;
        const bool known = r >= 0 && r < ctx.num_robots() && scene.robots[r].robot != nullptr;
        h += "<tr><td>" + (r >= 0 && r < ctx.num_robots() ? Swatch(r) : "") + ctx.RobotLabel(r) +
             "</td><td>" + PointLabel(pose, length) + "</td>";
        if (!pose.reachable) {
          h += "<td colspan=\"6\">" + StatusBadge(false, "", "NO IK SOLUTION") + "</td></tr>";
          continue;
        }
        const double inv_c = pose.condition_number > 0.0 && std::isfinite(pose.condition_number)
                                 ? 1.0 / pose.condition_number
                                 : 0.0;
        h += "<td>" + E(ToString(pose.branch)) + "</td><td class=\"n\">" +
             Fixed(pose.condition_number, 2) + "</td><td class=\"n\">" + Fixed(inv_c, 3) +
             "</td><td class=\"n\">" + Fixed(pose.phi, 3) + "</td>";
        if (known) {
          const Robot& robot = *scene.robots[r].robot;
          const JointMargin m = SmallestJointMargin(robot, pose.q);
          const bool low = m.margin < scene.verification.joint_margin;
          h += "<td class=\"n" + std::string(low ? " low" : "") + "\">" + Deg(m.margin) +
               (m.joint >= 0 ? " (" + E(robot.joint(m.joint).name) + ")" : "") + "</td><td>" +
               JointBarsSvg(robot, pose.q, scene.verification.joint_margin, r) + "</td>";
        } else {
          h += "<td>—</td><td>—</td>";
        }
        h += "</tr>";
      }
      h += "</table>";
    }
    h += "</article>";
  }
  h += "</section>";
  return h;
}

}  // namespace roboplace::report::internal
