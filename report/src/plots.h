// Chart helpers for the reports (private to report/): axes with "nice" ticks on linear or log
// scales, the viridis colour map, and small PNG images in data: URIs for heat maps.
//
// Shared by the plan report and (later) the sweep and study reports.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "svg.h"

namespace roboplace::report::internal {

/// The smallest and largest finite values; {inf, -inf} when there are none.
std::pair<double, double> FiniteRange(const std::vector<double>& values);
/// Linear axis limits around [lo, hi] with 6 % headroom each side ({0, 1} for a non-finite
/// range; a range of one value widened by a tenth of it).
std::pair<double, double> PaddedRange(double lo, double hi);

/// About `target` round tick values covering [lo, hi] (steps of 1, 2 or 5 x 10^k).
std::vector<double> NiceTicks(double lo, double hi, int target);
/// Decades (and 2, 5 within them when few decades) covering [lo, hi], lo > 0.
std::vector<double> LogTicks(double lo, double hi);
/// A tick label with as many decimals as the tick spacing needs.
std::string TickLabel(double value, double spacing);

struct AxisSpec {
  double min = 0.0;
  double max = 1.0;
  bool log = false;   ///< Log10 scale (min > 0).
  std::string label;  ///< Axis title with unit.
};

/// A rectangular plot area with axes, grid lines and tick labels.
class PlotFrame {
 public:
  /// The plot area is (left, top, width, height) in the builder's units; the axes are drawn
  /// immediately (grid underneath whatever is drawn next). `clip_id` must be unique in the page.
  PlotFrame(svg::Builder* builder, double left, double top, double width, double height, AxisSpec x,
            AxisSpec y, std::string clip_id);
  svg::Point Map(double x, double y) const;
  double left() const { return left_; }
  double top() const { return top_; }
  double width() const { return width_; }
  double height() const { return height_; }
  /// Clip id of the plot area (data drawn inside BeginClippedGroup(clip_id()) stays inside).
  const std::string& clip_id() const { return clip_id_; }

 private:
  double Fraction(const AxisSpec& axis, double value) const;
  svg::Builder* b_;
  double left_, top_, width_, height_;
  AxisSpec x_, y_;
  std::string clip_id_;
};

/// Unique ids for clip paths and patterns within one page ("c1", "c2", ...); one per page
/// render, so pages are byte-stable.
class IdSource {
 public:
  std::string Next(const char* prefix) { return prefix + std::to_string(++count_); }

 private:
  int count_ = 0;
};

/// Viridis colour for t in [0, 1] (clamped).
std::array<std::uint8_t, 3> Viridis(double t);
std::string HexColour(const std::array<std::uint8_t, 3>& rgb);

/// A palette image (row 0 at the top, one index per pixel, palette index 0 transparent) as a
/// "data:image/png;base64,..." URI: stored deflate blocks, so no compression library is needed
/// and the bytes are exact and stable. At most 256 palette entries.
std::string PaletteImageDataUri(int width, int height, const std::vector<std::uint8_t>& indices,
                                const std::vector<std::array<std::uint8_t, 3>>& palette);

}  // namespace roboplace::report::internal
