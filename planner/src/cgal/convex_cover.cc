#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "collision/mesh_hull.h"

namespace roboplace::planner {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point3 = Kernel::Point_3;
using Triangle3 = Kernel::Triangle_3;
using TriangleIterator = std::vector<Triangle3>::const_iterator;
using TreePrimitive = CGAL::AABB_triangle_primitive<Kernel, TriangleIterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, TreePrimitive>>;

using Polygon = std::vector<Vector3>;

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// How far off a cutting plane a point still lies on it (m).
constexpr double kOnPlane = 1e-9;

// A part of the mesh's surface: its triangles clipped to a cell of the cutting planes, the
// planes (n, c: n . x <= c inside), and its hull with how far that lies off the surface.
struct Piece {
  std::vector<Polygon> polygons;
  std::vector<std::pair<Vector3, double>> cuts;
  TriangleMesh hull;
  double looseness = 0.0;
  bool final = false;
};

// The part of `polygon` where n . x <= c (Sutherland-Hodgman against one plane): its vertices
// there and where its edges cross the plane, so its hull is that of the clipped polygon.
Polygon Clip(const Polygon& polygon, const Vector3& n, double c) {
  Polygon kept;
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const Vector3& p = polygon[i];
    const Vector3& q = polygon[(i + 1) % polygon.size()];
    const double dp = n.dot(p) - c, dq = n.dot(q) - c;
    if (dp <= 0.0) kept.push_back(p);
    if ((dp < 0.0 && dq > 0.0) || (dp > 0.0 && dq < 0.0)) {
      // From the lesser end: the triangles on either side of an edge cut it at the same point,
      // to the bit (near-duplicate points would cost the hull exact arithmetic).
      const bool forward =
          std::lexicographical_compare(p.data(), p.data() + 3, q.data(), q.data() + 3);
      kept.push_back(forward ? p + (dp / (dp - dq)) * (q - p) : q + (dq / (dq - dp)) * (p - q));
    }
  }
  return kept;
}

// Whether x lies on one of the piece's cutting planes.
bool OnCut(const Piece& piece, const Vector3& x) {
  for (const auto& [n, c] : piece.cuts) {
    if (std::abs(n.dot(x) - c) <= kOnPlane) return true;
  }
  return false;
}

class CoverMaker {
 public:
  explicit CoverMaker(const TriangleMesh& mesh) {
    triangles_.reserve(mesh.triangles.size());
    for (const auto& t : mesh.triangles) {
      const Vector3& a = mesh.vertices[t[0]];
      const Vector3& b = mesh.vertices[t[1]];
      const Vector3& c = mesh.vertices[t[2]];
      if (!((b - a).cross(c - a).squaredNorm() > 0.0)) continue;
      triangles_.emplace_back(Point3(a.x(), a.y(), a.z()), Point3(b.x(), b.y(), b.z()),
                              Point3(c.x(), c.y(), c.z()));
    }
    tree_.insert(triangles_.begin(), triangles_.end());
    tree_.build();
    tree_.accelerate_distance_queries();
  }

  bool empty() const { return triangles_.empty(); }

  // The piece's hull and its looseness: the farthest centroid of a hull face from the surface,
  // over the faces not wholly on a cutting plane (those cross the solid's inside, where nothing
  // outside the mesh can come closer than to the surface); measured only up to `limit` (a
  // looseness of at least that is all a caller needs to know then). False when the hull has no
  // volume.
  bool Evaluate(Piece* piece, double limit = kInfinity) const {
    TriangleMesh points;
    for (const Polygon& polygon : piece->polygons) {
      points.vertices.insert(points.vertices.end(), polygon.begin(), polygon.end());
    }
    if (points.vertices.size() < 4) return false;
    piece->hull = ConvexHull(points);
    if (piece->hull.triangles.size() < 4) return false;
    piece->looseness = 0.0;
    for (const auto& t : piece->hull.triangles) {
      const Vector3& a = piece->hull.vertices[t[0]];
      const Vector3& b = piece->hull.vertices[t[1]];
      const Vector3& c = piece->hull.vertices[t[2]];
      if (OnCut(*piece, a) && OnCut(*piece, b) && OnCut(*piece, c)) continue;
      const Vector3 m = (a + b + c) / 3.0;
      const double d2 = tree_.squared_distance(Point3(m.x(), m.y(), m.z()));
      piece->looseness = std::max(piece->looseness, std::sqrt(d2));
      if (piece->looseness >= limit) break;
    }
    return true;
  }

  // The piece cut in two by the plane n . x = c, each side's looseness measured up to `limit`;
  // false when either side has no volume or is at least that loose.
  bool Split(const Piece& piece, const Vector3& n, double c, double limit, Piece* below,
             Piece* above) const {
    *below = Piece{};
    *above = Piece{};
    below->cuts = piece.cuts;
    below->cuts.emplace_back(n, c);
    above->cuts = piece.cuts;
    above->cuts.emplace_back(-n, -c);
    for (const Polygon& polygon : piece.polygons) {
      Polygon lower = Clip(polygon, n, c);
      if (lower.size() >= 3) below->polygons.push_back(std::move(lower));
      Polygon upper = Clip(polygon, -n, -c);
      if (upper.size() >= 3) above->polygons.push_back(std::move(upper));
    }
    return Evaluate(below, limit) && below->looseness < limit && Evaluate(above, limit) &&
           above->looseness < limit;
  }

  // The best of a few cuts across the piece's principal axes (at a quarter, half and three
  // quarters of its extent along the longest, halfway along the others): the one whose worse
  // side is the least loose. False when none is less loose than the piece.
  bool BestSplit(const Piece& piece, Piece* below, Piece* above) const {
    Vector3 mean = Vector3::Zero();
    int count = 0;
    for (const Polygon& polygon : piece.polygons) {
      for (const Vector3& p : polygon) {
        mean += p;
        ++count;
      }
    }
    mean /= count;
    Matrix3 covariance = Matrix3::Zero();
    for (const Polygon& polygon : piece.polygons) {
      for (const Vector3& p : polygon) covariance += (p - mean) * (p - mean).transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Matrix3> solver(covariance);
    double best = piece.looseness;
    bool found = false;
    for (int axis = 2; axis >= 0; --axis) {  // Eigenvalues ascending: the longest axis first.
      const Vector3 n = solver.eigenvectors().col(axis).normalized();
      double lo = kInfinity, hi = -kInfinity;
      for (const Polygon& polygon : piece.polygons) {
        for (const Vector3& p : polygon) {
          lo = std::min(lo, n.dot(p));
          hi = std::max(hi, n.dot(p));
        }
      }
      const std::vector<double> fractions =
          axis == 2 ? std::vector<double>{0.25, 0.5, 0.75} : std::vector<double>{0.5};
      for (const double f : fractions) {
        Piece lower, upper;
        if (!Split(piece, n, lo + f * (hi - lo), best, &lower, &upper)) continue;
        const double worse = std::max(lower.looseness, upper.looseness);
        if (worse < best) {
          best = worse;
          *below = std::move(lower);
          *above = std::move(upper);
          found = true;
        }
      }
    }
    return found;
  }

 private:
  std::vector<Triangle3> triangles_;
  Tree tree_;
};

}  // namespace

ConvexCover MakeConvexCover(const TriangleMesh& mesh, double tolerance, int max_pieces) {
  ConvexCover cover;
  CoverMaker maker(mesh);
  if (maker.empty()) return cover;
  std::vector<Piece> pieces(1);
  for (const auto& t : mesh.triangles) {
    pieces[0].polygons.push_back({mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]});
  }
  if (!maker.Evaluate(&pieces[0])) return cover;
  while (static_cast<int>(pieces.size()) < max_pieces) {
    // The loosest piece still open.
    int worst = -1;
    for (int i = 0; i < static_cast<int>(pieces.size()); ++i) {
      if (pieces[i].final || pieces[i].looseness <= tolerance) continue;
      if (worst < 0 || pieces[i].looseness > pieces[worst].looseness) worst = i;
    }
    if (worst < 0) break;
    Piece below, above;
    if (!maker.BestSplit(pieces[worst], &below, &above)) {
      pieces[worst].final = true;
      continue;
    }
    pieces[worst] = std::move(below);
    pieces.push_back(std::move(above));
  }
  for (Piece& piece : pieces) {
    cover.looseness = std::max(cover.looseness, piece.looseness);
    piece.hull.source = mesh.source;
    cover.pieces.push_back(std::move(piece.hull));
  }
  return cover;
}

}  // namespace roboplace::planner
