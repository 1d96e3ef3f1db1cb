#include "collision/mesh_hull.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/convex_hull_3.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <tuple>
#include <vector>

namespace roboplace::planner {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point3 = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point3>;
using Triangle3 = Kernel::Triangle_3;
using TriangleIterator = std::vector<Triangle3>::const_iterator;
using TreePrimitive = CGAL::AABB_triangle_primitive<Kernel, TriangleIterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, TreePrimitive>>;

double SurfaceArea(const TriangleMesh& mesh) {
  double area = 0.0;
  for (const auto& t : mesh.triangles) {
    const Vector3& a = mesh.vertices[t[0]];
    area += 0.5 * (mesh.vertices[t[1]] - a).cross(mesh.vertices[t[2]] - a).norm();
  }
  return area;
}

}  // namespace

bool IsOwnConvexHull(const TriangleMesh& mesh, const TriangleMesh& hull) {
  if (hull.triangles.size() < 4 || mesh.triangles.empty()) return false;
  // Distinct vertices: STL files repeat each vertex once per triangle.
  std::vector<std::tuple<double, double, double>> distinct;
  distinct.reserve(mesh.vertices.size());
  for (const Vector3& v : mesh.vertices) distinct.emplace_back(v.x(), v.y(), v.z());
  std::sort(distinct.begin(), distinct.end());
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  if (distinct.size() != hull.vertices.size()) return false;
  const double mesh_area = SurfaceArea(mesh), hull_area = SurfaceArea(hull);
  return std::abs(mesh_area - hull_area) <= 1e-6 * hull_area;
}

namespace {

// The same surface with its vertices in lexicographic order of their coordinates and its triangles
// sorted, each starting at its least vertex (its orientation kept). CGAL's hull lists them in an
// order that follows memory addresses, which differ between threads and runs: a support search
// over the hull, and so a distance, would depend on them in its last bits.
TriangleMesh Canonical(TriangleMesh mesh) {
  const int n = static_cast<int>(mesh.vertices.size());
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  auto key = [&mesh](int i) {
    const Vector3& v = mesh.vertices[i];
    return std::array<double, 3>{v.x(), v.y(), v.z()};
  };
  std::sort(order.begin(), order.end(), [&](int a, int b) { return key(a) < key(b); });
  std::vector<int> rank(n);
  std::vector<Vector3> vertices(n);
  for (int k = 0; k < n; ++k) {
    rank[order[k]] = k;
    vertices[k] = mesh.vertices[order[k]];
  }
  mesh.vertices = std::move(vertices);
  for (std::array<int, 3>& t : mesh.triangles) {
    for (int& i : t) i = rank[i];
    std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
  }
  std::sort(mesh.triangles.begin(), mesh.triangles.end());
  return mesh;
}

}  // namespace

TriangleMesh ConvexHull(const TriangleMesh& mesh) {
  if (mesh.vertices.empty()) {
    throw std::invalid_argument(mesh.source + ": convex hull of a mesh without vertices");
  }
  // Distinct points only: an STL file repeats each vertex once per triangle around it, and the
  // hull's time grows with the points it is given.
  std::vector<std::array<double, 3>> distinct;
  distinct.reserve(mesh.vertices.size());
  for (const Vector3& v : mesh.vertices) distinct.push_back({v.x(), v.y(), v.z()});
  std::sort(distinct.begin(), distinct.end());
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  std::vector<Point3> points;
  points.reserve(distinct.size());
  for (const auto& [x, y, z] : distinct) points.emplace_back(x, y, z);
  if (points.size() < 4) return mesh;

  Mesh hull;
  CGAL::convex_hull_3(points.begin(), points.end(), hull);
  TriangleMesh out;
  out.source = mesh.source;
  out.vertices.reserve(hull.number_of_vertices());
  for (const Mesh::Vertex_index v : hull.vertices()) {
    const Point3& p = hull.point(v);
    out.vertices.emplace_back(p.x(), p.y(), p.z());
  }
  // convex_hull_3 fills a triangulated, outward-oriented surface; vertex indices are dense.
  for (const Mesh::Face_index f : hull.faces()) {
    std::array<int, 3> triangle{};
    int k = 0;
    for (const Mesh::Vertex_index v : CGAL::vertices_around_face(hull.halfedge(f), hull)) {
      if (k < 3) triangle[k] = static_cast<int>(v.idx());
      ++k;
    }
    if (k == 3) out.triangles.push_back(triangle);
  }
  // Coplanar or collinear points: one polygon, no solid.
  if (out.triangles.size() < 4) return mesh;
  return Canonical(std::move(out));
}

namespace {

Vector3 Centroid(const TriangleMesh& mesh) {
  Vector3 centre = Vector3::Zero();
  for (const Vector3& v : mesh.vertices) centre += v;
  return centre / static_cast<double>(mesh.vertices.size());
}

// max over the hull's vertices of u . v.
double Support(const TriangleMesh& hull, const Vector3& u) {
  double most = -std::numeric_limits<double>::infinity();
  for (const Vector3& v : hull.vertices) most = std::max(most, u.dot(v));
  return most;
}

// The polytope before its final scaling (ScaleToContain): the intersection of the support
// half-spaces u . (x - centre) <= h(u) - u . centre, as the polar dual of the hull of the points
// u / (h(u) - u . centre): each of that hull's faces is a corner, where its planes meet (a corner
// of more than three planes is a face split into triangles, whose corners agree to rounding and
// are merged). The hull's predicates are exact, so its faces are; the corners are rounded.
TriangleMesh IntersectSupports(const TriangleMesh& hull, const std::vector<Vector3>& directions,
                               const Vector3& centre) {
  std::vector<Point3> dual;
  dual.reserve(directions.size());
  for (const Vector3& u : directions) {
    const double offset = Support(hull, u) - u.dot(centre);
    if (!(offset > 0.0)) return {};  // The centre is not inside: degenerate.
    const Vector3 p = u / offset;
    dual.emplace_back(p.x(), p.y(), p.z());
  }
  Mesh dual_hull;
  CGAL::convex_hull_3(dual.begin(), dual.end(), dual_hull);
  if (dual_hull.number_of_faces() < 4) return {};
  std::vector<std::array<double, 3>> corners;
  for (const Mesh::Face_index f : dual_hull.faces()) {
    Matrix3 rows;
    int k = 0;
    for (const Mesh::Vertex_index v :
         CGAL::vertices_around_face(dual_hull.halfedge(f), dual_hull)) {
      if (k < 3) {
        const Point3& p = dual_hull.point(v);
        rows.row(k) = Vector3(p.x(), p.y(), p.z()).transpose();
      }
      ++k;
    }
    if (k != 3) return {};
    // The corner x with p . (x - centre) = 1 for the face's three points p.
    const Vector3 x = centre + rows.fullPivLu().solve(Vector3::Ones());
    if (!x.allFinite()) return {};
    corners.push_back({x.x(), x.y(), x.z()});
  }
  std::sort(corners.begin(), corners.end());
  TriangleMesh points;
  points.source = hull.source;
  for (const auto& [cx, cy, cz] : corners) {
    const Vector3 x(cx, cy, cz);
    // Vertices a hair apart (planes meeting at a shallow angle) would make sliver faces whose
    // normals rounding decides: one kept (the scaling below restores the containment).
    bool near = false;
    for (const Vector3& kept : points.vertices) near = near || (kept - x).squaredNorm() < 1e-12;
    if (!near) points.vertices.push_back(x);
  }
  if (points.vertices.size() < 4) return {};
  TriangleMesh outer = ConvexHull(points);
  if (outer.triangles.size() < 4) return {};
  return outer;
}

// Scales `outer` about `centre` (inside it) just enough that the hull is inside: along each of
// its face normals n, the hull's support h(n) at most its own, both measured from the centre.
// (Its own support over all its vertices, not the face's offset: a sliver face's normal is
// decided by rounding, and along it both supports move alike.) The corners are rounded; this
// makes the containment hold for the rounded polytope. False when degenerate.
bool ScaleToContain(const TriangleMesh& hull, const Vector3& centre, TriangleMesh* outer) {
  double scale = 1.0;
  for (const auto& t : outer->triangles) {
    const Vector3& a = outer->vertices[t[0]];
    const Vector3 n = (outer->vertices[t[1]] - a).cross(outer->vertices[t[2]] - a);
    if (!(n.squaredNorm() > 0.0)) continue;
    const double own = Support(*outer, n) - n.dot(centre);
    if (!(own > 0.0)) return false;
    scale = std::max(scale, (Support(hull, n) - n.dot(centre)) / own);
  }
  scale *= 1.0 + 1e-12;
  for (Vector3& v : outer->vertices) v = centre + scale * (v - centre);
  return true;
}

}  // namespace

BoundingPolytope MakeBoundingPolytope(const TriangleMesh& hull, double tolerance,
                                      int max_directions) {
  BoundingPolytope result;
  if (hull.triangles.size() < 4) return result;
  const Vector3 centre = Centroid(hull);
  std::vector<Vector3> directions;
  for (int x = -1; x <= 1; ++x) {
    for (int y = -1; y <= 1; ++y) {
      for (int z = -1; z <= 1; ++z) {
        if (x != 0 || y != 0 || z != 0) directions.push_back(Vector3(x, y, z).normalized());
      }
    }
  }
  std::vector<Triangle3> triangles;
  triangles.reserve(hull.triangles.size());
  auto point = [&](int i) {
    const Vector3& v = hull.vertices[i];
    return Point3(v.x(), v.y(), v.z());
  };
  for (const auto& t : hull.triangles)
    triangles.emplace_back(point(t[0]), point(t[1]), point(t[2]));
  Tree tree(triangles.begin(), triangles.end());
  tree.accelerate_distance_queries();
  TriangleMesh outer = IntersectSupports(hull, directions, centre);
  while (true) {
    if (outer.triangles.size() < 4) return result;
    // Each vertex's distance from the hull and the direction from the hull towards it.
    std::vector<std::pair<double, Vector3>> far;
    result.looseness = 0.0;
    for (const Vector3& w : outer.vertices) {
      const Point3 p = tree.closest_point(Point3(w.x(), w.y(), w.z()));
      const Vector3 d = w - Vector3(p.x(), p.y(), p.z());
      const double distance = d.norm();
      result.looseness = std::max(result.looseness, distance);
      if (distance > tolerance) far.emplace_back(distance, d / distance);
    }
    if (far.empty() || static_cast<int>(directions.size()) >= max_directions) break;
    std::sort(far.begin(), far.end(),
              [](const auto& a, const auto& b) { return a.first > b.first; });
    const std::size_t before = directions.size();
    for (const auto& [distance, u] : far) {
      if (static_cast<int>(directions.size()) >= max_directions) break;
      // Not along a direction already cut (a vertex of the next round may need it less).
      bool known = false;
      for (const Vector3& v : directions) known = known || u.dot(v) > std::cos(0.02);
      if (!known) directions.push_back(u);
    }
    if (directions.size() == before) break;
    outer = IntersectSupports(hull, directions, centre);
  }
  if (!ScaleToContain(hull, centre, &outer)) return {};
  result.looseness = 0.0;
  for (const Vector3& w : outer.vertices) {
    const Point3 p = tree.closest_point(Point3(w.x(), w.y(), w.z()));
    result.looseness = std::max(result.looseness, (w - Vector3(p.x(), p.y(), p.z())).norm());
  }
  result.polytope = std::move(outer);
  return result;
}

}  // namespace roboplace::planner
