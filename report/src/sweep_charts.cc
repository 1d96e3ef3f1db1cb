// Chart pieces the sweep and study reports share: the colour bar and the histogram.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "drawing.h"
#include "format.h"
#include "plots.h"
#include "sweep_page.h"

namespace roboplace::report::internal {

int EndValueDigits(double lo, double hi) {
  const double range = hi - lo;
  if (!std::isfinite(range)) return 4;
  if (range <= 0.0) {
    // One value: three significant digits.
    const double a = std::abs(lo);
    return a > 0.0 ? std::clamp(2 - static_cast<int>(std::floor(std::log10(a))), 0, 6) : 0;
  }
  // The range spans at least 100 steps of the last digit shown.
  return std::clamp(static_cast<int>(std::ceil(2.0 - std::log10(range) - 1e-9)), 0, 6);
}

// The end values stand beside the bar's ends and the label below it, so that a long label never
// runs into them.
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
  const int digits = EndValueDigits(lo, hi);
  b->Text({left - 5, top + 9}, Fixed(lo, digits),
          svg::TextStyle().Size(10).Anchor("end").Class("tick"));
  b->Text({left + width + 5, top + 9}, Fixed(hi, digits), svg::TextStyle().Size(10).Class("tick"));
  b->Text({left + width / 2, top + 25}, label,
          svg::TextStyle().Size(11).Anchor("middle").Class("lbl"));
}

// Histogram of the finite values; `scale` converts them for display (e.g. m to mm).
std::string Histogram(const std::vector<double>& raw, double scale, const std::string& label,
                      IdSource* ids, int bins) {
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

}  // namespace roboplace::report::internal
