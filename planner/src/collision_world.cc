#include "roboplace/planner/collision_world.h"

#include <fcl/fcl.h>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <numbers>
#include <optional>
#include <set>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "collision/mesh_hull.h"
#include "roboplace/core/random.h"
#include "roboplace/planner/parallel.h"

namespace roboplace::planner {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
// Below this unsigned FCL distance two shapes are taken to be in contact and the penetration
// depth is computed. FCL's mesh distance returns uninitialised denormals for touching meshes,
// so "<= 0" alone would miss them.
constexpr double kContactDistance = 1e-9;
// Joint positions sampled per robot to find the pairs its own geometry keeps within the margin.
constexpr int kStructuralConfigurations = 256;
// Contacts asked of FCL when measuring the penetration depth of a pair in contact.
constexpr std::size_t kMaxContacts = 16;
// How far a convex pair's distance may lie above its certificate, the gap along the line through
// the witness points (CertifiedDistance): the GJK tolerance and its effect on the direction.
constexpr double kCertificateTolerance = 1e-4;

std::string JoinNames(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& name : names) out += (out.empty() ? "" : ", ") + name;
  return out.empty() ? "none" : out;
}

std::string SceneSource(const Scene& scene) {
  return scene.source.empty() ? std::string("scene") : scene.source;
}

// Why `name` is not a body name of the scene; "" when it is one.
std::string UnknownBodyReason(const Scene& scene, const std::string& name) {
  const std::size_t slash = name.find('/');
  if (slash == std::string::npos) {
    std::vector<std::string> names;
    for (const EnvironmentObject& object : scene.environment) {
      if (object.name == name) return "";
      names.push_back(object.name);
    }
    return fmt::format(
        "no environment object '{}' (environment: {}; robot bodies are named ROBOT/LINK or "
        "ROBOT/tool)",
        name, JoinNames(names));
  }
  const std::string robot_name = name.substr(0, slash);
  const std::string link_name = name.substr(slash + 1);
  const int r = scene.FindRobot(robot_name);
  if (r < 0) {
    std::vector<std::string> names;
    for (const SceneRobot& robot : scene.robots) names.push_back(robot.name);
    return fmt::format("no robot '{}' (robots: {})", robot_name, JoinNames(names));
  }
  if (link_name == "tool") return "";
  std::vector<std::string> names;
  if (scene.robots[r].robot) {
    for (const ChainLink& link : scene.robots[r].robot->links()) {
      if (link.name == link_name) return "";
      names.push_back(link.name);
    }
  }
  names.emplace_back("tool");
  return fmt::format("robot '{}' has no link '{}' (links: {})", robot_name, link_name,
                     JoinNames(names));
}

std::shared_ptr<fcl::CollisionGeometryd> MakePrimitive(const Shape& shape) {
  switch (shape.kind) {
    case ShapeKind::kBox:
      return std::make_shared<fcl::Boxd>(shape.size.x(), shape.size.y(), shape.size.z());
    case ShapeKind::kCylinder:
      return std::make_shared<fcl::Cylinderd>(shape.radius, shape.length);
    case ShapeKind::kSphere:
      return std::make_shared<fcl::Sphered>(shape.radius);
    case ShapeKind::kCapsule:
      return std::make_shared<fcl::Capsuled>(shape.radius, shape.length);
    case ShapeKind::kMesh:
      break;
  }
  return nullptr;
}

// The convex hull of a mesh as an FCL convex shape (faces as [3, i, j, k, 3, ...]).
std::shared_ptr<fcl::Convexd> MakeConvexHull(const TriangleMesh& hull) {
  auto vertices =
      std::make_shared<std::vector<fcl::Vector3d>>(hull.vertices.begin(), hull.vertices.end());
  auto faces = std::make_shared<std::vector<int>>();
  faces->reserve(4 * hull.triangles.size());
  for (const auto& t : hull.triangles) faces->insert(faces->end(), {3, t[0], t[1], t[2]});
  auto convex =
      std::make_shared<fcl::Convexd>(vertices, static_cast<int>(hull.triangles.size()), faces);
  convex->computeLocalAABB();
  return convex;
}

std::shared_ptr<fcl::CollisionGeometryd> MakeMesh(const TriangleMesh& mesh) {
  std::vector<fcl::Vector3d> vertices(mesh.vertices.begin(), mesh.vertices.end());
  std::vector<fcl::Triangle> triangles;
  triangles.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) triangles.emplace_back(t[0], t[1], t[2]);
  auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  model->beginModel(static_cast<int>(triangles.size()), static_cast<int>(vertices.size()));
  model->addSubModel(vertices, triangles);
  model->endModel();
  model->computeLocalAABB();
  return model;
}

// What FCL needs of one mesh, made once per process (a plan builds several worlds of one scene,
// and a robot's meshes are shared by every scene that loads it): its hull, whether the mesh is
// that hull's surface (then the hull is the mesh, exactly), and its BVH, made on first use.
// The vertex neighbours of a convex hull (compressed rows: those of vertex i are
// neighbours[offsets[i] .. offsets[i + 1])), for the support search by hill climbing.
struct HullAdjacency {
  std::vector<int> offsets;
  std::vector<int> neighbours;
};

HullAdjacency MakeAdjacency(const TriangleMesh& hull) {
  std::vector<std::vector<int>> lists(hull.vertices.size());
  for (const auto& t : hull.triangles) {
    for (int k = 0; k < 3; ++k) {
      lists[t[k]].push_back(t[(k + 1) % 3]);
      lists[t[k]].push_back(t[(k + 2) % 3]);
    }
  }
  HullAdjacency adjacency;
  adjacency.offsets.push_back(0);
  for (auto& list : lists) {
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
    adjacency.neighbours.insert(adjacency.neighbours.end(), list.begin(), list.end());
    adjacency.offsets.push_back(static_cast<int>(adjacency.neighbours.size()));
  }
  return adjacency;
}

// A few of a big hull's vertices, spread by farthest-point sampling, and their own hull: the hull
// lies within `margin` of it, so a distance to the coarse hull less the margin is a lower bound
// of the distance to the hull, for a GJK on tens of vertices instead of thousands.
struct CoarseHull {
  std::shared_ptr<fcl::Convexd> convex;
  double margin = 0.0;
  std::vector<int> hull_index;  // [coarse vertex] its index among the hull's vertices.
};

double SegmentDistance(const Vector3& p1, const Vector3& q1, const Vector3& p2, const Vector3& q2);

// Distance from p to the solid triangle mesh `hull` (convex, outward): 0 inside.
double DistanceToConvex(const TriangleMesh& hull, const Vector3& p) {
  bool outside = false;
  for (const auto& t : hull.triangles) {
    const Vector3& a = hull.vertices[t[0]];
    const Vector3 n = (hull.vertices[t[1]] - a).cross(hull.vertices[t[2]] - a);
    if (n.dot(p - a) > 0.0) {
      outside = true;
      break;
    }
  }
  if (!outside) return 0.0;
  double best = kInfinity;
  for (const auto& t : hull.triangles) {
    // Closest point of the triangle (Ericson 5.1.5), through the segment distance of its edges
    // when the projection falls outside.
    const Vector3& a = hull.vertices[t[0]];
    const Vector3& b = hull.vertices[t[1]];
    const Vector3& c = hull.vertices[t[2]];
    const Vector3 n = (b - a).cross(c - a);
    const double area2 = n.squaredNorm();
    double d = kInfinity;
    if (area2 > 0.0) {
      const Vector3 q = p - n * (n.dot(p - a) / area2);
      const double u = (c - b).cross(q - b).dot(n), v = (a - c).cross(q - c).dot(n),
                   w = (b - a).cross(q - a).dot(n);
      if (u >= 0.0 && v >= 0.0 && w >= 0.0) d = (p - q).norm();
    }
    if (!std::isfinite(d)) {
      d = std::min(
          {SegmentDistance(p, p, a, b), SegmentDistance(p, p, b, c), SegmentDistance(p, p, c, a)});
    }
    best = std::min(best, d);
  }
  return best;
}

// Vertices of a hull above which a coarse hull is made, and how many it keeps.
constexpr std::size_t kCoarseHullAbove = 64;
constexpr int kCoarseHullVertices = 48;

std::optional<CoarseHull> MakeCoarseHull(const TriangleMesh& hull) {
  if (hull.vertices.size() <= kCoarseHullAbove) return std::nullopt;
  const std::size_t n = hull.vertices.size();
  Vector3 centre = Vector3::Zero();
  for (const Vector3& v : hull.vertices) centre += v;
  centre /= static_cast<double>(n);
  std::vector<double> nearest(n, kInfinity);
  std::vector<int> chosen;
  int next = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if ((hull.vertices[i] - centre).norm() > (hull.vertices[next] - centre).norm()) {
      next = static_cast<int>(i);
    }
  }
  while (static_cast<int>(chosen.size()) < kCoarseHullVertices) {
    chosen.push_back(next);
    int farthest = 0;
    for (std::size_t i = 0; i < n; ++i) {
      nearest[i] = std::min(nearest[i], (hull.vertices[i] - hull.vertices[next]).norm());
      if (nearest[i] > nearest[farthest]) farthest = static_cast<int>(i);
    }
    next = farthest;
  }
  TriangleMesh points;
  for (const int i : chosen) points.vertices.push_back(hull.vertices[i]);
  const TriangleMesh coarse = ConvexHull(points);
  if (coarse.triangles.size() < 4) return std::nullopt;
  CoarseHull result;
  for (const Vector3& v : hull.vertices) {
    result.margin = std::max(result.margin, DistanceToConvex(coarse, v));
  }
  result.margin = result.margin * (1.0 + 1e-9) + 1e-9;  // Rounding.
  // ConvexHull keeps the extreme points: map each back to the hull's index.
  for (const Vector3& v : coarse.vertices) {
    int index = chosen[0];
    for (const int i : chosen) {
      if ((hull.vertices[i] - v).squaredNorm() < (hull.vertices[index] - v).squaredNorm())
        index = i;
    }
    result.hull_index.push_back(index);
  }
  result.convex = MakeConvexHull(coarse);
  return result;
}

// Hulls of more vertices than this are bounded by a polytope of a few hundred (GJK's supports, and
// FCL's per-query scratch, grow with the vertices), within about 1 mm where 120 planes do it
// (the KR6 R900's hulls of 338 to 9556 vertices: 64 to 236 vertices, 0.45 to 3.2 mm).
constexpr std::size_t kBoundingPolytopeAbove = 256;
constexpr double kBoundingPolytopeTolerance = 1e-3;
constexpr int kBoundingPolytopeDirections = 120;

struct MeshGeometryCache {
  std::weak_ptr<const TriangleMesh> mesh;
  std::shared_ptr<fcl::Convexd> hull;
  std::shared_ptr<const HullAdjacency> adjacency;
  std::shared_ptr<const CoarseHull> coarse;  // Null for a hull of few vertices.
  // A polytope of few vertices containing a hull of many (MakeBoundingPolytope), null otherwise.
  std::shared_ptr<fcl::Convexd> outer;
  bool convex = false;
  std::shared_ptr<fcl::CollisionGeometryd> bvh;
};

std::mutex& MeshCacheMutex() {
  static std::mutex mutex;
  return mutex;
}

std::map<const TriangleMesh*, MeshGeometryCache>& MeshCache() {
  static std::map<const TriangleMesh*, MeshGeometryCache> cache;
  return cache;
}

// The hull of `mesh` and everything derived from it (no BVH: an exact world builds that when it
// needs it).
MeshGeometryCache MakeMeshGeometry(const std::shared_ptr<const TriangleMesh>& mesh) {
  const TriangleMesh hull = ConvexHull(*mesh);
  MeshGeometryCache entry;
  entry.mesh = mesh;
  entry.hull = MakeConvexHull(hull);
  entry.adjacency = std::make_shared<const HullAdjacency>(MakeAdjacency(hull));
  if (std::optional<CoarseHull> coarse = MakeCoarseHull(hull)) {
    entry.coarse = std::make_shared<const CoarseHull>(std::move(*coarse));
  }
  entry.convex = IsOwnConvexHull(*mesh, hull);
  if (hull.vertices.size() > kBoundingPolytopeAbove) {
    const BoundingPolytope outer =
        MakeBoundingPolytope(hull, kBoundingPolytopeTolerance, kBoundingPolytopeDirections);
    if (!outer.polytope.triangles.empty() &&
        outer.polytope.vertices.size() < hull.vertices.size()) {
      entry.outer = MakeConvexHull(outer.polytope);
    }
  }
  return entry;
}

bool IsCached(const MeshGeometryCache& entry, const std::shared_ptr<const TriangleMesh>& mesh) {
  return entry.hull != nullptr && entry.mesh.lock() == mesh;
}

// The cache entry of `mesh`, its hull made if new (under the lock: two threads building one
// world's meshes would otherwise hull the same mesh twice).
MeshGeometryCache& CachedMesh(const std::shared_ptr<const TriangleMesh>& mesh) {
  MeshGeometryCache& entry = MeshCache()[mesh.get()];
  if (!IsCached(entry, mesh)) entry = MakeMeshGeometry(mesh);
  return entry;
}

// Every mesh of the scene not cached yet, hulled in parallel (CGAL's hulls and bounding polytopes
// of a vendor robot take most of a world's construction) and then cached.
void PrepareMeshes(const Scene& scene) {
  std::vector<std::shared_ptr<const TriangleMesh>> meshes;
  auto add = [&meshes](const Shape& shape) {
    if (shape.kind != ShapeKind::kMesh || !shape.mesh || shape.mesh->triangles.empty()) return;
    if (std::find(meshes.begin(), meshes.end(), shape.mesh) == meshes.end())
      meshes.push_back(shape.mesh);
  };
  for (const SceneRobot& scene_robot : scene.robots) {
    if (!scene_robot.robot) continue;
    for (const ChainLink& link : scene_robot.robot->links()) {
      for (const PlacedShape& placed : link.collision) add(placed.shape);
    }
    for (const PlacedShape& placed : scene_robot.robot->tool().geometry) add(placed.shape);
  }
  for (const EnvironmentObject& object : scene.environment) add(object.shape.shape);
  {
    std::lock_guard<std::mutex> lock(MeshCacheMutex());
    std::erase_if(meshes, [](const std::shared_ptr<const TriangleMesh>& mesh) {
      const auto it = MeshCache().find(mesh.get());
      return it != MeshCache().end() && IsCached(it->second, mesh);
    });
  }
  if (meshes.size() < 2) return;  // One is made as fast where it is needed.
  std::vector<MeshGeometryCache> made(meshes.size());
  RunInParallel(static_cast<int>(meshes.size()), WorkerThreads(scene.options),
                [&](int i, int) { made[i] = MakeMeshGeometry(meshes[i]); });
  std::lock_guard<std::mutex> lock(MeshCacheMutex());
  for (std::size_t i = 0; i < meshes.size(); ++i) {
    MeshGeometryCache& entry = MeshCache()[meshes[i].get()];
    if (!IsCached(entry, meshes[i])) entry = std::move(made[i]);
  }
}

// Distance between segments [p1, q1] and [p2, q2] (Ericson, Real-Time Collision Detection 5.1.9).
double SegmentDistance(const Vector3& p1, const Vector3& q1, const Vector3& p2, const Vector3& q2) {
  constexpr double kTiny = 1e-18;
  const Vector3 d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0.0, t = 0.0;
  if (a <= kTiny && e <= kTiny) return r.norm();
  if (a <= kTiny) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= kTiny) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denominator = a * e - b * b;
      s = denominator > kTiny ? std::clamp((b * f - c * e) / denominator, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return ((p1 + s * d1) - (p2 + t * d2)).norm();
}

// A capsule enclosing a shape: the segment [p_A, p_B] and a radius, in the shape frame.
struct BoundingCapsule {
  Vector3 p_A = Vector3::Zero();
  Vector3 p_B = Vector3::Zero();
  double radius = 0.0;
};

// A box of half sizes h centred at c is enclosed by the capsule along its longest axis.
BoundingCapsule BoxCapsule(const Vector3& c, const Vector3& h) {
  int axis = 0;
  h.maxCoeff(&axis);
  BoundingCapsule capsule;
  capsule.p_A = c - h[axis] * Vector3::Unit(axis);
  capsule.p_B = c + h[axis] * Vector3::Unit(axis);
  capsule.radius = std::hypot(h[(axis + 1) % 3], h[(axis + 2) % 3]);
  return capsule;
}

BoundingCapsule ShapeCapsule(const Shape& shape) {
  switch (shape.kind) {
    case ShapeKind::kSphere:
      return {Vector3::Zero(), Vector3::Zero(), shape.radius};
    case ShapeKind::kCylinder:  // Every point lies within its radius of the axis segment.
    case ShapeKind::kCapsule:
      return {-0.5 * shape.length * Vector3::UnitZ(), 0.5 * shape.length * Vector3::UnitZ(),
              shape.radius};
    case ShapeKind::kBox:
      return BoxCapsule(Vector3::Zero(), 0.5 * shape.size);
    case ShapeKind::kMesh:
      break;
  }
  Vector3 lo = Vector3::Constant(kInfinity), hi = Vector3::Constant(-kInfinity);
  for (const Vector3& v : shape.mesh->vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  return BoxCapsule(0.5 * (lo + hi), 0.5 * (hi - lo));
}

struct ShapeEntry {
  std::shared_ptr<fcl::CollisionGeometryd> geometry;  // Immutable; shared by clones.
  std::unique_ptr<fcl::CollisionObjectd> object;
  bool is_mesh = false;
  Isometry3 X_LS = Isometry3::Identity();  // Shape frame in the body frame.
  Vector3 p_LC = Vector3::Zero();          // Bounding sphere centre in the body frame.
  double radius = 0.0;                     // Bounding sphere radius.
  BoundingCapsule capsule;                 // Bounding capsule, in the body frame.
  // For the separating-axis bound (SupportAlong): the primitive's kind and half sizes.
  ShapeKind kind = ShapeKind::kMesh;
  Vector3 half =
      Vector3::Zero();  // kBox: half edges; kCylinder, kCapsule: (radius, 0, half length).
  // Where the body's current placement puts the shape (with `object`'s transform): its bounding
  // sphere centre, capsule segment and frame in W. Mutable: derived on the first query that
  // needs them (Impl::PlacedShapes), not at every move.
  mutable Vector3 p_WC = Vector3::Zero();
  mutable Vector3 p_WA = Vector3::Zero();
  mutable Vector3 p_WB = Vector3::Zero();
  mutable Matrix3 R_WS = Matrix3::Identity();
  mutable Vector3 p_WS = Vector3::Zero();
  // kMesh as a convex shape (its hull, or in the cost's world its bounding polytope): its vertices
  // in the shape frame (owned by `geometry`), for the exact support; null for a primitive or an
  // exact (BVH) mesh.
  const std::vector<fcl::Vector3d>* hull_vertices = nullptr;
  // An exact (BVH) mesh, which is not convex: its triangles (for the point-inside test) and its
  // hull as a convex bound (distances to the hull are lower bounds of those to the mesh), with
  // the hull's vertices. Null otherwise.
  std::shared_ptr<const TriangleMesh> mesh;
  std::shared_ptr<fcl::CollisionGeometryd> bound_geometry;
  std::unique_ptr<fcl::CollisionObjectd> bound_object;
  const std::vector<fcl::Vector3d>* bound_vertices = nullptr;
  // The neighbours of convex_vertices(), and the vertex the last support search ended at (the
  // next one starts there: successive directions are mostly close).
  std::shared_ptr<const HullAdjacency> adjacency;
  // The coarse hull of convex_vertices() (CoarseHull), when it has many; placed with the shape.
  std::shared_ptr<const CoarseHull> coarse;
  std::unique_ptr<fcl::CollisionObjectd> coarse_object;
  // The bound tier's object of a mesh whose hull has many vertices: a polytope of few that
  // contains the hull (distances to it are lower bounds), with its vertices. Null otherwise.
  std::shared_ptr<fcl::Convexd> outer_geometry;
  std::unique_ptr<fcl::CollisionObjectd> outer_object;

  // The object FCL measures in the bound tier: the hull of a BVH mesh, else the shape itself.
  fcl::CollisionObjectd* convex_object() const {
    return bound_object ? bound_object.get() : object.get();
  }
  // The vertices behind ExactSupportAlong: the hull's (a BVH mesh's hull, or the shape's own).
  const std::vector<fcl::Vector3d>* convex_vertices() const {
    return bound_vertices != nullptr ? bound_vertices : hull_vertices;
  }
  // The object the bound tier measures: the bounding polytope, else convex_object().
  fcl::CollisionObjectd* bound_tier_object() const {
    return outer_object ? outer_object.get() : convex_object();
  }
};

// max over the shape of u . x (u a unit vector in W): exact for primitives, the bounding sphere's
// for meshes.
double SupportAlong(const ShapeEntry& shape, const Vector3& u) {
  switch (shape.kind) {
    case ShapeKind::kBox: {
      const Vector3 u_S = shape.R_WS.transpose() * u;
      return u.dot(shape.p_WS) + shape.half.dot(u_S.cwiseAbs());
    }
    case ShapeKind::kCylinder: {
      const double along = u.dot(shape.R_WS.col(2));
      return u.dot(shape.p_WS) + shape.half.z() * std::abs(along) +
             shape.half.x() * std::sqrt(std::max(0.0, 1.0 - along * along));
    }
    case ShapeKind::kCapsule:
      return u.dot(shape.p_WS) + shape.half.z() * std::abs(u.dot(shape.R_WS.col(2))) +
             shape.half.x();
    case ShapeKind::kSphere:
      return u.dot(shape.p_WS) + shape.half.x();
    case ShapeKind::kMesh:
      break;
  }
  return u.dot(shape.p_WC) + shape.radius;
}

// Gap between two shapes along the unit vector u (from a towards b): a lower bound of their
// distance (projection onto u shortens no distance); negative when their projections overlap.
double GapAlong(const ShapeEntry& a, const ShapeEntry& b, const Vector3& u) {
  return -SupportAlong(b, -u) - SupportAlong(a, u);
}

// SupportAlong, exact for convex hulls too (a pass over the hull's vertices); for a BVH mesh,
// its hull's support (the mesh's own: the hull's vertices are the mesh's extreme points).
// A hull's vertices are searched by hill climbing over its edges, from the extreme vertex of its
// coarse hull (CoarseHull) when it has one: a vertex no neighbour of which is further along u is
// the furthest of a convex polytope, and the coarse one lies close to it.
// With `bound`, in the bound tier: a shape with a bounding polytope by its vertices.
double ExactSupportAlong(const ShapeEntry& shape, const Vector3& u, bool bound = false) {
  const Vector3 u_S = shape.R_WS.transpose() * u;
  double most = -kInfinity;
  if (bound && shape.outer_geometry) {
    for (const fcl::Vector3d& v : shape.outer_geometry->getVertices())
      most = std::max(most, u_S.dot(v));
    return u.dot(shape.p_WS) + most;
  }
  const std::vector<fcl::Vector3d>* vertices = shape.convex_vertices();
  if (vertices == nullptr) return SupportAlong(shape, u);
  if (shape.coarse == nullptr || shape.adjacency == nullptr) {
    for (const fcl::Vector3d& v : *vertices) most = std::max(most, u_S.dot(v));
    return u.dot(shape.p_WS) + most;
  }
  int at = 0;
  for (const int i : shape.coarse->hull_index) {
    const double value = u_S.dot((*vertices)[i]);
    if (value > most) {
      most = value;
      at = i;
    }
  }
  const HullAdjacency& adjacency = *shape.adjacency;
  for (bool moved = true; moved;) {
    moved = false;
    for (int k = adjacency.offsets[at]; k < adjacency.offsets[at + 1]; ++k) {
      const int next = adjacency.neighbours[k];
      const double value = u_S.dot((*vertices)[next]);
      if (value > most) {
        most = value;
        at = next;
        moved = true;
      }
    }
  }
  return u.dot(shape.p_WS) + most;
}

// At least ExactSupportAlong, cheaper for big hulls: their coarse hull's support plus its margin.
double SupportBound(const ShapeEntry& shape, const Vector3& u) {
  if (shape.coarse == nullptr) return ExactSupportAlong(shape, u);
  const Vector3 u_S = shape.R_WS.transpose() * u;
  double most = -kInfinity;
  for (const fcl::Vector3d& v : shape.coarse->convex->getVertices())
    most = std::max(most, u_S.dot(v));
  return u.dot(shape.p_WS) + most + shape.coarse->margin;
}

// A lower bound of the gap along u (SupportBound).
double GapBoundAlong(const ShapeEntry& a, const ShapeEntry& b, const Vector3& u) {
  return -SupportBound(b, -u) - SupportBound(a, u);
}

// GapAlong with exact supports (convex hulls by their vertices).
double ExactGapAlong(const ShapeEntry& a, const ShapeEntry& b, const Vector3& u,
                     bool bound = false) {
  return -ExactSupportAlong(b, -u, bound) - ExactSupportAlong(a, u, bound);
}

// FCL's DistanceResult leaves its witness points uninitialised and fills them only on some
// paths: zeroed before each query, so that a query that gives none has none (WitnessGap then
// certifies nothing) instead of whatever the memory held, on which the distance would depend.
void ClearWitnesses(fcl::DistanceResultd* result) {
  result->nearest_points[0].setZero();
  result->nearest_points[1].setZero();
}

// Lower bound of two convex shapes' distance from a distance query's witness points: the gap
// along the line through them, which is the distance itself when they are the closest points.
double WitnessGap(const ShapeEntry& a, const ShapeEntry& b, const fcl::DistanceResultd& result,
                  bool bound) {
  const Vector3 d = result.nearest_points[1] - result.nearest_points[0];
  const double norm = d.norm();
  if (!(norm > 0.0)) return -kInfinity;
  return ExactGapAlong(a, b, d / norm, bound);
}

// An upper bound of the penetration depth of two convex shapes in contact: the least overlap of
// their projections over a few directions (moving b by a direction's overlap along it separates
// them, so each is at least the depth; the depth is the least over all directions). The
// directions: `normals` (a collision query's contact normals), the line between the centres,
// per shape its frame's axes (a box's face normals, a cylinder's or capsule's axis, a hull's
// frame) and, for a cylinder or capsule, the radial direction towards the other's centre (two
// parallel links side by side), and the cross products of the two frames' axes (two boxes' edge
// pairs, two skew cylinders side by side). Exact where the depth lies along one of them: a link
// in a table, coaxial, parallel or skew cylinders, two boxes (these are their 15 separating
// axes).
double LeastOverlap(const ShapeEntry& a, const ShapeEntry& b, const Vector3* normals,
                    std::size_t count) {
  double least = kInfinity;
  auto direction = [&](const Vector3& v) {
    const double norm = v.norm();
    if (!(norm > 1e-12)) return;
    const Vector3 u = v / norm;
    least = std::min({least, -ExactGapAlong(a, b, u), -ExactGapAlong(a, b, -u)});
  };
  for (std::size_t i = 0; i < count; ++i) direction(normals[i]);
  direction(b.p_WC - a.p_WC);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) direction(a.R_WS.col(i).cross(b.R_WS.col(j)));
  }
  for (const auto& [shape, other] : {std::pair{&a, &b}, std::pair{&b, &a}}) {
    for (int i = 0; i < 3; ++i) direction(shape->R_WS.col(i));
    if (shape->kind == ShapeKind::kCylinder || shape->kind == ShapeKind::kCapsule) {
      const Vector3 axis = shape->R_WS.col(2);
      const Vector3 d = other->p_WC - shape->p_WS;
      direction(d - axis.dot(d) * axis);
    }
  }
  return std::max(least, 0.0);
}

// Largest gap over a few axes: the face normals of boxes, the axes of cylinders (their end
// planes) and the line between the centres. Catches what capsules miss: a link above a table
// top, two links meeting at a joint beyond each other's end faces.
double SeparatingAxisBound(const ShapeEntry& a, const ShapeEntry& b) {
  const Vector3 d = b.p_WS - a.p_WS;
  double bound = -kInfinity;
  auto axis = [&](const Vector3& u) {
    const double side = u.dot(d);
    bound = std::max(bound, GapAlong(a, b, side >= 0.0 ? u : Vector3(-u)));
  };
  for (const ShapeEntry* shape : {&a, &b}) {
    if (shape->kind == ShapeKind::kBox) {
      for (int i = 0; i < 3; ++i) axis(shape->R_WS.col(i));
    } else if (shape->kind == ShapeKind::kCylinder) {
      axis(shape->R_WS.col(2));
    }
  }
  const double norm = d.norm();
  if (norm > 0.0) axis(d / norm);
  return bound;
}

// Lower bound of the distance between two shapes from their bounding capsules.
double CapsuleBound(const ShapeEntry& a, const ShapeEntry& b) {
  return SegmentDistance(a.p_WA, a.p_WB, b.p_WA, b.p_WB) - a.capsule.radius - b.capsule.radius;
}

// Lower bound of the distance between two shapes, good enough to prune at `threshold` when it
// is at least that: the capsules' bound, then the separating axes' when that falls short.
double ShapeLowerBound(const ShapeEntry& a, const ShapeEntry& b, double threshold) {
  const double capsules = CapsuleBound(a, b);
  if (capsules >= threshold) return capsules;
  return std::max(capsules, SeparatingAxisBound(a, b));
}

struct Body {
  std::string name;
  int robot = -1;  // -1 for the environment.
  int frame = 0;   // Attachment frame of the robot chain (0 base .. 6 last link); tool: 6.
  Isometry3 X_AL = Isometry3::Identity();  // Body frame in its attachment frame.
  std::vector<ShapeEntry> shapes;
  Vector3 p_LC = Vector3::Zero();  // Bounding sphere of the whole body, in its frame.
  double radius = 0.0;
  Vector3 p_AC = Vector3::Zero();  // The sphere's centre in the attachment frame (X_AL p_LC).
  Vector3 p_WC = Vector3::Zero();  // Its current centre in W.
  // A robot's body: its attachment frame in the robot's base (where the body is, with the
  // robot's X_WB). The body frame in W: set for the environment, derived from those for a
  // robot's body when its shapes are placed.
  Isometry3 X_BA = Isometry3::Identity();
  mutable Isometry3 X_WL = Isometry3::Identity();
  // Whether the shapes' placement (ShapeEntry::p_WC ... and the FCL objects) is the body's: most
  // pairs are pruned on the bodies' spheres, and their shapes never need placing.
  mutable bool shapes_placed = false;
  // Names the body's placement, keys the pair cache: new at every move, unique across worlds
  // (NewPlacementVersion), so a placement copied from another world keeps its cached pairs.
  uint64_t version = 0;
  // Whether a shape is a BVH mesh or has a bounding polytope: the bound tier's distances of the
  // body are then lower bounds (its hull's, its polytope's), not exact.
  bool bound_is_lower = false;
  // R_WL at placement `rotation_version` (Impl::Rotation), for the motion since a measurement.
  mutable Matrix3 R_WL = Matrix3::Identity();
  mutable uint64_t rotation_version = 0;
};

// A placement version no body of any world has had: versions only compare equal for one
// placement and its copies.
uint64_t NewPlacementVersion() {
  static std::atomic<uint64_t> next{1};
  return next.fetch_add(1, std::memory_order_relaxed);
}

struct CheckedPair {
  int a = 0;
  int b = 0;
  // The most two bodies of one robot are ever apart (LimitStructuralPairs), +inf otherwise: the
  // clearance penalty counts such a pair only below this, when it is less than the margin.
  double reach = std::numeric_limits<double>::infinity();
  // Cache of the last distance, valid while both bodies keep these versions; filled by const
  // queries. With `at_least`, `distance` is only a lower bound: the pair was measured up to a
  // threshold it does not come within (ForEachBelow), or, with `bound_tier` too, measured on the
  // hulls of its BVH meshes (NearestBound).
  mutable bool cached = false;
  mutable bool at_least = false;
  mutable bool bound_tier = false;
  mutable uint64_t version_a = 0;
  mutable uint64_t version_b = 0;
  mutable double distance = 0.0;
  // Where the two bodies were when `distance` was measured (bounding-sphere centres and
  // rotations in W): after they move, `distance` less the most any of their points moved is
  // still a lower bound (Impl::LowerBound), which skips most pairs between nearby poses.
  mutable Vector3 p_WCa = Vector3::Zero();
  mutable Vector3 p_WCb = Vector3::Zero();
  mutable Matrix3 R_WLa = Matrix3::Identity();
  mutable Matrix3 R_WLb = Matrix3::Identity();
  // The unit direction from a's closest point to b's at the last measurement that had one: the
  // gap of the moved bodies along it is a lower bound (separating-axis), close to the distance
  // after a small move, so it prunes most pairs between nearby poses without FCL.
  mutable bool has_axis = false;
  mutable Vector3 axis = Vector3::UnitX();
};

// The smallest clearance found by a query: the pair, its distance, and whether that distance is
// exact (false: a lower bound, from the hull of a BVH mesh).
struct NearestPair {
  int pair = -1;
  double distance = kInfinity;
  bool exact = true;
};

// Whether the point p_S (in a mesh's frame) lies inside the closed surface `mesh`: the parity of
// the crossings of three rays from p_S, by majority (one ray through an edge or a hole in an open
// surface does not decide). Moller-Trumbore per triangle.
bool PointInsideMesh(const TriangleMesh& mesh, const Vector3& p_S) {
  static const std::array<Vector3, 3> kRays = {Vector3(0.5773, 0.5774, 0.5775).normalized(),
                                               Vector3(-0.6412, 0.2311, 0.7319).normalized(),
                                               Vector3(0.1234, -0.8765, -0.4650).normalized()};
  int inside = 0;
  for (const Vector3& d : kRays) {
    int crossings = 0;
    for (const auto& t : mesh.triangles) {
      const Vector3& v0 = mesh.vertices[t[0]];
      const Vector3 e1 = mesh.vertices[t[1]] - v0, e2 = mesh.vertices[t[2]] - v0;
      const Vector3 h = d.cross(e2);
      const double det = e1.dot(h);
      if (std::abs(det) < 1e-15) continue;
      const Vector3 w = p_S - v0;
      const double u = w.dot(h) / det;
      if (u < 0.0 || u > 1.0) continue;
      const Vector3 q = w.cross(e1);
      const double v = d.dot(q) / det;
      if (v < 0.0 || u + v > 1.0) continue;
      if (e2.dot(q) / det > 0.0) ++crossings;
    }
    if (crossings % 2 == 1) ++inside;
  }
  return inside >= 2;
}

struct RobotEntry {
  std::shared_ptr<const Robot> robot;
  int first_body = 0;
  int end_body = 0;
  bool placed = false;
  Isometry3 X_WB = Isometry3::Identity();
  JointVector q = JointVector::Zero();
  KinematicState state;  // Scratch of SetConfiguration's forward kinematics; read nowhere else.
};

// Bounding sphere (centre in the body frame, radius) of one placed shape.
std::pair<Vector3, double> ShapeSphere(const PlacedShape& placed) {
  if (placed.shape.kind != ShapeKind::kMesh) {
    return {placed.X_LS.translation(),
            BoundingRadius(PlacedShape{placed.shape, Isometry3::Identity()})};
  }
  const TriangleMesh& mesh = *placed.shape.mesh;
  Vector3 lo = Vector3::Constant(kInfinity), hi = Vector3::Constant(-kInfinity);
  for (const Vector3& v : mesh.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const Vector3 p_SC = 0.5 * (lo + hi);
  double radius = 0.0;
  for (const Vector3& v : mesh.vertices) radius = std::max(radius, (v - p_SC).norm());
  return {placed.X_LS * p_SC, radius};
}

}  // namespace

void ValidateAllowedContacts(const Scene& scene) {
  for (std::size_t i = 0; i < scene.allowed_contacts.size(); ++i) {
    const auto& [first, second] = scene.allowed_contacts[i];
    for (int side = 0; side < 2; ++side) {
      const std::string& name = side == 0 ? first : second;
      const std::string reason = UnknownBodyReason(scene, name);
      if (!reason.empty()) {
        throw std::runtime_error(fmt::format("{}: allowed_contacts[{}][{}]: unknown body '{}': {}",
                                             SceneSource(scene), i, side, name, reason));
      }
    }
  }
}

struct CollisionWorld::Impl {
  std::vector<Body> bodies;
  std::vector<RobotEntry> robots;
  std::vector<CheckedPair> pairs;
  /// Indices into `pairs`, ascending: all of them; [robot] those between its own bodies or with
  /// the environment; those between bodies of two robots.
  std::vector<int> all_pairs;
  std::vector<std::vector<int>> own_pairs;
  std::vector<int> between_pairs;
  std::set<std::pair<int, int>> checked;  // (a < b) of `pairs`, for IsPairChecked.
  std::map<std::string, int> body_index;
  MeshGeometry mesh_geometry = MeshGeometry::kExact;
  mutable CollisionStatistics statistics;
  // Scratch of MinimumClearance: (lower bound, pair index) of the uncached pairs.
  mutable std::vector<std::pair<double, int>> candidates;
  // The direction between the witness points of the last convex distance FCL measured, and of
  // the shape pair nearest in the last BodyDistance (for CheckedPair::axis).
  mutable Vector3 last_witness = Vector3::UnitX();
  mutable bool has_witness = false;
  mutable Vector3 body_witness = Vector3::UnitX();
  mutable bool has_body_witness = false;

  void AddBody(Body body) {
    if (body.shapes.empty()) return;
    Vector3 lo = Vector3::Constant(kInfinity), hi = Vector3::Constant(-kInfinity);
    for (const ShapeEntry& shape : body.shapes) {
      lo = lo.cwiseMin(shape.p_LC - Vector3::Constant(shape.radius));
      hi = hi.cwiseMax(shape.p_LC + Vector3::Constant(shape.radius));
    }
    body.p_LC = body.shapes.size() == 1 ? body.shapes[0].p_LC : Vector3(0.5 * (lo + hi));
    body.p_AC = body.X_AL * body.p_LC;
    body.radius = 0.0;
    for (const ShapeEntry& shape : body.shapes) {
      body.radius = std::max(body.radius, (shape.p_LC - body.p_LC).norm() + shape.radius);
    }
    for (const ShapeEntry& shape : body.shapes) {
      body.bound_is_lower = body.bound_is_lower || shape.is_mesh || shape.outer_object != nullptr;
    }
    body_index[body.name] = static_cast<int>(bodies.size());
    bodies.push_back(std::move(body));
  }

  ShapeEntry MakeShape(const PlacedShape& placed, const std::string& owner) {
    ShapeEntry entry;
    std::shared_ptr<fcl::CollisionGeometryd> geometry;
    if (placed.shape.kind == ShapeKind::kMesh) {
      if (!placed.shape.mesh || placed.shape.mesh->triangles.empty()) {
        throw std::runtime_error(owner + ": mesh shape without triangles");
      }
      std::lock_guard<std::mutex> lock(MeshCacheMutex());
      MeshGeometryCache& cached = CachedMesh(placed.shape.mesh);
      // A hull is convex: FCL's signed distance handles it. A mesh that is its own hull is
      // measured as that hull, exactly (and as a solid); any other mesh exactly only as a BVH.
      // A hull of many vertices comes with its bounding polytope: the cost's world measures that
      // in its place (within about 1 mm), the verification's world in its bound tier.
      const bool polytope = mesh_geometry == MeshGeometry::kConvexHull && cached.outer;
      const bool hull = mesh_geometry == MeshGeometry::kConvexHull || cached.convex;
      if (polytope) {
        geometry = cached.outer;
        entry.hull_vertices = &cached.outer->getVertices();
      } else if (hull) {
        geometry = cached.hull;
        entry.hull_vertices = &cached.hull->getVertices();
      } else {
        if (!cached.bvh) cached.bvh = MakeMesh(*placed.shape.mesh);
        geometry = cached.bvh;
        entry.is_mesh = true;
        entry.mesh = placed.shape.mesh;
        entry.bound_geometry = cached.hull;
        entry.bound_object = std::make_unique<fcl::CollisionObjectd>(entry.bound_geometry);
        entry.bound_vertices = &cached.hull->getVertices();
      }
      if (!polytope) {  // The hull's search helpers, and its polytope for the bound tier.
        entry.adjacency = cached.adjacency;
        entry.coarse = cached.coarse;
        if (entry.coarse)
          entry.coarse_object = std::make_unique<fcl::CollisionObjectd>(entry.coarse->convex);
        if (cached.outer) {
          entry.outer_geometry = cached.outer;
          entry.outer_object = std::make_unique<fcl::CollisionObjectd>(entry.outer_geometry);
        }
      }
    } else {
      geometry = MakePrimitive(placed.shape);
    }
    entry.geometry = geometry;
    entry.object = std::make_unique<fcl::CollisionObjectd>(geometry);
    entry.X_LS = placed.X_LS;
    std::tie(entry.p_LC, entry.radius) = ShapeSphere(placed);
    entry.capsule = ShapeCapsule(placed.shape);
    entry.kind = placed.shape.kind;
    if (entry.kind == ShapeKind::kBox) {
      entry.half = 0.5 * placed.shape.size;
    } else if (entry.kind != ShapeKind::kMesh) {
      entry.half = Vector3(placed.shape.radius, 0.0, 0.5 * placed.shape.length);
    }
    entry.capsule.p_A = placed.X_LS * entry.capsule.p_A;
    entry.capsule.p_B = placed.X_LS * entry.capsule.p_B;
    return entry;
  }

  // Moves a body; its shapes follow when a query needs them (PlacedShapes).
  void PlaceBody(Body* body, const Isometry3& X_WL) {
    body->X_WL = X_WL;
    body->p_WC = X_WL * body->p_LC;
    body->shapes_placed = false;
    body->version = NewPlacementVersion();
  }

  // The body, its shapes placed where it is.
  const Body& PlacedShapes(int index) const {
    const Body& body = bodies[index];
    if (body.shapes_placed) return body;
    if (body.robot >= 0) {
      body.X_WL = Compose(Compose(robots[body.robot].X_WB, body.X_BA), body.X_AL);
    }
    const Isometry3& X_WL = body.X_WL;
    for (const ShapeEntry& shape : body.shapes) {
      const Isometry3 X_WS = Compose(X_WL, shape.X_LS);
      shape.object->setTransform(X_WS);
      if (shape.bound_object) shape.bound_object->setTransform(X_WS);
      if (shape.outer_object) shape.outer_object->setTransform(X_WS);
      if (shape.coarse_object) shape.coarse_object->setTransform(X_WS);
      shape.R_WS = X_WS.linear();
      shape.p_WS = X_WS.translation();
      shape.p_WC = X_WL * shape.p_LC;
      shape.p_WA = X_WL * shape.capsule.p_A;
      shape.p_WB = X_WL * shape.capsule.p_B;
    }
    body.shapes_placed = true;
    return body;
  }

  void PlaceRobot(int r, const Isometry3& X_WB, const KinematicState& state) {
    RobotEntry& entry = robots[r];
    entry.placed = true;
    entry.X_WB = X_WB;
    entry.q = state.q;
    for (int i = entry.first_body; i < entry.end_body; ++i) {
      Body& body = bodies[i];
      body.X_BA = state.X_BL[body.frame];
      body.p_WC = X_WB * (body.X_BA * body.p_AC);
      body.shapes_placed = false;
      body.version = NewPlacementVersion();
    }
  }

  // Signed distance between two shapes (negative: penetration depth). Without `depth`, a contact
  // returns 0 (the depth is not computed). Where FCL throws, FallbackDistance answers, counted in
  // statistics().fcl_failures. FCL's EPA (the signed distance of convex shapes in contact) throws
  // or fails an assertion, which aborts the process, on degenerate polytopes such as two equal
  // cylinders on one axis or a cylinder standing on a box face: nothing here asks FCL for a
  // signed distance (ContactDepth takes the depth from its collision query instead).
  // With `bound`, BVH meshes are measured as their hulls: a lower bound of the distance (and of
  // minus the penetration depth: a translation that separates the hulls separates the meshes).
  // With a finite `cap`, a BVH mesh's distance is measured only below it (the traversal skips
  // what cannot come closer): a distance of at least `cap` returns `cap`.
  double ShapeDistance(const ShapeEntry& a, const ShapeEntry& b, bool with_depth = true,
                       bool bound = false, double cap = kInfinity) const {
    try {
      return FclShapeDistance(a, b, with_depth, bound, cap);
    } catch (const std::exception&) {
      ++statistics.fcl_failures;
      return FallbackDistance(a, b, with_depth, bound);
    }
  }

  // ShapeDistance where FCL's distance query failed, on the side of a collision: the bounding
  // spheres' gap when they are apart (at most the distance); else touching (0) or, asked for the
  // depth, ContactDepth (a pair FCL's collision query finds apart is taken as touching), and
  // should that fail too, the spheres' overlap (at least the penetration depth).
  double FallbackDistance(const ShapeEntry& a, const ShapeEntry& b, bool with_depth,
                          bool bound) const {
    const double overlap = SphereOverlap(a, b);
    if (overlap < -kContactDistance) return -overlap;
    if (!with_depth) return 0.0;
    try {
      return ContactDepth(a, b, bound);
    } catch (const std::exception&) {
      return -std::max(overlap, kContactDistance);
    }
  }

  // ra + rb - |ca - cb| of the shapes' bounding spheres: at least the penetration depth when
  // positive (moving one sphere that far off the other separates them), minus a lower bound of
  // the distance otherwise.
  static double SphereOverlap(const ShapeEntry& a, const ShapeEntry& b) {
    return a.radius + b.radius - (a.p_WC - b.p_WC).norm();
  }

  double FclShapeDistance(const ShapeEntry& a, const ShapeEntry& b, bool with_depth, bool bound,
                          double cap) const {
    ++statistics.fcl_queries;
    // The unsigned distance (analytic for many primitive pairs); the depth only for contacts.
    fcl::DistanceRequestd request;
    fcl::DistanceResultd result;
    ClearWitnesses(&result);
    const bool convex = bound || (!a.is_mesh && !b.is_mesh);
    request.enable_nearest_points = convex;
    // FCL's BVH traversal starts from the result's distance and prunes every node not closer.
    if (!convex && cap < kInfinity) result.min_distance = cap;
    fcl::distance(Object(a, bound), Object(b, bound), request, result);
    double distance = result.min_distance;
    if (!convex && distance >= cap) return cap;
    // (The other solver may find the shapes touching: FCL answers -1 then.)
    if (convex && distance > kContactDistance)
      distance = CertifiedDistance(a, b, &request, &result, bound);
    if (convex && distance > kContactDistance) {
      const Vector3 d = result.nearest_points[1] - result.nearest_points[0];
      const double norm = d.norm();
      if (norm > 0.0 && std::isfinite(norm)) {
        last_witness = d / norm;
        has_witness = true;
      }
    }
    if (distance > kContactDistance) return distance;
    if (!with_depth) return 0.0;
    return ContactDepth(a, b, bound);
  }

  // A lower bound of the bound tier's distance of two shapes, from their coarse hulls (a shape
  // without one as it is in the bound tier) less the coarse margins; -inf in contact.
  double CoarseDistance(const ShapeEntry& a, const ShapeEntry& b) const {
    ++statistics.fcl_queries;
    fcl::DistanceRequestd request;
    fcl::DistanceResultd result;
    ClearWitnesses(&result);
    fcl::CollisionObjectd* object_a = a.coarse_object ? a.coarse_object.get() : a.convex_object();
    fcl::CollisionObjectd* object_b = b.coarse_object ? b.coarse_object.get() : b.convex_object();
    request.enable_nearest_points = true;
    try {
      fcl::distance(object_a, object_b, request, result);
    } catch (const std::exception&) {
      return -kInfinity;
    }
    if (!(result.min_distance > kContactDistance)) return -kInfinity;
    // FCL's GJK may stop short (CertifiedDistance): its answer is an upper bound; the gap along
    // the line through its witness points is the lower bound, and SupportBound adds the margins.
    const Vector3 d = result.nearest_points[1] - result.nearest_points[0];
    const double norm = d.norm();
    if (!(norm > 0.0) || !std::isfinite(norm)) return -kInfinity;
    return GapBoundAlong(a, b, d / norm);
  }

  static fcl::CollisionObjectd* Object(const ShapeEntry& shape, bool bound) {
    return bound ? shape.bound_tier_object() : shape.object.get();
  }

  // The exact distance of a shape pair with a BVH mesh, given its bound tier's `hull` distance:
  // FCL's BVH distance, which sees surfaces only, so where it finds them apart while the hulls
  // overlap, one shape may lie wholly inside a mesh: tested with a point of it, and a contact
  // (of at least the gap between the surfaces) when it does.
  double MeshShapeDistance(const ShapeEntry& a, const ShapeEntry& b, bool with_depth, double hull,
                           double cap) const {
    // (Hulls apart, nothing is inside the other: the BVH's distance, measured below the cap.)
    const double distance =
        ShapeDistance(a, b, with_depth, /*bound=*/false, hull > kContactDistance ? cap : kInfinity);
    if (distance <= kContactDistance || hull > kContactDistance) return distance;
    if (!Inside(a, b) && !Inside(b, a)) return distance;
    ++statistics.enclosed;
    return with_depth ? -distance : 0.0;
  }

  // Whether a point of `shape` lies inside `other`, when `other` is a BVH mesh (a solid shape
  // enclosing another is a contact to FCL already).
  static bool Inside(const ShapeEntry& shape, const ShapeEntry& other) {
    if (!other.is_mesh) return false;
    Vector3 p_WQ = shape.p_WS;  // A primitive's centre.
    if (const std::vector<fcl::Vector3d>* vertices = shape.convex_vertices()) {
      p_WQ = shape.R_WS * (*vertices)[0] + shape.p_WS;
    }
    return PointInsideMesh(*other.mesh, other.R_WS.transpose() * (p_WQ - other.p_WS));
  }

  // Minus the penetration depth of two shapes in contact (0 when FCL's collision query finds
  // them apart: touching). The depth from FCL's collision query (MPR, or an analytic test for
  // some primitive pairs), not from its signed distance: that runs libccd's EPA, which on
  // degenerate polytopes throws, asserts, or never returns (two KR6 link cylinders in a
  // four-robot scene: minutes in one query, no end). MPR's iterations are bounded; its depth is
  // measured along one direction, so it is at least the penetration depth, and so are the
  // bounding spheres' overlap and every projected overlap (LeastOverlap): the smallest of the
  // three. (A contact fails the verification whatever its depth; the clearance term needs a depth
  // that grows with the overlap and points out of it.) FCL 0.7's signed mesh distance asserts
  // when its own collision query finds no contact, too.
  double ContactDepth(const ShapeEntry& a, const ShapeEntry& b, bool bound = false) const {
    fcl::CollisionRequestd collision_request(kMaxContacts, true);
    fcl::CollisionResultd collision_result;
    fcl::collide(Object(a, bound), Object(b, bound), collision_request, collision_result);
    if (!collision_result.isCollision()) return 0.0;
    double depth = 0.0;
    std::array<Vector3, kMaxContacts> normals;
    std::size_t count = 0;
    for (std::size_t i = 0; i < collision_result.numContacts(); ++i) {
      const fcl::Contactd& contact = collision_result.getContact(i);
      if (std::isfinite(contact.penetration_depth))
        depth = std::max(depth, contact.penetration_depth);
      if (contact.normal.allFinite() && count < normals.size()) normals[count++] = contact.normal;
    }
    return -std::min({depth, SphereOverlap(a, b), LeastOverlap(a, b, normals.data(), count)});
  }

  // The distance of two separated convex shapes from FCL's first answer in `result`, certified.
  // FCL 0.7's GJK distance, with either solver, sometimes stops short of the closest points and
  // answers centimetres too much (two cylinders 19.8 mm apart reported at 61.8 mm).
  // Its answer is the distance of two points of the shapes, so an upper bound; the gap along the
  // line through them is a lower bound, equal to it at the closest points. An answer whose gap
  // falls short is asked of the other solver, and the smaller kept; an answer neither certifies
  // is counted (statistics().uncertified) and the smaller one returned.
  double CertifiedDistance(const ShapeEntry& a, const ShapeEntry& b, fcl::DistanceRequestd* request,
                           fcl::DistanceResultd* result, bool bound) const {
    double upper = result->min_distance;
    double lower = WitnessGap(a, b, *result, bound);
    if (upper - lower <= kCertificateTolerance) return upper;
    ++statistics.second_solver;
    request->gjk_solver_type = fcl::GST_INDEP;
    result->clear();
    ClearWitnesses(result);
    fcl::distance(Object(a, bound), Object(b, bound), *request, *result);
    request->gjk_solver_type = fcl::GST_LIBCCD;
    upper = std::min(upper, result->min_distance);
    lower = std::max(lower, WitnessGap(a, b, *result, bound));
    if (upper - lower > kCertificateTolerance) ++statistics.uncertified;
    return upper;
  }

  // Exact signed distance between two bodies: the smallest over their shape pairs, skipping
  // shape pairs whose bounds cannot beat the best so far. Measured up to `cap`: a distance of at
  // least `cap` returns `cap` (shape pairs bounded beyond it are not measured), a smaller one is
  // exact. Without `depth`, bodies in contact give 0 at the first shape pair found touching.
  // With `bound`, the bound tier: BVH meshes as their hulls (a lower bound; exact for bodies
  // without BVH meshes). Exactly, a pair with a BVH mesh is measured on the hulls first and on the
  // triangles only when the hulls come within the best so far.
  double BodyDistance(int ia, int ib, bool depth = true, double cap = kInfinity,
                      bool bound = false) const {
    const Body& a = PlacedShapes(ia);
    const Body& b = PlacedShapes(ib);
    double best = cap;
    has_body_witness = false;
    for (const ShapeEntry& sa : a.shapes) {
      for (const ShapeEntry& sb : b.shapes) {
        if (ShapeLowerBound(sa, sb, best) >= best) continue;
        if ((sa.coarse || sb.coarse) && best > 0.0 && CoarseDistance(sa, sb) >= best) continue;
        has_witness = false;
        double d = 0.0;
        if (sa.is_mesh || sb.is_mesh) {
          const double hull = ShapeDistance(sa, sb, depth, /*bound=*/true);
          d = bound || hull >= best ? hull : MeshShapeDistance(sa, sb, depth, hull, best);
        } else {
          d = ShapeDistance(sa, sb, depth, bound);
        }
        if (d < best) {
          best = d;
          has_body_witness = has_witness;
          body_witness = last_witness;
        }
        if (!depth && best <= 0.0) return 0.0;
      }
    }
    return best;
  }

  // The pair's cache holds for its bodies' placements (its distance, or a bound with at_least).
  bool Cached(const CheckedPair& pair) const {
    return pair.cached && pair.version_a == bodies[pair.a].version &&
           pair.version_b == bodies[pair.b].version;
  }
  bool CachedExactly(const CheckedPair& pair) const { return Cached(pair) && !pair.at_least; }

  // Cheap lower bound of an uncached pair's distance: the bounding spheres, or the last distance
  // less how far the bodies moved since, when that is larger.
  double LowerBound(const CheckedPair& pair) const {
    const Body& a = bodies[pair.a];
    const Body& b = bodies[pair.b];
    const double spheres = (a.p_WC - b.p_WC).norm() - a.radius - b.radius;
    if (!pair.cached || !(pair.distance > 0.0)) return spheres;
    // Only a clearance bounds the next one so: a depth is an estimate (ContactDepth), and the
    // comparisons with other pairs' depths need bounds of those estimates, which spheres give.
    const double moved = pair.distance - Motion(pair.a, pair.p_WCa, pair.R_WLa) -
                         Motion(pair.b, pair.p_WCb, pair.R_WLb);
    return moved > 0.0 ? std::max(spheres, moved) : spheres;
  }

  // The most any point of a body moved since it was at (sphere centre p_WC, rotation R_WL): the
  // centre's displacement plus the radius times |R - R_then| (spectral norm, at most the
  // Frobenius norm over sqrt(2), which is exact for a rotation), and a rounding allowance.
  double Motion(int index, const Vector3& p_WC, const Matrix3& R_WL) const {
    const Body& body = bodies[index];
    if (body.version == 0) return 0.0;
    const double turned = (Rotation(index) - R_WL).norm() * std::numbers::sqrt2 / 2.0;
    return (body.p_WC - p_WC).norm() + body.radius * turned + 1e-12;
  }

  // The body's rotation in W at its current placement, computed once per placement.
  const Matrix3& Rotation(int index) const {
    const Body& body = bodies[index];
    if (body.rotation_version != body.version) {
      body.R_WL =
          body.robot >= 0
              ? Matrix3(robots[body.robot].X_WB.linear() * body.X_BA.linear() * body.X_AL.linear())
              : Matrix3(body.X_WL.linear());
      body.rotation_version = body.version;
    }
    return body.R_WL;
  }

  // Tighter and dearer: the smallest bound over the shape pairs (ShapeLowerBound); returns as soon
  // as it is below `threshold`, when it cannot prune.
  double ShapesLowerBound(const CheckedPair& pair, double threshold) const {
    const Body& a = PlacedShapes(pair.a);
    const Body& b = PlacedShapes(pair.b);
    if (pair.has_axis) {
      double gap = kInfinity;
      for (const ShapeEntry& sa : a.shapes) {
        for (const ShapeEntry& sb : b.shapes) {
          gap = std::min(gap, GapBoundAlong(sa, sb, pair.axis));
          if (gap < threshold) break;
        }
        if (gap < threshold) break;
      }
      if (gap >= threshold && gap > 0.0) return gap;  // (Depths are estimates: LowerBound.)
    }
    double bound = kInfinity;
    for (const ShapeEntry& sa : a.shapes) {
      for (const ShapeEntry& sb : b.shapes) {
        bound = std::min(bound, ShapeLowerBound(sa, sb, threshold));
        if (bound < threshold) return bound;  // Cannot prune: the rest does not matter.
      }
    }
    return bound;
  }

  void CachePair(const CheckedPair& pair, double distance, bool at_least = false,
                 bool bound_tier = false) const {
    const Body& a = bodies[pair.a];
    const Body& b = bodies[pair.b];
    pair.distance = distance;
    pair.cached = true;
    pair.at_least = at_least || bound_tier;
    pair.bound_tier = bound_tier;
    pair.version_a = a.version;
    pair.version_b = b.version;
    pair.p_WCa = a.p_WC;
    pair.p_WCb = b.p_WC;
    pair.R_WLa = Rotation(pair.a);
    pair.R_WLb = Rotation(pair.b);
    if (has_body_witness) {
      pair.axis = body_witness;
      pair.has_axis = true;
      has_body_witness = false;
    }
  }

  // The nearest checked pair and its distance; (-1, inf) when there is none. With `bound`, in the
  // bound tier: the distance is a lower bound of the exact smallest clearance (exact unless a BVH
  // mesh's hull gave it), for a caller that only needs the exact value below some threshold.
  // With a `cap`, only a pair closer than it is sought: (-1, cap) when there is none.
  NearestPair Nearest(bool bound = false, double cap = kInfinity) const {
    statistics.pair_queries += static_cast<long>(pairs.size());
    NearestPair best;
    best.distance = cap;
    candidates.clear();
    for (int p = 0; p < static_cast<int>(pairs.size()); ++p) {
      const CheckedPair& pair = pairs[p];
      const bool cached = Cached(pair);
      if (cached && (!pair.at_least || (bound && pair.bound_tier))) {
        ++statistics.cache_hits;
        if (pair.distance < best.distance) best = {p, pair.distance, !pair.at_least};
      } else {
        candidates.emplace_back(LowerBound(pair), p);
      }
    }
    // In increasing order of the bound (the pairs are distinct, so the order is the sorted one),
    // from a min-heap: the search mostly ends after a few, and sorting them all cost more than
    // the search.
    const auto later = std::greater<std::pair<double, int>>();
    std::make_heap(candidates.begin(), candidates.end(), later);
    while (!candidates.empty()) {
      std::pop_heap(candidates.begin(), candidates.end(), later);
      const auto [lower, p] = candidates.back();
      candidates.pop_back();
      if (lower >= best.distance) {
        statistics.pruned += static_cast<long>(candidates.size() + 1);
        break;
      }
      const CheckedPair& pair = pairs[p];
      if (ShapesLowerBound(pair, best.distance) >= best.distance) {
        ++statistics.pruned;
        continue;
      }
      const bool inexact =
          bound && (bodies[pair.a].bound_is_lower || bodies[pair.b].bound_is_lower);
      // Measured only below the best so far: beyond it, a lower bound is all the search needs.
      const double d = BodyDistance(pair.a, pair.b, /*depth=*/true, best.distance, inexact);
      CachePair(pair, d, d >= best.distance, inexact);
      if (d < best.distance) best = {p, d, !inexact};
    }
    return best;
  }

  // Calls visit(pair index, distance) for every checked pair closer than threshold, until it
  // returns false. Without `depth`, pairs in contact are visited with distance 0 (not cached).
  template <typename Visit>
  // With `within_reach`, a pair of one robot's own bodies is visited only below its structural
  // reach when that is less than `threshold` (the clearance penalty counts it only there).
  void ForEachBelow(double threshold_all, Visit&& visit, bool depth = true,
                    const ClearancePairs& selection = {}, bool within_reach = false) const {
    const std::vector<int>& selected = SelectedPairs(selection);
    statistics.pair_queries += static_cast<long>(selected.size());
    for (const int p : selected) {
      const CheckedPair& pair = pairs[p];
      // (Just above the reach: a pair touching at a reach of 0 is still visited, for its depth.)
      const double threshold =
          within_reach ? std::min(threshold_all, pair.reach + 1e-6) : threshold_all;
      double d;
      if (Cached(pair) && (!pair.at_least || pair.distance >= threshold)) {
        ++statistics.cache_hits;
        d = pair.distance;
      } else if (LowerBound(pair) >= threshold || ShapesLowerBound(pair, threshold) >= threshold) {
        ++statistics.pruned;
        continue;
      } else {
        // Measured only up to the threshold: the visit needs no more.
        d = BodyDistance(pair.a, pair.b, depth, threshold);
        if (d >= threshold) {
          CachePair(pair, threshold, true);
        } else if (depth || d > 0.0) {
          CachePair(pair, d);
        }
      }
      if (d >= threshold) continue;
      if constexpr (std::is_same_v<decltype(visit(p, d)), bool>) {
        if (!visit(p, d)) return;
      } else {
        visit(p, d);
      }
    }
  }

  // The pairs of a selection, in index order.
  const std::vector<int>& SelectedPairs(const ClearancePairs& selection) const {
    switch (selection.kind) {
      case ClearancePairs::Kind::kAll:
        break;
      case ClearancePairs::Kind::kOwn:
        return own_pairs.at(selection.robot);
      case ClearancePairs::Kind::kBetweenRobots:
        return between_pairs;
    }
    return all_pairs;
  }

  int BodyOrThrow(const std::string& name) const {
    const auto it = body_index.find(name);
    if (it == body_index.end()) {
      std::vector<std::string> names;
      for (const Body& body : bodies) names.push_back(body.name);
      throw std::invalid_argument(
          fmt::format("collision world: unknown body '{}' (bodies: {})", name, JoinNames(names)));
    }
    return it->second;
  }

  ClearanceRecord Record(const NearestPair& nearest) const {
    return Record(nearest.pair, nearest.distance);
  }

  ClearanceRecord Record(int p, double d) const {
    ClearanceRecord record;
    record.distance = d;
    if (p >= 0) {
      record.body_a = bodies[pairs[p].a].name;
      record.body_b = bodies[pairs[p].b].name;
    }
    return record;
  }
};

CollisionWorld::CollisionWorld(const Scene& scene, MeshGeometry mesh_geometry)
    : impl_(std::make_unique<Impl>()) {
  ValidateAllowedContacts(scene);
  PrepareMeshes(scene);
  Impl& w = *impl_;
  w.mesh_geometry = mesh_geometry;
  w.robots.resize(scene.robots.size());
  for (std::size_t r = 0; r < scene.robots.size(); ++r) {
    const SceneRobot& scene_robot = scene.robots[r];
    if (!scene_robot.robot) {
      throw std::runtime_error(fmt::format("{}: robots[{}] ('{}'): robot model not loaded",
                                           SceneSource(scene), r, scene_robot.name));
    }
    const Robot& robot = *scene_robot.robot;
    RobotEntry& entry = w.robots[r];
    entry.robot = scene_robot.robot;
    entry.first_body = static_cast<int>(w.bodies.size());
    for (const ChainLink& link : robot.links()) {
      Body body;
      body.name = scene_robot.name + "/" + link.name;
      body.robot = static_cast<int>(r);
      body.frame = link.frame;
      body.X_AL = link.X_AL;
      for (const PlacedShape& placed : link.collision) {
        body.shapes.push_back(w.MakeShape(placed, body.name));
      }
      w.AddBody(std::move(body));
    }
    Body tool;
    tool.name = scene_robot.name + "/tool";
    tool.robot = static_cast<int>(r);
    tool.frame = kNumJoints;
    tool.X_AL = robot.X_L6F();
    for (const PlacedShape& placed : robot.tool().geometry) {
      tool.shapes.push_back(w.MakeShape(placed, tool.name));
    }
    w.AddBody(std::move(tool));
    entry.end_body = static_cast<int>(w.bodies.size());
  }
  for (const EnvironmentObject& object : scene.environment) {
    Body body;
    body.name = object.name;
    body.shapes.push_back(
        w.MakeShape(PlacedShape{object.shape.shape, Isometry3::Identity()}, object.name));
    w.AddBody(std::move(body));
    w.PlaceBody(&w.bodies.back(), object.shape.X_LS);
  }

  std::set<std::pair<int, int>> allowed;
  for (const auto& [first, second] : scene.allowed_contacts) {
    // Names already validated; a valid name may still have no body (a link without geometry).
    const int a = FindBody(first);
    const int b = FindBody(second);
    if (a >= 0 && b >= 0) allowed.emplace(std::min(a, b), std::max(a, b));
  }
  const int n = static_cast<int>(w.bodies.size());
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) {
      const Body& body_a = w.bodies[a];
      const Body& body_b = w.bodies[b];
      if (body_a.robot < 0 && body_b.robot < 0) continue;
      if (body_a.robot == body_b.robot && std::abs(body_a.frame - body_b.frame) <= 1) continue;
      if (allowed.count({a, b})) continue;
      CheckedPair& pair = w.pairs.emplace_back();
      pair.a = a;
      pair.b = b;
      w.checked.emplace(a, b);
    }
  }
  w.own_pairs.resize(w.robots.size());
  for (int p = 0; p < static_cast<int>(w.pairs.size()); ++p) {
    w.all_pairs.push_back(p);
    const int ra = w.bodies[w.pairs[p].a].robot, rb = w.bodies[w.pairs[p].b].robot;
    if (ra >= 0 && rb >= 0 && ra != rb) {
      w.between_pairs.push_back(p);
    } else {
      w.own_pairs[ra >= 0 ? ra : rb].push_back(p);
    }
  }
  for (int r = 0; r < static_cast<int>(w.robots.size()); ++r) {
    SetConfiguration(r, Isometry3::Identity(), JointVector::Zero());
  }
}

CollisionWorld::~CollisionWorld() = default;
CollisionWorld::CollisionWorld(CollisionWorld&&) noexcept = default;
CollisionWorld& CollisionWorld::operator=(CollisionWorld&&) noexcept = default;
CollisionWorld::CollisionWorld(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

CollisionWorld CollisionWorld::Clone() const {
  auto copy = std::make_unique<Impl>();
  const Impl& w = *impl_;
  for (const Body& body : w.bodies) {
    Body& twin = copy->bodies.emplace_back();
    twin.name = body.name;
    twin.robot = body.robot;
    twin.frame = body.frame;
    twin.X_AL = body.X_AL;
    twin.p_LC = body.p_LC;
    twin.p_AC = body.p_AC;
    twin.X_BA = body.X_BA;
    twin.radius = body.radius;
    twin.p_WC = body.p_WC;
    twin.X_WL = body.X_WL;
    twin.shapes_placed = body.shapes_placed;
    twin.version = body.version;
    twin.bound_is_lower = body.bound_is_lower;
    twin.R_WL = body.R_WL;
    twin.rotation_version = body.rotation_version;
    for (const ShapeEntry& shape : body.shapes) {
      ShapeEntry& shape_twin = twin.shapes.emplace_back();
      shape_twin.geometry = shape.geometry;
      shape_twin.object =
          std::make_unique<fcl::CollisionObjectd>(shape.geometry, shape.object->getTransform());
      shape_twin.is_mesh = shape.is_mesh;
      shape_twin.hull_vertices = shape.hull_vertices;
      shape_twin.mesh = shape.mesh;
      shape_twin.bound_geometry = shape.bound_geometry;
      shape_twin.bound_vertices = shape.bound_vertices;
      shape_twin.adjacency = shape.adjacency;
      shape_twin.coarse = shape.coarse;
      if (shape.coarse) {
        shape_twin.coarse_object = std::make_unique<fcl::CollisionObjectd>(
            shape.coarse->convex, shape.object->getTransform());
      }
      if (shape.bound_geometry) {
        shape_twin.bound_object = std::make_unique<fcl::CollisionObjectd>(
            shape.bound_geometry, shape.object->getTransform());
      }
      shape_twin.outer_geometry = shape.outer_geometry;
      if (shape.outer_geometry) {
        shape_twin.outer_object = std::make_unique<fcl::CollisionObjectd>(
            shape.outer_geometry, shape.object->getTransform());
      }
      shape_twin.X_LS = shape.X_LS;
      shape_twin.p_LC = shape.p_LC;
      shape_twin.radius = shape.radius;
      shape_twin.capsule = shape.capsule;
      shape_twin.p_WC = shape.p_WC;
      shape_twin.p_WA = shape.p_WA;
      shape_twin.p_WB = shape.p_WB;
      shape_twin.kind = shape.kind;
      shape_twin.half = shape.half;
      shape_twin.R_WS = shape.R_WS;
      shape_twin.p_WS = shape.p_WS;
    }
  }
  copy->robots = w.robots;
  copy->body_index = w.body_index;
  copy->mesh_geometry = w.mesh_geometry;
  copy->checked = w.checked;
  copy->all_pairs = w.all_pairs;
  copy->own_pairs = w.own_pairs;
  copy->between_pairs = w.between_pairs;
  for (const CheckedPair& pair : w.pairs) {
    CheckedPair& twin = copy->pairs.emplace_back();
    twin.a = pair.a;
    twin.b = pair.b;
    twin.reach = pair.reach;
  }
  return CollisionWorld(std::move(copy));
}

int CollisionWorld::num_robots() const { return static_cast<int>(impl_->robots.size()); }
int CollisionWorld::num_bodies() const { return static_cast<int>(impl_->bodies.size()); }
const std::string& CollisionWorld::body_name(int body) const { return impl_->bodies[body].name; }

int CollisionWorld::FindBody(const std::string& name) const {
  const auto it = impl_->body_index.find(name);
  return it == impl_->body_index.end() ? -1 : it->second;
}

int CollisionWorld::num_checked_pairs() const { return static_cast<int>(impl_->pairs.size()); }

bool CollisionWorld::IsPairChecked(const std::string& body_a, const std::string& body_b) const {
  const int a = impl_->BodyOrThrow(body_a);
  const int b = impl_->BodyOrThrow(body_b);
  return impl_->checked.count({std::min(a, b), std::max(a, b)}) > 0;
}

std::vector<std::pair<std::string, std::string>> CollisionWorld::CheckedPairs() const {
  std::vector<std::pair<std::string, std::string>> names;
  for (const CheckedPair& pair : impl_->pairs) {
    names.emplace_back(impl_->bodies[pair.a].name, impl_->bodies[pair.b].name);
  }
  return names;
}

void CollisionWorld::SetConfiguration(int robot, const Isometry3& X_WB, const JointVector& q) {
  RobotEntry& entry = impl_->robots.at(robot);
  if (entry.placed && entry.q == q && entry.X_WB.matrix() == X_WB.matrix()) return;
  ForwardKinematics(*entry.robot, q, &entry.state);
  impl_->PlaceRobot(robot, X_WB, entry.state);
}

void CollisionWorld::SetConfiguration(int robot, const Isometry3& X_WB,
                                      const KinematicState& state) {
  RobotEntry& entry = impl_->robots.at(robot);
  if (entry.placed && entry.q == state.q && entry.X_WB.matrix() == X_WB.matrix()) return;
  impl_->PlaceRobot(robot, X_WB, state);
}

void CollisionWorld::CopyRobotPlacement(int robot, const CollisionWorld& from) {
  Impl& to = *impl_;
  const Impl& source = *from.impl_;
  if (source.bodies.size() != to.bodies.size() || source.pairs.size() != to.pairs.size() ||
      source.robots.size() != to.robots.size()) {
    throw std::invalid_argument("CopyRobotPlacement: the worlds are not clones of one world");
  }
  const RobotEntry& placed = source.robots.at(robot);
  RobotEntry& entry = to.robots.at(robot);
  if (entry.placed && entry.q == placed.q && entry.X_WB.matrix() == placed.X_WB.matrix()) return;
  entry.placed = placed.placed;
  entry.X_WB = placed.X_WB;
  entry.q = placed.q;
  for (int i = entry.first_body; i < entry.end_body; ++i) {
    const Body& a = source.bodies[i];
    Body& b = to.bodies[i];
    for (size_t k = 0; a.shapes_placed && k < a.shapes.size(); ++k) {
      b.shapes[k].object->setTransform(a.shapes[k].object->getTransform());
      if (b.shapes[k].bound_object) {
        b.shapes[k].bound_object->setTransform(a.shapes[k].object->getTransform());
      }
      if (b.shapes[k].coarse_object) {
        b.shapes[k].coarse_object->setTransform(a.shapes[k].object->getTransform());
      }
      b.shapes[k].p_WC = a.shapes[k].p_WC;
      b.shapes[k].p_WA = a.shapes[k].p_WA;
      b.shapes[k].p_WB = a.shapes[k].p_WB;
      b.shapes[k].R_WS = a.shapes[k].R_WS;
      b.shapes[k].p_WS = a.shapes[k].p_WS;
    }
    b.p_WC = a.p_WC;
    b.X_BA = a.X_BA;
    b.X_WL = a.X_WL;
    b.shapes_placed = a.shapes_placed;
    b.version = a.version;
    b.R_WL = a.R_WL;
    b.rotation_version = a.rotation_version;
  }
  // Its pairs with itself and the environment measured there hold here (the versions say
  // whether the environment is placed alike).
  for (const int p : source.own_pairs[robot]) {
    const CheckedPair& a = source.pairs[p];
    const CheckedPair& b = to.pairs[p];
    b.cached = a.cached;
    b.at_least = a.at_least;
    b.bound_tier = a.bound_tier;
    b.version_a = a.version_a;
    b.version_b = a.version_b;
    b.distance = a.distance;
    b.p_WCa = a.p_WCa;
    b.p_WCb = a.p_WCb;
    b.R_WLa = a.R_WLa;
    b.R_WLb = a.R_WLb;
    b.has_axis = a.has_axis;
    b.axis = a.axis;
  }
}

void CollisionWorld::SetObjectPose(const std::string& name, const Isometry3& X_WS) {
  const int index = FindBody(name);
  if (index < 0 || impl_->bodies[index].robot >= 0) {
    throw std::invalid_argument("no environment object '" + name + "' in the collision world");
  }
  impl_->PlaceBody(&impl_->bodies[index], X_WS);
}

ClearanceRecord CollisionWorld::MinimumClearance() const { return impl_->Record(impl_->Nearest()); }

ClearanceRecord CollisionWorld::MinimumClearanceBelow(double cap) const {
  return impl_->Record(impl_->Nearest(/*bound=*/false, cap));
}

ClearanceRecord CollisionWorld::MinimumClearanceBound(bool* exact) const {
  const NearestPair nearest = impl_->Nearest(/*bound=*/true);
  if (exact != nullptr) *exact = nearest.exact;
  return impl_->Record(nearest);
}

std::vector<ClearanceRecord> CollisionWorld::ClearancesBelow(double threshold) const {
  std::vector<ClearanceRecord> records;
  impl_->ForEachBelow(threshold,
                      [&](int pair, double d) { records.push_back(impl_->Record(pair, d)); });
  std::sort(records.begin(), records.end(), [](const ClearanceRecord& x, const ClearanceRecord& y) {
    return x.distance < y.distance;
  });
  return records;
}

std::vector<PairLimit> CollisionWorld::LimitStructuralPairs(double margin, int configurations) {
  Impl& w = *impl_;
  std::vector<PairLimit> limited;
  if (!(margin > 0.0) || configurations < 1) return limited;
  for (int r = 0; r < static_cast<int>(w.robots.size()); ++r) {
    const Robot& robot = *w.robots[r].robot;
    const JointVector lower = robot.lower_limits(), upper = robot.upper_limits();
    std::vector<int> mine;
    for (const int p : w.own_pairs[r]) {
      if (w.bodies[w.pairs[p].a].robot == r && w.bodies[w.pairs[p].b].robot == r) {
        mine.push_back(p);
      }
    }
    std::vector<double> most(mine.size(), -kInfinity);
    // A fixed sequence (splitmix64), the same on every platform.
    uint64_t state = 0x5eed0000ULL + static_cast<uint64_t>(r);
    // A pair once found at least the margin apart is not limited: it is measured no more (and
    // only up to the margin), and the sampling ends when no pair is left.
    std::size_t open = mine.size();
    for (int k = 0; k < configurations && open > 0; ++k) {
      JointVector q;
      for (int i = 0; i < kNumJoints; ++i) q[i] = SplitMix64Uniform(&state, lower[i], upper[i]);
      SetConfiguration(r, Isometry3::Identity(), q);
      for (size_t j = 0; j < mine.size(); ++j) {
        if (most[j] >= margin) continue;
        most[j] = std::max(most[j], w.BodyDistance(w.pairs[mine[j]].a, w.pairs[mine[j]].b,
                                                   /*depth=*/true, margin));
        if (most[j] >= margin) --open;
      }
    }
    SetConfiguration(r, Isometry3::Identity(), JointVector::Zero());
    for (size_t j = 0; j < mine.size(); ++j) {
      CheckedPair& pair = w.pairs[mine[j]];
      if (most[j] >= margin) continue;
      pair.reach = std::max(most[j], 0.0);
      limited.push_back(PairLimit{w.bodies[pair.a].name, w.bodies[pair.b].name, pair.reach});
    }
  }
  return limited;
}

double CollisionWorld::Distance(const std::string& body_a, const std::string& body_b) const {
  return impl_->BodyDistance(impl_->BodyOrThrow(body_a), impl_->BodyOrThrow(body_b));
}

const CollisionStatistics& CollisionWorld::statistics() const { return impl_->statistics; }

namespace {

// One pair's share of the clearance penalty at distance d: ((m - d) / margin)^2 below m, the
// margin or the pair's structural reach when that is less.
double PairPenalty(double margin, const CheckedPair& pair, double d) {
  const double m = std::min(margin, pair.reach);
  if (d >= m) return 0.0;
  const double shortfall = (m - d) / margin;
  return shortfall * shortfall;
}

}  // namespace

double ClearancePenalty(const CollisionWorld& world, double margin) {
  return ClearancePenalty(world, margin, kInfinity);
}

double ClearancePenalty(const CollisionWorld& world, double margin, double limit,
                        const ClearancePairs& pairs) {
  if (!(margin > 0.0)) return 0.0;
  double penalty = 0.0;
  const bool exact = limit == kInfinity;
  bool contact = false;
  // Straight on the pair list: this runs inside the cost, so no names are built.
  const auto& checked = world.impl_->pairs;
  world.impl_->ForEachBelow(
      margin,
      [&](int p, double d) {
        penalty += PairPenalty(margin, checked[p], d);
        contact = contact || d <= 0.0;
        return exact || penalty <= limit;
      },
      exact, pairs, /*within_reach=*/true);
  // A contact counted as touching leaves the sum short of its depth: exact again if it matters.
  if (!exact && contact && penalty <= limit)
    return ClearancePenalty(world, margin, kInfinity, pairs);
  return penalty;
}

double TouchingClearancePenalty(const CollisionWorld& world, double margin,
                                const ClearancePairs& pairs, bool* contact) {
  if (!(margin > 0.0)) return 0.0;
  double penalty = 0.0;
  const auto& checked = world.impl_->pairs;
  world.impl_->ForEachBelow(
      margin,
      [&](int p, double d) {
        penalty += PairPenalty(margin, checked[p], d);
        if (d <= 0.0) *contact = true;
      },
      false, pairs, /*within_reach=*/true);
  return penalty;
}

double ClearancePenalty(CollisionWorld* world, const std::vector<Isometry3>& X_WB,
                        const std::vector<JointVector>& q, double margin) {
  for (int r = 0; r < world->num_robots(); ++r) world->SetConfiguration(r, X_WB.at(r), q.at(r));
  return ClearancePenalty(*world, margin);
}

namespace {

class FclClearanceTerm final : public ClearanceTerm {
 public:
  // Mesh links as their convex hulls: GJK instead of a BVH traversal in every evaluation, and
  // never more clearance than the meshes have (the verification measures the meshes).
  explicit FclClearanceTerm(const Scene& scene)
      : prototype_(scene, scene.options.clearance_exact_meshes ? MeshGeometry::kExact
                                                               : MeshGeometry::kConvexHull) {
    limits_ =
        prototype_.LimitStructuralPairs(scene.weights.clearance_margin, kStructuralConfigurations);
  }

  std::vector<PairLimit> Limits() const override { return limits_; }

  struct Worlds final : Scratch {
    // [trajectory] -> (s, world) for each insertion pose the cost evaluates there.
    std::vector<std::vector<std::pair<double, CollisionWorld>>> by_trajectory;
    std::vector<std::vector<const PoseSolution*>> poses;  // [trajectory], reused.
    std::vector<double> samples;                          // Reused.
    std::vector<const PoseSolution*> held;                // [robot] its pose in the first world.
  };

  std::unique_ptr<Scratch> MakeScratch() const override { return std::make_unique<Worlds>(); }

  double Penalty(const ClearanceQuery& query, Scratch* scratch) const override {
    const Scene& scene = *query.scene;
    auto* worlds = static_cast<Worlds*>(scratch);
    const int trajectories = static_cast<int>(scene.trajectories.size());
    if (trajectories == 0) return 0.0;
    worlds->by_trajectory.resize(trajectories);
    worlds->poses.resize(trajectories);
    for (auto& poses : worlds->poses) poses.clear();
    for (int k = 0; k < query.num_poses; ++k) {
      const PoseSolution& pose = query.poses[k];
      if (pose.trajectory >= 0 && pose.trajectory < trajectories) {
        worlds->poses[pose.trajectory].push_back(&pose);
      }
    }
    const double margin = scene.weights.clearance_margin;
    double total = 0.0;
    for (int i = 0; i < trajectories; ++i) {
      const auto& poses = worlds->poses[i];
      if (poses.empty()) continue;  // Not in this query (a one-trajectory evaluation).
      // The insertion poses along this trajectory; the guides hold their entry pose.
      worlds->samples.clear();
      for (const PoseSolution* pose : poses) {
        if (scene.robots[pose->robot].role == RobotRole::kInsert) {
          worlds->samples.push_back(pose->s);
        }
      }
      if (worlds->samples.empty()) worlds->samples.push_back(0.0);
      std::sort(worlds->samples.begin(), worlds->samples.end());
      worlds->samples.erase(std::unique(worlds->samples.begin(), worlds->samples.end()),
                            worlds->samples.end());
      // Every world of the trajectory made first: `first` must not move.
      for (const double s : worlds->samples) WorldAt(worlds, i, s);
      const CollisionWorld* first = nullptr;
      worlds->held.assign(prototype_.num_robots(), nullptr);
      for (const double s : worlds->samples) {
        CollisionWorld& world = WorldAt(worlds, i, s);
        for (int r = 0; r < world.num_robots(); ++r) {
          // Robot r's pose at s: its last pose on the trajectory at or before s.
          const PoseSolution* at = nullptr;
          for (const PoseSolution* pose : poses) {
            if (pose->robot == r && pose->s <= s && (at == nullptr || pose->s > at->s)) at = pose;
          }
          if (at == nullptr) continue;
          // A robot holding the pose it has in the first sample's world (a guide): copied from
          // there with its own pairs, which are not measured again.
          if (first != nullptr && worlds->held[r] == at) {
            world.CopyRobotPlacement(r, *first);
          } else {
            world.SetConfiguration(r, query.X_WB[r], at->q);
          }
          if (first == nullptr) worlds->held[r] = at;
        }
        if (first == nullptr) first = &world;
        if (query.contact != nullptr) {
          total += TouchingClearancePenalty(world, margin, query.pairs, query.contact);
          continue;
        }
        // The limit is on the mean over trajectories.
        total += ClearancePenalty(world, margin, query.limit * trajectories - total, query.pairs);
        if (total / trajectories > query.limit) return total / trajectories;
      }
    }
    return total / trajectories;
  }

 private:
  CollisionWorld& WorldAt(Worlds* worlds, int trajectory, double s) const {
    auto& list = worlds->by_trajectory[trajectory];
    for (auto& [at, world] : list) {
      if (at == s) return world;
    }
    return list.emplace_back(s, prototype_.Clone()).second;
  }

  CollisionWorld prototype_;
  std::vector<PairLimit> limits_;
};

}  // namespace

std::shared_ptr<const ClearanceTerm> MakeClearanceTerm(const Scene& scene) {
  return std::make_shared<FclClearanceTerm>(scene);
}

}  // namespace roboplace::planner
