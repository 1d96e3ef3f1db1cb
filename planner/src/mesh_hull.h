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

}  // namespace roboplace::planner
