// The drawings to scale: the top view of the room and the robots at each trajectory.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "drawing.h"
#include "format.h"
#include "plots.h"
#include "roboplace/planner/placement.h"
#include "sections.h"
#include "svg.h"

namespace roboplace::report::internal {
namespace {

using planner::PoseRecord;

svg::Point MapV(const svg::Viewport& vp, const Vector2& p) { return vp.Map(p.x(), p.y()); }

std::vector<svg::Point> MapAll(const svg::Viewport& vp, const std::vector<Vector2>& points) {
  std::vector<svg::Point> out;
  out.reserve(points.size());
  for (const Vector2& p : points) out.push_back(MapV(vp, p));
  return out;
}

void DrawBodies(svg::Builder* b, const svg::Viewport& vp, std::vector<Body> bodies) {
  std::stable_sort(bodies.begin(), bodies.end(),
                   [](const Body& a, const Body& c) { return a.depth < c.depth; });
  for (const Body& body : bodies) {
    // A third of a pixel is below what the eye (or the printer) resolves.
    const std::vector<svg::Point> pts = svg::SimplifyPolygon(MapAll(vp, body.outline), 0.35);
    b->Polygon(pts, svg::Style().Class(body.css_class));
  }
}

// Light grid lines every "nice" step with labels along the bottom and left edges.
void DrawFloorGrid(svg::Builder* b, const svg::Viewport& vp, const char* u_name, const char* v_name,
                   bool labels) {
  const double span = std::max(vp.x_max() - vp.x_min(), vp.y_max() - vp.y_min());
  const std::vector<double> probe = NiceTicks(0.0, span, 6);
  const double step = probe.size() > 1 ? probe[1] - probe[0] : 0.5;
  const std::vector<double> xs =
      NiceTicks(vp.x_min(), vp.x_max(), 1 + int((vp.x_max() - vp.x_min()) / step));
  const std::vector<double> ys =
      NiceTicks(vp.y_min(), vp.y_max(), 1 + int((vp.y_max() - vp.y_min()) / step));
  for (const double x : xs) {
    b->Line(vp.Map(x, vp.y_min()), vp.Map(x, vp.y_max()), svg::Style().Class("floorgrid"));
  }
  for (const double y : ys) {
    b->Line(vp.Map(vp.x_min(), y), vp.Map(vp.x_max(), y), svg::Style().Class("floorgrid"));
  }
  if (!labels) return;
  const double xsp = xs.size() > 1 ? xs[1] - xs[0] : step;
  const double ysp = ys.size() > 1 ? ys[1] - ys[0] : step;
  for (size_t k = 0; k < xs.size(); ++k) {
    const svg::Point p = vp.Map(xs[k], vp.y_min());
    if (p.x < vp.left() + 14 || p.x > vp.left() + vp.width() - 14) continue;
    b->Text({p.x, p.y - 3},
            TickLabel(xs[k], xsp) + (k + 2 == xs.size() ? std::string(" ") + u_name : ""),
            svg::TextStyle().Size(9.5).Anchor("middle").Class("tick"));
  }
  for (size_t k = 0; k < ys.size(); ++k) {
    const svg::Point p = vp.Map(vp.x_min(), ys[k]);
    if (p.y < vp.top() + 10 || p.y > vp.top() + vp.height() - 14) continue;
    b->Text({p.x + 3, p.y - 2},
            TickLabel(ys[k], ysp) + (k + 2 == ys.size() ? std::string(" ") + v_name : ""),
            svg::TextStyle().Size(9.5).Class("tick"));
  }
}

// A scale bar of a round length at the bottom right of the viewport.
void DrawScaleBar(svg::Builder* b, const svg::Viewport& vp) {
  const double target = 0.22 * vp.width() / vp.scale_x();  // about a fifth of the width, in m
  const double magnitude = std::pow(10.0, std::floor(std::log10(target)));
  double length = magnitude;
  for (const double m : {2.0, 5.0, 10.0}) {
    if (m * magnitude <= target) length = m * magnitude;
  }
  const double px = length * vp.scale_x();
  const double x1 = vp.left() + vp.width() - 12, x0 = x1 - px, y = vp.top() + 24;
  b->Rect(x0 - 4, y - 16, px + 8, 22, svg::Style().Fill("#fff").FillOpacity(0.8));
  b->Line({x0, y}, {x1, y}, svg::Style().Stroke("#111").StrokeWidth(2));
  b->Line({x0, y - 4}, {x0, y + 3}, svg::Style().Stroke("#111").StrokeWidth(1));
  b->Line({x1, y - 4}, {x1, y + 3}, svg::Style().Stroke("#111").StrokeWidth(1));
  const std::string text =
      length >= 1.0 ? Fixed(length, 0) + " m" : Fixed(length * 1000.0, 0) + " mm";
  b->Text({(x0 + x1) / 2, y - 5}, text, svg::TextStyle().Size(10).Anchor("middle"));
}

// Arrow from a to b (screen), with a small head, and a label past its tip.
void DrawArrow(svg::Builder* b, svg::Point a, svg::Point c, const std::string& label,
               const std::string& colour) {
  b->Line(a, c, svg::Style().Stroke(colour).StrokeWidth(1.6));
  const double dx = c.x - a.x, dy = c.y - a.y, n = std::hypot(dx, dy);
  if (!(n > 1e-9)) return;
  const double ux = dx / n, uy = dy / n;
  const std::vector<svg::Point> head = {c,
                                        {c.x - 7 * ux + 3.5 * uy, c.y - 7 * uy - 3.5 * ux},
                                        {c.x - 7 * ux - 3.5 * uy, c.y - 7 * uy + 3.5 * ux}};
  b->Polygon(head, svg::Style().Fill(colour));
  b->Text({c.x + 8 * ux, c.y + 8 * uy + 3.5}, label,
          svg::TextStyle().Size(10.5).Anchor("middle").Bold().Class("lbl"));
}

void DrawPatientAxes(svg::Builder* b, const svg::Viewport& vp, const planner::Scene& scene,
                     View view, double length) {
  const Vector3 o = scene.X_WP.translation();
  const char* names[3] = {"xP", "yP", "zP"};
  for (int k = 0; k < 3; ++k) {
    const Vector3 tip = o + length * scene.X_WP.linear().col(k);
    const Vector2 a = Project(view, o), c = Project(view, tip);
    // An axis seen end-on has no direction on the page.
    if ((c - a).norm() < 0.2 * length) continue;
    DrawArrow(b, MapV(vp, a), MapV(vp, c), names[k], "#111");
  }
}

// Places text labels next to their anchors without overlapping one another: tries above,
// below, right and left of the anchor box and skips the label when all four collide.
class LabelPlacer {
 public:
  struct Box {
    double x0, y0, x1, y1;
  };
  bool Place(svg::Builder* b, Box anchor, const std::string& text, double size, bool bold,
             bool force = false) {
    double chars = 0;
    for (const unsigned char c : text) chars += (c & 0xc0) != 0x80 ? 1 : 0;
    const double w = chars * size * (bold ? 0.62 : 0.56), h = size;
    const double cx = 0.5 * (anchor.x0 + anchor.x1), cy = 0.5 * (anchor.y0 + anchor.y1);
    std::vector<Box> candidates;
    for (const double gap : {3.0, 9.0}) {
      const Box above{cx - w / 2, anchor.y0 - gap - h, cx + w / 2, anchor.y0 - gap};
      const Box below{cx - w / 2, anchor.y1 + gap, cx + w / 2, anchor.y1 + gap + h};
      const Box right{anchor.x1 + gap, cy - h / 2, anchor.x1 + gap + w, cy + h / 2};
      const Box left{anchor.x0 - gap - w, cy - h / 2, anchor.x0 - gap, cy + h / 2};
      candidates.insert(candidates.end(), {above,
                                           below,
                                           right,
                                           left,
                                           {right.x0, above.y0, right.x1, above.y1},
                                           {left.x0, above.y0, left.x1, above.y1},
                                           {right.x0, below.y0, right.x1, below.y1},
                                           {left.x0, below.y0, left.x1, below.y1}});
    }
    for (const Box& c : candidates) {
      if (c.x0 < 0 || c.y0 < 0 || c.x1 > b->width() || c.y1 > b->height()) continue;
      const bool clash = std::any_of(placed_.begin(), placed_.end(), [&](const Box& p) {
        return c.x0 < p.x1 && p.x0 < c.x1 && c.y0 < p.y1 && p.y0 < c.y1;
      });
      if (!clash) return Draw(b, c, text, size, bold);
    }
    return force ? Draw(b, candidates.front(), text, size, bold) : false;
  }
  /// Reserves an area (a marker) that labels must avoid.
  void Reserve(Box box) { placed_.push_back(box); }

 private:
  bool Draw(svg::Builder* b, const Box& c, const std::string& text, double size, bool bold) {
    placed_.push_back(c);
    b->Text({0.5 * (c.x0 + c.x1), c.y1 - 0.18 * size}, text,
            svg::TextStyle().Size(size).Anchor("middle").Bold(bold).Class("lbl"));
    return true;
  }
  std::vector<Box> placed_;
};

double PatientHeight(const PlanContext& ctx) {
  if (ctx.scene.trajectories.empty()) return ctx.scene.X_WP.translation().z();
  double z = 0.0;
  for (size_t i = 0; i < ctx.scene.trajectories.size(); ++i)
    z += ctx.EntryW(static_cast<int>(i)).z();
  return z / ctx.scene.trajectories.size();
}

// Index of the first trajectory where every robot has a reachable entry pose, else -1.
int ShowcaseTrajectory(const PlanContext& ctx) {
  for (size_t i = 0; i < ctx.scene.trajectories.size(); ++i) {
    bool all = true;
    for (int r = 0; r < ctx.num_robots(); ++r) {
      const PoseRecord* pose = ctx.EntryPose(static_cast<int>(i), r);
      all = all && pose != nullptr && pose->reachable && ctx.scene.robots[r].robot != nullptr;
    }
    if (all) return static_cast<int>(i);
  }
  return -1;
}

std::string FloorPlanSvg(const PlanContext& ctx, int showcase) {
  const planner::Scene& scene = ctx.scene;
  const double z_patient = PatientHeight(ctx);
  Bounds2 ext;
  for (int r = 0; r < ctx.num_robots(); ++r) {
    const planner::Bounds& bounds = scene.RobotBounds(r);
    ext.Add(Vector2(bounds.x_min, bounds.y_min));
    ext.Add(Vector2(bounds.x_max, bounds.y_max));
  }
  std::vector<Body> bodies = EnvironmentBodies(scene, View::kTop, ctx.meshes);
  for (const Body& body : bodies) ext.Add(body.outline);
  std::vector<double> reach(ctx.num_robots(), 0.0);
  for (int r = 0; r < ctx.num_robots(); ++r) {
    const Vector3 p = ctx.X_WB[r].translation();
    if (scene.robots[r].robot)
      reach[r] = ReachRadiusAtHeight(*scene.robots[r].robot, ctx.X_WB[r], z_patient);
    ext.Add(Vector2(p.x() - reach[r], p.y() - reach[r]));
    ext.Add(Vector2(p.x() + reach[r], p.y() + reach[r]));
    ext.Add(Vector2(p.x(), p.y()));
  }
  if (!ctx.input.workspace_regions.empty()) {
    for (const auto& polygons : ctx.input.workspace_regions) {
      for (const auto& polygon : polygons) ext.Add(polygon);
    }
  }
  for (size_t i = 0; i < scene.trajectories.size(); ++i) {
    ext.Add(Project(View::kTop, ctx.EntryW(static_cast<int>(i))));
  }
  ext.Pad(0.1);

  svg::Builder b(620, 560);
  const svg::Viewport vp(ext.u_min, ext.u_max, ext.v_min, ext.v_max, 4, 4, 612, 552, true);
  b.Rect(vp.left(), vp.top(), vp.width(), vp.height(), svg::Style().Fill("#fcfcfc").Stroke("#999"));
  DrawFloorGrid(&b, vp, "x (m)", "y (m)", true);

  // Allowed base region of each robot (its own bounds, else the scene's).
  for (int r = 0; r < ctx.num_robots(); ++r) {
    const planner::Bounds& bounds = scene.RobotBounds(r);
    const svg::Point b0 = vp.Map(bounds.x_min, bounds.y_max);
    const svg::Point b1 = vp.Map(bounds.x_max, bounds.y_min);
    b.Rect(b0.x, b0.y, b1.x - b0.x, b1.y - b0.y,
           svg::Style().Class("bounds").Stroke(RobotColour(r)));
  }

  // Workspace regions used for the initial guesses.
  for (size_t r = 0; r < ctx.input.workspace_regions.size(); ++r) {
    for (const auto& polygon : ctx.input.workspace_regions[r]) {
      std::vector<Vector2> pts(polygon.begin(), polygon.end());
      const std::vector<svg::Point> mapped = MapAll(vp, pts);
      b.Polygon(mapped, svg::Style().Class(fmt::format("r{} ws", r)));
    }
  }
  // Reach at the patient's height.
  for (int r = 0; r < ctx.num_robots(); ++r) {
    if (reach[r] <= 0.0) continue;
    const Vector3 p = ctx.X_WB[r].translation();
    b.Circle(vp.Map(p.x(), p.y()), reach[r] * vp.scale_x(),
             svg::Style().Class(fmt::format("r{} reach", r)));
  }

  // Environment, base footprints and the arms at the showcase trajectory.
  for (int r = 0; r < ctx.num_robots(); ++r) {
    const planner::SceneRobot& robot = scene.robots[r];
    if (!robot.robot) continue;
    const std::string cls = fmt::format("r{} lk", r);
    if (showcase >= 0) {
      const PoseRecord* pose = ctx.EntryPose(showcase, r);
      const RobotFigure f = PoseFigure(*robot.robot, robot.name, ctx.X_WB[r], pose->q, View::kTop,
                                       cls, fmt::format("r{} tl", r), ctx.meshes);
      bodies.insert(bodies.end(), f.bodies.begin(), f.bodies.end());
    } else {
      const std::vector<Body> base =
          BaseBodies(*robot.robot, robot.name, ctx.X_WB[r], View::kTop, cls, ctx.meshes);
      bodies.insert(bodies.end(), base.begin(), base.end());
    }
  }
  DrawBodies(&b, vp, bodies);

  // Trajectories (projected) and the patient frame.
  for (size_t i = 0; i < scene.trajectories.size(); ++i) {
    const int t = static_cast<int>(i);
    b.Line(MapV(vp, Project(View::kTop, ctx.EntryW(t))),
           MapV(vp, Project(View::kTop, ctx.TargetW(t))), svg::Style().Class("tline"));
    b.Circle(MapV(vp, Project(View::kTop, ctx.EntryW(t))), 1.6, svg::Style().Fill("#111"));
  }
  DrawPatientAxes(&b, vp, scene, View::kTop, 0.15);

  // Bases: marker, heading of the base x axis, name and position; then the environment's names
  // where there is room.
  LabelPlacer labels;
  for (int r = 0; r < ctx.num_robots(); ++r) {
    const Vector3 p = ctx.X_WB[r].translation();
    const svg::Point c = vp.Map(p.x(), p.y());
    labels.Reserve({c.x - 7, c.y - 7, c.x + 7, c.y + 7});
  }
  for (int r = 0; r < ctx.num_robots(); ++r) {
    const Vector3 p = ctx.X_WB[r].translation();
    const Vector3 x_axis = ctx.X_WB[r].linear().col(0);
    const svg::Point c = vp.Map(p.x(), p.y());
    const svg::Point h = vp.Map(p.x() + 0.18 * x_axis.x(), p.y() + 0.18 * x_axis.y());
    b.Line(c, h, svg::Style().Stroke(RobotColour(r)).StrokeWidth(2.5));
    b.Circle(c, 6, svg::Style().Fill("#fff").Stroke(RobotColour(r)).StrokeWidth(2.5));
    b.Circle(c, 2, svg::Style().Fill(RobotColour(r)));
    labels.Place(&b, {c.x - 7, c.y - 7, c.x + 7, c.y + 7},
                 scene.robots[r].name + " (" + Fixed(p.x(), 2) + ", " + Fixed(p.y(), 2) + ")", 11,
                 true, true);
  }
  for (const planner::EnvironmentObject& object : scene.environment) {
    const std::vector<svg::Point> outline =
        MapAll(vp, ShapeOutline(object.shape.shape, object.shape.X_LS, View::kTop, ctx.meshes));
    if (outline.empty()) continue;
    LabelPlacer::Box box{1e300, 1e300, -1e300, -1e300};
    for (const svg::Point& q : outline) {
      box = {std::min(box.x0, q.x), std::min(box.y0, q.y), std::max(box.x1, q.x),
             std::max(box.y1, q.y)};
    }
    const double cx = 0.5 * (box.x0 + box.x1), cy = 0.5 * (box.y0 + box.y1);
    // Large objects carry their name inside.
    if (box.x1 - box.x0 > 90 && box.y1 - box.y0 > 24) box = {cx, cy + 8, cx, cy + 8};
    labels.Place(&b, box, object.name, 10, false);
  }
  DrawScaleBar(&b, vp);
  return b.Finish("Top view of the room to scale: " + scene.name);
}

std::string ZoomSvg(const PlanContext& ctx) {
  const planner::Scene& scene = ctx.scene;
  Bounds2 ext;
  for (size_t i = 0; i < scene.trajectories.size(); ++i) {
    ext.Add(Project(View::kTop, ctx.EntryW(static_cast<int>(i))));
    ext.Add(Project(View::kTop, ctx.TargetW(static_cast<int>(i))));
  }
  ext.Add(Project(View::kTop, scene.X_WP.translation()));
  ext.Pad(0.035);
  const double cu = 0.5 * (ext.u_min + ext.u_max), cv = 0.5 * (ext.v_min + ext.v_max);
  const double half =
      std::max({0.08, 0.5 * (ext.u_max - ext.u_min), 0.5 * (ext.v_max - ext.v_min)});
  svg::Builder b(400, 400);
  const svg::Viewport vp(cu - half, cu + half, cv - half, cv + half, 4, 4, 392, 392, true);
  const std::string clip = ctx.ids->Next("clip");
  b.Rect(vp.left(), vp.top(), vp.width(), vp.height(), svg::Style().Fill("#fcfcfc").Stroke("#999"));
  b.ClipRect(clip, vp.left(), vp.top(), vp.width(), vp.height());
  b.BeginClippedGroup(clip);
  DrawFloorGrid(&b, vp, "x", "y", false);
  DrawBodies(&b, vp, EnvironmentBodies(scene, View::kTop, ctx.meshes));
  DrawPatientAxes(&b, vp, scene, View::kTop, 0.03);

  const double tick = 0.1 * half;  // roll indicator length, m
  LabelPlacer labels;
  for (size_t k = 0; k < scene.trajectories.size(); ++k) {
    const int i = static_cast<int>(k);
    const svg::Point pe = MapV(vp, Project(View::kTop, ctx.EntryW(i)));
    const svg::Point pg = MapV(vp, Project(View::kTop, ctx.TargetW(i)));
    labels.Reserve({pe.x - 4, pe.y - 4, pe.x + 4, pe.y + 4});
    labels.Reserve({pg.x - 4, pg.y - 4, pg.x + 4, pg.y + 4});
  }
  for (size_t k = 0; k < scene.trajectories.size(); ++k) {
    const int i = static_cast<int>(k);
    const Vector3 e = ctx.EntryW(i), g = ctx.TargetW(i), d = ctx.AxisW(i);
    const svg::Point pe = MapV(vp, Project(View::kTop, e)), pg = MapV(vp, Project(View::kTop, g));
    b.Line(pe, pg, svg::Style().Class("tline"));
    // Tool x axis of every robot at this entry (the roll).
    for (int r = 0; r < ctx.num_robots(); ++r) {
      const Isometry3 X_WT =
          planner::ToolPose(e, d, ctx.X_WB[r].translation(), ctx.plan.placement.RollAt(r, i));
      const Vector3 tip = e + tick * X_WT.linear().col(0);
      const svg::Point pt = MapV(vp, Project(View::kTop, tip));
      b.Line(pe, pt, svg::Style().Stroke(RobotColour(r)).StrokeWidth(2.2));
      b.Circle(pt, 2.2, svg::Style().Fill(RobotColour(r)));
      labels.Reserve({std::min(pe.x, pt.x) - 2, std::min(pe.y, pt.y) - 2, std::max(pe.x, pt.x) + 2,
                      std::max(pe.y, pt.y) + 2});
    }
    b.Circle(pe, 3, svg::Style().Fill("#fff").Stroke("#111").StrokeWidth(1.4));
    b.Line({pg.x - 3, pg.y - 3}, {pg.x + 3, pg.y + 3},
           svg::Style().Stroke("#111").StrokeWidth(1.4));
    b.Line({pg.x - 3, pg.y + 3}, {pg.x + 3, pg.y - 3},
           svg::Style().Stroke("#111").StrokeWidth(1.4));
  }
  for (size_t k = 0; k < scene.trajectories.size(); ++k) {
    const svg::Point pe = MapV(vp, Project(View::kTop, ctx.EntryW(static_cast<int>(k))));
    labels.Place(&b, {pe.x - 4, pe.y - 4, pe.x + 4, pe.y + 4}, scene.trajectories[k].name, 11, true,
                 true);
  }
  b.EndGroup();
  DrawScaleBar(&b, vp);
  return b.Finish("Close-up of the trajectories seen from above, with each tool's roll", "zoom");
}

}  // namespace

std::string TopViewSection(const PlanContext& ctx) {
  const int showcase = ShowcaseTrajectory(ctx);
  std::string h = "<section id=\"top-view\" class=\"page\"><h2>Top view</h2><div class=\"views\">";
  std::string caption = "The room from above, to scale";
  if (showcase >= 0) {
    caption += "; arms drawn at the entry of " + HtmlEscape(ctx.scene.trajectories[showcase].name);
  }
  h += Figure(FloorPlanSvg(ctx, showcase), 620, caption + ".");
  h += Figure(ZoomSvg(ctx), 400,
              "Close-up from above: entry ○, target ×, and each tool's x axis (its roll) in the "
              "robot's colour.");
  h += "</div>";
  h += "<p class=\"note\">";
  for (int r = 0; r < ctx.num_robots(); ++r) {
    h += fmt::format("<span class=\"sw\" style=\"background:{}\"></span>", RobotColour(r)) +
         ctx.RobotLabel(r) + " · ";
  }
  h += "Dashed circle: outer bound of the reach at the patient's height (z = " +
       Fixed(PatientHeight(ctx), 3) +
       " m). Dashed rectangles: the floor region allowed for each base, in the robot's colour. ";
  if (ctx.input.workspace_regions.empty()) {
    h += "Workspace regions for the initial guesses: not computed. ";
  } else {
    h += "Tinted polygons: the workspace regions from which all of a robot's poses are reachable "
         "(initial guesses). ";
  }
  h += "Grey: environment objects. A base's short thick line shows its x axis.</p></section>";
  return h;
}

Bounds2 TrajectoryViewExtent(const PlanContext& ctx, View view) {
  const planner::Scene& scene = ctx.scene;
  // The robots, the trajectories and the environment near the patient; the rest is clipped
  // (the floor plan shows all of it).
  Bounds2 ext;
  for (const Body& body : EnvironmentBodies(scene, view, ctx.meshes)) {
    Bounds2 b;
    b.Add(body.outline);
    const Vector2 centre(0.5 * (b.u_min + b.u_max), 0.5 * (b.v_min + b.v_max));
    if ((centre - Project(view, scene.X_WP.translation())).norm() < 0.4) ext.Add(body.outline);
  }
  for (int r = 0; r < ctx.num_robots(); ++r) ext.Add(Project(view, ctx.X_WB[r].translation()));
  for (size_t k = 0; k < scene.trajectories.size(); ++k) {
    const int i = static_cast<int>(k);
    ext.Add(Project(view, ctx.EntryW(i)));
    ext.Add(Project(view, ctx.TargetW(i)));
    for (int r = 0; r < ctx.num_robots(); ++r) {
      if (!scene.robots[r].robot) continue;
      for (const PoseRecord* pose : {ctx.EntryPose(i, r), ctx.TargetPose(i, r)}) {
        if (pose == nullptr || !pose->reachable) continue;
        const RobotFigure f = PoseFigure(*scene.robots[r].robot, scene.robots[r].name, ctx.X_WB[r],
                                         pose->q, view, "", "", ctx.meshes);
        for (const Body& body : f.bodies) ext.Add(body.outline);
        ext.Add(f.skeleton);
      }
    }
  }
  ext.Pad(0.05);
  return ext;
}

Bounds2 CloseUpExtent(const PlanContext& ctx, int i, View view) {
  Bounds2 ext;
  ext.Add(Project(view, ctx.EntryW(i)));
  ext.Add(Project(view, ctx.TargetW(i)));
  for (int r = 0; r < ctx.num_robots(); ++r) {
    const PoseRecord* pose = ctx.EntryPose(i, r);
    if (pose != nullptr && pose->reachable) ext.Add(Project(view, pose->p_WJ5));
  }
  ext.Pad(0.04);
  if (ext.empty()) return ext;
  // Square, at least 16 cm across.
  const double cu = 0.5 * (ext.u_min + ext.u_max), cv = 0.5 * (ext.v_min + ext.v_max);
  const double half =
      std::max({0.08, 0.5 * (ext.u_max - ext.u_min), 0.5 * (ext.v_max - ext.v_min)});
  ext.u_min = cu - half;
  ext.u_max = cu + half;
  ext.v_min = cv - half;
  ext.v_max = cv + half;
  return ext;
}

std::string TrajectoryViewSvg(const PlanContext& ctx, int i, View view, const Bounds2& extent,
                              double width, double height, bool close_up) {
  const planner::Scene& scene = ctx.scene;
  svg::Builder b(width, height);
  const svg::Viewport vp(extent.u_min, extent.u_max, extent.v_min, extent.v_max, 2, 2, width - 4,
                         height - 4, true);
  b.Rect(vp.left(), vp.top(), vp.width(), vp.height(), svg::Style().Fill("#fcfcfc").Stroke("#999"));
  // The environment may extend far beyond the robots (a long table): clip it.
  const std::string clip = ctx.ids->Next("clip");
  b.ClipRect(clip, vp.left(), vp.top(), vp.width(), vp.height());
  b.BeginClippedGroup(clip);
  DrawFloorGrid(&b, vp, ViewAxisU(view), ViewAxisV(view), !close_up);

  std::vector<Body> bodies = EnvironmentBodies(scene, view, ctx.meshes);
  std::vector<RobotFigure> entry(ctx.num_robots());
  std::vector<bool> has_entry(ctx.num_robots(), false);
  std::vector<Body> ghosts;
  std::vector<Vector3> j5(ctx.num_robots(), Vector3::Zero());
  for (int r = 0; r < ctx.num_robots(); ++r) {
    const planner::SceneRobot& robot = scene.robots[r];
    if (!robot.robot) continue;
    const PoseRecord* pose = ctx.EntryPose(i, r);
    if (pose != nullptr && pose->reachable) {
      entry[r] = PoseFigure(*robot.robot, robot.name, ctx.X_WB[r], pose->q, view,
                            fmt::format("r{} lk", r), fmt::format("r{} tl", r), ctx.meshes);
      has_entry[r] = true;
      j5[r] = pose->p_WJ5;
      bodies.insert(bodies.end(), entry[r].bodies.begin(), entry[r].bodies.end());
    } else {
      const std::vector<Body> base = BaseBodies(*robot.robot, robot.name, ctx.X_WB[r], view,
                                                fmt::format("r{} lk", r), ctx.meshes);
      bodies.insert(bodies.end(), base.begin(), base.end());
    }
    const PoseRecord* target = ctx.TargetPose(i, r);
    if (target != nullptr && target->reachable) {
      const RobotFigure f =
          PoseFigure(*robot.robot, robot.name, ctx.X_WB[r], target->q, view,
                     fmt::format("r{} gh", r), fmt::format("r{} gh", r), ctx.meshes);
      ghosts.insert(ghosts.end(), f.bodies.begin(), f.bodies.end());
    }
  }
  DrawBodies(&b, vp, bodies);
  DrawBodies(&b, vp, ghosts);

  // The two bodies that come closest, outlined where they do, when closer than the margin.
  const planner::TrajectoryCheck* check = ctx.Check(i);
  if (check != nullptr && check->min_clearance.distance < scene.verification.clearance_margin) {
    std::vector<Body> closest;
    const bool have_q = static_cast<int>(check->min_clearance_q.size()) == ctx.num_robots();
    for (int r = 0; r < ctx.num_robots(); ++r) {
      const planner::SceneRobot& robot = scene.robots[r];
      if (!robot.robot) continue;
      const PoseRecord* pose = ctx.EntryPose(i, r);
      const JointVector* q = have_q ? &check->min_clearance_q[r]
                                    : (pose != nullptr && pose->reachable ? &pose->q : nullptr);
      if (q == nullptr) continue;
      const RobotFigure f =
          PoseFigure(*robot.robot, robot.name, ctx.X_WB[r], *q, view, "hit", "hit", ctx.meshes);
      closest.insert(closest.end(), f.bodies.begin(), f.bodies.end());
    }
    for (const Body& body : EnvironmentBodies(scene, view, ctx.meshes)) {
      closest.push_back(body);
      closest.back().css_class = "hit";
    }
    std::erase_if(closest, [&](const Body& body) {
      return body.name != check->min_clearance.body_a && body.name != check->min_clearance.body_b;
    });
    DrawBodies(&b, vp, closest);
  }

  // The trajectory, with its axis extended outwards.
  const Vector3 e = ctx.EntryW(i), g = ctx.TargetW(i), d = ctx.AxisW(i);
  b.Line(MapV(vp, Project(view, e - 0.3 * d)), MapV(vp, Project(view, e)),
         svg::Style().Class("axisline"));
  b.Line(MapV(vp, Project(view, e)), MapV(vp, Project(view, g)), svg::Style().Class("tline"));

  for (int r = 0; r < ctx.num_robots(); ++r) {
    if (!has_entry[r]) continue;
    const std::vector<svg::Point> skeleton = MapAll(vp, entry[r].skeleton);
    b.Polyline(skeleton, svg::Style().Class("skel"));
  }
  // J5 distances between robot pairs.
  for (int r = 0; r < ctx.num_robots(); ++r) {
    for (int s = r + 1; s < ctx.num_robots(); ++s) {
      if (!has_entry[r] || !has_entry[s]) continue;
      const svg::Point a = MapV(vp, entry[r].j5), c = MapV(vp, entry[s].j5);
      b.Line(a, c, svg::Style().Class("j5d"));
      b.Text({0.5 * (a.x + c.x), 0.5 * (a.y + c.y) - 5}, Mm((j5[r] - j5[s]).norm(), 0),
             svg::TextStyle().Size(10).Anchor("middle").Class("lbl"));
    }
  }
  for (int r = 0; r < ctx.num_robots(); ++r) {
    if (has_entry[r]) b.Circle(MapV(vp, entry[r].j5), 3.2, svg::Style().Class("j5"));
  }
  b.Circle(MapV(vp, Project(view, e)), 2.5,
           svg::Style().Fill("#fff").Stroke("#111").StrokeWidth(1.2));
  // Robot names at their bases.
  for (int r = 0; r < (close_up ? 0 : ctx.num_robots()); ++r) {
    const svg::Point p = MapV(vp, Project(view, ctx.X_WB[r].translation()));
    b.Text({p.x, p.y - 6}, scene.robots[r].name,
           svg::TextStyle().Size(11).Anchor("middle").Fill(RobotColour(r)).Bold().Class("lblc"));
  }
  b.EndGroup();
  DrawScaleBar(&b, vp);
  return b.Finish(std::string(ViewName(view)) + " of the robots at " + scene.trajectories[i].name);
}

}  // namespace roboplace::report::internal
