#include "drawing.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "roboplace/core/kinematics.h"
#include "svg.h"

namespace roboplace::report::internal {
namespace {

// Samples per circle for round shapes: the hull of 32 points is within 0.5 % of the true
// outline, far below a pixel at report scales.
constexpr int kCircleSamples = 32;

// Unit vectors of the view's screen axes in W (for sphere silhouettes).
void ScreenAxes(View view, Vector3* e_u, Vector3* e_v) {
  switch (view) {
    case View::kTop:
      *e_u = Vector3::UnitX();
      *e_v = Vector3::UnitY();
      break;
    case View::kSide:
      *e_u = Vector3::UnitX();
      *e_v = Vector3::UnitZ();
      break;
    case View::kFront:
      *e_u = Vector3::UnitY();
      *e_v = Vector3::UnitZ();
      break;
  }
}

std::vector<Vector2> Hull(const std::vector<Vector2>& points) {
  std::vector<svg::Point> p;
  p.reserve(points.size());
  for (const Vector2& q : points) p.push_back({q.x(), q.y()});
  std::vector<Vector2> out;
  for (const svg::Point& q : svg::ConvexHull(std::move(p))) out.emplace_back(q.x, q.y);
  return out;
}

void AddSilhouetteCircle(View view, const Vector3& centre, double radius,
                         std::vector<Vector2>* points) {
  Vector3 e_u = Vector3::UnitX(), e_v = Vector3::UnitY();
  ScreenAxes(view, &e_u, &e_v);
  for (int k = 0; k < kCircleSamples; ++k) {
    const double t = 2.0 * kPi * k / kCircleSamples;
    points->push_back(Project(view, centre + radius * (std::cos(t) * e_u + std::sin(t) * e_v)));
  }
}

void AddBodies(const std::vector<PlacedShape>& shapes, const Isometry3& X_WL, View view,
               const std::string& css_class, const std::string& name, MeshCache* cache,
               std::vector<Body>* out) {
  for (const PlacedShape& placed : shapes) {
    const Isometry3 X_WS = X_WL * placed.X_LS;
    Body body;
    body.outline = ShapeOutline(placed.shape, X_WS, view, cache);
    if (body.outline.size() < 2) continue;
    body.depth = Depth(view, X_WS.translation());
    body.css_class = css_class;
    body.name = name;
    out->push_back(std::move(body));
  }
}

}  // namespace

const char* ViewName(View view) {
  switch (view) {
    case View::kTop:
      return "top view (looking down)";
    case View::kSide:
      return "side view (from −y)";
    case View::kFront:
      return "front view (from +x)";
  }
  return "";
}

const char* ViewAxisU(View view) { return view == View::kFront ? "y" : "x"; }
const char* ViewAxisV(View view) { return view == View::kTop ? "y" : "z"; }

Vector2 Project(View view, const Vector3& p) {
  switch (view) {
    case View::kTop:
      return {p.x(), p.y()};
    case View::kSide:
      return {p.x(), p.z()};
    case View::kFront:
      return {p.y(), p.z()};
  }
  return {p.x(), p.y()};
}

double Depth(View view, const Vector3& p) {
  switch (view) {
    case View::kTop:
      return p.z();
    case View::kSide:
      return -p.y();
    case View::kFront:
      return p.x();
  }
  return 0.0;
}

const std::vector<Vector3>& MeshCache::SupportPoints(const TriangleMesh& mesh) {
  auto found = points_.find(&mesh);
  if (found != points_.end()) return found->second;
  std::vector<Vector3> support;
  // Directions on a Fibonacci sphere; the vertex farthest along each is a hull vertex.
  constexpr int kDirections = 600;
  std::vector<char> taken(mesh.vertices.size(), 0);
  for (int k = 0; k < kDirections && !mesh.vertices.empty(); ++k) {
    const double z = 1.0 - (2.0 * k + 1.0) / kDirections;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = k * 2.399963229728653;  // golden angle
    const Vector3 u(r * std::cos(phi), r * std::sin(phi), z);
    size_t best = 0;
    double best_dot = -std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < mesh.vertices.size(); ++i) {
      const double dot = u.dot(mesh.vertices[i]);
      if (dot > best_dot) {
        best_dot = dot;
        best = i;
      }
    }
    if (!taken[best]) {
      taken[best] = 1;
      support.push_back(mesh.vertices[best]);
    }
  }
  return points_.emplace(&mesh, std::move(support)).first->second;
}

std::vector<Vector2> ShapeOutline(const Shape& shape, const Isometry3& X_WS, View view,
                                  MeshCache* cache) {
  std::vector<Vector2> points;
  switch (shape.kind) {
    case ShapeKind::kBox:
      for (int i = 0; i < 8; ++i) {
        const Vector3 corner(((i & 1) ? 0.5 : -0.5) * shape.size.x(),
                             ((i & 2) ? 0.5 : -0.5) * shape.size.y(),
                             ((i & 4) ? 0.5 : -0.5) * shape.size.z());
        points.push_back(Project(view, X_WS * corner));
      }
      break;
    case ShapeKind::kSphere:
      AddSilhouetteCircle(view, X_WS.translation(), shape.radius, &points);
      break;
    case ShapeKind::kCapsule:
      AddSilhouetteCircle(view, X_WS * Vector3(0, 0, 0.5 * shape.length), shape.radius, &points);
      AddSilhouetteCircle(view, X_WS * Vector3(0, 0, -0.5 * shape.length), shape.radius, &points);
      break;
    case ShapeKind::kCylinder:
      for (int end = 0; end < 2; ++end) {
        const double z = (end == 0 ? -0.5 : 0.5) * shape.length;
        for (int k = 0; k < kCircleSamples; ++k) {
          const double t = 2.0 * kPi * k / kCircleSamples;
          points.push_back(Project(
              view, X_WS * Vector3(shape.radius * std::cos(t), shape.radius * std::sin(t), z)));
        }
      }
      break;
    case ShapeKind::kMesh:
      if (shape.mesh) {
        const std::vector<Vector3>& vertices =
            cache != nullptr && shape.mesh->vertices.size() > 1000
                ? cache->SupportPoints(*shape.mesh)
                : shape.mesh->vertices;
        points.reserve(vertices.size());
        for (const Vector3& v : vertices) points.push_back(Project(view, X_WS * v));
      }
      break;
  }
  return Hull(points);
}

RobotFigure PoseFigure(const Robot& robot, const std::string& robot_name, const Isometry3& X_WB,
                       const JointVector& q, View view, const std::string& link_class,
                       const std::string& tool_class, MeshCache* cache) {
  RobotFigure figure;
  KinematicState state;
  ForwardKinematics(robot, q, &state);
  std::vector<Isometry3> X_BL;
  LinkPoses(robot, state, &X_BL);
  for (size_t i = 0; i < robot.links().size(); ++i) {
    const ChainLink& link = robot.links()[i];
    AddBodies(link.collision, X_WB * X_BL[i], view, link_class, robot_name + "/" + link.name, cache,
              &figure.bodies);
  }
  AddBodies(robot.tool().geometry, X_WB * state.X_BF, view, tool_class, robot_name + "/tool", cache,
            &figure.bodies);
  figure.skeleton.push_back(Project(view, X_WB.translation()));
  for (int k = 0; k < kNumJoints; ++k)
    figure.skeleton.push_back(Project(view, X_WB * state.p_BJ[k]));
  figure.skeleton.push_back(Project(view, X_WB * state.X_BF.translation()));
  figure.skeleton.push_back(Project(view, X_WB * state.X_BT.translation()));
  figure.j5 = Project(view, X_WB * state.p_BJ[4]);
  figure.tcp = Project(view, X_WB * state.X_BT.translation());
  return figure;
}

std::vector<Body> BaseBodies(const Robot& robot, const std::string& robot_name,
                             const Isometry3& X_WB, View view, const std::string& css_class,
                             MeshCache* cache) {
  std::vector<Body> bodies;
  for (const ChainLink& link : robot.links()) {
    if (link.frame != 0) continue;
    AddBodies(link.collision, X_WB * link.X_AL, view, css_class, robot_name + "/" + link.name,
              cache, &bodies);
  }
  return bodies;
}

std::vector<Body> EnvironmentBodies(const planner::Scene& scene, View view, MeshCache* cache) {
  std::vector<Body> bodies;
  for (const planner::EnvironmentObject& object : scene.environment) {
    AddBodies({object.shape}, Isometry3::Identity(), view, "env", object.name, cache, &bodies);
  }
  return bodies;
}

double ReachRadiusAtHeight(const Robot& robot, const Isometry3& X_WB, double z_W) {
  KinematicState state;
  ForwardKinematics(robot, JointVector::Zero(), &state);
  const Vector3 p_WJ2 = X_WB * state.p_BJ[1];
  const Vector3 p_WB = X_WB.translation();
  double reach = 0.0;
  for (int k = 2; k < kNumJoints; ++k) reach += robot.joint(k).X_PJ.translation().norm();
  reach += robot.X_L6F().translation().norm() + robot.tool().X_FT.translation().norm();
  const double dz = z_W - p_WJ2.z();
  if (std::abs(dz) >= reach) return 0.0;
  const double offset = std::hypot(p_WJ2.x() - p_WB.x(), p_WJ2.y() - p_WB.y());
  return offset + std::sqrt(reach * reach - dz * dz);
}

void Bounds2::Add(const Vector2& p) {
  if (!std::isfinite(p.x()) || !std::isfinite(p.y())) return;
  u_min = std::min(u_min, p.x());
  u_max = std::max(u_max, p.x());
  v_min = std::min(v_min, p.y());
  v_max = std::max(v_max, p.y());
}

void Bounds2::Add(const std::vector<Vector2>& points) {
  for (const Vector2& p : points) Add(p);
}

void Bounds2::Pad(double margin) {
  if (empty()) return;
  u_min -= margin;
  u_max += margin;
  v_min -= margin;
  v_max += margin;
}

}  // namespace roboplace::report::internal
