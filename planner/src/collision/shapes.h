// The collision world's shapes and bodies (internal): a placed shape with its bounds, the
// support functions and lower bounds between shapes, bodies, checked pairs and robots.
#pragma once

#include <unordered_map>

#include "collision/geometry.h"
#include "collision/gjk.h"

namespace roboplace::planner::collision {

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
  // The coarse hull of convex_vertices() (CoarseHull), when it has many: where support searches
  // start, and cheaper support bounds (SupportBound).
  std::shared_ptr<const CoarseHull> coarse;
  // The bound tier's object of a mesh whose hull has many vertices: a polytope of few that
  // contains the hull (distances to it are lower bounds), with its vertices. Null otherwise.
  std::shared_ptr<fcl::Convexd> outer_geometry;
  std::unique_ptr<fcl::CollisionObjectd> outer_object;
  std::shared_ptr<const HullAdjacency> outer_adjacency;  // Its vertices' neighbours.
  // A BVH mesh's convex cover (CoverPiece), placed with it: convex shapes in the mesh's frame
  // whose union covers its surface, for a bound tighter than the hull's. Empty otherwise.
  std::vector<ShapeEntry> pieces;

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
inline double SupportAlong(const ShapeEntry& shape, const Vector3& u) {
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
inline double GapAlong(const ShapeEntry& a, const ShapeEntry& b, const Vector3& u) {
  return -SupportAlong(b, -u) - SupportAlong(a, u);
}

// SupportAlong, exact for convex hulls too; for a BVH mesh, its hull's support (the mesh's own:
// the hull's vertices are the mesh's extreme points). A hull's vertices are searched by hill
// climbing over its edges (FurthestVertex), from the extreme vertex of its coarse hull
// (CoarseHull) when it has one, which lies close to the furthest.
// With `bound`, in the bound tier: a shape with a bounding polytope by its vertices.
inline double ExactSupportAlong(const ShapeEntry& shape, const Vector3& u, bool bound = false) {
  const Vector3 u_S = shape.R_WS.transpose() * u;
  if (bound && shape.outer_geometry) {
    const std::vector<fcl::Vector3d>& vertices = shape.outer_geometry->getVertices();
    return u.dot(shape.p_WS) +
           u_S.dot(vertices[FurthestVertex(vertices, shape.outer_adjacency.get(), nullptr, u_S)]);
  }
  const std::vector<fcl::Vector3d>* vertices = shape.convex_vertices();
  if (vertices == nullptr) return SupportAlong(shape, u);
  const std::vector<int>* starts = shape.coarse ? &shape.coarse->hull_index : nullptr;
  return u.dot(shape.p_WS) +
         u_S.dot((*vertices)[FurthestVertex(*vertices, shape.adjacency.get(), starts, u_S)]);
}

// The shape as GJK measures it in the tier FCL would (FclShapeDistance): with `bound`, a BVH
// mesh as its bounding polytope or hull; a primitive as itself (a sphere as its centre and a
// capsule as its segment, with their radii as the margin). Null `vertices` of a mesh shape that
// has none in that tier (a BVH mesh measured exactly): GJK cannot measure it.
inline ConvexCore CoreOf(const ShapeEntry& shape, bool bound) {
  ConvexCore core;
  core.R_WS = shape.R_WS;
  core.p_WS = shape.p_WS;
  if (bound && shape.outer_geometry) {
    core.kind = ConvexCore::Kind::kVertices;
    core.vertices = &shape.outer_geometry->getVertices();
    core.adjacency = shape.outer_adjacency.get();
  } else if (const std::vector<fcl::Vector3d>* vertices = shape.convex_vertices()) {
    core.kind = ConvexCore::Kind::kVertices;
    core.vertices = vertices;
    core.adjacency = shape.adjacency.get();
    if (shape.coarse) core.starts = &shape.coarse->hull_index;
  } else {
    switch (shape.kind) {
      case ShapeKind::kBox:
        core.kind = ConvexCore::Kind::kBox;
        core.half = shape.half;
        break;
      case ShapeKind::kCylinder:
        core.kind = ConvexCore::Kind::kCylinder;
        core.half = shape.half;
        break;
      case ShapeKind::kCapsule:
        core.kind = ConvexCore::Kind::kSegment;
        core.half = Vector3(0.0, 0.0, shape.half.z());
        core.margin = shape.half.x();
        break;
      case ShapeKind::kSphere:
        core.kind = ConvexCore::Kind::kPoint;
        core.margin = shape.half.x();
        break;
      case ShapeKind::kMesh:
        core.kind = ConvexCore::Kind::kVertices;
        break;
    }
  }
  return core;
}

// FCL's narrow phase at the leaves of a BVH mesh's traversal against one convex shape: each
// triangle against `shape` (the shape as CoreOf, placed where FCL's transform puts it) by
// GjkDistance, and by FCL's own libccd where that finds them touching or does not converge (its
// answer is then FCL's). The traversal asks nothing else of it.
struct TriangleGjkSolver {
  // How far apart a leaf's two bounds may lie for its answer to stand (1 um: a traversal's leaves
  // decide which triangle is nearest, so they are held tighter than a shape pair's certificate).
  static constexpr double kLeafTolerance = 1e-6;
  ConvexCore shape;
  fcl::detail::GJKSolver_libccd<double> fallback;

  template <typename Shape>
  bool shapeTriangleDistance(const Shape& s, const fcl::Transform3d& X_WS, const fcl::Vector3d& P1,
                             const fcl::Vector3d& P2, const fcl::Vector3d& P3,
                             const fcl::Transform3d& X_WM, double* dist, fcl::Vector3d* p1,
                             fcl::Vector3d* p2) const {
    ConvexCore triangle;
    triangle.kind = ConvexCore::Kind::kTriangle;
    triangle.corners = {X_WM * P1, X_WM * P2, X_WM * P3};
    const Vector3 centroid =
        (triangle.corners[0] + triangle.corners[1] + triangle.corners[2]) / 3.0;
    const ConvexDistance gjk = GjkDistance(shape, triangle, centroid - shape.p_WS);
    if (gjk.separated && gjk.upper - gjk.lower <= kLeafTolerance) {
      if (dist != nullptr) *dist = gjk.upper;
      if (p1 != nullptr) *p1 = gjk.p_WA;
      if (p2 != nullptr) *p2 = gjk.p_WB;
      return true;
    }
    return fallback.shapeTriangleDistance(s, X_WS, P1, P2, P3, X_WM, dist, p1, p2);
  }
  template <typename Shape>
  bool shapeTriangleDistance(const Shape& s, const fcl::Transform3d& X_WS, const fcl::Vector3d& P1,
                             const fcl::Vector3d& P2, const fcl::Vector3d& P3, double* dist,
                             fcl::Vector3d* p1, fcl::Vector3d* p2) const {
    return shapeTriangleDistance(s, X_WS, P1, P2, P3, fcl::Transform3d::Identity(), dist, p1, p2);
  }
};

// The distance of a BVH mesh (`mesh`, placed at X_WM) and the convex `shape` (within the sphere
// at p_WC of `radius`) where it is below *best, into *best, with its witness points (mesh side
// p_WM, shape side p_WS); *best is left as it is where nothing comes below it. FCL's tree is
// descended closer child first, a node pruned by the distance of its box to the shape's bounding
// sphere (cheaper than FCL's test of the node's box against the shape's, which a tool's long
// cylinder or a flange's hull fill loosely); each leaf, a triangle, is measured by GJK. False
// where a leaf could not be decided (touching the shape, or not certified): the caller measures
// another way then, and *best may have come down already.
class MeshConvexDescent {
 public:
  MeshConvexDescent(const fcl::BVHModel<fcl::OBBRSSd>& mesh, const fcl::Transform3d& X_WM,
                    const ConvexCore& shape, const Vector3& p_WC, double radius)
      : mesh_(mesh), X_WM_(X_WM), shape_(shape), p_WC_(p_WC), radius_(radius) {}

  bool Run(double* best, Vector3* p_WM, Vector3* p_WS) {
    best_ = best;
    p_WM_ = p_WM;
    p_WS_ = p_WS;
    return mesh_.getNumBVs() == 0 || NodeBound(0) >= *best_ || Descend(0);
  }

 private:
  // A lower bound of the distance of the node's triangles to the shape: its box against the
  // shape's bounding sphere (GJK on the box and the shape itself costs more than it prunes).
  double NodeBound(int node) const {
    const fcl::OBBd& obb = mesh_.getBV(node).bv.obb;
    const Vector3 p_WB = X_WM_ * obb.To;
    const Vector3 p_BC = (X_WM_.linear() * obb.axis).transpose() * (p_WC_ - p_WB);
    return (p_BC.cwiseAbs() - obb.extent).cwiseMax(0.0).norm() - radius_;
  }

  bool Descend(int node) {
    const fcl::BVNode<fcl::OBBRSSd>& bv = mesh_.getBV(node);
    if (bv.isLeaf()) return Leaf(bv.primitiveId());
    std::array<std::pair<double, int>, 2> children{
        std::pair{NodeBound(bv.leftChild()), bv.leftChild()},
        std::pair{NodeBound(bv.rightChild()), bv.rightChild()}};
    if (children[1].first < children[0].first) std::swap(children[0], children[1]);
    for (const auto& [bound, child] : children) {
      if (bound >= *best_) continue;  // (Checked again: the first child may have lowered best.)
      if (!Descend(child)) return false;
    }
    return true;
  }

  bool Leaf(int triangle_index) {
    const fcl::Triangle& t = mesh_.tri_indices[triangle_index];
    ConvexCore triangle;
    triangle.kind = ConvexCore::Kind::kTriangle;
    triangle.corners = {X_WM_ * mesh_.vertices[t[0]], X_WM_ * mesh_.vertices[t[1]],
                        X_WM_ * mesh_.vertices[t[2]]};
    const Vector3 centroid =
        (triangle.corners[0] + triangle.corners[1] + triangle.corners[2]) / 3.0;
    const ConvexDistance gjk = GjkDistance(shape_, triangle, centroid - shape_.p_WS);
    if (!gjk.separated || gjk.upper - gjk.lower > TriangleGjkSolver::kLeafTolerance) return false;
    if (gjk.upper < *best_) {
      *best_ = gjk.upper;
      *p_WS_ = gjk.p_WA;
      *p_WM_ = gjk.p_WB;
    }
    return true;
  }

  const fcl::BVHModel<fcl::OBBRSSd>& mesh_;
  const fcl::Transform3d& X_WM_;
  const ConvexCore& shape_;
  Vector3 p_WC_;
  double radius_;
  double* best_ = nullptr;
  Vector3* p_WM_ = nullptr;
  Vector3* p_WS_ = nullptr;
};

// FCL's distance of a BVH mesh (`mesh`, placed at X_WM) and a convex shape of type Shape, its
// leaves measured by `solver`; into `result`, whose distance on entry caps the traversal.
template <typename Shape>
void TraverseMeshAgainstConvex(const fcl::CollisionGeometryd& mesh, const fcl::Transform3d& X_WM,
                               const fcl::CollisionGeometryd& shape, const fcl::Transform3d& X_WS,
                               const TriangleGjkSolver& solver,
                               const fcl::DistanceRequestd& request, fcl::DistanceResultd* result) {
  fcl::detail::orientedBVHShapeDistance<
      fcl::detail::MeshShapeDistanceTraversalNodeOBBRSS<Shape, TriangleGjkSolver>, fcl::OBBRSSd,
      Shape, TriangleGjkSolver>(&mesh, X_WM, &shape, X_WS, &solver, request, *result);
}

// At least ExactSupportAlong, cheaper for big hulls: their coarse hull's support plus its margin.
inline double SupportBound(const ShapeEntry& shape, const Vector3& u) {
  if (shape.coarse == nullptr) return ExactSupportAlong(shape, u);
  const Vector3 u_S = shape.R_WS.transpose() * u;
  double most = -kInfinity;
  for (const fcl::Vector3d& v : shape.coarse->convex->getVertices())
    most = std::max(most, u_S.dot(v));
  return u.dot(shape.p_WS) + most + shape.coarse->margin;
}

// A lower bound of the gap along u (SupportBound).
inline double GapBoundAlong(const ShapeEntry& a, const ShapeEntry& b, const Vector3& u) {
  return -SupportBound(b, -u) - SupportBound(a, u);
}

// GapAlong with exact supports (convex hulls by their vertices).
inline double ExactGapAlong(const ShapeEntry& a, const ShapeEntry& b, const Vector3& u,
                            bool bound = false) {
  return -ExactSupportAlong(b, -u, bound) - ExactSupportAlong(a, u, bound);
}

// FCL's DistanceResult leaves its witness points uninitialised and fills them only on some
// paths: zeroed before each query, so that a query that gives none has none (WitnessGap then
// certifies nothing) instead of whatever the memory held, on which the distance would depend.
inline void ClearWitnesses(fcl::DistanceResultd* result) {
  result->nearest_points[0].setZero();
  result->nearest_points[1].setZero();
}

// Lower bound of two convex shapes' distance from a distance query's witness points: the gap
// along the line through them, which is the distance itself when they are the closest points.
inline double WitnessGap(const ShapeEntry& a, const ShapeEntry& b,
                         const fcl::DistanceResultd& result, bool bound) {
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
inline double LeastOverlap(const ShapeEntry& a, const ShapeEntry& b, const Vector3* normals,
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
inline double SeparatingAxisBound(const ShapeEntry& a, const ShapeEntry& b) {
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
inline double CapsuleBound(const ShapeEntry& a, const ShapeEntry& b) {
  return SegmentDistance(a.p_WA, a.p_WB, b.p_WA, b.p_WB) - a.capsule.radius - b.capsule.radius;
}

// Lower bound of the distance between two shapes, good enough to prune at `threshold` when it
// is at least that: the capsules' bound, then the separating axes' when that falls short.
inline double ShapeLowerBound(const ShapeEntry& a, const ShapeEntry& b, double threshold) {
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
inline uint64_t NewPlacementVersion() {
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
  // still a lower bound (Impl::CacheLowerBound), which skips most pairs between nearby poses.
  mutable Vector3 p_WCa = Vector3::Zero();
  mutable Vector3 p_WCb = Vector3::Zero();
  mutable Matrix3 R_WLa = Matrix3::Identity();
  mutable Matrix3 R_WLb = Matrix3::Identity();
  // The unit direction from a's closest point to b's at the last measurement that had one: the
  // gap of the moved bodies along it is a lower bound (separating-axis), close to the distance
  // after a small move, so it prunes most pairs between nearby poses without FCL.
  mutable bool has_axis = false;
  mutable Vector3 axis = Vector3::UnitX();
  // A lower bound (> 0) of the exact clearance that a query measured, and where the bodies were
  // then: the exact distance, or what a query capped below it found (every shape pair at least
  // so far apart). Kept while the cache above holds weaker answers (a bound tier's hull
  // distance, a threshold's at_least), it bounds the clearance after a move too
  // (Impl::MeasuredLowerBound).
  mutable bool has_measured = false;
  mutable double measured_distance = 0.0;
  mutable Vector3 measured_p_WCa = Vector3::Zero();
  mutable Vector3 measured_p_WCb = Vector3::Zero();
  mutable Matrix3 measured_R_WLa = Matrix3::Identity();
  mutable Matrix3 measured_R_WLb = Matrix3::Identity();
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
inline bool PointInsideMesh(const TriangleMesh& mesh, const Vector3& p_S) {
  static const std::array<Vector3, 3> kRays = {Vector3(0.5773, 0.5774, 0.5775).normalized(),
                                               Vector3(-0.6412, 0.2311, 0.7319).normalized(),
                                               Vector3(0.1234, -0.8765, -0.4650).normalized()};
  int inside = 0;
  for (int ray = 0; ray < 3; ++ray) {
    // (Two rays that agree decide the majority.)
    if (ray == 2 && (inside == 0 || inside == 2)) break;
    const Vector3& d = kRays[ray];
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

}  // namespace roboplace::planner::collision

namespace roboplace::planner {

// What the cost's worlds of one thread measured between one robot's own bodies whose frames are
// two joints apart (link 2 and link 4, link 4 and the tool), by those two joint angles in cells
// of kOwnPairMemoCell: such a distance depends on the bodies' relative pose alone, so what one
// world measured (another trajectory's pose, another evaluation) bounds it in another at nearby
// angles: that distance less how far b moved in a's frame between the two relative poses.
struct OwnPairMemo {
  struct Entry {
    double distance = 0.0;  // A lower bound (> 0) of the pair's clearance at this relative pose.
    Vector3 p_ab = Vector3::Zero();      // b's sphere centre from a's, in a's frame.
    Matrix3 R_ab = Matrix3::Identity();  // b's rotation in a's frame.
  };
  std::unordered_map<uint64_t, Entry> entries;
};

}  // namespace roboplace::planner

namespace roboplace::planner::collision {

// The memo's cell of a joint angle (rad): 1 degree; and the entries a memo holds at most (about
// 40 MB; a plan of two vendor KR6 makes some 40 thousand).
constexpr double kOwnPairMemoCell = std::numbers::pi / 180.0;
constexpr std::size_t kOwnPairMemoEntries = std::size_t{1} << 18;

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
inline std::pair<Vector3, double> ShapeSphere(const PlacedShape& placed) {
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

}  // namespace roboplace::planner::collision
