// The sweep report's weight simplex: a ternary chart of (k1, k2, k3), one marker per point
// coloured by the chosen metric, with its colour bar.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "drawing.h"
#include "format.h"
#include "sweep_page.h"

namespace roboplace::report::internal {

using planner::FormatNumber;
using planner::SweepRow;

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
    values.reserve(rows.size());
    for (const SweepRow& row : rows) values.push_back(k == 0 ? row.k1 : k == 1 ? row.k2 : row.k3);
    std::sort(values.begin(), values.end());
    for (std::size_t i = 1; i < values.size(); ++i) {
      if (values[i] - values[i - 1] > 1e-9) step = std::min(step, values[i] - values[i - 1]);
    }
  }
  return step;
}

std::string TernarySvg(const SweepReportInput& input) {
  svg::Builder b(640, 610);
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
  // The reading hint goes below the corner labels: beside them it would run into k1's.
  b.Text({(A.x + B.x) / 2, A.y + 52}, "k1 along the bottom, k2 right, k3 left",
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
  ColourBar(&b, 170, 568, 300, lo, hi,
            MetricLabel(input.metric) +
                (LowerIsBetter(input.metric) ? ": lower is better" : ": higher is better"));
  return b.Finish("Weight simplex coloured by " + input.metric);
}

}  // namespace roboplace::report::internal
