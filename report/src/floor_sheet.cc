// The floor set-up sheet (floor_sheet.h): a to-scale top view on A4 with the bases dimensioned
// from the landmark, and the same numbers in a table.
#include "roboplace/report/floor_sheet.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "roboplace/planner/placement.h"
#include "roboplace/report/svg.h"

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

// An arrowhead at `tip` pointing along `direction` (page mm).
void Arrowhead(svg::Builder* b, Point tip, Point direction) {
  const double norm = std::hypot(direction.x, direction.y);
  if (!(norm > 0.0)) return;
  const double ux = direction.x / norm, uy = direction.y / norm;
  const double length = 2.2, half_width = 0.7;
  const std::vector<Point> head = {
      tip,
      {tip.x - length * ux - half_width * uy, tip.y - length * uy + half_width * ux},
      {tip.x - length * ux + half_width * uy, tip.y - length * uy - half_width * ux}};
  b->Polygon(head, svg::Style().Fill(kInk).Stroke("none"));
}

// A dimension line from a to b (page mm) with arrowheads at both ends and its label beside it.
void Dimension(svg::Builder* b, Point a, Point b_end, const std::string& label, bool vertical) {
  b->Line(a, b_end, svg::Style().Stroke(kInk).StrokeWidth(0.25));
  Arrowhead(b, a, {a.x - b_end.x, a.y - b_end.y});
  Arrowhead(b, b_end, {b_end.x - a.x, b_end.y - a.y});
  const Point middle{0.5 * (a.x + b_end.x), 0.5 * (a.y + b_end.y)};
  if (vertical) {
    b->Text({middle.x - 1.2, middle.y}, label,
            svg::TextStyle().Size(3.2).Anchor("middle").Rotate(-90).Fill(kInk));
  } else {
    b->Text({middle.x, middle.y - 1.2}, label,
            svg::TextStyle().Size(3.2).Anchor("middle").Fill(kInk));
  }
}

void ExtensionLine(svg::Builder* b, Point a, Point b_end) {
  b->Line(a, b_end, svg::Style().Stroke(kInk).StrokeWidth(0.15).Dash("1 1"));
}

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
  b.Rect(0, 0, kPageWidth, kPageHeight, svg::Style().Fill("#fff").Stroke("none"));
  const svg::TextStyle body = svg::TextStyle().Size(3.5).Fill(kInk);
  b.Text({kMargin, kMargin + 4}, "Floor set-up: " + scene.name,
         svg::TextStyle().Size(6).Bold().Fill(kInk));
  b.Text({kMargin, kMargin + 11},
         "Plan: " + plan_label + " (" + planner::ToString(plan.status) + ")", body);
  b.Text({kMargin, kMargin + 16.5},
         fmt::format("Base centres measured from: {} (x {} mm, y {} mm in the world frame)",
                     landmark.name, Mm(landmark.p_W.x()), Mm(landmark.p_W.y())),
         body);
  b.Text(
      {kMargin, kMargin + 22},
      fmt::format("Scale 1:{} on A4: print at 100 % (no fit to page); check the scale bar.", scale),
      svg::TextStyle().Size(3.5).Bold().Fill(kInk));
  b.Rect(kDrawLeft, kDrawTop, kDrawWidth, kDrawHeight,
         svg::Style().Fill("none").Stroke(kInk).StrokeWidth(0.3));

  // The environment, then the bases above it.
  for (std::size_t i = 0; i < objects.size(); ++i) {
    if (objects[i].size() < 3) continue;
    std::vector<Point> outline;
    Vector2 centre = Vector2::Zero();
    for (const Vector2& p : objects[i]) {
      outline.push_back(map(p));
      centre += p / static_cast<double>(objects[i].size());
    }
    b.Polygon(outline, svg::Style().Fill(kObjectFill).Stroke("#777").StrokeWidth(0.25));
    b.Text(map(centre), scene.environment[i].name,
           svg::TextStyle().Size(3).Anchor("middle").Baseline("middle").Fill("#444"));
  }

  const Point p_L = map(landmark.p_W);
  for (int r = 0; r < robots; ++r) {
    const Vector2& p_WB = plan.placement.base_xy[r];
    const Point centre = map(p_WB);
    const double radius = map.Length(radii[r]);
    b.Circle(centre, std::max(radius, 1.0),
             svg::Style().Fill(kBaseFill).Stroke(kInk).StrokeWidth(0.35));
    b.Line({centre.x - 2, centre.y}, {centre.x + 2, centre.y},
           svg::Style().Stroke(kInk).StrokeWidth(0.2));
    b.Line({centre.x, centre.y - 2}, {centre.x, centre.y + 2},
           svg::Style().Stroke(kInk).StrokeWidth(0.2));
    // The base's x axis (yaw from the world x axis, counter-clockwise seen from above).
    const double yaw = scene.robots[r].base_yaw;
    const double axis = std::max(radius * 1.4, 8.0);
    const Point direction{std::sin(yaw), std::cos(yaw)};
    const Point tip{centre.x + axis * direction.x, centre.y + axis * direction.y};
    b.Line(centre, tip, svg::Style().Stroke("#c00").StrokeWidth(0.35));
    Arrowhead(&b, tip, direction);
    b.Text({tip.x + 1.5 * direction.x, tip.y + 1.5 * direction.y + 1.2},
           fmt::format("x of base, yaw {} deg", svg::Num(RadToDeg(yaw), 1)),
           svg::TextStyle().Size(2.8).Fill("#c00").Anchor(direction.x < -0.3 ? "end" : "start"));
    b.Text({centre.x, centre.y + std::max(radius, 1.0) + 4}, scene.robots[r].name,
           svg::TextStyle().Size(3.5).Bold().Anchor("middle").Fill(kInk));

    // y from the landmark on a row above the landmark, x on a column outside the footprint.
    const double side = p_WB.y() >= landmark.p_W.y() ? 1.0 : -1.0;
    const double row = p_L.y - 8.0 - 6.0 * r;
    const double column = centre.x + side * (std::max(radius, 1.0) + 6.0);
    ExtensionLine(&b, p_L, {p_L.x, row - 1.5});
    ExtensionLine(&b, centre, {centre.x, row - 1.5});
    Dimension(&b, {p_L.x, row}, {centre.x, row},
              fmt::format("y {} mm", Mm(p_WB.y() - landmark.p_W.y())), false);
    ExtensionLine(&b, p_L, {column + side * 1.5, p_L.y});
    ExtensionLine(&b, centre, {column + side * 1.5, centre.y});
    Dimension(&b, {column, p_L.y}, {column, centre.y},
              fmt::format("x {} mm", Mm(p_WB.x() - landmark.p_W.x())), true);
  }

  // The landmark, over the dimension lines that start from it.
  b.Circle(p_L, 1.6, svg::Style().Fill("#fff").Stroke(kInk).StrokeWidth(0.35));
  b.Line({p_L.x - 3, p_L.y}, {p_L.x + 3, p_L.y}, svg::Style().Stroke(kInk).StrokeWidth(0.3));
  b.Line({p_L.x, p_L.y - 3}, {p_L.x, p_L.y + 3}, svg::Style().Stroke(kInk).StrokeWidth(0.3));
  b.Text({p_L.x + 2.5, p_L.y + 4.5}, landmark.name, svg::TextStyle().Size(3).Fill(kInk));

  // The world axes and the scale bar, in the frame's corners.
  const Point axes{kDrawLeft + 6, kDrawTop + 6};
  b.Line(axes, {axes.x, axes.y + 12}, svg::Style().Stroke(kInk).StrokeWidth(0.35));
  Arrowhead(&b, {axes.x, axes.y + 12}, {0, 1});
  b.Text({axes.x + 1.5, axes.y + 15}, "+x", svg::TextStyle().Size(3).Fill(kInk));
  b.Line(axes, {axes.x + 12, axes.y}, svg::Style().Stroke(kInk).StrokeWidth(0.35));
  Arrowhead(&b, {axes.x + 12, axes.y}, {1, 0});
  b.Text({axes.x + 14, axes.y + 1}, "+y", svg::TextStyle().Size(3).Fill(kInk));
  b.Text({axes.x + 1.5, axes.y - 1.5}, "world frame, seen from above",
         svg::TextStyle().Size(2.5).Fill("#444"));

  const double bar_metres = scale <= 25 ? 1.0 : (scale <= 100 ? 2.0 : 5.0);
  const double bar = map.Length(bar_metres);
  const Point bar_start{kDrawLeft + kDrawWidth - 6 - bar, kDrawTop + kDrawHeight - 8};
  for (int k = 0; k < 10; ++k) {
    b.Rect(bar_start.x + k * bar / 10, bar_start.y, bar / 10, 1.5,
           svg::Style().Fill(k % 2 == 0 ? kInk : "#fff").Stroke(kInk).StrokeWidth(0.15));
  }
  b.Text({bar_start.x, bar_start.y + 5}, "0", svg::TextStyle().Size(3).Anchor("middle").Fill(kInk));
  b.Text({bar_start.x + bar, bar_start.y + 5}, fmt::format("{} mm", svg::Num(1000 * bar_metres, 0)),
         svg::TextStyle().Size(3).Anchor("middle").Fill(kInk));
  b.Text({bar_start.x + 0.5 * bar, bar_start.y - 1.5},
         fmt::format("{} mm on paper", svg::Num(bar, 1)),
         svg::TextStyle().Size(2.5).Anchor("middle").Fill("#444"));

  // The table: one row per robot.
  const double table_top = kDrawTop + kDrawHeight + 10;
  const double columns[] = {kMargin,       kMargin + 40,  kMargin + 70,
                            kMargin + 100, kMargin + 125, kMargin + 150};
  const char* headers[] = {"robot",     "x (mm)",      "y (mm)",
                           "yaw (deg)", "base z (mm)", "footprint r (mm)"};
  for (int c = 0; c < 6; ++c) {
    b.Text({columns[c], table_top}, headers[c], svg::TextStyle().Size(3.5).Bold().Fill(kInk));
  }
  b.Line({kMargin, table_top + 1.5}, {kPageWidth - kMargin, table_top + 1.5},
         svg::Style().Stroke(kInk).StrokeWidth(0.3));
  for (int r = 0; r < robots; ++r) {
    const double y = table_top + 7 + 6 * r;
    const Vector2& p_WB = plan.placement.base_xy[r];
    const std::string cells[] = {scene.robots[r].name,
                                 Mm(p_WB.x() - landmark.p_W.x()),
                                 Mm(p_WB.y() - landmark.p_W.y()),
                                 svg::Num(RadToDeg(scene.robots[r].base_yaw), 1),
                                 Mm(scene.robots[r].base_z),
                                 Mm(radii[r])};
    for (int c = 0; c < 6; ++c) b.Text({columns[c], y}, cells[c], body);
  }
  const double notes = table_top + 7 + 6 * robots + 3;
  b.Text({kMargin, notes},
         "x, y: from the landmark to the base centre along the world axes; yaw: the base's x axis "
         "from +x,",
         svg::TextStyle().Size(3).Fill("#444"));
  b.Text({kMargin, notes + 4.5},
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
