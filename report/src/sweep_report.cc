// The sweep report: the simplex, the c / J5 trade-off with its Pareto front, and the table.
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
#include "svg.h"
#include "sweep_page.h"

namespace roboplace::report {
namespace {

using internal::AxisSpec;
using internal::E;
using internal::Figure;
using internal::FiniteRange;
using internal::Fixed;
using internal::IdSource;
using internal::kFail;
using internal::kInf;
using internal::Kpi;
using internal::KText;
using internal::MeanOf;
using internal::MetricLabel;
using internal::PaddedRange;
using internal::PageEnd;
using internal::PageStart;
using internal::PlotFrame;
using internal::RobotName;
using internal::Td;
using internal::TernarySvg;
using planner::FormatNumber;
using planner::SweepRow;

std::string ParetoSvg(const SweepReportInput& input, const std::vector<int>& front, IdSource* ids) {
  std::vector<double> cs, j5s;
  for (const SweepRow& row : input.rows) {
    if (!row.feasible) continue;
    cs.push_back(MeanOf(row.c));
    j5s.push_back(row.min_j5_distance * 1000.0);
  }
  const auto [c_lo, c_hi] = PaddedRange(FiniteRange(cs).first, FiniteRange(cs).second);
  const auto [j_lo, j_hi] = PaddedRange(FiniteRange(j5s).first, FiniteRange(j5s).second);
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

}  // namespace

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

}  // namespace roboplace::report
