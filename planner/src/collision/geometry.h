// The collision world's geometry (internal): FCL shapes of primitives, hulls and meshes, the
// mesh cache (hulls, coarse hulls, bounding polytopes, built once per mesh), segment and
// point-to-hull distances, bounding capsules.
#pragma once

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
#include <span>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "collision/gjk.h"
#include "collision/mesh_hull.h"
#include "parallel.h"
#include "roboplace/core/random.h"
#include "roboplace/planner/collision_world.h"
#include "roboplace/planner/scene.h"
namespace roboplace::planner::collision {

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
// m: how far beyond the distance a query needs a mesh's triangles are measured, so that the
// pair's next queries after small moves can be skipped on what was found (a BVH traversal capped
// at the need finds nothing beyond it).
constexpr double kMeasuredBeyond = 0.02;

inline std::string JoinNames(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& name : names) out += (out.empty() ? "" : ", ") + name;
  return out.empty() ? "none" : out;
}

inline std::string SceneSource(const Scene& scene) {
  return scene.source.empty() ? std::string("scene") : scene.source;
}

// Why `name` is not a body name of the scene; "" when it is one.
inline std::string UnknownBodyReason(const Scene& scene, const std::string& name) {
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

inline std::shared_ptr<fcl::CollisionGeometryd> MakePrimitive(const Shape& shape) {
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
inline std::shared_ptr<fcl::Convexd> MakeConvexHull(const TriangleMesh& hull) {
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

inline std::shared_ptr<fcl::CollisionGeometryd> MakeMesh(const TriangleMesh& mesh) {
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
inline HullAdjacency MakeAdjacency(const TriangleMesh& hull) {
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
  for (int x = -1; x <= 1; ++x) {
    for (int y = -1; y <= 1; ++y) {
      for (int z = -1; z <= 1; ++z) {
        const int nonzero = (x != 0) + (y != 0) + (z != 0);
        if (nonzero != 1 && nonzero != 3) continue;  // The 6 axes and 8 diagonals.
        const Vector3 u(x, y, z);
        int best = 0;
        for (int i = 1; i < static_cast<int>(hull.vertices.size()); ++i) {
          if (u.dot(hull.vertices[i]) > u.dot(hull.vertices[best])) best = i;
        }
        if (std::find(adjacency.starts.begin(), adjacency.starts.end(), best) ==
            adjacency.starts.end())
          adjacency.starts.push_back(best);
      }
    }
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

inline double SegmentDistance(const Vector3& p1, const Vector3& q1, const Vector3& p2,
                              const Vector3& q2);

// Distance from p to the solid triangle mesh `hull` (convex, outward): 0 inside.
inline double DistanceToConvex(const TriangleMesh& hull, const Vector3& p) {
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
  // The closest point of a convex solid to a point outside lies on a face that the point sees
  // (p - q is in the normal cone at q, so some face through q has n . (p - q) > 0): only those
  // are measured, with a nanometre's allowance for rounding.
  constexpr double kSeesAllowance = 1e-9;
  double best = kInfinity;
  for (const auto& t : hull.triangles) {
    // Closest point of the triangle (Ericson 5.1.5), through the segment distance of its edges
    // when the projection falls outside.
    const Vector3& a = hull.vertices[t[0]];
    const Vector3& b = hull.vertices[t[1]];
    const Vector3& c = hull.vertices[t[2]];
    const Vector3 n = (b - a).cross(c - a);
    const double area2 = n.squaredNorm();
    if (area2 > 0.0 && n.dot(p - a) <= -kSeesAllowance * std::sqrt(area2)) continue;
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

inline std::optional<CoarseHull> MakeCoarseHull(const TriangleMesh& hull) {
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

// A mesh that is not convex is bounded in the verification's bound tier by a cover of convex
// pieces (MakeConvexCover) where its hull lies farther off it than kCoverTolerance: at most
// kCoverPieces, each within kCoverTolerance of the surface where that many do it.
constexpr double kCoverTolerance = 5e-3;
constexpr int kCoverPieces = 8;

// One piece of a mesh's convex cover, in the mesh's frame: its hull as FCL's convex shape, the
// hull's search helpers, and its bounding sphere.
struct CoverPiece {
  std::shared_ptr<fcl::Convexd> hull;
  std::shared_ptr<const HullAdjacency> adjacency;
  std::shared_ptr<const CoarseHull> coarse;  // Null for a hull of few vertices.
  Vector3 p_SC = Vector3::Zero();
  double radius = 0.0;
};

struct MeshGeometryCache {
  std::weak_ptr<const TriangleMesh> mesh;
  std::shared_ptr<fcl::Convexd> hull;
  std::shared_ptr<const HullAdjacency> adjacency;
  std::shared_ptr<const CoarseHull> coarse;  // Null for a hull of few vertices.
  // A polytope of few vertices containing a hull of many (MakeBoundingPolytope), null otherwise.
  std::shared_ptr<fcl::Convexd> outer;
  std::shared_ptr<const HullAdjacency> outer_adjacency;  // Its vertices' neighbours.
  bool convex = false;
  std::shared_ptr<fcl::CollisionGeometryd> bvh;
  // The convex cover of a mesh that is not convex, when it is tighter than the hull; else empty.
  std::vector<CoverPiece> pieces;
};

inline std::mutex& MeshCacheMutex() {
  static std::mutex mutex;
  return mutex;
}

inline std::map<const TriangleMesh*, MeshGeometryCache>& MeshCache() {
  static std::map<const TriangleMesh*, MeshGeometryCache> cache;
  return cache;
}

// The hull of `mesh` and everything derived from it (no BVH: an exact world builds that when it
// needs it).
inline MeshGeometryCache MakeMeshGeometry(const std::shared_ptr<const TriangleMesh>& mesh) {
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
      entry.outer_adjacency = std::make_shared<const HullAdjacency>(MakeAdjacency(outer.polytope));
    }
  }
  if (!entry.convex) {
    const ConvexCover cover = MakeConvexCover(*mesh, kCoverTolerance, kCoverPieces);
    for (const TriangleMesh& piece : cover.pieces) {
      if (cover.pieces.size() < 2) break;
      CoverPiece& made = entry.pieces.emplace_back();
      made.hull = MakeConvexHull(piece);
      made.adjacency = std::make_shared<const HullAdjacency>(MakeAdjacency(piece));
      if (std::optional<CoarseHull> coarse = MakeCoarseHull(piece)) {
        made.coarse = std::make_shared<const CoarseHull>(std::move(*coarse));
      }
      Vector3 lo = Vector3::Constant(kInfinity), hi = Vector3::Constant(-kInfinity);
      for (const Vector3& v : piece.vertices) {
        lo = lo.cwiseMin(v);
        hi = hi.cwiseMax(v);
      }
      made.p_SC = 0.5 * (lo + hi);
      for (const Vector3& v : piece.vertices)
        made.radius = std::max(made.radius, (v - made.p_SC).norm());
    }
  }
  return entry;
}

inline bool IsCached(const MeshGeometryCache& entry,
                     const std::shared_ptr<const TriangleMesh>& mesh) {
  return entry.hull != nullptr && entry.mesh.lock() == mesh;
}

// The cache entry of `mesh`, its hull made if new (under the lock: two threads building one
// world's meshes would otherwise hull the same mesh twice).
inline MeshGeometryCache& CachedMesh(const std::shared_ptr<const TriangleMesh>& mesh) {
  MeshGeometryCache& entry = MeshCache()[mesh.get()];
  if (!IsCached(entry, mesh)) entry = MakeMeshGeometry(mesh);
  return entry;
}

// Every mesh of the scene not cached yet, hulled in parallel (CGAL's hulls and bounding polytopes
// of a vendor robot take most of a world's construction) and then cached.
inline void PrepareMeshes(const Scene& scene) {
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
inline double SegmentDistance(const Vector3& p1, const Vector3& q1, const Vector3& p2,
                              const Vector3& q2) {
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
inline BoundingCapsule BoxCapsule(const Vector3& c, const Vector3& h) {
  int axis = 0;
  h.maxCoeff(&axis);
  BoundingCapsule capsule;
  capsule.p_A = c - h[axis] * Vector3::Unit(axis);
  capsule.p_B = c + h[axis] * Vector3::Unit(axis);
  capsule.radius = std::hypot(h[(axis + 1) % 3], h[(axis + 2) % 3]);
  return capsule;
}

inline BoundingCapsule ShapeCapsule(const Shape& shape) {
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

}  // namespace roboplace::planner::collision
