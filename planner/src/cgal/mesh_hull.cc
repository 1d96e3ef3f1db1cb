#include "mesh_hull.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/convex_hull_3.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <tuple>
#include <vector>

namespace roboplace::planner {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point3 = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point3>;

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

TriangleMesh ConvexHull(const TriangleMesh& mesh) {
  if (mesh.vertices.empty()) {
    throw std::invalid_argument(mesh.source + ": convex hull of a mesh without vertices");
  }
  std::vector<Point3> points;
  points.reserve(mesh.vertices.size());
  for (const Vector3& v : mesh.vertices) points.emplace_back(v.x(), v.y(), v.z());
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
  return out;
}

}  // namespace roboplace::planner
