// The pieces the sweep and study reports share (private to report/): the page shell (style
// sheet, header, footer, key-figure cards, figures, table cells), the shared chart pieces (the
// colour bar, the histogram) and the weight simplex of the sweep report (simplex_chart.cc).
#pragma once

#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "format.h"
#include "plots.h"
#include "roboplace/planner/sweep.h"
#include "roboplace/report/sweep_report.h"
#include "svg.h"

namespace roboplace::report::internal {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr const char* kGrey = "#9a9a9a";
inline constexpr const char* kFail = "#b84a00";
inline constexpr const char* kPass = "#007a5a";

// ---- The page (sweep_page.cc) ----

/// The mean of the values; NaN when there are none.
double MeanOf(const std::vector<double>& values);
/// The name of robot r, "robot N" past the names given.
std::string RobotName(const std::vector<std::string>& robots, int r);
/// The page's style sheet with one colour class per robot.
std::string PageCss(int robots);
/// The page up to and including its header.
std::string PageStart(const std::string& title, const std::string& subtitle_html, int robots,
                      const std::string& version);
/// The footer and the end of the page.
std::string PageEnd(const std::string& version, const std::string& generated_by);
/// A figure with its caption.
std::string Figure(const std::string& svg, const std::string& caption_html);
/// A table cell of class `cls`.
std::string Td(const std::string& text, const std::string& cls = "n");

// ---- Shared chart pieces (sweep_charts.cc) ----

/// Decimals for the end values of a colour bar over [lo, hi]: enough that the range spans 100
/// steps of the last digit (5.1427 .. 9.0778 -> 2: "5.14", "9.08"), 0 to 6.
int EndValueDigits(double lo, double hi);
/// A horizontal viridis colour bar, 10 high from `top`: its end values beside its ends, `label`
/// centred below (baseline at top + 25).
void ColourBar(svg::Builder* b, double left, double top, double width, double lo, double hi,
               const std::string& label);
/// Histogram of the finite values; `scale` converts them for display (e.g. m to mm).
std::string Histogram(const std::vector<double>& raw, double scale, const std::string& label,
                      IdSource* ids, int bins = 20);

// ---- The weight simplex (simplex_chart.cc) ----

/// Whether a lower value of the metric is the better one.
bool LowerIsBetter(const std::string& metric);
/// The metric's name as the charts label it.
std::string MetricLabel(const std::string& metric);
/// "(k1, k2, k3)" of a row.
std::string KText(const planner::SweepRow& row);
/// The weight simplex, one marker per point coloured by the input's metric.
std::string TernarySvg(const SweepReportInput& input);

}  // namespace roboplace::report::internal
