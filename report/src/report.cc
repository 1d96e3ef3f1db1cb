#include "roboplace/report/report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "format.h"
#include "roboplace/report/svg.h"
#include "sections.h"

namespace roboplace::report {

std::string HtmlEscape(std::string_view text) { return svg::Escape(text); }

Heatmap HeatmapFromDexterityMap(const planner::Scene& scene, const planner::Placement& placement,
                                const planner::DexterityMap& map) {
  Heatmap heatmap;
  heatmap.robot = map.robot;
  const std::string robot = map.robot >= 0 && map.robot < static_cast<int>(scene.robots.size())
                                ? scene.robots[map.robot].name
                                : "robot " + std::to_string(map.robot);
  heatmap.title = map.value == planner::DexterityValue::kObjective
                      ? "Q with the other robots held"
                      : "mean condition number c of " + robot;
  heatmap.nx = map.nx;
  heatmap.ny = map.ny;
  heatmap.x0 = map.x_min;
  heatmap.y0 = map.y_min;
  heatmap.dx = map.nx > 1 ? (map.x_max - map.x_min) / (map.nx - 1) : 0.0;
  heatmap.dy = map.ny > 1 ? (map.y_max - map.y_min) / (map.ny - 1) : 0.0;
  heatmap.values = map.values;
  for (size_t k = 0; k < heatmap.values.size(); ++k) {
    if (k >= map.feasible.size() || !map.feasible[k]) {
      heatmap.values[k] = std::numeric_limits<double>::quiet_NaN();
    }
  }
  if (map.robot >= 0 && map.robot < static_cast<int>(placement.base_xy.size())) {
    heatmap.chosen = placement.base_xy[map.robot];
  }
  return heatmap;
}

std::vector<std::vector<std::vector<Vector2>>> WorkspaceRegions(
    const planner::Scene& scene, const std::vector<planner::FloorRegion>& regions) {
  std::vector<std::vector<std::vector<Vector2>>> out(scene.robots.size());
  for (const planner::FloorRegion& region : regions) {
    if (region.robot < 0 || region.robot >= static_cast<int>(out.size()) || region.empty()) {
      continue;
    }
    out[region.robot].push_back(region.polygon);
  }
  return out;
}

namespace internal {
namespace {

using planner::PlanStatus;
using planner::PoseRecord;
using planner::RobotRole;
using planner::TrajectoryCheck;
using planner::TrajectoryRecord;

std::string E(std::string_view text) { return HtmlEscape(text); }

const char* RoleLabel(RobotRole role) {
  return role == RobotRole::kGuide ? "guide (holds at the entry)" : "insert (entry → target)";
}

std::string Swatch(int r) {
  return fmt::format("<span class=\"sw\" style=\"background:{}\"></span>", RobotColour(r));
}

std::string Kpi(const std::string& value, const std::string& label, const std::string& cls = "") {
  return "<div class=\"kpi" + (cls.empty() ? "" : " " + cls) + "\"><b>" + value + "</b><span>" +
         label + "</span></div>";
}

// Smallest distance to a limit over the joints of q, and which joint.
struct JointMargin {
  double margin = 0.0;
  int joint = -1;
};
JointMargin SmallestJointMargin(const Robot& robot, const JointVector& q) {
  JointMargin best{std::numeric_limits<double>::infinity(), -1};
  for (int k = 0; k < kNumJoints; ++k) {
    const double m =
        std::min(q[k] - robot.joint(k).limits.lower, robot.joint(k).limits.upper - q[k]);
    if (m < best.margin) best = {m, k};
  }
  return best;
}

std::string PointLabel(const PoseRecord& pose, double length) {
  if (pose.at_entry && pose.s <= 0.0) return "entry";
  if (pose.s >= 1.0) return "target";
  return "s = " + Fixed(pose.s, 2) + " (" + Mm(pose.s * length) + ")";
}

std::string StatusBadge(bool ok, const std::string& pass_text = "PASS",
                        const std::string& fail_text = "FAIL") {
  return ok ? "<span class=\"badge pass\">✓ " + pass_text + "</span>"
            : "<span class=\"badge fail\">✗ " + fail_text + "</span>";
}

std::string RollText(const PlanContext& ctx, int r, int i) {
  const planner::Placement& p = ctx.plan.placement;
  if (r >= static_cast<int>(p.roll.size()) || p.roll[r].empty()) return "—";
  if (p.roll[r].size() == 1) return Deg(p.roll[r][0]);
  if (i >= 0 && i < static_cast<int>(p.roll[r].size())) return Deg(p.roll[r][i]);
  const auto [lo, hi] = std::minmax_element(p.roll[r].begin(), p.roll[r].end());
  return Deg(*lo) + " … " + Deg(*hi) + " (per trajectory)";
}

// The stacked bar of Q's weighted terms.
struct Term {
  std::string name;
  double value;
  const char* colour;
};

std::string TermsBarSvg(const std::vector<Term>& terms, double total) {
  svg::Builder b(640, 30);
  double sum = 0.0;
  for (const Term& t : terms) sum += std::max(0.0, std::isfinite(t.value) ? t.value : 0.0);
  if (!(sum > 0.0)) return "";
  double x = 0.0;
  for (const Term& t : terms) {
    const double v = std::max(0.0, std::isfinite(t.value) ? t.value : 0.0);
    const double w = 640.0 * v / sum;
    if (w <= 0.0) continue;
    b.Rect(x, 2, w, 26, svg::Style().Fill(t.colour).Extra("stroke=\"#fff\""));
    if (w > 70) {
      b.Text({x + w / 2, 19}, t.name + " " + Percent(v / sum),
             svg::TextStyle().Size(11).Anchor("middle").Fill("#000"));
    }
    x += w;
  }
  return b.Finish("Share of each weighted term in Q = " + Fixed(total, 4), "bar");
}

}  // namespace

std::string NotComputed(const std::string& what) {
  return "<p class=\"na\">Not computed: " + what + "</p>";
}

std::string Figure(const std::string& svg_markup, double width, const std::string& caption_html) {
  return "<figure style=\"max-width:" + svg::Num(width, 0) + "px\">" + svg_markup +
         (caption_html.empty() ? "" : "<figcaption>" + caption_html + "</figcaption>") +
         "</figure>";
}

std::string PlanContext::RobotLabel(int r) const {
  if (r >= 0 && r < num_robots()) return E(scene.robots[r].name);
  return "robot " + std::to_string(r);
}

Vector3 PlanContext::EntryW(int i) const { return scene.X_WP * scene.trajectories[i].p_PE; }
Vector3 PlanContext::TargetW(int i) const { return scene.X_WP * scene.trajectories[i].p_PG; }
Vector3 PlanContext::AxisW(int i) const {
  const Vector3 d = TargetW(i) - EntryW(i);
  const double n = d.norm();
  return n > 0.0 ? Vector3(d / n) : Vector3(-Vector3::UnitZ());
}

const TrajectoryCheck* PlanContext::Check(int i) const {
  if (!plan.verification) return nullptr;
  const auto& checks = plan.verification->trajectories;
  const std::string& name = scene.trajectories[i].name;
  if (i < static_cast<int>(checks.size()) && checks[i].name == name) return &checks[i];
  for (const TrajectoryCheck& c : checks) {
    if (c.name == name) return &c;
  }
  return nullptr;
}

const TrajectoryRecord* PlanContext::Record(int i) const {
  const auto& records = plan.trajectories;
  const std::string& name = scene.trajectories[i].name;
  if (i < static_cast<int>(records.size()) && records[i].name == name) return &records[i];
  for (const TrajectoryRecord& t : records) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

const PoseRecord* PlanContext::EntryPose(int i, int r) const {
  const TrajectoryRecord* record = Record(i);
  if (record == nullptr) return nullptr;
  const PoseRecord* best = nullptr;
  for (const PoseRecord& pose : record->poses) {
    if (pose.robot != r) continue;
    if (best == nullptr || pose.s < best->s || (pose.at_entry && !best->at_entry)) best = &pose;
  }
  return best;
}

const PoseRecord* PlanContext::TargetPose(int i, int r) const {
  if (r < 0 || r >= num_robots() || scene.robots[r].role != RobotRole::kInsert) return nullptr;
  const TrajectoryRecord* record = Record(i);
  if (record == nullptr) return nullptr;
  const PoseRecord* best = nullptr;
  for (const PoseRecord& pose : record->poses) {
    if (pose.robot != r || pose.at_entry) continue;
    if (best == nullptr || pose.s > best->s) best = &pose;
  }
  return best;
}

std::string SummarySection(const PlanContext& ctx) {
  const planner::PlanResult& plan = ctx.plan;
  const planner::Scene& scene = ctx.scene;
  const auto& v = plan.verification;
  const bool feasible = plan.status == PlanStatus::kFeasible;
  std::string h = "<section id=\"summary\"><h2>Summary</h2>";
  if (!feasible) {
    h += "<p class=\"alert\"><b>No feasible placement.</b> " +
         E(plan.reason.empty() ? plan.cost.infeasible_reason : plan.reason) + "</p>";
  } else if (v && !v->all_pass()) {
    h += "<p class=\"alert\"><b>Verification failed</b> on at least one trajectory: see the "
         "trajectory table.</p>";
  }
  if (!ctx.input.changed_inputs.empty()) {
    h += "<p class=\"alert\"><b>Inputs changed since planning:</b> this report draws the scene "
         "as its files are now and the plan as it was made; " +
         std::to_string(ctx.input.changed_inputs.size()) +
         " file(s) differ (see Traceability). Plan again before use.</p>";
  }

  // Key figures.
  h += "<div class=\"kpis\">";
  h += Kpi(feasible ? "feasible" : "infeasible", "status", feasible ? "ok" : "bad");
  if (v) {
    int passing = 0;
    for (const TrajectoryCheck& c : v->trajectories) passing += c.ok ? 1 : 0;
    h += Kpi(Percent(v->execution_rate),
             fmt::format("execution rate ({} of {} trajectories)", passing, v->trajectories.size()),
             v->all_pass() ? "ok" : "bad");
    h += Kpi(Mm(v->min_clearance.distance), "minimum clearance: " + E(v->min_clearance.body_a) +
                                                " – " + E(v->min_clearance.body_b));
  } else {
    h += Kpi("—", "execution rate (not verified)");
    h += Kpi("—", "minimum clearance (not verified)");
  }
  h += Kpi(Fixed(plan.cost.Q, 4), "objective Q");
  double j5_min = std::numeric_limits<double>::infinity();
  std::string j5_where;
  for (const TrajectoryRecord& t : plan.trajectories) {
    if (std::isfinite(t.j5_distance) && t.j5_distance > 0.0 && t.j5_distance < j5_min) {
      j5_min = t.j5_distance;
      j5_where = t.name;
    }
  }
  if (ctx.num_robots() >= 2 && std::isfinite(j5_min)) {
    h += Kpi(Mm(j5_min), "smallest J5 distance (" + E(j5_where) + ")");
  } else {
    h += Kpi("—", ctx.num_robots() < 2 ? "J5 distance (one robot)" : "J5 distance");
  }
  h += Kpi(Fixed(plan.solver.seconds, 3) + " s",
           fmt::format("solve time, {} evaluations", plan.solver.evaluations));
  h += "</div>";

  // Objective and its terms.
  const planner::Weights& w = scene.weights;
  auto sum = [](const std::vector<double>& values) {
    double s = 0.0;
    for (const double x : values) s += x;
    return s;
  };
  auto per_robot = [&](const std::vector<double>& values, int digits) {
    std::string s;
    for (size_t r = 0; r < values.size(); ++r) {
      if (r > 0) s += "<br>";
      s += ctx.RobotLabel(static_cast<int>(r)) + " " + Fixed(values[r], digits);
    }
    return s;
  };
  const double c_sum = sum(plan.cost.c), phi_sum = sum(plan.cost.phi);
  std::vector<Term> terms = {{"k1·Σc", w.k1 * c_sum, "#E69F00"},
                             {"k2·Σφ", w.k2 * phi_sum, "#56B4E9"},
                             {"k3·e", w.k3 * plan.cost.e, "#CC79A7"}};
  const bool clearance_on = w.k_clearance != 0.0 || plan.cost.clearance != 0.0;
  if (clearance_on)
    terms.push_back({"k4·clearance", w.k_clearance * plan.cost.clearance, "#F0E442"});
  double term_sum = 0.0;
  for (const Term& t : terms) term_sum += t.value;
  const double residual = plan.cost.Q - term_sum;
  const bool has_residual =
      std::isfinite(residual) && std::abs(residual) > 1e-6 * std::max(1.0, std::abs(plan.cost.Q));
  if (has_residual) terms.push_back({"penalty", residual, "#bbbbbb"});

  h += "<h3>Objective Q = k1 Σc + k2 Σφ + k3 e";
  h += clearance_on ? " + k4 clearance" : "";
  h += "</h3><table class=\"terms\"><tr><th>term</th><th>value per robot</th><th>sum</th>"
       "<th>weight</th><th>weighted</th></tr>";
  auto term_row = [&](const Term& t, const std::string& what, const std::string& values,
                      const std::string& total, const std::string& weight) {
    h += "<tr><td><span class=\"sw\" style=\"background:" + std::string(t.colour) + "\"></span>" +
         what + "</td><td class=\"n\">" + values + "</td><td class=\"n\">" + total +
         "</td><td class=\"n\">" + weight + "</td><td class=\"n\">" + Fixed(t.value, 4) +
         "</td></tr>";
  };
  term_row(terms[0], "c: mean normalized condition number", per_robot(plan.cost.c, 3),
           Fixed(c_sum, 3), "k1 = " + Fixed(w.k1, 3));
  term_row(terms[1], "φ: joint-limit avoidance", per_robot(plan.cost.phi, 4), Fixed(phi_sum, 4),
           "k2 = " + Fixed(w.k2, 3));
  std::string e_text = Fixed(plan.cost.e, 3) + " 1/m";
  if (plan.cost.e > 0.0 && std::isfinite(plan.cost.e))
    e_text += " (≈ " + Mm(1.0 / plan.cost.e, 0) + ")";
  term_row(terms[2], "e: mean inverse J5 distance", ctx.num_robots() < 2 ? "—" : e_text,
           Fixed(plan.cost.e, 3), "k3 = " + Fixed(w.k3, 3));
  size_t next = 3;
  if (clearance_on) {
    term_row(terms[next++], "clearance penalty (margin " + Mm(w.clearance_margin) + ")", "—",
             Fixed(plan.cost.clearance, 4), "k4 = " + Fixed(w.k_clearance, 3));
  }
  if (has_residual) {
    term_row(terms[next], "infeasibility penalty and rounding", "—", "—", "—");
  }
  h += "<tr class=\"total\"><td colspan=\"4\"><b>Q</b></td><td class=\"n\"><b>" +
       Fixed(plan.cost.Q, 4) + "</b></td></tr></table>";
  h += TermsBarSvg(terms, plan.cost.Q);

  // Robots and their placement.
  h += "<h3>Robots and placement</h3><table><tr><th>robot</th><th>role</th><th>base x, y (m)</th>"
       "<th>base z (m)</th><th>base yaw</th><th>tool roll α</th><th>L (m)</th><th>posture</th>"
       "<th>tool</th></tr>";
  for (int r = 0; r < ctx.num_robots(); ++r) {
    const planner::SceneRobot& robot = scene.robots[r];
    const Vector3 p = ctx.X_WB[r].translation();
    h += "<tr><td>" + Swatch(r) + ctx.RobotLabel(r) + "</td><td>" + RoleLabel(robot.role) +
         "</td><td class=\"n\">" + Fixed(p.x(), 3) + ", " + Fixed(p.y(), 3) +
         "</td><td class=\"n\">" + Fixed(p.z(), 3) + "</td><td class=\"n\">" + Deg(robot.base_yaw) +
         "</td><td class=\"n\">" + RollText(ctx, r, -1) + "</td><td class=\"n\">" +
         Fixed(robot.characteristic_length, 3) + "</td><td>" +
         (robot.posture.automatic ? std::string("auto") : E(ToString(robot.posture.branch))) +
         "</td><td>" + (robot.robot ? E(robot.robot->tool().name) : "—") + "</td></tr>";
  }
  h += "</table>";
  h += "<p class=\"note\">Solver: " + E(plan.solver.name.empty() ? "—" : plan.solver.name) +
       fmt::format(", {} start(s), {} evaluations, ", plan.solver.starts, plan.solver.evaluations) +
       Fixed(plan.solver.seconds, 3) + " s wall time. Floor bounds of the bases:";
  for (size_t r = 0; r < scene.robots.size(); ++r) {
    const planner::Bounds& bounds = scene.RobotBounds(static_cast<int>(r));
    h += std::string(r == 0 ? " " : "; ") + E(scene.robots[r].name) + " x " +
         Fixed(bounds.x_min, 2) + " … " + Fixed(bounds.x_max, 2) + " m, y " +
         Fixed(bounds.y_min, 2) + " … " + Fixed(bounds.y_max, 2) + " m";
  }
  h += ".</p>";
  h += "</section>";
  return h;
}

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

std::string TraceabilitySection(const PlanContext& ctx) {
  const planner::Scene& scene = ctx.scene;
  std::string h =
      "<section id=\"traceability\" class=\"page\"><h2>Traceability</h2><table "
      "class=\"kv\">";
  h += "<tr><th>program</th><td>roboplace " +
       E(ctx.input.version.empty() ? "(unknown version)" : ctx.input.version) + "</td></tr>";
  h += "<tr><th>command</th><td class=\"mono\">" +
       E(ctx.input.generated_by.empty() ? "—" : ctx.input.generated_by) + "</td></tr>";
  h += "<tr><th>scene</th><td>" + E(scene.name) + "<br><span class=\"mono\">" +
       E(scene.source.empty() ? "(built in code)" : scene.source) + "</span></td></tr>";
  for (int r = 0; r < ctx.num_robots(); ++r) {
    const planner::SceneRobot& robot = scene.robots[r];
    h += "<tr><th>" + Swatch(r) + ctx.RobotLabel(r) + "</th><td><span class=\"mono\">" +
         E(robot.urdf_path.empty() ? "(no URDF path)" : robot.urdf_path) + "</span>";
    if (!robot.tool_path.empty()) h += "<br><span class=\"mono\">" + E(robot.tool_path) + "</span>";
    h += "</td></tr>";
  }
  h += "</table><h3>Input checksums (SHA-256)</h3>";
  if (scene.input_checksums.empty()) {
    h += NotComputed("the scene records no input files (built in code).");
  } else {
    h += "<table class=\"sums\"><tr><th>file</th><th>SHA-256</th></tr>";
    for (const auto& [path, sum] : scene.input_checksums) {
      h += "<tr><td class=\"mono\">" + E(path) + "</td><td class=\"mono\">" + E(sum) + "</td></tr>";
    }
    h += "</table>";
  }
  if (!ctx.input.changed_inputs.empty()) {
    h += "<h3>Changed since planning</h3><table class=\"sums\"><tr><th>file</th><th>SHA-256 "
         "when planned</th><th>now</th></tr>";
    for (const planner::InputChange& change : ctx.input.changed_inputs) {
      h += "<tr><td class=\"mono\">" + E(change.path) + "</td><td class=\"mono\">" +
           E(change.planned.empty() ? "(not recorded)" : change.planned) +
           "</td><td class=\"mono\">" + E(change.now.empty() ? "(not read)" : change.now) +
           "</td></tr>";
    }
    h += "</table>";
  }
  h += "<h3>Conventions</h3><p class=\"note\">World frame W: floor, z up; P: patient frame; "
       "lengths in metres (mm where noted), angles in degrees. Tool frame T: z along the "
       "trajectory into the patient; at roll 0 its x axis points from the trajectory axis "
       "towards the robot's base, and the roll α turns it about z (right hand). c is the "
       "condition number of the Jacobian normalized by the characteristic length L (1 is "
       "ideal); φ is the joint-limit criterion (0 = every joint mid-range); e is the mean "
       "inverse distance between the joint-5 origins of robot pairs. Joint margins are "
       "distances to the nearer limit.</p>";
  h += "</section>";
  return h;
}

namespace {

std::string PageCss(int num_robots) {
  std::string css = std::string(kPageBaseCss) + R"(nav{font-size:13px;margin:8px 0 4px}
nav a{margin-right:12px;color:#0b5394}
a{color:#0b5394}
table{border-collapse:collapse;font-size:13px;margin:6px 0 12px}
th,td{border-bottom:1px solid var(--line);padding:3px 8px;text-align:left;vertical-align:middle}
th{background:#f2f2f2;font-weight:600}
table.kv th{width:150px}
.grow{flex:1 1 300px;min-width:300px}
.grow table{width:100%}
td.n{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}
td.low{color:var(--fail);font-weight:600}
tr.total td{border-top:2px solid #333}
.badge{display:inline-block;padding:0 7px;border-radius:3px;color:#fff;font-weight:700;font-size:12px;letter-spacing:.03em;vertical-align:1px}
.pass{background:var(--pass)}.fail{background:var(--fail)}.unk{background:#666}
)" + std::string(kKpiCss) +
                    R"(.alert{border-left:4px solid var(--fail);background:#fff3ea;padding:5px 12px}
.note,.meta{color:var(--muted);font-size:12.5px}
.sw{display:inline-block;width:10px;height:10px;border-radius:2px;margin-right:5px;vertical-align:0}
.mono{font-family:ui-monospace,"SFMono-Regular",Menlo,Consolas,"Liberation Mono",monospace;font-size:12px;word-break:break-all}
.views,.cards{display:flex;flex-wrap:wrap;gap:10px;align-items:flex-start}
figure{margin:0}
figcaption{font-size:12px;color:var(--muted);margin-top:2px}
svg{max-width:100%;height:auto}
svg .tick{fill:#444}
svg .lbl,svg .lblc{paint-order:stroke;stroke:#fff;stroke-width:3px;stroke-linejoin:round}
svg .lbl{fill:#222}
.plotbg{fill:#fff}.frame{fill:none;stroke:#777;stroke-width:1}.grid{stroke:#e6e6e6;stroke-width:1}
.env{fill:#dedede;stroke:#8a8a8a;stroke-width:.8}
.bounds{fill:none;stroke:#444;stroke-width:1;stroke-dasharray:6 4}
.floorgrid{stroke:#ececec;stroke-width:1}
.tline{stroke:#111;stroke-width:1.6}
.axisline{stroke:#111;stroke-width:.8;stroke-dasharray:3 3}
.skel{fill:none;stroke:#222;stroke-width:1;stroke-opacity:.75}
.j5{fill:#fff;stroke:#111;stroke-width:1.4}
.j5d{stroke:#111;stroke-width:1;stroke-dasharray:1.5 2.5}
.jt{fill:#eee}.jm{fill:#f4c7a8}
.hatch{stroke:#b5b5b5;stroke-width:1}
.hit{fill:none;stroke:#000;stroke-width:2.2}
image.px{image-rendering:crisp-edges;image-rendering:pixelated}
svg.zoom .env{fill:#efefef}
article.trajcard{border-top:1px solid var(--line);padding-top:4px;margin-top:18px}
)";
  for (int r = 0; r < std::max(1, num_robots); ++r) {
    const char* c = RobotColour(r);
    css += fmt::format(
        ".r{0}{{stroke:{1};fill:{1}}}.r{0}.lk{{fill-opacity:.22;stroke-width:1.2}}"
        ".r{0}.tl{{fill-opacity:.75;stroke-width:.8}}.r{0}.gh{{fill:none;stroke-width:1;"
        "stroke-dasharray:4 3}}.r{0}.reach{{fill:none;stroke-width:1.2;stroke-dasharray:8 4}}"
        ".r{0}.ws{{fill-opacity:.12;stroke-width:1;stroke-dasharray:3 2}}\n",
        r, c);
  }
  css += R"(@media print{
@page{size:A4;margin:12mm}
body{font-size:10pt}
main{max-width:none;padding:0}
nav{display:none}
section.page{break-before:page}
h2,h3{break-after:avoid}
article.trajcard,figure,table,.kpis{break-inside:avoid}
.views{flex-wrap:nowrap;gap:6px}
.views>figure{flex:0 1 auto;min-width:0}
.grow{min-width:280px}
.cards>figure{flex:0 1 32%}
a{color:inherit;text-decoration:none}
})";
  return css;
}

}  // namespace
}  // namespace internal

std::string RenderPlanReport(const ReportInput& input) {
  using namespace internal;
  if (input.scene == nullptr || input.plan == nullptr) {
    throw std::invalid_argument("RenderPlanReport: scene and plan are required");
  }
  const planner::Scene& scene = *input.scene;
  const planner::PlanResult& plan = *input.plan;
  if (plan.placement.base_xy.size() != scene.robots.size()) {
    throw std::invalid_argument(fmt::format(
        "RenderPlanReport: the plan places {} base(s) but the scene '{}' has {} robot(s)",
        plan.placement.base_xy.size(), scene.name, scene.robots.size()));
  }
  for (size_t k = 0; k < input.dexterity.size(); ++k) {
    const Heatmap& m = input.dexterity[k];
    if (m.nx < 0 || m.ny < 0 ||
        m.values.size() != static_cast<size_t>(m.nx) * static_cast<size_t>(m.ny)) {
      throw std::invalid_argument(
          fmt::format("RenderPlanReport: dexterity[{}] '{}': {} values for a {} x {} grid", k,
                      m.title, m.values.size(), m.nx, m.ny));
    }
  }

  IdSource ids;
  MeshCache meshes;
  PlanContext ctx{scene, plan, input, {}, &ids, &meshes};
  for (size_t r = 0; r < scene.robots.size(); ++r) {
    ctx.X_WB.push_back(planner::BasePose(scene, plan.placement, static_cast<int>(r)));
  }

  const bool feasible = plan.status == planner::PlanStatus::kFeasible;
  const std::string name = scene.name.empty() ? std::string("(unnamed scene)") : scene.name;
  std::string html;
  html.reserve(1 << 20);
  html += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  html +=
      "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; style-src "
      "'unsafe-inline'; img-src data:\">\n";
  html += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  html += "<meta name=\"generator\" content=\"roboplace " + HtmlEscape(input.version) + "\">\n";
  html += "<title>Plan report: " + HtmlEscape(name) + "</title>\n<style>\n" +
          PageCss(ctx.num_robots()) + "\n</style>\n</head>\n<body>\n<main>\n";
  html += "<header><h1>Plan report: " + HtmlEscape(name) + " " +
          (feasible ? std::string("<span class=\"badge pass\">✓ FEASIBLE</span>")
                    : std::string("<span class=\"badge fail\">✗ INFEASIBLE</span>")) +
          "</h1>";
  html += fmt::format("<p>{} robot(s), {} trajectory(ies)", scene.robots.size(),
                      scene.trajectories.size());
  if (!scene.source.empty())
    html += " · <span class=\"mono\">" + HtmlEscape(scene.source) + "</span>";
  html += " · roboplace " + HtmlEscape(input.version.empty() ? "?" : input.version) + "</p>";
  html +=
      "<nav><a href=\"#summary\">Summary</a><a href=\"#top-view\">Top view</a>"
      "<a href=\"#trajectories\">Trajectories</a><a href=\"#convergence\">Convergence</a>"
      "<a href=\"#clearance\">Clearance</a><a href=\"#dexterity\">Dexterity</a>"
      "<a href=\"#robustness\">Robustness</a><a href=\"#traceability\">Traceability</a>"
      "</nav></header>\n";
  html += SummarySection(ctx) + "\n";
  html += TopViewSection(ctx) + "\n";
  html += TrajectoriesSection(ctx) + "\n";
  html += ConvergenceSection(ctx) + "\n";
  html += ClearanceSection(ctx) + "\n";
  html += DexteritySection(ctx) + "\n";
  html += RobustnessSection(ctx) + "\n";
  html += TraceabilitySection(ctx) + "\n";
  html += "<footer><p class=\"note\">Generated by roboplace " + HtmlEscape(input.version) +
          ". This page is self-contained: no scripts, no network access.</p></footer>\n";
  html += "</main>\n</body>\n</html>\n";
  return html;
}

}  // namespace roboplace::report
