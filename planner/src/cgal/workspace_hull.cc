// CGAL lives in this file only (slow to compile, -frounding-math): the 3D convex hull of the
// sampled wrist centres. The slicing and intersection that follow are half-plane clipping of
// convex polygons in plain double arithmetic, which is all the floor regions need. This file
// calls only roboplace::core and inline planner code, so the CGAL library depends on nothing
// in roboplace::planner.
#include "roboplace/planner/workspace_hull.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/convex_hull_3.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "roboplace/core/kinematics.h"
#include "roboplace/core/random.h"

namespace roboplace::planner {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point3 = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point3>;

double Cross(const Vector2& a, const Vector2& b) { return a.x() * b.y() - a.y() * b.x(); }

// Keeps the part of the convex polygon where a . p <= c.
void ClipHalfPlane(const Vector2& a, double c, std::vector<Vector2>* polygon,
                   std::vector<Vector2>* scratch) {
  scratch->clear();
  const size_t n = polygon->size();
  for (size_t i = 0; i < n; ++i) {
    const Vector2& p = (*polygon)[i];
    const Vector2& q = (*polygon)[(i + 1) % n];
    const double fp = a.dot(p) - c, fq = a.dot(q) - c;
    if (fp <= 0.0) scratch->push_back(p);
    if ((fp < 0.0 && fq > 0.0) || (fp > 0.0 && fq < 0.0)) {
      const double t = fp / (fp - fq);
      scratch->push_back(p + t * (q - p));
    }
  }
  polygon->swap(*scratch);
}

}  // namespace

bool WristHull::Contains(const Vector3& p_B, double tolerance) const {
  for (size_t f = 0; f < normals.size(); ++f) {
    if (normals[f].dot(p_B) > offsets[f] + tolerance) return false;
  }
  return !normals.empty();
}

WristHull ComputeWristHull(const Robot& robot, const WorkspaceHullOptions& options) {
  std::mt19937 rng(options.seed);
  KinematicState state;
  std::vector<Point3> points;
  points.reserve(options.samples);
  // The joint-5 origin depends on q1..q4 only; q5 and q6 are sampled anyway (cheap, generic).
  for (int k = 0; k < options.samples; ++k) {
    JointVector q;
    for (int j = 0; j < kNumJoints; ++j) {
      const JointLimits& limits = robot.joint(j).limits;
      q[j] = UniformReal(rng, limits.lower, limits.upper);
    }
    ForwardKinematics(robot, q, &state);
    const Vector3& p = state.p_BJ[4];
    points.emplace_back(p.x(), p.y(), p.z());
  }
  Mesh mesh;
  CGAL::convex_hull_3(points.begin(), points.end(), mesh);
  // CGAL's output order depends on memory addresses; everything below is made canonical (sorted
  // vertices, faces from their sorted corners, sorted planes) so that the hull, and the regions
  // and starts built from it, are bit-for-bit the same in every run.
  using Key = std::array<double, 3>;
  auto key = [](const Point3& p) { return Key{p.x(), p.y(), p.z()}; };
  WristHull hull;
  hull.samples = options.samples;
  std::vector<Key> vertices;
  for (Mesh::Vertex_index v : mesh.vertices()) vertices.push_back(key(mesh.point(v)));
  std::sort(vertices.begin(), vertices.end());
  Vector3 interior = Vector3::Zero();
  for (const Key& v : vertices) {
    hull.vertices.emplace_back(v[0], v[1], v[2]);
    interior += hull.vertices.back();
  }
  interior /= std::max<size_t>(1, vertices.size());
  std::vector<std::array<double, 4>> planes;
  for (Mesh::Face_index f : mesh.faces()) {
    std::vector<Key> corners;
    for (Mesh::Vertex_index v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) {
      corners.push_back(key(mesh.point(v)));
    }
    if (corners.size() < 3) continue;
    std::sort(corners.begin(), corners.end());
    const Vector3 a(corners[0][0], corners[0][1], corners[0][2]);
    const Vector3 b(corners[1][0], corners[1][1], corners[1][2]);
    const Vector3 c(corners[2][0], corners[2][1], corners[2][2]);
    Vector3 normal = (b - a).cross(c - a);
    const double length = normal.norm();
    if (!(length > 1e-15)) continue;  // sliver face: its neighbours bound the hull
    normal /= length;
    if (normal.dot(a - interior) < 0.0) normal = -normal;  // outward
    planes.push_back({normal.x(), normal.y(), normal.z(), normal.dot(a)});
  }
  std::sort(planes.begin(), planes.end());
  for (const auto& plane : planes) {
    hull.normals.emplace_back(plane[0], plane[1], plane[2]);
    hull.offsets.push_back(plane[3]);
  }
  return hull;
}

double FloorRegion::Area() const {
  double twice = 0.0;
  for (size_t i = 0; i < polygon.size(); ++i) {
    twice += Cross(polygon[i], polygon[(i + 1) % polygon.size()]);
  }
  return 0.5 * std::abs(twice);
}

Vector2 FloorRegion::Centroid() const {
  if (polygon.empty()) return Vector2::Zero();
  double twice = 0.0;
  Vector2 sum = Vector2::Zero();
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Vector2& p = polygon[i];
    const Vector2& q = polygon[(i + 1) % polygon.size()];
    const double w = Cross(p, q);
    twice += w;
    sum += w * (p + q);
  }
  if (std::abs(twice) < 1e-18) {
    Vector2 mean = Vector2::Zero();
    for (const Vector2& p : polygon) mean += p;
    return mean / static_cast<double>(polygon.size());
  }
  return sum / (3.0 * twice);
}

bool FloorRegion::Contains(const Vector2& p) const {
  if (empty()) return false;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Vector2& a = polygon[i];
    const Vector2& b = polygon[(i + 1) % polygon.size()];
    if (Cross(b - a, p - a) < -1e-12) return false;
  }
  return true;
}

Vector2 FloorRegion::Sample(std::mt19937_64& rng) const {
  if (empty()) return Centroid();
  Vector2 lo = polygon[0], hi = polygon[0];
  for (const Vector2& p : polygon) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  for (int attempt = 0; attempt < 1000; ++attempt) {
    // y before x, as separate statements: the order of the arguments of one call is unspecified
    // (GCC and clang differ), and the plans depend on it.
    const double y = UniformReal(rng, lo.y(), hi.y());
    const double x = UniformReal(rng, lo.x(), hi.x());
    Vector2 p(x, y);
    if (Contains(p)) return p;
  }
  return Centroid();
}

std::vector<FloorRegion> ComputeFloorRegions(const Scene& scene,
                                             const WorkspaceHullOptions& options) {
  // The joint-5 origin does not depend on the tool: robots from the same URDF share a hull.
  std::vector<WristHull> hulls;
  for (size_t r = 0; r < scene.robots.size(); ++r) {
    const Robot& robot = *scene.robots[r].robot;
    size_t same = r;
    for (size_t k = 0; k < r; ++k) {
      if (scene.robots[k].urdf_path == scene.robots[r].urdf_path &&
          scene.robots[k].robot->source() == robot.source()) {
        same = k;
        break;
      }
    }
    hulls.push_back(same < r ? hulls[same] : ComputeWristHull(robot, options));
  }
  return ComputeFloorRegions(scene, hulls);
}

std::vector<FloorRegion> ComputeFloorRegions(const Scene& scene,
                                             const std::vector<WristHull>& hulls) {
  std::vector<FloorRegion> regions;
  std::vector<Vector2> scratch;
  for (size_t r = 0; r < scene.robots.size(); ++r) {
    const SceneRobot& robot = scene.robots[r];
    const WristHull& hull = hulls[r];
    FloorRegion region;
    region.robot = static_cast<int>(r);
    const Bounds& b = scene.RobotBounds(static_cast<int>(r));
    region.polygon = {Vector2(b.x_min, b.y_min), Vector2(b.x_max, b.y_min),
                      Vector2(b.x_max, b.y_max), Vector2(b.x_min, b.y_max)};

    // The wrist centre of a pose: the TCP point moved along the tool axis by the axial offset
    // of the joint-5 origin in T, then by its lateral offset (tools mounted across the flange)
    // in a direction the roll decides. So it lies on a circle of that radius about the axis,
    // and the base can serve the pose only if some point of the circle is inside the hull:
    // per face, the circle's lowest point, m . w - lateral |m x d|, must be below the plane.
    KinematicState state;
    JointVector mid = 0.5 * (robot.robot->lower_limits() + robot.robot->upper_limits());
    ForwardKinematics(*robot.robot, mid, &state);
    const Vector3 p_TC = state.X_BT.inverse() * state.p_BJ[4];
    const double axial = p_TC.z();
    const double lateral = p_TC.head<2>().norm();
    std::vector<Vector3> wrists, axes;  // Circle centres and the tool axis there.
    for (const Trajectory& t : scene.trajectories) {
      const Vector3 p_WE = scene.X_WP * t.p_PE, p_WG = scene.X_WP * t.p_PG;
      const Vector3 d = (p_WG - p_WE).normalized();
      wrists.push_back(p_WE + axial * d);
      axes.push_back(d);
      // The hull is convex: entry and target enclose every point of the insertion between.
      if (robot.role == RobotRole::kInsert) {
        wrists.push_back(p_WG + axial * d);
        axes.push_back(d);
      }
    }
    const Matrix3 R_WB = AxisAngleRotation(Vector3::UnitZ(), robot.base_yaw);
    for (size_t f = 0; f < hull.normals.size() && !region.empty(); ++f) {
      // w - p_WB in R H  <=>  m . (w - p_WB) <= offset with m = R n; p_WB = (x, y, z_b).
      const Vector3 m = R_WB * hull.normals[f];
      const Vector2 a(-m.x(), -m.y());
      for (size_t k = 0; k < wrists.size(); ++k) {
        const Vector3& w = wrists[k];
        const double c =
            hull.offsets[f] - m.dot(w) + lateral * m.cross(axes[k]).norm() + m.z() * robot.base_z;
        if (a.norm() < 1e-12) {
          if (c < 0.0) region.polygon.clear();
          continue;
        }
        ClipHalfPlane(a, c, &region.polygon, &scratch);
        if (region.empty()) break;
      }
    }
    if (region.empty()) region.polygon.clear();
    regions.push_back(std::move(region));
  }
  return regions;
}

}  // namespace roboplace::planner
