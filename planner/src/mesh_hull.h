// The convex hull of a triangle mesh (CGAL's convex_hull_3), for the clearance term of the cost:
// a link's hull contains the link, so distances to it are lower bounds of the true ones, and FCL
// measures them with GJK on the hull's vertices instead of a BVH traversal of every triangle.
#pragma once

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

}  // namespace roboplace::planner
