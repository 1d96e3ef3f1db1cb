// The floor set-up sheet (floor_sheet.h): a to-scale top view on A4 with the bases dimensioned
// from the landmark, and the same numbers in a table.
#include "roboplace/report/floor_sheet.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "roboplace/planner/placement.h"
#include "svg.h"

namespace roboplace::report {
namespace {

using planner::Scene;
using planner::Vector2;
using svg::Point;

constexpr double kPageWidth = 210.0;   // mm, A4 portrait
constexpr double kPageHeight = 297.0;  // mm
constexpr double kMargin = 15.0;       // mm
// The drawing's frame on the page (mm); the title above it, the table below.
constexpr double kDrawLeft = kMargin;
constexpr double kDrawTop = 38.0;
constexpr double kDrawWidth = kPageWidth - 2.0 * kMargin;
constexpr double kDrawHeight = 172.0;
constexpr int kScales[] = {10, 20, 25, 50, 100, 200};  // 1:N
// Room (mm on paper) kept around the drawn content inside the frame, for the dimension lines.
constexpr double kRoom = 16.0;

const char kInk[] = "#000";
const char kObjectFill[] = "#d9d9d9";
const char kBaseFill[] = "#cfe2f3";

std::string Mm(double metres) { return svg::Num(1000.0 * metres, 0); }

// World (x, y) in metres to the page (mm): x down the page, y to the right, seen from above.
class SheetMap {
 public:
  SheetMap(double x_centre, double y_centre, int scale)
      : x_centre_(x_centre), y_centre_(y_centre), mm_per_m_(1000.0 / scale) {}
  Point operator()(double x, double y) const {
    return {kDrawLeft + 0.5 * kDrawWidth + (y - y_centre_) * mm_per_m_,
            kDrawTop + 0.5 * kDrawHeight + (x - x_centre_) * mm_per_m_};
  }
  Point operator()(const Vector2& p_W) const { return (*this)(p_W.x(), p_W.y()); }
  double Length(double metres) const { return metres * mm_per_m_; }

 private:
  double x_centre_, y_centre_, mm_per_m_;
};

// The footprint of an environment object on the floor: the convex hull of its shape's points
// projected along z (box corners, circle rims, mesh vertices), in W.
std::vector<Vector2> ObjectFootprint(const planner::EnvironmentObject& object) {
  const PlacedShape& placed = object.shape;
  const Shape& shape = placed.shape;
  std::vector<Vector3> points_S;
  auto rims = [&](double radius, std::initializer_list<double> heights) {
    for (int k = 0; k < 48; ++k) {
      const double angle = 2.0 * kPi * k / 48;
      for (const double z : heights) {
        points_S.emplace_back(radius * std::cos(angle), radius * std::sin(angle), z);
      }
    }
  };
  switch (shape.kind) {
    case ShapeKind::kBox:
      for (int corner = 0; corner < 8; ++corner) {
        points_S.push_back(
            0.5 * shape.size.cwiseProduct(Vector3((corner & 1) ? 1 : -1, (corner & 2) ? 1 : -1,
                                                  (corner & 4) ? 1 : -1)));
      }
      break;
    case ShapeKind::kSphere:
      for (int k = 0; k < 48; ++k) {
        const double angle = 2.0 * kPi * k / 48;
        const Vector3 p_W = placed.X_LS.translation() +
                            shape.radius * Vector3(std::cos(angle), std::sin(angle), 0.0);
        points_S.push_back(placed.X_LS.inverse() * p_W);
      }
      break;
    case ShapeKind::kCylinder:
      rims(shape.radius, {-0.5 * shape.length, 0.5 * shape.length});
      break;
    case ShapeKind::kCapsule:
      rims(shape.radius, {-0.5 * shape.length, 0.5 * shape.length});
      for (const double end : {-0.5, 0.5}) {
        for (int k = 0; k < 48; ++k) {
          const double angle = 2.0 * kPi * k / 48;
          const Vector3 centre_W = placed.X_LS * Vector3(0, 0, end * shape.length);
          points_S.push_back(
              placed.X_LS.inverse() *
              (centre_W + shape.radius * Vector3(std::cos(angle), std::sin(angle), 0)));
        }
      }
      break;
    case ShapeKind::kMesh:
      if (shape.mesh) points_S = shape.mesh->vertices;
      break;
  }
  std::vector<svg::Point> projected;
  for (const Vector3& p_S : points_S) {
    const Vector3 p_W = placed.X_LS * p_S;
    projected.push_back({p_W.x(), p_W.y()});
  }
  std::vector<Vector2> hull;
  for (const svg::Point& p : svg::ConvexHull(projected)) hull.emplace_back(p.x, p.y);
  return hull;
}

// Text boxes are estimated, not measured: a character is about 0.6 of the font size wide (0.7
// in bold), the ascent 0.8 and the descent 0.2 of it. That is a little wider than DejaVu Serif,
// the widest of the usual fonts (0.52 regular, 0.62 bold, averaged over the sheet's texts), so
// boxes that do not overlap here do not overlap on paper.
constexpr double kCharWidth = 0.6;
constexpr double kBoldCharWidth = 0.7;
// Clearance (mm on paper) kept between a label and other labels or drawn lines.
constexpr double kClearance = 0.4;
// A label further than this (mm on paper) from what it labels gets a leader line to it.
constexpr double kLeaderGap = 3.0;

struct Box {
  double x0, y0, x1, y1;
  Box Grown(double d) const { return {x0 - d, y0 - d, x1 + d, y1 + d}; }
  bool Overlaps(const Box& o) const { return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1; }
  bool Inside(const Box& o) const { return x0 >= o.x0 && x1 <= o.x1 && y0 >= o.y0 && y1 <= o.y1; }
};

std::size_t Characters(const std::string& text) {
  return static_cast<std::size_t>(
      std::count_if(text.begin(), text.end(), [](char c) { return (c & 0xC0) != 0x80; }));
}

// The estimated box of `text` drawn at `at` with `style` (page mm), rotation included.
Box TextBox(Point at, const std::string& text, const svg::TextStyle& style) {
  const double width = (style.bold ? kBoldCharWidth : kCharWidth) * style.size *
                       static_cast<double>(Characters(text));
  const double start = style.anchor == "middle" ? -0.5 * width
                       : style.anchor == "end"  ? -width
                                                : 0.0;
  const double top = style.baseline == "middle" ? -0.5 * style.size : -0.8 * style.size;
  const double bottom = style.baseline == "middle" ? 0.5 * style.size : 0.2 * style.size;
  const double angle = style.rotate * kPi / 180.0;
  const double c = std::cos(angle), s = std::sin(angle);
  Box box{1e300, 1e300, -1e300, -1e300};
  for (const double u : {start, start + width}) {
    for (const double v : {top, bottom}) {
      const double x = at.x + c * u - s * v, y = at.y + s * u + c * v;
      box = {std::min(box.x0, x), std::min(box.y0, y), std::max(box.x1, x), std::max(box.y1, y)};
    }
  }
  return box;
}

// Whether the segment a-b passes through `box` (Liang-Barsky clipping).
bool SegmentHitsBox(Point a, Point b, const Box& box) {
  double t0 = 0.0, t1 = 1.0;
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double p[] = {-dx, dx, -dy, dy};
  const double q[] = {a.x - box.x0, box.x1 - a.x, a.y - box.y0, box.y1 - a.y};
  for (int k = 0; k < 4; ++k) {
    if (p[k] == 0.0) {
      if (q[k] < 0.0) return false;
    } else {
      const double t = q[k] / p[k];
      if (p[k] < 0.0) {
        t0 = std::max(t0, t);
      } else {
        t1 = std::min(t1, t);
      }
      if (t0 > t1) return false;
    }
  }
  return true;
}

bool PointInPolygon(Point p, const std::vector<Point>& polygon) {
  bool inside = false;
  for (std::size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    const Point& a = polygon[i];
    const Point& b = polygon[j];
    if ((a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x) {
      inside = !inside;
    }
  }
  return inside;
}

// Where a label may go: its anchor point and text-anchor.
struct Spot {
  Point at;
  std::string anchor;
};

// The drawn geometry the labels must keep clear of, the labels placed so far, and the choice of
// each label's position: the first candidate spot whose box is inside the bounds and clear of
// both (the first candidate when none is).
class LabelLayout {
 public:
  void AddSegment(Point a, Point b) { segments_.push_back({a, b}); }
  void AddRectangle(double x, double y, double w, double h) {
    AddPolygon({{x, y}, {x + w, y}, {x + w, y + h}, {x, y + h}});
  }
  /// A filled disc: labels go outside it.
  void AddDisc(Point centre, double radius) { discs_.push_back({centre, radius}); }
  /// A filled polygon: labels go outside it, except its own label (see Place); returns its index.
  int AddPolygon(std::vector<Point> polygon) {
    polygons_.push_back(std::move(polygon));
    return static_cast<int>(polygons_.size()) - 1;
  }

  /// Draws a text at a fixed position and keeps its box clear of later labels.
  void Fixed(svg::Builder* b, Point at, const std::string& text, const svg::TextStyle& style) {
    b->Text(at, text, style);
    texts_.push_back(TextBox(at, text, style));
  }

  /// Draws `text` at the first free spot of `spots` within `bounds` and returns true; when none
  /// is free, draws it at the first spot if `force`, and returns false. `inside` names a polygon
  /// the label may (and then must) lie within.
  bool Place(svg::Builder* b, const std::vector<Spot>& spots, const std::string& text,
             svg::TextStyle style, const Box& bounds, int inside = -1, bool force = true) {
    for (const Spot& spot : spots) {
      style.anchor = spot.anchor;
      if (Free(TextBox(spot.at, text, style), bounds, inside)) {
        Fixed(b, spot.at, text, style);
        return true;
      }
    }
    if (force && !spots.empty()) {
      style.anchor = spots.front().anchor;
      Fixed(b, spots.front().at, text, style);
    }
    return false;
  }

  /// When the last placed text is more than kLeaderGap from the circle (`centre`, `radius`) it
  /// labels, joins the two by a thin line, unless that line would cross another text.
  void Leader(svg::Builder* b, Point centre, double radius, const std::string& colour) {
    if (texts_.empty()) return;
    const Box& label = texts_.back();
    const Point nearest{std::clamp(centre.x, label.x0, label.x1),
                        std::clamp(centre.y, label.y0, label.y1)};
    const double distance = std::hypot(nearest.x - centre.x, nearest.y - centre.y);
    if (!(distance - radius > kLeaderGap)) return;
    const double ux = (nearest.x - centre.x) / distance, uy = (nearest.y - centre.y) / distance;
    const Point from{centre.x + (radius + 0.5) * ux, centre.y + (radius + 0.5) * uy};
    const Point to{nearest.x - 0.5 * ux, nearest.y - 0.5 * uy};
    for (std::size_t k = 0; k + 1 < texts_.size(); ++k) {
      if (SegmentHitsBox(from, to, texts_[k])) return;
    }
    b->Line(from, to, svg::Style().Stroke(colour).StrokeWidth(0.15));
    AddSegment(from, to);
  }

 private:
  bool Free(const Box& box, const Box& bounds, int inside) const {
    if (!box.Inside(bounds)) return false;
    const Box padded = box.Grown(kClearance);
    for (const Box& other : texts_) {
      if (padded.Overlaps(other)) return false;
    }
    for (const auto& [a, b] : segments_) {
      if (SegmentHitsBox(a, b, padded)) return false;
    }
    for (const auto& [centre, radius] : discs_) {
      const double dx = std::max({padded.x0 - centre.x, 0.0, centre.x - padded.x1});
      const double dy = std::max({padded.y0 - centre.y, 0.0, centre.y - padded.y1});
      if (dx * dx + dy * dy < radius * radius) return false;
    }
    const Point corners[] = {{padded.x0, padded.y0},
                             {padded.x1, padded.y0},
                             {padded.x1, padded.y1},
                             {padded.x0, padded.y1}};
    for (int i = 0; i < static_cast<int>(polygons_.size()); ++i) {
      const std::vector<Point>& polygon = polygons_[i];
      if (i == inside) {
        for (const Point& corner : corners) {
          if (!PointInPolygon(corner, polygon)) return false;
        }
        continue;
      }
      if (PointInPolygon({0.5 * (box.x0 + box.x1), 0.5 * (box.y0 + box.y1)}, polygon)) return false;
      for (std::size_t k = 0; k < polygon.size(); ++k) {
        if (SegmentHitsBox(polygon[k], polygon[(k + 1) % polygon.size()], padded)) return false;
      }
    }
    return true;
  }

  std::vector<std::pair<Point, Point>> segments_;
  std::vector<std::pair<Point, double>> discs_;
  std::vector<std::vector<Point>> polygons_;
  std::vector<Box> texts_;
};

// Candidate spots for a label of `size` around the box `around` (page mm): below, above, right,
// left and the four corners, first close by and then further out; then a ring of directions at
// growing distances, so that a crowded drawing still has a free spot near the anchor.
std::vector<Spot> SpotsAround(const Box& around, double size) {
  std::vector<Spot> spots;
  const double mid_x = 0.5 * (around.x0 + around.x1), mid_y = 0.5 * (around.y0 + around.y1);
  for (const double gap : {1.2, 3.0, 6.0}) {
    const double below = around.y1 + gap + 0.8 * size, above = around.y0 - gap - 0.2 * size;
    const double level = mid_y + 0.3 * size;
    spots.push_back({{mid_x, below}, "middle"});
    spots.push_back({{mid_x, above}, "middle"});
    spots.push_back({{around.x1 + gap, level}, "start"});
    spots.push_back({{around.x0 - gap, level}, "end"});
    spots.push_back({{around.x1 + 0.5 * gap, below}, "start"});
    spots.push_back({{around.x0 - 0.5 * gap, below}, "end"});
    spots.push_back({{around.x1 + 0.5 * gap, above}, "start"});
    spots.push_back({{around.x0 - 0.5 * gap, above}, "end"});
  }
  const double half_x = 0.5 * (around.x1 - around.x0), half_y = 0.5 * (around.y1 - around.y0);
  constexpr int kDirections = 24;
  for (double gap = 2.0; gap <= 30.0; gap += 2.0) {
    for (int k = 0; k < kDirections; ++k) {
      const double angle = 2.0 * kPi * k / kDirections;
      const double c = std::cos(angle), s = std::sin(angle);
      const Point at{mid_x + (half_x + gap) * c, mid_y + (half_y + gap) * s + 0.3 * size};
      spots.push_back(
          {{at.x, at.y + 0.5 * size * s}, c > 0.25 ? "start" : (c < -0.25 ? "end" : "middle")});
    }
  }
  return spots;
}

// An arrowhead at `tip` pointing along `direction` (page mm); its outline goes into `layout`.
void Arrowhead(svg::Builder* b, LabelLayout* layout, Point tip, Point direction) {
  const double norm = std::hypot(direction.x, direction.y);
  if (!(norm > 0.0)) return;
  const double ux = direction.x / norm, uy = direction.y / norm;
  const double length = 2.2, half_width = 0.7;
  const std::vector<Point> head = {
      tip,
      {tip.x - length * ux - half_width * uy, tip.y - length * uy + half_width * ux},
      {tip.x - length * ux + half_width * uy, tip.y - length * uy - half_width * ux}};
  b->Polygon(head, svg::Style().Fill(kInk).Stroke("none"));
  layout->AddPolygon(head);
}

constexpr double kDimensionSize = 3.2;  // font size of the dimension texts (mm)

// A dimension line from a to b (page mm) with arrowheads at both ends; its lines go into the
// layout and the candidate spots of its label (beside the line's middle, then along it, then
// beyond its ends) are returned.
std::vector<Spot> Dimension(svg::Builder* b, LabelLayout* layout, Point a, Point b_end,
                            bool vertical) {
  b->Line(a, b_end, svg::Style().Stroke(kInk).StrokeWidth(0.25));
  Arrowhead(b, layout, a, {a.x - b_end.x, a.y - b_end.y});
  Arrowhead(b, layout, b_end, {b_end.x - a.x, b_end.y - a.y});
  layout->AddSegment(a, b_end);
  const double s = kDimensionSize;
  std::vector<Spot> spots;
  for (const double f : {0.5, 0.25, 0.75}) {
    const Point at{a.x + f * (b_end.x - a.x), a.y + f * (b_end.y - a.y)};
    if (vertical) {
      // Rotated by -90 degrees: the text runs up the page and its ascent points to -x.
      spots.push_back({{at.x - 1.2, at.y}, "middle"});
      spots.push_back({{at.x + 1.2 + 0.8 * s, at.y}, "middle"});
    } else {
      spots.push_back({{at.x, at.y - 1.2}, "middle"});
      spots.push_back({{at.x, at.y + 1.2 + 0.8 * s}, "middle"});
    }
  }
  // Then beyond the ends, and further from the line all along it.
  for (const double gap : {2.0, 6.0, 10.0}) {
    if (vertical) {
      const double x = a.x + 0.3 * s;
      spots.push_back({{x, std::min(a.y, b_end.y) - gap}, "start"});
      spots.push_back({{x, std::max(a.y, b_end.y) + gap}, "end"});
    } else {
      const double y = a.y + 0.3 * s;
      spots.push_back({{std::max(a.x, b_end.x) + gap, y}, "start"});
      spots.push_back({{std::min(a.x, b_end.x) - gap, y}, "end"});
    }
  }
  for (const double offset : {1.2, 3.0, 5.0, 7.0, 10.0}) {
    for (int k = 0; k <= 10; ++k) {
      const double f = 0.1 * k;
      const Point at{a.x + f * (b_end.x - a.x), a.y + f * (b_end.y - a.y)};
      if (vertical) {
        spots.push_back({{at.x - offset, at.y}, "middle"});
        spots.push_back({{at.x + offset + 0.8 * s, at.y}, "middle"});
      } else {
        spots.push_back({{at.x, at.y - offset}, "middle"});
        spots.push_back({{at.x, at.y + offset + 0.8 * s}, "middle"});
      }
    }
  }
  return spots;
}

void ExtensionLine(svg::Builder* b, LabelLayout* layout, Point a, Point b_end) {
  b->Line(a, b_end, svg::Style().Stroke(kInk).StrokeWidth(0.15).Dash("1 1"));
  layout->AddSegment(a, b_end);
}

// A label still to be placed: its text, style and candidate spots, and the polygon it may sit in.
// `leader_radius` < 0: no leader line; else one to the circle (leader_centre, leader_radius)
// when the label lands far from it.
struct PendingLabel {
  std::string text;
  svg::TextStyle style;
  std::vector<Spot> spots;
  int inside = -1;
  Point leader_centre{};
  double leader_radius = -1.0;
};

}  // namespace

planner::Landmark FloorLandmark(const Scene& scene) {
  if (scene.landmark) return *scene.landmark;
  planner::Landmark landmark;
  landmark.name = "patient frame origin";
  landmark.p_W = scene.X_WP.translation().head<2>();
  return landmark;
}

std::string RenderFloorSheet(const Scene& scene, const planner::PlanResult& plan,
                             const std::string& plan_label) {
  const int robots = static_cast<int>(scene.robots.size());
  if (static_cast<int>(plan.placement.base_xy.size()) != robots) {
    throw std::invalid_argument(
        fmt::format("plan: placement has {} base positions for the scene's {} robots",
                    plan.placement.base_xy.size(), robots));
  }
  const planner::Landmark landmark = FloorLandmark(scene);
  std::vector<double> radii;
  for (const planner::SceneRobot& robot : scene.robots) {
    radii.push_back(robot.robot ? planner::FootprintRadius(*robot.robot) : 0.0);
  }
  std::vector<std::vector<Vector2>> objects;
  for (const planner::EnvironmentObject& object : scene.environment) {
    objects.push_back(ObjectFootprint(object));
  }

  // The content's extent in W, and the smallest standard scale at which it fits the frame.
  double x_min = landmark.p_W.x(), x_max = x_min, y_min = landmark.p_W.y(), y_max = y_min;
  auto extend = [&](const Vector2& p, double radius) {
    x_min = std::min(x_min, p.x() - radius);
    x_max = std::max(x_max, p.x() + radius);
    y_min = std::min(y_min, p.y() - radius);
    y_max = std::max(y_max, p.y() + radius);
  };
  for (int r = 0; r < robots; ++r) extend(plan.placement.base_xy[r], radii[r]);
  for (const std::vector<Vector2>& outline : objects) {
    for (const Vector2& p : outline) extend(p, 0.0);
  }
  int scale = kScales[std::size(kScales) - 1];
  for (const int candidate : kScales) {
    const double mm_per_m = 1000.0 / candidate;
    if ((y_max - y_min) * mm_per_m <= kDrawWidth - 2.0 * kRoom &&
        (x_max - x_min) * mm_per_m <= kDrawHeight - 2.0 * kRoom) {
      scale = candidate;
      break;
    }
  }
  const SheetMap map(0.5 * (x_min + x_max), 0.5 * (y_min + y_max), scale);

  svg::Builder b(kPageWidth, kPageHeight, 2);
  LabelLayout layout;
  b.Rect(0, 0, kPageWidth, kPageHeight, svg::Style().Fill("#fff").Stroke("none"));
  const svg::TextStyle body = svg::TextStyle().Size(3.5).Fill(kInk);
  layout.Fixed(&b, {kMargin, kMargin + 4}, "Floor set-up: " + scene.name,
               svg::TextStyle().Size(6).Bold().Fill(kInk));
  layout.Fixed(&b, {kMargin, kMargin + 11},
               "Plan: " + plan_label + " (" + planner::ToString(plan.status) + ")", body);
  layout.Fixed(&b, {kMargin, kMargin + 16.5},
               fmt::format("Base centres measured from: {} (x {} mm, y {} mm in the world frame)",
                           landmark.name, Mm(landmark.p_W.x()), Mm(landmark.p_W.y())),
               body);
  layout.Fixed(
      &b, {kMargin, kMargin + 22},
      fmt::format("Scale 1:{} on A4: print at 100 % (no fit to page); check the scale bar.", scale),
      svg::TextStyle().Size(3.5).Bold().Fill(kInk));
  b.Rect(kDrawLeft, kDrawTop, kDrawWidth, kDrawHeight,
         svg::Style().Fill("none").Stroke(kInk).StrokeWidth(0.3));
  // Labels in the drawing stay 1 mm inside its frame.
  const Box frame{kDrawLeft + 1, kDrawTop + 1, kDrawLeft + kDrawWidth - 1,
                  kDrawTop + kDrawHeight - 1};

  // The geometry first, into the layout; the labels are placed once all of it is known, in
  // order of how much room they need next to their anchor: dimensions, yaws, robot names, the
  // landmark, the objects.
  std::vector<PendingLabel> dimensions, names, yaws, object_labels;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    if (objects[i].size() < 3) continue;
    std::vector<Point> outline;
    Vector2 centre = Vector2::Zero();
    Box extent{1e300, 1e300, -1e300, -1e300};
    for (const Vector2& p : objects[i]) {
      const Point q = map(p);
      outline.push_back(q);
      extent = {std::min(extent.x0, q.x), std::min(extent.y0, q.y), std::max(extent.x1, q.x),
                std::max(extent.y1, q.y)};
      centre += p / static_cast<double>(objects[i].size());
    }
    b.Polygon(outline, svg::Style().Fill(kObjectFill).Stroke("#777").StrokeWidth(0.25));
    const int index = layout.AddPolygon(outline);
    const svg::TextStyle style = svg::TextStyle().Size(3).Fill("#444");
    // Inside the outline when the name fits there, else beside it.
    object_labels.push_back({scene.environment[i].name,
                             svg::TextStyle(style).Baseline("middle"),
                             {{map(centre), "middle"}},
                             index});
    object_labels.push_back({scene.environment[i].name, style, SpotsAround(extent, 3), -1});
  }

  const Point p_L = map(landmark.p_W);
  for (int r = 0; r < robots; ++r) {
    const Vector2& p_WB = plan.placement.base_xy[r];
    const Point centre = map(p_WB);
    const double radius = std::max(map.Length(radii[r]), 1.0);
    b.Circle(centre, radius, svg::Style().Fill(kBaseFill).Stroke(kInk).StrokeWidth(0.35));
    layout.AddDisc(centre, radius);
    b.Line({centre.x - 2, centre.y}, {centre.x + 2, centre.y},
           svg::Style().Stroke(kInk).StrokeWidth(0.2));
    b.Line({centre.x, centre.y - 2}, {centre.x, centre.y + 2},
           svg::Style().Stroke(kInk).StrokeWidth(0.2));
    layout.AddSegment({centre.x - 2, centre.y}, {centre.x + 2, centre.y});
    layout.AddSegment({centre.x, centre.y - 2}, {centre.x, centre.y + 2});
    // The base's x axis (yaw from the world x axis, counter-clockwise seen from above).
    const double yaw = scene.robots[r].base_yaw;
    const double axis = std::max(radius * 1.4, 8.0);
    const Point direction{std::sin(yaw), std::cos(yaw)};
    const Point tip{centre.x + axis * direction.x, centre.y + axis * direction.y};
    b.Line(centre, tip, svg::Style().Stroke("#c00").StrokeWidth(0.35));
    Arrowhead(&b, &layout, tip, direction);
    layout.AddSegment(centre, tip);
    PendingLabel yaw_label{
        fmt::format("x of base, yaw {} deg", svg::Num(RadToDeg(yaw), 1)),
        svg::TextStyle().Size(2.8).Fill("#c00"),
        {{{tip.x + 1.5 * direction.x, tip.y + 1.5 * direction.y + 1.2},
          direction.x < -0.3 ? "end" : (direction.x > 0.3 ? "start" : "middle")}}};
    const std::vector<Spot> around_tip =
        SpotsAround({tip.x - 1.0, tip.y - 1.0, tip.x + 1.0, tip.y + 1.0}, 2.8);
    yaw_label.spots.insert(yaw_label.spots.end(), around_tip.begin(), around_tip.end());
    yaw_label.leader_centre = tip;
    yaw_label.leader_radius = 1.0;
    yaws.push_back(std::move(yaw_label));
    names.push_back(
        {scene.robots[r].name, svg::TextStyle().Size(3.5).Bold().Fill(kInk),
         SpotsAround({centre.x - radius, centre.y - radius, centre.x + radius, centre.y + radius},
                     3.5),
         -1, centre, radius});

    // y from the landmark on a row above the landmark, x on a column outside the footprint.
    const double side = p_WB.y() >= landmark.p_W.y() ? 1.0 : -1.0;
    const double row = p_L.y - 8.0 - 6.0 * r;
    const double column = centre.x + side * (radius + 6.0);
    const svg::TextStyle dimension = svg::TextStyle().Size(kDimensionSize).Fill(kInk);
    ExtensionLine(&b, &layout, p_L, {p_L.x, row - 1.5});
    ExtensionLine(&b, &layout, centre, {centre.x, row - 1.5});
    dimensions.push_back({fmt::format("y {} mm", Mm(p_WB.y() - landmark.p_W.y())), dimension,
                          Dimension(&b, &layout, {p_L.x, row}, {centre.x, row}, false)});
    ExtensionLine(&b, &layout, p_L, {column + side * 1.5, p_L.y});
    ExtensionLine(&b, &layout, centre, {column + side * 1.5, centre.y});
    dimensions.push_back({fmt::format("x {} mm", Mm(p_WB.x() - landmark.p_W.x())),
                          svg::TextStyle(dimension).Rotate(-90),
                          Dimension(&b, &layout, {column, p_L.y}, {column, centre.y}, true)});
  }

  // The landmark, over the dimension lines that start from it.
  b.Circle(p_L, 1.6, svg::Style().Fill("#fff").Stroke(kInk).StrokeWidth(0.35));
  b.Line({p_L.x - 3, p_L.y}, {p_L.x + 3, p_L.y}, svg::Style().Stroke(kInk).StrokeWidth(0.3));
  b.Line({p_L.x, p_L.y - 3}, {p_L.x, p_L.y + 3}, svg::Style().Stroke(kInk).StrokeWidth(0.3));
  layout.AddDisc(p_L, 1.6);
  layout.AddSegment({p_L.x - 3, p_L.y}, {p_L.x + 3, p_L.y});
  layout.AddSegment({p_L.x, p_L.y - 3}, {p_L.x, p_L.y + 3});
  PendingLabel landmark_label{
      landmark.name, svg::TextStyle().Size(3).Fill(kInk), {{{p_L.x + 2.5, p_L.y + 4.5}, "start"}}};
  const std::vector<Spot> around_landmark =
      SpotsAround({p_L.x - 3.0, p_L.y - 3.0, p_L.x + 3.0, p_L.y + 3.0}, 3);
  landmark_label.spots.insert(landmark_label.spots.end(), around_landmark.begin(),
                              around_landmark.end());

  // The world axes and the scale bar, in the frame's corners.
  const Point axes{kDrawLeft + 6, kDrawTop + 6};
  b.Line(axes, {axes.x, axes.y + 12}, svg::Style().Stroke(kInk).StrokeWidth(0.35));
  Arrowhead(&b, &layout, {axes.x, axes.y + 12}, {0, 1});
  layout.AddSegment(axes, {axes.x, axes.y + 12});
  layout.Fixed(&b, {axes.x + 1.5, axes.y + 15}, "+x", svg::TextStyle().Size(3).Fill(kInk));
  b.Line(axes, {axes.x + 12, axes.y}, svg::Style().Stroke(kInk).StrokeWidth(0.35));
  Arrowhead(&b, &layout, {axes.x + 12, axes.y}, {1, 0});
  layout.AddSegment(axes, {axes.x + 12, axes.y});
  layout.Fixed(&b, {axes.x + 12, axes.y + 4.2}, "+y",
               svg::TextStyle().Size(3).Anchor("middle").Fill(kInk));
  layout.Fixed(&b, {axes.x + 1.5, axes.y - 1.5}, "world frame, seen from above",
               svg::TextStyle().Size(2.5).Fill("#444"));

  const double bar_metres = scale <= 25 ? 1.0 : (scale <= 100 ? 2.0 : 5.0);
  const double bar = map.Length(bar_metres);
  const Point bar_start{kDrawLeft + kDrawWidth - 12 - bar, kDrawTop + kDrawHeight - 8};
  for (int k = 0; k < 10; ++k) {
    b.Rect(bar_start.x + k * bar / 10, bar_start.y, bar / 10, 1.5,
           svg::Style().Fill(k % 2 == 0 ? kInk : "#fff").Stroke(kInk).StrokeWidth(0.15));
  }
  layout.AddRectangle(bar_start.x, bar_start.y, bar, 1.5);
  layout.Fixed(&b, {bar_start.x, bar_start.y + 5}, "0",
               svg::TextStyle().Size(3).Anchor("middle").Fill(kInk));
  layout.Fixed(&b, {bar_start.x + bar, bar_start.y + 5},
               fmt::format("{} mm", svg::Num(1000 * bar_metres, 0)),
               svg::TextStyle().Size(3).Anchor("middle").Fill(kInk));
  layout.Fixed(&b, {bar_start.x + 0.5 * bar, bar_start.y - 1.5},
               fmt::format("{} mm on paper", svg::Num(bar, 1)),
               svg::TextStyle().Size(2.5).Anchor("middle").Fill("#444"));

  // The labels of the drawing, over its geometry.
  for (const std::vector<PendingLabel>* group : {&dimensions, &yaws, &names}) {
    for (const PendingLabel& label : *group) {
      layout.Place(&b, label.spots, label.text, label.style, frame);
      if (label.leader_radius >= 0.0) {
        layout.Leader(&b, label.leader_centre, label.leader_radius, label.style.fill);
      }
    }
  }
  layout.Place(&b, landmark_label.spots, landmark_label.text, landmark_label.style, frame);
  layout.Leader(&b, p_L, 2.0, kInk);
  // Each object has two entries: inside its outline if it fits, else around it.
  for (std::size_t k = 0; k + 1 < object_labels.size(); k += 2) {
    const PendingLabel& in = object_labels[k];
    const PendingLabel& out = object_labels[k + 1];
    if (!layout.Place(&b, in.spots, in.text, in.style, frame, in.inside, /*force=*/false)) {
      layout.Place(&b, out.spots, out.text, out.style, frame);
    }
  }

  // The table: one row per robot, each column as wide as its widest text plus a gap, the
  // page's remaining width shared out between the columns.
  const double table_top = kDrawTop + kDrawHeight + 10;
  const char* headers[] = {"robot",     "x (mm)",      "y (mm)",
                           "yaw (deg)", "base z (mm)", "footprint r (mm)"};
  std::vector<std::array<std::string, 6>> rows;
  for (int r = 0; r < robots; ++r) {
    const Vector2& p_WB = plan.placement.base_xy[r];
    rows.push_back({scene.robots[r].name, Mm(p_WB.x() - landmark.p_W.x()),
                    Mm(p_WB.y() - landmark.p_W.y()),
                    svg::Num(RadToDeg(scene.robots[r].base_yaw), 1), Mm(scene.robots[r].base_z),
                    Mm(radii[r])});
  }
  constexpr double kColumnGap = 4.0;
  double widths[6];
  double total = 0.0;
  for (int c = 0; c < 6; ++c) {
    widths[c] = kBoldCharWidth * 3.5 * static_cast<double>(Characters(headers[c]));
    for (const auto& row : rows) {
      widths[c] = std::max(widths[c], kCharWidth * 3.5 * static_cast<double>(Characters(row[c])));
    }
    widths[c] += kColumnGap;
    total += widths[c];
  }
  const double spare = std::max(0.0, (kPageWidth - 2.0 * kMargin + kColumnGap - total) / 6.0);
  double columns[6] = {kMargin};
  for (int c = 1; c < 6; ++c) columns[c] = columns[c - 1] + widths[c - 1] + spare;
  for (int c = 0; c < 6; ++c) {
    layout.Fixed(&b, {columns[c], table_top}, headers[c],
                 svg::TextStyle().Size(3.5).Bold().Fill(kInk));
  }
  b.Line({kMargin, table_top + 1.5}, {kPageWidth - kMargin, table_top + 1.5},
         svg::Style().Stroke(kInk).StrokeWidth(0.3));
  for (int r = 0; r < robots; ++r) {
    const double y = table_top + 7 + 6 * r;
    for (int c = 0; c < 6; ++c) layout.Fixed(&b, {columns[c], y}, rows[r][c], body);
  }
  const double notes = table_top + 7 + 6 * robots + 3;
  layout.Fixed(
      &b, {kMargin, notes},
      "x, y: from the landmark to the base centre along the world axes; yaw: the base's x axis "
      "from +x,",
      svg::TextStyle().Size(3).Fill("#444"));
  layout.Fixed(
      &b, {kMargin, notes + 4.5},
      "counter-clockwise seen from above. Base z is the height of the base frame (set on the "
      "cart).",
      svg::TextStyle().Size(3).Fill("#444"));
  std::string sheet = b.Finish("Floor set-up sheet: " + scene.name);
  // Millimetres on paper: the builder writes CSS pixels.
  const std::string pixels =
      fmt::format("width=\"{}\" height=\"{}\"", svg::Num(kPageWidth, 1), svg::Num(kPageHeight, 1));
  const std::size_t at = sheet.find(pixels);
  if (at != std::string::npos) {
    sheet.replace(at, pixels.size(),
                  fmt::format("width=\"{}mm\" height=\"{}mm\"", svg::Num(kPageWidth, 1),
                              svg::Num(kPageHeight, 1)));
  }
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n" + sheet + "\n";
}

}  // namespace roboplace::report
