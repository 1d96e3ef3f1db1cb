// The convex hull of a triangle mesh (CGAL's convex_hull_3), for the clearance term of the cost:
// a link's hull contains the link, so distances to it are lower bounds of the true ones, and FCL
// measures them with GJK on the hull's vertices instead of a BVH traversal of every triangle.
#pragma once

#include <vector>

#include "roboplace/core/geometry.h"

namespace roboplace::planner {

/// The hull's vertices and outward-facing triangles; `source` names the mesh's file. A mesh
/// with fewer than 4 vertices or all of them coplanar has no solid hull: returned as it is. Throws
/// std::invalid_argument on a mesh without vertices.
TriangleMesh ConvexHull(const TriangleMesh& mesh);

/// Whether `mesh` is the closed surface of its own convex hull `hull` (ConvexHull(mesh)): every
/// distinct vertex of the mesh is a vertex of the hull and the two surfaces have the same area
/// (to 1e-6 relative). Such a mesh (most vendors' collision meshes are) is a convex solid: its
/// distances are those of the hull, exactly. Conservative: a convex mesh with a vertex inside a
/// flat face, or an open or doubled surface, is reported not convex.
bool IsOwnConvexHull(const TriangleMesh& mesh, const TriangleMesh& hull);

/// A convex polytope of few vertices that contains `hull` and lies within `tolerance` of it where
/// it can: the intersection of the hull's support half-spaces (each contains the hull) along the
/// 26 directions of a cube's faces, edges and corners, then,
/// round by round, along the directions that cut off its vertices farthest from the hull (from
/// the hull's closest point to the vertex), until every vertex is within `tolerance` of the hull
/// or `max_directions` are used. `looseness` is the farthest any vertex of it lies from the hull
/// (its Hausdorff distance from the hull). Empty `polytope` when `hull` is not a solid.
struct BoundingPolytope {
  TriangleMesh polytope;
  double looseness = 0.0;
};
BoundingPolytope MakeBoundingPolytope(const TriangleMesh& hull, double tolerance,
                                      int max_directions);

/// Convex pieces whose union covers the surface of `mesh`: the hulls of its triangles clipped to
/// the cells of a few cutting planes, each cell's cut where its hull lies farthest off the
/// surface, until every hull lies within `tolerance` of it or there are `max_pieces`.
/// `looseness` is how far the loosest lies off the surface: the farthest centroid of a hull face
/// not on a cutting plane (those pass through the solid, where nothing outside it comes closer
/// than to the surface). A point outside the solid is as far from the surface as from the
/// nearest piece at least, so the nearest piece's distance is a lower bound of a mesh's distance
/// that is tighter than its hull's; it does not see a shape wholly inside the solid (a caller
/// tests for that). No pieces for a mesh without a non-degenerate triangle; one for a convex mesh.
struct ConvexCover {
  std::vector<TriangleMesh> pieces;
  double looseness = 0.0;
};
ConvexCover MakeConvexCover(const TriangleMesh& mesh, double tolerance, int max_pieces);

}  // namespace roboplace::planner
