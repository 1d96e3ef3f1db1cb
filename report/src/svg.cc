#include "svg.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace roboplace::report::svg {

std::string Num(double value, int digits) {
  if (!std::isfinite(value)) return "0";
  digits = std::clamp(digits, 0, 9);
  std::string text = fmt::format("{:.{}f}", value, digits);
  if (text.find('.') != std::string::npos) {
    while (text.back() == '0') text.pop_back();
    if (text.back() == '.') text.pop_back();
  }
  if (text == "-0") text = "0";
  return text;
}

std::string Escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char ch : text) {
    switch (ch) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        // C0 controls are not allowed in HTML text (and NUL is dropped silently by parsers).
        if ((static_cast<unsigned char>(ch) < 0x20 && ch != '\t' && ch != '\n' && ch != '\r') ||
            ch == 0x7f) {
          out += "&#xFFFD;";
        } else {
          out += ch;
        }
    }
  }
  return out;
}

Builder::Builder(double width, double height, int digits)
    : width_(width), height_(height), digits_(digits) {}

bool Builder::Finite(std::initializer_list<double> values) {
  for (const double v : values) {
    if (!std::isfinite(v)) {
      ++skipped_;
      return false;
    }
  }
  return true;
}

std::string Builder::StyleAttributes(const Style& style) const {
  std::string a;
  if (!style.css_class.empty()) a += " class=\"" + Escape(style.css_class) + "\"";
  if (!style.stroke.empty()) a += " stroke=\"" + Escape(style.stroke) + "\"";
  if (style.stroke_width && std::isfinite(*style.stroke_width)) {
    a += " stroke-width=\"" + Num(*style.stroke_width, 2) + "\"";
  }
  if (!style.fill.empty()) a += " fill=\"" + Escape(style.fill) + "\"";
  if (style.fill_opacity && std::isfinite(*style.fill_opacity)) {
    a += " fill-opacity=\"" + Num(*style.fill_opacity, 2) + "\"";
  }
  if (style.stroke_opacity && std::isfinite(*style.stroke_opacity)) {
    a += " stroke-opacity=\"" + Num(*style.stroke_opacity, 2) + "\"";
  }
  if (!style.dash.empty()) a += " stroke-dasharray=\"" + Escape(style.dash) + "\"";
  if (!style.extra.empty()) a += " " + style.extra;
  return a;
}

void Builder::Line(Point a, Point b, const Style& style) {
  if (!Finite({a.x, a.y, b.x, b.y})) return;
  body_ += "<line x1=\"" + N(a.x) + "\" y1=\"" + N(a.y) + "\" x2=\"" + N(b.x) + "\" y2=\"" +
           N(b.y) + "\"" + StyleAttributes(style) + "/>";
}

namespace {
bool AllFinite(std::span<const Point> points) {
  return std::all_of(points.begin(), points.end(),
                     [](const Point& p) { return std::isfinite(p.x) && std::isfinite(p.y); });
}
}  // namespace

void Builder::Polyline(std::span<const Point> points, const Style& style) {
  if (points.size() < 2) return;
  if (!AllFinite(points)) {
    ++skipped_;
    return;
  }
  body_ += "<polyline points=\"";
  for (size_t i = 0; i < points.size(); ++i) {
    if (i > 0) body_ += ' ';
    body_ += N(points[i].x) + "," + N(points[i].y);
  }
  body_ += "\"" + StyleAttributes(style) + "/>";
}

void Builder::Polygon(std::span<const Point> points, const Style& style) {
  if (points.size() < 2) return;
  if (!AllFinite(points)) {
    ++skipped_;
    return;
  }
  body_ += "<polygon points=\"";
  for (size_t i = 0; i < points.size(); ++i) {
    if (i > 0) body_ += ' ';
    body_ += N(points[i].x) + "," + N(points[i].y);
  }
  body_ += "\"" + StyleAttributes(style) + "/>";
}

void Builder::Circle(Point centre, double radius, const Style& style) {
  if (!Finite({centre.x, centre.y, radius}) || radius < 0.0) return;
  body_ += "<circle cx=\"" + N(centre.x) + "\" cy=\"" + N(centre.y) + "\" r=\"" + N(radius) + "\"" +
           StyleAttributes(style) + "/>";
}

void Builder::Rect(double x, double y, double w, double h, const Style& style) {
  if (!Finite({x, y, w, h}) || w < 0.0 || h < 0.0) return;
  body_ += "<rect x=\"" + N(x) + "\" y=\"" + N(y) + "\" width=\"" + N(w) + "\" height=\"" + N(h) +
           "\"" + StyleAttributes(style) + "/>";
}

void Builder::Path(const std::string& d, const Style& style) {
  if (d.empty()) return;
  body_ += "<path d=\"" + d + "\"" + StyleAttributes(style) + "/>";
}

void Builder::Text(Point at, std::string_view text, const TextStyle& style) {
  if (!Finite({at.x, at.y, style.size, style.rotate})) return;
  body_ += "<text x=\"" + N(at.x) + "\" y=\"" + N(at.y) + "\"";
  if (style.size != 12.0) body_ += " font-size=\"" + Num(style.size, 1) + "\"";
  if (!style.anchor.empty() && style.anchor != "start") {
    body_ += " text-anchor=\"" + Escape(style.anchor) + "\"";
  }
  if (!style.fill.empty()) body_ += " fill=\"" + Escape(style.fill) + "\"";
  if (style.bold) body_ += " font-weight=\"bold\"";
  if (!style.css_class.empty()) body_ += " class=\"" + Escape(style.css_class) + "\"";
  if (!style.baseline.empty()) {
    body_ += " dominant-baseline=\"" + Escape(style.baseline) + "\"";
  }
  if (style.rotate != 0.0) {
    body_ += " transform=\"rotate(" + Num(style.rotate, 1) + " " + N(at.x) + " " + N(at.y) + ")\"";
  }
  body_ += ">" + Escape(text) + "</text>";
}

void Builder::Image(double x, double y, double w, double h, const std::string& data_uri,
                    const std::string& css_class) {
  if (!Finite({x, y, w, h})) return;
  // Only data: URIs; anything else would be blocked by the CSP (and is a bug here).
  if (data_uri.rfind("data:", 0) != 0) return;
  body_ += "<image x=\"" + N(x) + "\" y=\"" + N(y) + "\" width=\"" + N(w) + "\" height=\"" + N(h) +
           "\" preserveAspectRatio=\"none\"";
  if (!css_class.empty()) body_ += " class=\"" + Escape(css_class) + "\"";
  body_ += " href=\"" + Escape(data_uri) + "\"/>";
}

void Builder::Title(std::string_view text) { body_ += "<title>" + Escape(text) + "</title>"; }

void Builder::BeginGroup(const Style& style, const std::string& transform) {
  body_ += "<g" + StyleAttributes(style);
  if (!transform.empty()) body_ += " transform=\"" + Escape(transform) + "\"";
  body_ += ">";
  ++open_groups_;
}

void Builder::EndGroup() {
  if (open_groups_ == 0) return;
  body_ += "</g>";
  --open_groups_;
}

void Builder::ClipRect(const std::string& id, double x, double y, double w, double h) {
  if (!Finite({x, y, w, h})) return;
  body_ += "<defs><clipPath id=\"" + Escape(id) + "\"><rect x=\"" + N(x) + "\" y=\"" + N(y) +
           "\" width=\"" + N(w) + "\" height=\"" + N(h) + "\"/></clipPath></defs>";
}

void Builder::BeginClippedGroup(const std::string& clip_id) {
  body_ += "<g clip-path=\"url(#" + Escape(clip_id) + ")\">";
  ++open_groups_;
}

void Builder::Raw(std::string_view markup) { body_ += markup; }

std::string Builder::Finish(std::string_view label, const std::string& css_class) const {
  std::string out = "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 " + Num(width_, 1) +
                    " " + Num(height_, 1) + "\" width=\"" + Num(width_, 1) + "\" height=\"" +
                    Num(height_, 1) + "\" role=\"img\" aria-label=\"" + Escape(label) + "\"";
  if (!css_class.empty()) out += " class=\"" + Escape(css_class) + "\"";
  out += ">";
  out += body_;
  for (int i = 0; i < open_groups_; ++i) out += "</g>";
  out += "</svg>";
  return out;
}

PathData& PathData::MoveTo(Point p) {
  if (!std::isfinite(p.x) || !std::isfinite(p.y)) {
    pen_down_ = false;
    return *this;
  }
  if (!d_.empty()) d_ += ' ';
  d_ += 'M';
  d_ += Num(p.x, digits_);
  d_ += ' ';
  d_ += Num(p.y, digits_);
  pen_down_ = true;
  return *this;
}

PathData& PathData::LineTo(Point p) {
  if (!std::isfinite(p.x) || !std::isfinite(p.y)) {
    pen_down_ = false;
    return *this;
  }
  if (!pen_down_) return MoveTo(p);
  d_ += 'L';
  d_ += Num(p.x, digits_);
  d_ += ' ';
  d_ += Num(p.y, digits_);
  return *this;
}

PathData& PathData::Close() {
  if (pen_down_) d_ += "Z";
  pen_down_ = false;
  return *this;
}

Viewport::Viewport(double x_min, double x_max, double y_min, double y_max, double left, double top,
                   double width, double height, bool equal_aspect)
    : x_min_(x_min),
      x_max_(x_max),
      y_min_(y_min),
      y_max_(y_max),
      left_(left),
      top_(top),
      width_(width),
      height_(height) {
  // Degenerate or non-finite ranges get a unit span so that Map stays finite.
  auto fix = [](double& lo, double& hi) {
    if (!std::isfinite(lo) || !std::isfinite(hi)) {
      lo = 0.0;
      hi = 1.0;
    }
    if (hi < lo) std::swap(lo, hi);
    if (hi - lo < 1e-12) {
      lo -= 0.5;
      hi += 0.5;
    }
  };
  fix(x_min_, x_max_);
  fix(y_min_, y_max_);
  sx_ = width_ / (x_max_ - x_min_);
  sy_ = height_ / (y_max_ - y_min_);
  if (equal_aspect) {
    const double s = std::min(sx_, sy_);
    const double cx = 0.5 * (x_min_ + x_max_), cy = 0.5 * (y_min_ + y_max_);
    const double hx = 0.5 * width_ / s, hy = 0.5 * height_ / s;
    x_min_ = cx - hx;
    x_max_ = cx + hx;
    y_min_ = cy - hy;
    y_max_ = cy + hy;
    sx_ = sy_ = s;
  }
  x0_ = left_ - sx_ * x_min_;
  y0_ = top_ + sy_ * y_max_;
}

std::vector<Point> SimplifyPolygon(std::span<const Point> points, double tolerance) {
  std::vector<Point> kept(points.begin(), points.end());
  if (kept.size() <= 3 || !(tolerance > 0.0)) return kept;
  auto distance = [](const Point& p, const Point& a, const Point& b) {
    const double dx = b.x - a.x, dy = b.y - a.y, n = std::hypot(dx, dy);
    if (n < 1e-12) return std::hypot(p.x - a.x, p.y - a.y);
    return std::abs((p.x - a.x) * dy - (p.y - a.y) * dx) / n;
  };
  std::vector<Point> out;
  out.reserve(kept.size());
  out.push_back(kept[0]);
  for (size_t i = 1; i < kept.size(); ++i) {
    const Point& next = i + 1 < kept.size() ? kept[i + 1] : kept[0];
    if (distance(kept[i], out.back(), next) < tolerance) continue;
    out.push_back(kept[i]);
  }
  return out.size() >= 3 ? out : kept;
}

std::vector<Point> ConvexHull(std::vector<Point> points) {
  points.erase(
      std::remove_if(points.begin(), points.end(),
                     [](const Point& p) { return !std::isfinite(p.x) || !std::isfinite(p.y); }),
      points.end());
  std::sort(points.begin(), points.end(),
            [](const Point& a, const Point& b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  points.erase(std::unique(points.begin(), points.end(),
                           [](const Point& a, const Point& b) { return a.x == b.x && a.y == b.y; }),
               points.end());
  if (points.size() < 3) return points;
  auto cross = [](const Point& o, const Point& a, const Point& b) {
    return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
  };
  std::vector<Point> hull(2 * points.size());
  size_t k = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], points[i]) <= 0.0) --k;
    hull[k++] = points[i];
  }
  for (size_t i = points.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], points[i - 1]) <= 0.0) --k;
    hull[k++] = points[i - 1];
  }
  hull.resize(k - 1);
  return hull;
}

}  // namespace roboplace::report::svg
