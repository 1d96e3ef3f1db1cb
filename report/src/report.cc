#include "roboplace/report/report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "format.h"
#include "plan_html.h"
#include "sections.h"
#include "svg.h"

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
