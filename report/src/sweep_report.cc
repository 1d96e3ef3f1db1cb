#include "roboplace/report/sweep_report.h"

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
#include "roboplace/report/svg.h"

namespace roboplace::report {
namespace {

using internal::AxisSpec;
using internal::Fixed;
using internal::IdSource;
using internal::PlotFrame;
using internal::RobotColour;
using planner::FormatNumber;
using planner::SweepRow;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr const char* kGrey = "#9a9a9a";
constexpr const char* kFail = "#b84a00";
constexpr const char* kPass = "#007a5a";

std::string E(std::string_view text) { return HtmlEscape(text); }

double MeanOf(const std::vector<double>& values) {
  if (values.empty()) return kNaN;
  double sum = 0.0;
  for (double v : values) sum += v;
  return sum / static_cast<double>(values.size());
}

std::string RobotName(const std::vector<std::string>& robots, int r) {
  return r < static_cast<int>(robots.size()) ? robots[r] : fmt::format("robot {}", r + 1);
}

std::pair<double, double> FiniteRange(const std::vector<double>& values) {
  double lo = kInf, hi = -kInf;
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  return {lo, hi};
}

std::pair<double, double> Padded(double lo, double hi) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) return {0.0, 1.0};
  if (hi - lo < 1e-12 * std::max(1.0, std::abs(hi))) {
    const double pad = std::max(1e-6, 0.1 * std::abs(hi));
    return {lo - pad, hi + pad};
  }
  const double pad = 0.06 * (hi - lo);
  return {lo - pad, hi + pad};
}

std::string PageCss(int robots) {
  std::string css =
      R"(:root{--ink:#1b1b1b;--muted:#595959;--line:#d4d4d4;--pass:#007a5a;--fail:#b84a00}
*{box-sizing:border-box}
body{margin:0;background:#fff;color:var(--ink);font:14px/1.45 system-ui,-apple-system,"Segoe UI",Roboto,"Helvetica Neue",Arial,"Noto Sans","Liberation Sans",sans-serif}
main{max-width:1080px;margin:0 auto;padding:12px 20px 40px}
header h1{font-size:24px;margin:10px 0 2px}
header p{margin:2px 0;color:var(--muted)}
h2{font-size:19px;margin:30px 0 10px;padding-bottom:3px;border-bottom:2px solid #333}
h3{font-size:15.5px;margin:18px 0 6px}
table{border-collapse:collapse;font-size:12.5px;margin:6px 0 12px}
th,td{border-bottom:1px solid var(--line);padding:2px 7px;text-align:left;vertical-align:middle}
th{background:#f2f2f2;font-weight:600}
td.n{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}
td.bad{color:var(--fail);font-weight:600}
tr.front td{background:#fff6df}
.kpis{display:grid;grid-template-columns:repeat(auto-fill,minmax(165px,1fr));gap:8px;margin:8px 0}
.kpi{border:1px solid var(--line);border-left:4px solid #888;border-radius:3px;padding:5px 10px}
.kpi.ok{border-left-color:var(--pass)}.kpi.bad{border-left-color:var(--fail)}
.kpi b{display:block;font-size:20px;font-variant-numeric:tabular-nums}
.kpi span{display:block;color:var(--muted);font-size:12px;line-height:1.3}
.na{color:var(--muted);font-style:italic;border-left:3px solid #aaa;background:#f6f6f6;padding:4px 10px}
.note,.meta{color:var(--muted);font-size:12.5px}
.mono{font-family:ui-monospace,"SFMono-Regular",Menlo,Consolas,"Liberation Mono",monospace;font-size:12px;word-break:break-all}
.figs{display:flex;flex-wrap:wrap;gap:12px;align-items:flex-start}
figure{margin:0}
figcaption{font-size:12px;color:var(--muted);margin-top:2px;max-width:620px}
svg{max-width:100%;height:auto}
svg .tick{fill:#444}
svg .lbl{fill:#222;paint-order:stroke;stroke:#fff;stroke-width:3px;stroke-linejoin:round}
.plotbg{fill:#fff}.frame{fill:none;stroke:#777;stroke-width:1}.grid{stroke:#e6e6e6;stroke-width:1}
.tri{fill:none;stroke:#555;stroke-width:1.2}.trigrid{stroke:#e3e3e3;stroke-width:1}
.env{fill:#dedede;stroke:#8a8a8a;stroke-width:.8}
.tline{stroke:#111;stroke-width:1.6}
.skel{fill:none;stroke:#222;stroke-width:1;stroke-opacity:.75}
.j5{fill:#fff;stroke:#111;stroke-width:1.4}
.bar{fill:#5b7fa6}
)";
  for (int r = 0; r < std::max(1, robots); ++r) {
    css += fmt::format(
        ".r{0}{{stroke:{1};fill:{1}}}.r{0}.lk{{fill-opacity:.22;stroke-width:1.2}}"
        ".r{0}.tl{{fill-opacity:.75;stroke-width:.8}}\n",
        r, RobotColour(r));
  }
  css += R"(@media print{
@page{size:A4;margin:12mm}
body{font-size:10pt}
main{max-width:none;padding:0}
section.page{break-before:page}
h2,h3{break-after:avoid}
figure,table,.kpis{break-inside:avoid}
})";
  return css;
}

std::string PageStart(const std::string& title, const std::string& subtitle_html, int robots,
                      const std::string& version) {
  std::string html = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  html +=
      "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; style-src "
      "'unsafe-inline'; img-src data:\">\n";
  html += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  html += "<meta name=\"generator\" content=\"roboplace " + E(version) + "\">\n";
  html += "<title>" + E(title) + "</title>\n<style>\n" + PageCss(robots) +
          "\n</style>\n</head>\n<body>\n<main>\n";
  html += "<header><h1>" + E(title) + "</h1><p>" + subtitle_html + "</p></header>\n";
  return html;
}

std::string PageEnd(const std::string& version, const std::string& generated_by) {
  std::string html =
      "<footer><p class=\"note\">Generated by roboplace " + E(version.empty() ? "?" : version);
  if (!generated_by.empty()) {
    html += " with <span class=\"mono\">" + E(generated_by) + "</span>";
  }
  html += ". This page is self-contained: no scripts, no network access.</p></footer>\n";
  html += "</main>\n</body>\n</html>\n";
  return html;
}

std::string Kpi(const std::string& value, const std::string& label, const std::string& cls = "") {
  return "<div class=\"kpi" + (cls.empty() ? "" : " " + cls) + "\"><b>" + value + "</b><span>" +
         label + "</span></div>";
}

std::string Figure(const std::string& svg, const std::string& caption_html) {
  return "<figure>" + svg + "<figcaption>" + caption_html + "</figcaption></figure>";
}

std::string Td(const std::string& text, const std::string& cls = "n") {
  return "<td class=\"" + cls + "\">" + text + "</td>";
}

// A horizontal viridis colour bar with its end values.
void ColourBar(svg::Builder* b, double left, double top, double width, double lo, double hi,
               const std::string& label) {
  constexpr int kSteps = 48;
  const double w = width / kSteps;
  for (int i = 0; i < kSteps; ++i) {
    const double t = (i + 0.5) / kSteps;
    b->Rect(left + i * w, top, w + 0.2, 10,
            svg::Style().Fill(internal::HexColour(internal::Viridis(t))));
  }
  b->Rect(left, top, width, 10, svg::Style().Class("frame"));
  b->Text({left, top + 23}, Fixed(lo, 4), svg::TextStyle().Size(10).Class("tick"));
  b->Text({left + width, top + 23}, Fixed(hi, 4),
          svg::TextStyle().Size(10).Anchor("end").Class("tick"));
  b->Text({left + width / 2, top + 23}, label,
          svg::TextStyle().Size(11).Anchor("middle").Class("lbl"));
}

// Histogram of the finite values; `scale` converts them for display (e.g. m to mm).
std::string Histogram(const std::vector<double>& raw, double scale, const std::string& label,
                      IdSource* ids, int bins = 20) {
  std::vector<double> values;
  for (double v : raw) {
    if (std::isfinite(v)) values.push_back(v * scale);
  }
  if (values.empty()) return "<p class=\"na\">No values.</p>";
  auto [lo, hi] = FiniteRange(values);
  if (hi - lo < 1e-12) {
    lo -= 0.5;
    hi += 0.5;
  }
  std::vector<int> counts(bins, 0);
  for (double v : values) {
    const int k = std::clamp(static_cast<int>((v - lo) / (hi - lo) * bins), 0, bins - 1);
    ++counts[k];
  }
  const int top = *std::max_element(counts.begin(), counts.end());
  svg::Builder b(480, 250);
  PlotFrame frame(&b, 58, 10, 405, 190, AxisSpec{lo, hi, false, label},
                  AxisSpec{0.0, top * 1.1 + 0.5, false, "count"}, ids->Next("clip"));
  for (int k = 0; k < bins; ++k) {
    if (counts[k] == 0) continue;
    const svg::Point a = frame.Map(lo + (hi - lo) * k / bins, counts[k]);
    const svg::Point c = frame.Map(lo + (hi - lo) * (k + 1) / bins, 0.0);
    b.BeginGroup();
    b.Rect(a.x + 0.5, a.y, std::max(0.5, c.x - a.x - 1.0), c.y - a.y, svg::Style().Class("bar"));
    b.Title(fmt::format("{} to {}: {}", Fixed(lo + (hi - lo) * k / bins, 3),
                        Fixed(lo + (hi - lo) * (k + 1) / bins, 3), counts[k]));
    b.EndGroup();
  }
  return b.Finish("Histogram of " + label);
}

// ---- Sweep -----------------------------------------------------------------------------------

bool LowerIsBetter(const std::string& metric) {
  return metric == "Q" || metric == "c" || metric == "phi" || metric == "e";
}

std::string MetricLabel(const std::string& metric) {
  static const std::map<std::string, std::string> kLabels = {
      {"Q", "Q (its weights differ per point)"},
      {"c", "mean condition number c"},
      {"phi", "mean joint-limit term phi"},
      {"e", "separation e (1/m)"},
      {"min_j5_distance", "smallest J5 distance (m)"},
      {"min_clearance", "smallest clearance (m)"},
      {"execution_rate", "execution rate"}};
  const auto it = kLabels.find(metric);
  return it == kLabels.end() ? metric : it->second;
}

std::string KText(const SweepRow& row) {
  return fmt::format("({}, {}, {})", FormatNumber(row.k1), FormatNumber(row.k2),
                     FormatNumber(row.k3));
}

// Smallest spacing between distinct k values: the grid step, for the marker size.
double GridStep(const std::vector<SweepRow>& rows) {
  double step = 1.0;
  for (int k = 0; k < 3; ++k) {
    std::vector<double> values;
    for (const SweepRow& row : rows) values.push_back(k == 0 ? row.k1 : k == 1 ? row.k2 : row.k3);
    std::sort(values.begin(), values.end());
    for (std::size_t i = 1; i < values.size(); ++i) {
      if (values[i] - values[i - 1] > 1e-9) step = std::min(step, values[i] - values[i - 1]);
    }
  }
  return step;
}

std::string TernarySvg(const SweepReportInput& input) {
  svg::Builder b(640, 590);
  const svg::Point A{70, 500}, B{570, 500}, C{320, 500 - 500 * std::sqrt(3.0) / 2.0};
  const auto map = [&](double k1, double k2, double k3) {
    return svg::Point{k1 * A.x + k2 * B.x + k3 * C.x, k1 * A.y + k2 * B.y + k3 * C.y};
  };
  for (int i = 1; i < 10; ++i) {
    const double t = i / 10.0;
    b.Line(map(t, 1 - t, 0), map(t, 0, 1 - t), svg::Style().Class("trigrid"));
    b.Line(map(1 - t, t, 0), map(0, t, 1 - t), svg::Style().Class("trigrid"));
    b.Line(map(1 - t, 0, t), map(0, 1 - t, t), svg::Style().Class("trigrid"));
  }
  const std::vector<svg::Point> triangle = {A, B, C};
  b.Polygon(triangle, svg::Style().Class("tri"));
  for (int i = 0; i <= 10; i += 2) {
    const double t = i / 10.0;
    const std::string label = Fixed(t, 1);
    const svg::Point p1 = map(t, 1 - t, 0), p2 = map(0, t, 1 - t), p3 = map(1 - t, 0, t);
    b.Text({p1.x, p1.y + 15}, label, svg::TextStyle().Size(10).Anchor("middle").Class("tick"));
    b.Text({p2.x + 8, p2.y + 3}, label, svg::TextStyle().Size(10).Class("tick"));
    b.Text({p3.x - 8, p3.y + 3}, label, svg::TextStyle().Size(10).Anchor("end").Class("tick"));
  }
  b.Text({A.x - 10, A.y + 32}, "k1 = 1 (condition number)", svg::TextStyle().Size(12).Bold());
  b.Text({B.x + 10, B.y + 32}, "k2 = 1 (joint limits)",
         svg::TextStyle().Size(12).Anchor("end").Bold());
  b.Text({C.x, C.y - 12}, "k3 = 1 (separation)", svg::TextStyle().Size(12).Anchor("middle").Bold());
  b.Text({(A.x + B.x) / 2, A.y + 32}, "k1 along the bottom, k2 right, k3 left",
         svg::TextStyle().Size(10).Anchor("middle").Class("tick"));

  std::vector<double> values;
  for (const SweepRow& row : input.rows) {
    values.push_back(row.feasible ? SweepMetricValue(row, input.metric) : kNaN);
  }
  const auto [lo, hi] = FiniteRange(values);
  const double radius = std::clamp(0.42 * 500.0 * GridStep(input.rows), 2.5, 16.0);
  for (std::size_t i = 0; i < input.rows.size(); ++i) {
    const SweepRow& row = input.rows[i];
    const svg::Point p = map(row.k1, row.k2, row.k3);
    b.BeginGroup();
    if (!row.feasible) {
      b.Circle(p, radius, svg::Style().Fill("#eeeeee").Stroke(kGrey).StrokeWidth(1));
      b.Line({p.x - radius * 0.6, p.y - radius * 0.6}, {p.x + radius * 0.6, p.y + radius * 0.6},
             svg::Style().Stroke(kFail).StrokeWidth(1.5));
      b.Line({p.x - radius * 0.6, p.y + radius * 0.6}, {p.x + radius * 0.6, p.y - radius * 0.6},
             svg::Style().Stroke(kFail).StrokeWidth(1.5));
    } else if (!std::isfinite(values[i])) {
      b.Circle(p, radius, svg::Style().Fill("none").Stroke(kGrey).StrokeWidth(1.2));
    } else {
      const double t = hi > lo ? (values[i] - lo) / (hi - lo) : 0.5;
      svg::Style style = svg::Style().Fill(internal::HexColour(internal::Viridis(t)));
      if (row.execution_rate < 1.0) {
        style.Stroke(kFail).StrokeWidth(2.0);
      } else {
        style.Stroke("#ffffff").StrokeWidth(0.6);
      }
      b.Circle(p, radius, style);
    }
    b.Title(fmt::format("id {}: k = {}; {} = {}{}{}", row.id, KText(row), input.metric,
                        Fixed(values[i], 4), row.feasible ? "" : "; infeasible",
                        row.feasible && row.execution_rate < 1.0
                            ? "; execution " + internal::Percent(row.execution_rate)
                            : ""));
    b.EndGroup();
  }
  // The paper's weights.
  const svg::Point paper = map(0.1, 0.6, 0.3);
  b.Circle(paper, radius + 4,
           svg::Style().Fill("none").Stroke("#111").StrokeWidth(1.4).Dash("3 2"));
  b.Text({paper.x + radius + 6, paper.y - radius - 2}, "paper (0.1, 0.6, 0.3)",
         svg::TextStyle().Size(10).Class("lbl"));
  ColourBar(&b, 170, 545, 300, lo, hi,
            MetricLabel(input.metric) +
                (LowerIsBetter(input.metric) ? ": lower is better" : ": higher is better"));
  return b.Finish("Weight simplex coloured by " + input.metric);
}

std::string ParetoSvg(const SweepReportInput& input, const std::vector<int>& front, IdSource* ids) {
  std::vector<double> cs, j5s;
  for (const SweepRow& row : input.rows) {
    if (!row.feasible) continue;
    cs.push_back(MeanOf(row.c));
    j5s.push_back(row.min_j5_distance * 1000.0);
  }
  const auto [c_lo, c_hi] = Padded(FiniteRange(cs).first, FiniteRange(cs).second);
  const auto [j_lo, j_hi] = Padded(FiniteRange(j5s).first, FiniteRange(j5s).second);
  svg::Builder b(640, 400);
  PlotFrame frame(
      &b, 70, 12, 550, 330,
      AxisSpec{c_lo, c_hi, false, "mean condition number c over the robots (lower is better)"},
      AxisSpec{j_lo, j_hi, false, "smallest J5 distance, mm (higher is better)"},
      ids->Next("clip"));
  b.BeginClippedGroup(frame.clip_id());
  std::map<int, const SweepRow*> by_id;
  for (const SweepRow& row : input.rows) by_id[row.id] = &row;
  std::vector<svg::Point> line;
  for (int id : front) {
    const SweepRow& row = *by_id.at(id);
    line.push_back(frame.Map(MeanOf(row.c), row.min_j5_distance * 1000.0));
  }
  if (line.size() > 1) b.Polyline(line, svg::Style().Stroke(kFail).StrokeWidth(1.5).Fill("none"));
  for (const SweepRow& row : input.rows) {
    if (!row.feasible) continue;
    const svg::Point p = frame.Map(MeanOf(row.c), row.min_j5_distance * 1000.0);
    const bool on_front = std::find(front.begin(), front.end(), row.id) != front.end();
    b.BeginGroup();
    if (row.execution_rate < 1.0) {
      b.Circle(p, 4, svg::Style().Fill("#ffffff").Stroke(kFail).StrokeWidth(1.3));
    } else {
      b.Circle(p, on_front ? 5 : 4,
               svg::Style().Fill(on_front ? kFail : "#0072B2").FillOpacity(on_front ? 1.0 : 0.7));
    }
    b.Title(fmt::format("id {}: k = {}; c = {}; J5 = {}", row.id, KText(row),
                        Fixed(MeanOf(row.c), 3), internal::Mm(row.min_j5_distance)));
    b.EndGroup();
  }
  b.EndGroup();
  for (int id : front) {
    const SweepRow& row = *by_id.at(id);
    const svg::Point p = frame.Map(MeanOf(row.c), row.min_j5_distance * 1000.0);
    b.Text({p.x + 7, p.y - 6}, KText(row), svg::TextStyle().Size(9.5).Class("lbl"));
  }
  return b.Finish("Trade-off between condition number and separation");
}

std::string SweepTable(const SweepReportInput& input, const std::vector<int>& front) {
  const int robots = input.rows.empty() ? 0 : static_cast<int>(input.rows[0].c.size());
  std::string h = "<table><thead><tr><th>id</th><th>k1</th><th>k2</th><th>k3</th><th>Q</th>";
  for (int r = 0; r < robots; ++r) h += "<th>c " + E(RobotName(input.robots, r)) + "</th>";
  for (int r = 0; r < robots; ++r) h += "<th>phi " + E(RobotName(input.robots, r)) + "</th>";
  h += "<th>e 1/m</th><th>J5 min</th><th>clearance</th><th>executed</th><th>feasible</th>"
       "<th>Pareto</th><th>reason</th></tr></thead><tbody>";
  for (const SweepRow& row : input.rows) {
    const bool on_front = std::find(front.begin(), front.end(), row.id) != front.end();
    h += on_front ? "<tr class=\"front\">" : "<tr>";
    h += Td(std::to_string(row.id)) + Td(E(FormatNumber(row.k1))) + Td(E(FormatNumber(row.k2))) +
         Td(E(FormatNumber(row.k3))) + Td(Fixed(row.Q, 4));
    for (double c : row.c) h += Td(Fixed(c, 3));
    for (double p : row.phi) h += Td(Fixed(p, 3));
    h += Td(Fixed(row.e, 3)) + Td(internal::Mm(row.min_j5_distance)) +
         Td(internal::Mm(row.min_clearance),
            row.min_clearance < 0.0 ? std::string("n bad") : std::string("n")) +
         Td(internal::Percent(row.execution_rate), row.execution_rate < 1.0 ? "n bad" : "n") +
         Td(row.feasible ? "yes" : "no", row.feasible ? "" : "bad") +
         Td(on_front ? "yes" : "", "") + Td(E(row.reason), "") + "</tr>";
  }
  return h + "</tbody></table>";
}

// ---- Fig. 2 drawing --------------------------------------------------------------------------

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

// ---- Public ----------------------------------------------------------------------------------

std::vector<std::string> SweepMetrics() {
  return {"Q", "c", "phi", "e", "min_j5_distance", "min_clearance", "execution_rate"};
}

double SweepMetricValue(const SweepRow& row, const std::string& metric) {
  if (metric == "Q") return row.Q;
  if (metric == "c") return MeanOf(row.c);
  if (metric == "phi") return MeanOf(row.phi);
  if (metric == "e") return row.e;
  if (metric == "min_j5_distance") return row.min_j5_distance;
  if (metric == "min_clearance") return row.min_clearance;
  if (metric == "execution_rate") return row.execution_rate;
  std::string names;
  for (const std::string& m : SweepMetrics()) names += (names.empty() ? "" : ", ") + m;
  throw std::invalid_argument(
      fmt::format("--metric: unknown metric '{}' (expected one of {})", metric, names));
}

std::vector<int> SweepParetoFront(const std::vector<SweepRow>& rows) {
  std::vector<const SweepRow*> candidates;
  for (const SweepRow& row : rows) {
    if (row.feasible && std::isfinite(MeanOf(row.c)) && std::isfinite(row.min_j5_distance)) {
      candidates.push_back(&row);
    }
  }
  std::sort(candidates.begin(), candidates.end(), [](const SweepRow* a, const SweepRow* b) {
    const double ca = MeanOf(a->c), cb = MeanOf(b->c);
    if (ca != cb) return ca < cb;
    if (a->min_j5_distance != b->min_j5_distance) return a->min_j5_distance > b->min_j5_distance;
    return a->id < b->id;
  });
  std::vector<int> front;
  double best_j5 = -kInf;
  for (const SweepRow* row : candidates) {
    if (row->min_j5_distance > best_j5) {
      front.push_back(row->id);
      best_j5 = row->min_j5_distance;
    }
  }
  return front;
}

std::string RenderSweepReport(const SweepReportInput& input) {
  SweepMetricValue(SweepRow{}, input.metric);  // validates the name
  std::vector<SweepRow> rows = input.rows;
  std::sort(rows.begin(), rows.end(),
            [](const SweepRow& a, const SweepRow& b) { return a.id < b.id; });
  SweepReportInput sorted = input;
  sorted.rows = std::move(rows);
  const int robots = sorted.rows.empty() ? static_cast<int>(input.robots.size())
                                         : static_cast<int>(sorted.rows[0].c.size());
  IdSource ids;
  const std::vector<int> front = SweepParetoFront(sorted.rows);

  int feasible = 0, executed = 0;
  for (const SweepRow& row : sorted.rows) {
    feasible += row.feasible ? 1 : 0;
    executed += row.feasible && row.execution_rate >= 1.0 ? 1 : 0;
  }
  const std::string name = input.scene_name.empty() ? "(unnamed scene)" : input.scene_name;
  std::string html =
      PageStart("Weight sweep: " + name,
                fmt::format("{} weight triples on the simplex k1 + k2 + k3 = 1 · coloured by {}",
                            sorted.rows.size(), E(input.metric)),
                robots, input.version);
  html += "<section id=\"summary\"><h2>Summary</h2><div class=\"kpis\">";
  html += Kpi(std::to_string(sorted.rows.size()), "points");
  html += Kpi(std::to_string(feasible), "feasible plans", feasible > 0 ? "ok" : "bad");
  html += Kpi(std::to_string(executed), "plans whose every trajectory executes",
              executed > 0 ? "ok" : "bad");
  html += Kpi(std::to_string(front.size()), "on the Pareto front (c vs J5 distance)");
  html +=
      "</div><p class=\"note\">Each point is planned with threads = 1 from the scene's seed "
      "and verified without robustness. Q values of different points use different weights "
      "and are not comparable; compare c, phi, the J5 distance and the clearance. Wall "
      "times are in the data file only.</p></section>\n";
  html += "<section id=\"simplex\"><h2>Weight simplex</h2><div class=\"figs\">" +
          Figure(TernarySvg(sorted),
                 "Each disc is one weight triple, coloured by " + E(MetricLabel(input.metric)) +
                     ". Crossed discs: no feasible placement; orange rings: feasible but not "
                     "every trajectory executes; hollow: metric undefined. The dashed ring "
                     "marks the paper's weights.") +
          "</div></section>\n";
  html += "<section id=\"pareto\" class=\"page\"><h2>Dexterity versus separation</h2>";
  if (front.empty()) {
    html += "<p class=\"na\">No feasible point with a J5 distance: nothing to compare.</p>";
  } else {
    html += "<div class=\"figs\">" +
            Figure(ParetoSvg(sorted, front, &ids),
                   "Every feasible point: the mean condition number over the robots against the "
                   "smallest distance between the robots' joint-5 origins. The orange line joins "
                   "the Pareto front (no other point has both a lower c and a larger distance); "
                   "hollow: not every trajectory executes.") +
            "</div>";
  }
  html += "</section>\n";
  html += "<section id=\"table\" class=\"page\"><h2>Every point</h2>" + SweepTable(sorted, front) +
          "</section>\n";
  html += PageEnd(input.version, input.generated_by);
  return html;
}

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
    const auto [h_lo, h_hi] = Padded(FiniteRange(hs).first, FiniteRange(hs).second);
    const auto [y_lo, y_hi] = Padded(FiniteRange(ys).first, FiniteRange(ys).second);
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
      "<th>case</th><th>k1</th><th>k2</th><th>k3</th><th>plan</th>";
  for (int r = 0; r < robots; ++r) {
    html += "<th>c " + E(scene.robots[r].name) + "</th><th>phi " + E(scene.robots[r].name) +
            "</th><th>distance " + E(scene.robots[r].name) + "</th><th>horizontal</th>";
  }
  html += "</tr></thead><tbody>";
  for (const planner::Fig2Case& c : result.cases) {
    const bool feasible = c.plan.status == planner::PlanStatus::kFeasible;
    html += "<tr><td>" + E(c.label) + "</td>" + Td(E(FormatNumber(c.weights.k1))) +
            Td(E(FormatNumber(c.weights.k2))) + Td(E(FormatNumber(c.weights.k3))) +
            Td(feasible ? "feasible" : "infeasible", feasible ? "" : "bad");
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
