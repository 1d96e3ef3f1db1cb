// The reports of the paper's studies: Monte Carlo over patient poses, Fig. 4 and Fig. 2.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

#include "drawing.h"
#include "format.h"
#include "plots.h"
#include "roboplace/planner/placement.h"
#include "roboplace/report/report.h"
#include "roboplace/report/sweep_report.h"
#include "svg.h"
#include "sweep_page.h"

namespace roboplace::report {
namespace {

using internal::AxisSpec;
using internal::E;
using internal::Figure;
using internal::FiniteRange;
using internal::Fixed;
using internal::Histogram;
using internal::IdSource;
using internal::kFail;
using internal::kNaN;
using internal::kPass;
using internal::Kpi;
using internal::PaddedRange;
using internal::PageEnd;
using internal::PageStart;
using internal::PlotFrame;
using internal::RobotColour;
using internal::Td;
using planner::FormatNumber;

const planner::PoseRecord* EntryPose(const planner::PlanResult& plan, int trajectory, int r) {
  if (trajectory >= static_cast<int>(plan.trajectories.size())) return nullptr;
  for (const planner::PoseRecord& pose : plan.trajectories[trajectory].poses) {
    if (pose.robot == r && pose.reachable && pose.at_entry) return &pose;
  }
  return nullptr;
}

// The robots of a plan at trajectory `t` in one view over a shared extent.
std::string RobotsViewSvg(const planner::Scene& scene, const planner::PlanResult& plan, int t,
                          internal::View view, const internal::Bounds2& extent,
                          const std::string& label) {
  using internal::Body;
  std::vector<Body> bodies = internal::EnvironmentBodies(scene, view);
  std::vector<internal::RobotFigure> figures;
  for (int r = 0; r < static_cast<int>(scene.robots.size()); ++r) {
    if (r >= static_cast<int>(plan.placement.base_xy.size())) break;
    const planner::PoseRecord* pose = EntryPose(plan, t, r);
    if (pose == nullptr) continue;
    const Isometry3 X_WB = planner::BasePose(scene, plan.placement, r);
    internal::RobotFigure figure =
        internal::PoseFigure(*scene.robots[r].robot, scene.robots[r].name, X_WB, pose->q, view,
                             fmt::format("r{} lk", r), fmt::format("r{} tl", r));
    for (Body& body : figure.bodies) bodies.push_back(body);
    figures.push_back(std::move(figure));
  }
  std::stable_sort(bodies.begin(), bodies.end(),
                   [](const Body& a, const Body& b) { return a.depth < b.depth; });
  svg::Builder b(300, 260);
  const svg::Viewport vp(extent.u_min, extent.u_max, extent.v_min, extent.v_max, 8, 8, 284, 244,
                         true);
  for (const Body& body : bodies) {
    std::vector<svg::Point> outline;
    for (const Vector2& p : body.outline) outline.push_back(vp.Map(p.x(), p.y()));
    b.BeginGroup();
    b.Polygon(outline, svg::Style().Class(body.css_class));
    b.Title(body.name);
    b.EndGroup();
  }
  for (const internal::RobotFigure& figure : figures) {
    std::vector<svg::Point> skeleton;
    for (const Vector2& p : figure.skeleton) skeleton.push_back(vp.Map(p.x(), p.y()));
    b.Polyline(skeleton, svg::Style().Class("skel"));
    b.Circle(vp.Map(figure.j5.x(), figure.j5.y()), 3, svg::Style().Class("j5"));
  }
  if (t < static_cast<int>(scene.trajectories.size())) {
    const Vector2 e = internal::Project(view, scene.X_WP * scene.trajectories[t].p_PE);
    const Vector2 g = internal::Project(view, scene.X_WP * scene.trajectories[t].p_PG);
    b.Line(vp.Map(e.x(), e.y()), vp.Map(g.x(), g.y()), svg::Style().Class("tline"));
  }
  return b.Finish(label);
}

internal::Bounds2 Fig2Extent(const planner::Scene& scene, const planner::Fig2Result& result,
                             internal::View view) {
  internal::Bounds2 extent;
  for (const planner::Fig2Case& c : result.cases) {
    for (int r = 0; r < static_cast<int>(scene.robots.size()); ++r) {
      if (r >= static_cast<int>(c.plan.placement.base_xy.size())) break;
      const planner::PoseRecord* pose = EntryPose(c.plan, 0, r);
      if (pose == nullptr) continue;
      const Isometry3 X_WB = planner::BasePose(scene, c.plan.placement, r);
      const internal::RobotFigure figure = internal::PoseFigure(
          *scene.robots[r].robot, scene.robots[r].name, X_WB, pose->q, view, "", "");
      for (const internal::Body& body : figure.bodies) extent.Add(body.outline);
      extent.Add(figure.skeleton);
    }
  }
  for (const planner::Trajectory& t : scene.trajectories) {
    extent.Add(internal::Project(view, scene.X_WP * t.p_PE));
  }
  if (extent.empty()) {
    extent.Add(Vector2(-1, -1));
    extent.Add(Vector2(1, 1));
  }
  extent.Pad(0.05);
  return extent;
}

}  // namespace

std::string RenderMonteCarloReport(const MonteCarloReportInput& input) {
  std::vector<planner::MonteCarloRow> rows = input.rows;
  std::sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  const planner::MonteCarloSummary s = planner::SummarizeMonteCarlo(rows);
  IdSource ids;
  const std::string name = input.scene_name.empty() ? "(unnamed scene)" : input.scene_name;
  std::string subtitle = fmt::format("{} random patient poses", s.samples);
  if (input.options != nullptr) {
    const planner::MonteCarloOptions& o = *input.options;
    subtitle += fmt::format(
        " · height {} to {} mm, roll {} to {}°, pitch {} to {}°, yaw {} to {}° · seed {}",
        Fixed(o.height_min * 1000, 0), Fixed(o.height_max * 1000, 0),
        Fixed(RadToDeg(o.roll_min), 0), Fixed(RadToDeg(o.roll_max), 0),
        Fixed(RadToDeg(o.pitch_min), 0), Fixed(RadToDeg(o.pitch_max), 0),
        Fixed(RadToDeg(o.yaw_min), 0), Fixed(RadToDeg(o.yaw_max), 0), o.seed);
  }
  std::string html = PageStart("Monte Carlo study: " + name, E(subtitle),
                               static_cast<int>(input.robots.size()), input.version);
  html += "<section id=\"summary\"><h2>Summary</h2><div class=\"kpis\">";
  html += Kpi(internal::Percent(s.execution_rate, 1),
              fmt::format("execution rate ({} of {} trajectories)", s.executed, s.trajectories),
              s.execution_rate >= 0.95 ? "ok" : "bad");
  html +=
      Kpi(fmt::format("{} / {}", s.fully_executed, s.samples),
          "poses whose every trajectory executes", s.fully_executed == s.samples ? "ok" : "bad");
  html += Kpi(fmt::format("{} / {}", s.feasible, s.samples), "poses with a feasible plan",
              s.feasible == s.samples ? "ok" : "bad");
  html += Kpi(std::to_string(s.collisions), "trajectories failing by collision",
              s.collisions == 0 ? "ok" : "bad");
  html += Kpi(internal::Mm(s.min_clearance), "smallest clearance, verified plans",
              s.min_clearance > 0 ? "ok" : "bad");
  html += Kpi(Fixed(s.plan_time.median, 2) + " s", "median planning time per pose (1 thread)");
  html +=
      "</div><p class=\"note\">The paper (section 3.2): \"a very high execution rate for all "
      "phantom trajectories\" and no collisions for executed trajectories.</p></section>\n";

  html += "<section id=\"failures\"><h2>Failures by reason</h2>";
  if (s.failures.empty()) {
    html += "<p>None: every trajectory of every pose executed.</p>";
  } else {
    html += "<table><thead><tr><th>reason</th><th>count</th></tr></thead><tbody>";
    for (const auto& [reason, count] : s.failures) {
      html += "<tr><td>" + E(reason) + "</td>" + Td(std::to_string(count)) + "</tr>";
    }
    html +=
        "</tbody></table><p class=\"note\">Per trajectory (first failure of its check); an "
        "infeasible plan counts once as \"plan infeasible\".</p>";
  }
  html += "</section>\n";

  std::vector<double> clearance, j5, plan_time, heights, yaws;
  for (const auto& row : rows) {
    clearance.push_back(row.min_clearance);
    j5.push_back(row.min_j5_distance);
    plan_time.push_back(row.plan_seconds);
  }
  html += "<section id=\"histograms\" class=\"page\"><h2>Distributions</h2><div class=\"figs\">";
  html += Figure(Histogram(clearance, 1000.0, "smallest clearance per pose, mm", &ids),
                 "Smallest full-link clearance of each verified plan.");
  html += Figure(Histogram(j5, 1000.0, "smallest J5 distance per pose, mm", &ids),
                 "Smallest distance between the joint-5 origins along every insertion.");
  html += Figure(Histogram(plan_time, 1.0, "planning time per pose, s", &ids),
                 "Wall time of the optimizer, one thread per pose.");
  // Poses: yaw against height, marked by outcome.
  {
    svg::Builder b(480, 250);
    std::vector<double> hs, ys;
    for (const auto& row : rows) {
      hs.push_back(row.height * 1000.0);
      ys.push_back(row.yaw_deg);
    }
    const auto [h_lo, h_hi] = PaddedRange(FiniteRange(hs).first, FiniteRange(hs).second);
    const auto [y_lo, y_hi] = PaddedRange(FiniteRange(ys).first, FiniteRange(ys).second);
    PlotFrame frame(&b, 58, 10, 405, 190, AxisSpec{y_lo, y_hi, false, "patient yaw, °"},
                    AxisSpec{h_lo, h_hi, false, "height offset, mm"}, ids.Next("clip"));
    for (const auto& row : rows) {
      const svg::Point p = frame.Map(row.yaw_deg, row.height * 1000.0);
      b.BeginGroup();
      if (!row.feasible) {
        b.Line({p.x - 3.5, p.y - 3.5}, {p.x + 3.5, p.y + 3.5},
               svg::Style().Stroke(kFail).StrokeWidth(1.6));
        b.Line({p.x - 3.5, p.y + 3.5}, {p.x + 3.5, p.y - 3.5},
               svg::Style().Stroke(kFail).StrokeWidth(1.6));
      } else if (row.executed < row.trajectories) {
        b.Circle(p, 3.5, svg::Style().Fill("#ffffff").Stroke(kFail).StrokeWidth(1.4));
      } else {
        b.Circle(p, 3, svg::Style().Fill(kPass).FillOpacity(0.75));
      }
      b.Title(fmt::format("pose {}: height {} mm, yaw {}°: {} of {} executed{}", row.id,
                          Fixed(row.height * 1000, 1), Fixed(row.yaw_deg, 1), row.executed,
                          row.trajectories, row.failures.empty() ? "" : "; " + row.failures));
      b.EndGroup();
    }
    html += Figure(b.Finish("Patient poses and outcomes"),
                   "Each pose: green, every trajectory executes; orange ring, some fail; cross, "
                   "no feasible plan.");
  }
  html += "</div></section>\n";

  html += "<section id=\"poses\" class=\"page\"><h2>Poses that did not fully execute</h2>";
  std::string table;
  int shown = 0;
  for (const auto& row : rows) {
    if (row.feasible && row.executed == row.trajectories) continue;
    if (++shown > 500) break;
    table += "<tr>" + Td(std::to_string(row.id)) + Td(Fixed(row.height * 1000, 1)) +
             Td(Fixed(row.roll_deg, 1)) + Td(Fixed(row.pitch_deg, 1)) + Td(Fixed(row.yaw_deg, 1)) +
             Td(fmt::format("{}/{}", row.executed, row.trajectories)) + Td(E(row.failures), "") +
             Td(E(row.reason), "") + "</tr>";
  }
  if (table.empty()) {
    html += "<p>None.</p>";
  } else {
    html +=
        "<table><thead><tr><th>pose</th><th>height mm</th><th>roll °</th><th>pitch °</th>"
        "<th>yaw °</th><th>executed</th><th>failures</th><th>reason</th></tr></thead><tbody>" +
        table + "</tbody></table>";
    if (shown > 500) html += "<p class=\"note\">The first 500 are listed.</p>";
  }
  html += "</section>\n";
  html += PageEnd(input.version, input.generated_by);
  return html;
}

std::string RenderFig4Report(const Fig4ReportInput& input) {
  if (input.result == nullptr) throw std::invalid_argument("RenderFig4Report: result is required");
  const planner::Fig4Result& r = *input.result;
  const int robots = static_cast<int>(r.robots.size());
  IdSource ids;
  const std::string name = input.scene_name.empty() ? "(unnamed scene)" : input.scene_name;
  std::string html = PageStart(
      "Fig. 4 study: " + name,
      fmt::format("Effect of the separation criterion on the condition number · {} trajectories "
                  "from {} patient poses",
                  r.trajectories.size(), r.samples),
      robots, input.version);
  html += "<section id=\"summary\"><h2>Result</h2><div class=\"kpis\">";
  html += Kpi(Fixed(r.mean_deterioration, 1) + " %",
              "mean deterioration of the scaled condition number (paper: about 35 %)");
  html += Kpi(Fixed(r.mean_raw_deterioration, 1) + " %", "same on the raw condition number c");
  html += Kpi(Fixed(r.mean_minmax_deterioration, 1) + " %",
              "same with min-max scaling over the study's values");
  html += Kpi(std::to_string(r.trajectories.size()), "trajectories compared",
              r.trajectories.size() >= 30 ? "ok" : "bad");
  html += Kpi(std::to_string(r.infeasible_plans), "infeasible plans (left out)",
              r.infeasible_plans == 0 ? "ok" : "bad");
  html += "</div>";
  html += fmt::format(
      "<p>Without separation: k = ({}, {}, {}); with separation: k = ({}, {}, {}). The condition "
      "number of a robot on a trajectory is the mean over its poses there; it is scaled as "
      "1 − 1/c (0 = isotropic, 1 = singular; lower is better). Deterioration = (mean with − "
      "mean without) / mean without.</p>",
      FormatNumber(r.without.k1), FormatNumber(r.without.k2), FormatNumber(r.without.k3),
      FormatNumber(r.with.k1), FormatNumber(r.with.k2), FormatNumber(r.with.k3));
  html +=
      "<table><thead><tr><th>robot</th><th>mean 1 − 1/c without</th><th>with</th>"
      "<th>deterioration</th><th>mean c without</th><th>with</th><th>deterioration</th></tr>"
      "</thead><tbody>";
  for (int k = 0; k < robots; ++k) {
    html += "<tr><td>" + fmt::format("C{} ", k + 1) + E(r.robots[k]) + "</td>" +
            Td(Fixed(r.scaled_without[k], 4)) + Td(Fixed(r.scaled_with[k], 4)) +
            Td(Fixed(r.deterioration[k], 1) + " %") + Td(Fixed(r.raw_without[k], 3)) +
            Td(Fixed(r.raw_with[k], 3)) + Td(Fixed(r.raw_deterioration[k], 1) + " %") + "</tr>";
  }
  html += "</tbody></table>";
  if (!r.mean_j5_without.empty() && !r.mean_j5_with.empty()) {
    html += "<p>Mean J5 distance at the entries: " + internal::Mm(r.mean_j5_without[0]) +
            " without separation, " + internal::Mm(r.mean_j5_with[0]) + " with.</p>";
  }
  html += "</section>\n";

  // The paper's Fig. 3 (separation avoids collision) read off the same plans, each verified.
  html +=
      "<section id=\"fig3\"><h2>Fig. 3: the plans verified</h2><table><thead><tr>"
      "<th>plans</th><th>verified</th><th>trajectories executed</th><th>mean J5</th>"
      "<th>min J5</th><th>min clearance</th><th>pair</th><th>colliding trajectories</th>"
      "</tr></thead><tbody>";
  for (const planner::Fig3Reading* f : {&r.fig3_without, &r.fig3_with}) {
    html +=
        "<tr>" + Td(f == &r.fig3_without ? "without separation" : "with separation", "") +
        Td(fmt::format("{} of {}", f->verified, f->plans), f->verified == f->plans ? "" : "bad") +
        Td(fmt::format("{} of {}", f->executed, f->trajectories)) +
        Td(internal::Mm(f->mean_j5_distance)) + Td(internal::Mm(f->min_j5_distance)) +
        Td(internal::Mm(f->min_clearance.distance), f->min_clearance.distance > 0.0 ? "" : "bad") +
        Td(E(f->min_clearance.body_a + " – " + f->min_clearance.body_b), "") +
        Td(fmt::format("{} ({} between the robots)", f->collisions, f->robot_collisions),
           f->collisions == 0 ? "" : "bad") +
        "</tr>";
  }
  html +=
      "</tbody></table><p class=\"note\">Each feasible plan is simulated trajectory by "
      "trajectory (the guide holds at the entry, the instrument inserts linearly, every link of "
      "both robots, the tools and the environment checked). A colliding trajectory has two "
      "checked bodies touching or overlapping at some sample. The paper's Fig. 3: without the "
      "separation criterion the robots collide.</p></section>\n";

  html += "<section id=\"chart\" class=\"page\"><h2>Fig. 4</h2>";
  if (r.trajectories.empty()) {
    html += "<p class=\"na\">No trajectory where both plans are feasible.</p>";
  } else {
    const int n = static_cast<int>(r.trajectories.size());
    double top = 0.0;
    for (const auto& t : r.trajectories) {
      for (int k = 0; k < robots; ++k) {
        top = std::max({top, planner::ScaledConditionNumber(t.c_without[k]),
                        planner::ScaledConditionNumber(t.c_with[k])});
      }
    }
    svg::Builder b(760, 360);
    PlotFrame frame(&b, 60, 12, 560, 290, AxisSpec{0.5, n + 0.5, false, "trajectory"},
                    AxisSpec{0.0, top > 0.5 ? 1.0 : std::max(0.1, top * 1.15), false,
                             "scaled condition number 1 − 1/c (lower is better)"},
                    ids.Next("clip"));
    for (int k = 0; k < robots; ++k) {
      for (int with = 0; with < 2; ++with) {
        std::vector<svg::Point> line;
        for (int i = 0; i < n; ++i) {
          const double c = with ? r.trajectories[i].c_with[k] : r.trajectories[i].c_without[k];
          line.push_back(frame.Map(i + 1, planner::ScaledConditionNumber(c)));
        }
        svg::Style style = svg::Style().Stroke(RobotColour(k)).StrokeWidth(1.6).Fill("none");
        if (with) style.Dash("5 3");
        b.Polyline(line, style);
        for (const svg::Point& p : line) {
          b.Circle(p, 2.2,
                   svg::Style()
                       .Fill(with ? "#ffffff" : RobotColour(k))
                       .Stroke(RobotColour(k))
                       .StrokeWidth(1));
        }
      }
      const double y = 24 + 36 * k;
      b.Line({632, y}, {656, y}, svg::Style().Stroke(RobotColour(k)).StrokeWidth(1.6));
      b.Text({660, y + 4}, fmt::format("C{}", k + 1), svg::TextStyle().Size(11));
      b.Line({632, y + 16}, {656, y + 16},
             svg::Style().Stroke(RobotColour(k)).StrokeWidth(1.6).Dash("5 3"));
      b.Text({660, y + 20}, fmt::format("C{}d", k + 1), svg::TextStyle().Size(11));
    }
    html += "<div class=\"figs\">" +
            Figure(b.Finish("Scaled condition number with and without separation"),
                   "As the paper's Fig. 4: C1, C2 the condition number of each robot without the "
                   "separation criterion (k3 = 0), C1d, C2d with it (the scene's weights); "
                   "trajectories in sample order.") +
            "</div>";
  }
  html += "</section>\n";

  html +=
      "<section id=\"trajectories\" class=\"page\"><h2>Every trajectory</h2><table><thead>"
      "<tr><th>#</th><th>pose</th><th>trajectory</th>";
  for (int k = 0; k < robots; ++k) {
    html += fmt::format("<th>c{0} without</th><th>c{0} with</th>", k + 1);
  }
  html += "</tr></thead><tbody>";
  for (std::size_t i = 0; i < r.trajectories.size(); ++i) {
    const planner::Fig4Trajectory& t = r.trajectories[i];
    html +=
        "<tr>" + Td(std::to_string(i + 1)) + Td(std::to_string(t.sample)) + Td(E(t.trajectory), "");
    for (int k = 0; k < robots; ++k)
      html += Td(Fixed(t.c_without[k], 3)) + Td(Fixed(t.c_with[k], 3));
    html += "</tr>";
  }
  html += "</tbody></table></section>\n";
  html += PageEnd(input.version, input.generated_by);
  return html;
}

std::string RenderFig2Report(const Fig2ReportInput& input) {
  if (input.scene == nullptr || input.result == nullptr) {
    throw std::invalid_argument("RenderFig2Report: scene and result are required");
  }
  const planner::Scene& scene = *input.scene;
  const planner::Fig2Result& result = *input.result;
  const int robots = static_cast<int>(scene.robots.size());
  const std::string name = scene.name.empty() ? "(unnamed scene)" : scene.name;
  std::string html = PageStart(
      "Fig. 2 study: " + name,
      "Optimal placements for the individual criteria: a) condition number, b) joint-limit "
      "avoidance, c) both (no separation)",
      robots, input.version);
  html +=
      "<section id=\"summary\"><h2>Base-to-target distances</h2><table><thead><tr>"
      "<th>case</th><th>k1</th><th>k2</th><th>k3</th><th>plan</th><th>verified</th>"
      "<th>executed</th><th>min clearance</th>";
  for (int r = 0; r < robots; ++r) {
    html += "<th>c " + E(scene.robots[r].name) + "</th><th>phi " + E(scene.robots[r].name) +
            "</th><th>distance " + E(scene.robots[r].name) + "</th><th>horizontal</th>";
  }
  html += "</tr></thead><tbody>";
  for (const planner::Fig2Case& c : result.cases) {
    const bool feasible = c.plan.status == planner::PlanStatus::kFeasible;
    html += "<tr><td>" + E(c.label) + "</td>" + Td(E(FormatNumber(c.weights.k1))) +
            Td(E(FormatNumber(c.weights.k2))) + Td(E(FormatNumber(c.weights.k3))) +
            Td(feasible ? "feasible" : "infeasible", feasible ? "" : "bad") +
            Td(c.check.verified ? "yes" : "no", c.check.verified ? "" : "bad") +
            Td(fmt::format("{} of {}", c.check.executed, c.check.trajectories)) +
            Td(internal::Mm(c.check.min_clearance.distance) +
                   (feasible ? " (" + E(c.check.min_clearance.body_a) + " – " +
                                   E(c.check.min_clearance.body_b) + ")"
                             : ""),
               "");
    for (int r = 0; r < robots; ++r) {
      const double cr = r < static_cast<int>(c.plan.cost.c.size()) ? c.plan.cost.c[r] : kNaN;
      const double pr = r < static_cast<int>(c.plan.cost.phi.size()) ? c.plan.cost.phi[r] : kNaN;
      html += Td(Fixed(cr, 3)) + Td(Fixed(pr, 3)) +
              Td(internal::Mm(
                  r < static_cast<int>(c.mean_distance.size()) ? c.mean_distance[r] : kNaN, 0)) +
              Td(internal::Mm(r < static_cast<int>(c.mean_horizontal_distance.size())
                                  ? c.mean_horizontal_distance[r]
                                  : kNaN,
                              0));
    }
    html += "</tr>";
  }
  html +=
      "</tbody></table><p class=\"note\">Distance: mean over each robot's poses of the "
      "distance from its base origin to the tool point (entry; entry and target for the "
      "insertion robot). The paper: a) puts the targets close to the base, b) far from it "
      "(stretched arm), c) in between.</p></section>\n";
  html += "<section id=\"pictures\" class=\"page\"><h2>The three placements</h2>";
  if (scene.trajectories.empty()) {
    html += "<p class=\"na\">The scene has no trajectory.</p>";
  } else {
    const internal::Bounds2 side = Fig2Extent(scene, result, internal::View::kSide);
    const internal::Bounds2 top = Fig2Extent(scene, result, internal::View::kTop);
    for (const planner::Fig2Case& c : result.cases) {
      html += "<h3>" + E(c.label) + "</h3><div class=\"figs\">";
      html += Figure(
          RobotsViewSvg(scene, c.plan, 0, internal::View::kSide, side, "Side view of " + c.label),
          "Side view (x right, z up) at the entry of " + E(scene.trajectories[0].name) + ".");
      html += Figure(
          RobotsViewSvg(scene, c.plan, 0, internal::View::kTop, top, "Top view of " + c.label),
          "Top view (x right, y up), same pose.");
      html += "</div>";
    }
  }
  html += "</section>\n";
  html += PageEnd(input.version, input.generated_by);
  return html;
}

}  // namespace roboplace::report
