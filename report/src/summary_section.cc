// The report's summary: status, Q and its terms, the robots, the execution check.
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

}  // namespace roboplace::report::internal
