// A small SVG builder for the reports: lines, polylines, polygons, circles, rectangles, paths,
// text, images and groups, in the user units of a viewBox, written as inline SVG for HTML.
//
// Output is byte-stable: every number goes through Num(), a fixed-precision formatter that never
// prints "nan", "inf" or "-0"; an element with a non-finite coordinate or size is left out
// (counted by skipped()) rather than drawn in the wrong place. Text and attribute values are
// escaped. Styling is by presentation attributes or by CSS classes defined in the page's
// inline <style>; both are allowed under the report's Content-Security-Policy.
//
// Usage:
//   svg::Builder b(400, 300);                     // viewBox 0 0 400 300, 400 x 300 CSS px
//   b.Line({10, 10}, {390, 10}, svg::Style().Stroke("#000").StrokeWidth(1));
//   b.Text({200, 150}, "Q = 1.23", svg::TextStyle().Size(12).Anchor("middle"));
//   std::string markup = b.Finish("Convergence of Q");   // <svg ...>...</svg>
//
// Viewport maps data coordinates (y up, e.g. metres in the world) onto a rectangle of the
// drawing (y down), optionally with equal scales on both axes (drawings to scale).
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace roboplace::report::svg {

struct Point {
  double x = 0.0;
  double y = 0.0;
};

/// `value` with at most `digits` decimals (0..9), trailing zeros and a trailing '.' trimmed,
/// "-0" printed as "0"; a non-finite value prints "0". Locale independent, byte-stable.
std::string Num(double value, int digits = 2);

/// Escapes &, <, >, " and ' for text and attribute values (XML and HTML alike); control
/// characters other than tab, newline and carriage return become U+FFFD.
std::string Escape(std::string_view text);

/// Presentation of a shape. Unset fields are not written (the CSS class or SVG default applies).
// Every member of Style and TextStyle has an initializer, so that a designated initializer
// ({.stroke = "#000"}) names only what it sets.
struct Style {
  std::string css_class{};                 ///< class="..." (space separated names).
  std::string stroke{};                    ///< Colour, "none", or "" to omit.
  std::optional<double> stroke_width{};    ///< User units.
  std::string fill{};                      ///< Colour, "none", "url(#id)", or "" to omit.
  std::optional<double> fill_opacity{};    ///< 0..1.
  std::optional<double> stroke_opacity{};  ///< 0..1.
  std::string dash{};                      ///< stroke-dasharray, e.g. "4 2".
  std::string extra{};                     ///< Further trusted attributes, written verbatim.

  // Chainable setters: svg::Style().Class("grid").Stroke("#000").StrokeWidth(1).
  Style& Class(std::string v) {
    css_class = std::move(v);
    return *this;
  }
  Style& Stroke(std::string v) {
    stroke = std::move(v);
    return *this;
  }
  Style& StrokeWidth(double v) {
    stroke_width = v;
    return *this;
  }
  Style& Fill(std::string v) {
    fill = std::move(v);
    return *this;
  }
  Style& FillOpacity(double v) {
    fill_opacity = v;
    return *this;
  }
  Style& StrokeOpacity(double v) {
    stroke_opacity = v;
    return *this;
  }
  Style& Dash(std::string v) {
    dash = std::move(v);
    return *this;
  }
  Style& Extra(std::string v) {
    extra = std::move(v);
    return *this;
  }
};

struct TextStyle {
  double size = 12.0;    ///< font-size in user units.
  std::string anchor{};  ///< "start" (default, omitted), "middle" or "end".
  std::string fill{};    ///< "" = inherit (CSS).
  bool bold = false;
  std::string css_class{};
  std::string baseline{};  ///< dominant-baseline, e.g. "middle", "hanging"; "" = omit.
  double rotate = 0.0;     ///< Degrees, about the anchor point.

  // Chainable setters: svg::TextStyle().Size(10).Anchor("middle").Bold().
  TextStyle& Size(double v) {
    size = v;
    return *this;
  }
  TextStyle& Anchor(std::string v) {
    anchor = std::move(v);
    return *this;
  }
  TextStyle& Fill(std::string v) {
    fill = std::move(v);
    return *this;
  }
  TextStyle& Bold(bool v = true) {
    bold = v;
    return *this;
  }
  TextStyle& Class(std::string v) {
    css_class = std::move(v);
    return *this;
  }
  TextStyle& Baseline(std::string v) {
    baseline = std::move(v);
    return *this;
  }
  TextStyle& Rotate(double v) {
    rotate = v;
    return *this;
  }
};

/// Builds one <svg> element. Elements are appended in drawing order (later on top).
class Builder {
 public:
  /// An SVG of `width` x `height` CSS pixels whose viewBox is (0 0 width height); coordinates
  /// are written with `digits` decimals.
  Builder(double width, double height, int digits = 1);

  double width() const { return width_; }
  double height() const { return height_; }
  /// Elements left out because of a non-finite number.
  int skipped() const { return skipped_; }
  /// Formats a coordinate with this builder's precision.
  std::string N(double value) const { return Num(value, digits_); }

  void Line(Point a, Point b, const Style& style);
  void Polyline(std::span<const Point> points, const Style& style);
  void Polygon(std::span<const Point> points, const Style& style);
  void Circle(Point centre, double radius, const Style& style);
  void Rect(double x, double y, double w, double h, const Style& style);
  /// A path from PathData (already formatted, finite by construction).
  void Path(const std::string& d, const Style& style);
  /// Escaped text; multi-line text is not supported (one call per line).
  void Text(Point at, std::string_view text, const TextStyle& style);
  /// An <image> with a data: URI (the only image source the report's CSP allows).
  void Image(double x, double y, double w, double h, const std::string& data_uri,
             const std::string& css_class = "");
  /// <title> of the current group or the whole drawing: a tooltip and an accessible name.
  void Title(std::string_view text);

  /// Opens a <g>; `transform` is written verbatim (trusted, built from Num()).
  void BeginGroup(const Style& style = {}, const std::string& transform = "");
  void EndGroup();
  /// A clipping rectangle usable as clip-path="url(#id)"; `id` must be unique in the page.
  void ClipRect(const std::string& id, double x, double y, double w, double h);
  /// Opens a <g> clipped by a ClipRect id.
  void BeginClippedGroup(const std::string& clip_id);
  /// Trusted markup (e.g. <defs> with a <pattern>), written verbatim.
  void Raw(std::string_view markup);

  /// The finished <svg> with role="img" and an aria-label; open groups are closed.
  std::string Finish(std::string_view label, const std::string& css_class = "") const;

 private:
  bool Finite(std::initializer_list<double> values);
  std::string StyleAttributes(const Style& style) const;

  double width_;
  double height_;
  int digits_;
  int open_groups_ = 0;
  int skipped_ = 0;
  std::string body_;
};

/// Incremental SVG path data ("M 1 2 L 3 4 Z"); points with a non-finite coordinate break the
/// path (the next finite point starts a new subpath).
class PathData {
 public:
  explicit PathData(int digits = 1) : digits_(digits) {}
  PathData& MoveTo(Point p);
  PathData& LineTo(Point p);
  PathData& Close();
  bool empty() const { return d_.empty(); }
  const std::string& str() const { return d_; }

 private:
  int digits_;
  bool pen_down_ = false;
  std::string d_;
};

/// Maps data coordinates (x right, y up) onto the drawing rectangle (left, top, width, height)
/// with y down. With `equal_aspect`, one scale serves both axes and the data range is centred.
class Viewport {
 public:
  Viewport(double x_min, double x_max, double y_min, double y_max, double left, double top,
           double width, double height, bool equal_aspect);
  Point Map(double x, double y) const { return {x0_ + sx_ * x, y0_ - sy_ * y}; }
  /// Drawing units per data unit along x (and along y when equal_aspect).
  double scale_x() const { return sx_; }
  double scale_y() const { return sy_; }
  /// Data range actually shown (wider than asked along one axis when equal_aspect).
  double x_min() const { return x_min_; }
  double x_max() const { return x_max_; }
  double y_min() const { return y_min_; }
  double y_max() const { return y_max_; }
  double left() const { return left_; }
  double top() const { return top_; }
  double width() const { return width_; }
  double height() const { return height_; }

 private:
  double x_min_, x_max_, y_min_, y_max_;
  double left_, top_, width_, height_;
  double sx_ = 1.0, sy_ = 1.0, x0_ = 0.0, y0_ = 0.0;
};

/// A closed polygon with the vertices dropped that lie within `tolerance` of the segment joining
/// their kept neighbours (one greedy pass); keeps at least three vertices. Shrinks the outlines
/// of finely tessellated shapes to what is visible at the drawing's scale.
std::vector<Point> SimplifyPolygon(std::span<const Point> points, double tolerance);

/// Convex hull (counter-clockwise in data coordinates, Andrew's monotone chain) of the finite
/// points; deterministic for a given input order.
std::vector<Point> ConvexHull(std::vector<Point> points);

}  // namespace roboplace::report::svg
